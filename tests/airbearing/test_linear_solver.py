"""Low-memory linear solves of the Reynolds Newton steps (issue 17 item 5): AMG-preconditioned
Krylov in the place of the sparse LU gives the same pressures and the same flying attitude."""
import numpy as np
import pytest
import scipy.sparse as sp

from tfc.airbearing import Attitude, OperatingConditions, StaticAirBearing, SuspensionLoad
from tfc.airbearing import reynolds
from tfc.airbearing.gridgen import graded_grid
from tfc.airbearing.reynolds import AMGKrylovSolve, SparsePattern, factorize, resolve_linear_solver
from tfc.errors import ConvergenceError

COND = OperatingConditions(omega=1000.0, radius=0.02, skew=0.1)


def _solver(slider, linear_solver, n=33):
    return StaticAirBearing(slider, graded_grid(slider, n, n), COND, "fk-wb2", linear_solver=linear_solver)


def test_auto_picks_the_lu_below_the_threshold_and_amg_above():
    assert resolve_linear_solver("auto", reynolds.AMG_MIN_UNKNOWNS) == "lu"
    assert resolve_linear_solver("auto", reynolds.AMG_MIN_UNKNOWNS + 1) == "amg"
    assert resolve_linear_solver("amg", 10) == "amg" and resolve_linear_solver("lu", 10**7) == "lu"
    with pytest.raises(ValueError, match="linear_solver must be one of"):
        resolve_linear_solver("cholesky", 10)


def test_amg_solve_matches_the_lu_on_the_reynolds_jacobian(two_rail_slider):
    ab = _solver(two_rail_slider, "lu")
    att = Attitude(20e-9, 100e-6, 5e-6)
    hf = (ab.face_spacing(att), ab.segment_spacing(att))
    ff = ab.flux_function(hf, want_dh=True)(*ab.net.gather(np.ones(ab.n)))
    J = ab.net.jacobian(ff)
    B = np.column_stack([ab.net.residual(ff.F), ab.net.sensitivity(ff, ab.face_basis)])
    x_lu = factorize(J, order=ab.net.order).solve(B)
    amg = factorize(J, order=ab.net.order, solver="amg")
    assert isinstance(amg, AMGKrylovSolve) and amg.shape == J.shape and amg.nnz >= J.nnz
    x = amg.solve(B)
    assert x.shape == B.shape
    for k in range(B.shape[1]):   # true residuals within the solver's tolerance
        assert np.linalg.norm(B[:, k] - J @ x[:, k]) <= 10 * amg.rtol * np.linalg.norm(B[:, k])
    assert np.abs(x - x_lu).max() <= 1e-8 * np.abs(x_lu).max()
    assert np.array_equal(amg.solve(np.zeros(ab.n)), np.zeros(ab.n))
    assert len(amg.iterations) == B.shape[1] and max(amg.iterations) < 100


def test_amg_solve_that_misses_its_tolerance_raises(two_rail_slider):
    ab = _solver(two_rail_slider, "amg", n=17)
    ff = ab.flux_function(ab.face_spacing(Attitude(20e-9, 100e-6, 0.0)))(*ab.net.gather(np.ones(ab.n)))
    solve = AMGKrylovSolve(ab.net.jacobian(ff), "unit solve", [0.5], rtol=1e-30, max_iterations=40)
    with pytest.raises(ConvergenceError, match="Krylov solve reached") as err:
        solve.solve(np.ones(ab.n))   # below round-off: never reached
    assert err.value.history == [0.5]


@pytest.mark.parametrize("method", ["bordered", "nested"])
def test_attitude_with_amg_equals_the_lu_attitude(two_rail_slider, method):
    susp = SuspensionLoad(preload=20e-3, offset_x=20e-6, pitch_torque=0.2e-6, roll_torque=0.05e-6)
    results = {}
    for solver in ("lu", "amg"):
        ab = _solver(two_rail_slider, solver)
        assert ab.net.linear_solver == solver
        results[solver] = ab.solve_attitude(susp, Attitude(20e-9, 100e-6, 0.0), tol=1e-9, method=method)
    lu, amg = results["lu"], results["amg"]
    assert amg.history[-1]["residual"] < 1e-9
    assert amg.fh == pytest.approx(lu.fh, rel=1e-8)
    assert amg.pitch == pytest.approx(lu.pitch, rel=1e-8)
    assert amg.roll == pytest.approx(lu.roll, rel=1e-6, abs=1e-6 * abs(lu.pitch))
    assert np.abs(amg.pressure - lu.pressure).max() <= 1e-7 * lu.pressure.max()
    assert np.allclose(amg.stiffness, lu.stiffness, rtol=1e-6, atol=1e-8 * np.abs(lu.stiffness).max())


def test_sparse_pattern_sums_duplicates_like_a_coo_matrix():
    rng = np.random.default_rng(3)
    n, m = 40, 300
    rows, cols, vals = rng.integers(0, n, m), rng.integers(0, n, m), rng.standard_normal(m)
    pat = SparsePattern(rows, cols, n)
    _, inverse = np.unique(rows.astype(np.int64) * n + cols, return_inverse=True)
    assert pat.inverse.dtype == np.int32 and np.array_equal(pat.inverse, inverse)
    ref = sp.coo_matrix((vals, (rows, cols)), shape=(n, n)).tocsr()
    A = pat.matrix(vals)
    assert A.nnz == ref.nnz == pat.nnz
    assert np.allclose(A.toarray(), ref.toarray(), rtol=0, atol=1e-15)
