"""AMG-PCG with the rigid modes deflated (fem_models.elasticity.AMGSolver) and the recycled
Galerkin guess from the kept products A u (fem_models.SliderBody)."""
import numpy as np
import pytest
import scipy.sparse.linalg as spla

from fem_models import AbsLoad, SliderBody
from fem_models.cholesky import constrain
from fem_models.elasticity import AMGSolver

from fem_test_helpers import coarse_body


@pytest.fixture(scope="module")
def body():
    return SliderBody(coarse_body(), cache=False)


def _thermal_rhs(sb):
    sol = sb.solve(0.05, AbsLoad(htc=1e5))
    theta = sol.temperature - sb.ambient_temperature
    return sb.elast.C @ (theta + sb.ambient_temperature - sb.reference_temperature)


@pytest.mark.parametrize("constraint", ["back-fixed", "free"])
def test_deflated_cg_solves_the_same_system_in_fewer_iterations(body, constraint):
    """Deflating the six (masked) rigid motions keeps the solution — against a direct solve of
    the constrained system, within what the residual tolerance allows (κ-bounded) — and removes
    the iterations the isolated small eigenvalue of the component-block preconditioner cost
    (measured on this mesh: 70 → 51 back-fixed, 111 → 70 free)."""
    sb = body if constraint == "back-fixed" else SliderBody(body.body, constraint=constraint, cache=False)
    b = _thermal_rhs(sb)
    es = sb._elastic_solver
    A, fixed = sb.elast.A, np.flatnonzero(es._keep == 0)
    Am, keep = constrain(A, fixed)
    exact = spla.spsolve(Am.tocsc(), b * keep)
    runs = {}
    for modes in (None, sb.elast.R):
        s = AMGSolver(Am, fixed, P=sb.elast.A_lumped, ncomp=3, tol=1e-9, constrained=True, coarse_modes=modes)
        x = s.solve(b)
        assert np.abs(x[fixed]).max() == 0.0
        assert np.abs(x - exact).max() < 1e-5 * np.abs(exact).max()
        assert np.allclose(s.last_product, Am @ x, rtol=0, atol=1e-12 * np.abs(b).max())
        assert s.history[-1] <= 1e-9 * 10
        runs[modes is None] = (x, s.iterations)
    (xd, itd), (xp, itp) = runs[False], runs[True]
    assert itd < 0.85 * itp, (itd, itp)
    assert np.abs(xd - xp).max() < 1e-5 * np.abs(exact).max()


def test_deflation_space_is_masked_and_a_orthonormal(body):
    s = body._elastic_solver.amg()
    W, AW = s._W, s._AW
    assert W.shape[1] == 6
    assert np.abs(W[s._keep == 0]).max() == 0.0
    assert np.allclose(W.T @ AW, np.eye(6), atol=1e-10)


def test_recycled_products_give_the_galerkin_guess_without_products(body):
    """The Galerkin guess from the kept products A u equals the one that multiplies them out (on
    the AMG-PCG path, also where a Cholesky binding is installed: a factorized operator solves
    exactly and keeps no products)."""
    sb = SliderBody(body.body, cache=False, elastic_solver="amg", thermal_solver="amg")
    sb.expect_resolves()
    for h in (1e5, 1.1e5, 1.2e5):
        sb.solve(0.05, AbsLoad(htc=h))
    es = sb._elastic_solver
    keep = es._keep
    assert len(sb._u_history) == len(sb._Au_history) == 3
    for u, au in zip(sb._u_history, sb._Au_history):
        assert np.allclose(au, es.Am @ (u * keep), rtol=0, atol=1e-12 * np.abs(au).max())
    b = _thermal_rhs(body) * keep
    basis = [u * keep for u in sb._u_history]
    g1 = sb._galerkin_guess(es.Am, b, basis, sb._Au_history)
    g2 = sb._galerkin_guess(es.Am, b, basis)
    assert np.allclose(g1, g2, rtol=0, atol=1e-9 * np.abs(g2).max())
