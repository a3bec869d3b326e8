"""Solver policy of the FE body: nested-dissection order, Cholesky factor vs AMG-PCG, fallback."""
import numpy as np
import pytest
import scipy.sparse as sp

from fem_models import AbsLoad, SliderBody
from fem_models import cholesky
from fem_models.cholesky import OperatorSolver, cholmod_available, constrain, tensor_nested_dissection
from tfc.errors import ConfigError
from tfc.geometry.grid import ABSGrid

from fem_test_helpers import coarse_body

needs_cholmod = pytest.mark.skipif(not cholmod_available(), reason="no optional CHOLMOD binding installed")


def installed(backend):
    return pytest.param(backend, marks=pytest.mark.skipif(
        not cholesky._module_imports(backend), reason=f"optional {backend} not installed"))


every_backend = pytest.mark.parametrize("backend", [installed(b) for b in cholesky.CHOLESKY_BACKENDS])


def laplacian_3d(nx, ny, nz):
    def d1(n):
        return sp.diags([-np.ones(n - 1), 2 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1])
    I = [sp.identity(n) for n in (nx, ny, nz)]
    return (sp.kron(sp.kron(d1(nx), I[1]), I[2]) + sp.kron(sp.kron(I[0], d1(ny)), I[2])
            + sp.kron(sp.kron(I[0], I[1]), d1(nz))).tocsr()


def test_nested_dissection_is_a_permutation_with_separators_last():
    shape = (9, 7, 5)
    node_id = np.arange(np.prod(shape)).reshape(shape)
    p = tensor_nested_dissection(node_id, leaf=8)
    assert np.array_equal(np.sort(p), np.arange(node_id.size))
    # the top separator (middle x plane, the longest direction) is eliminated last
    top = node_id[4].ravel()
    assert np.array_equal(np.sort(p[-top.size:]), np.sort(top))
    # no edge of the grid graph joins the two halves: left nodes precede right ones without coupling
    A = laplacian_3d(*shape)
    left, right = node_id[:4].ravel(), node_id[5:].ravel()
    assert A[left][:, right].nnz == 0


def test_constrain_keeps_spd_and_zero_rows():
    A = laplacian_3d(4, 3, 3)
    fixed = np.array([0, 5, 17])
    Am, keep = constrain(A, fixed)
    assert np.all(keep[fixed] == 0) and keep.sum() == A.shape[0] - 3
    assert (Am - Am.T).nnz == 0
    assert np.allclose(Am[fixed].toarray()[:, np.setdiff1d(np.arange(A.shape[0]), fixed)], 0)
    assert np.linalg.eigvalsh(Am.toarray()).min() > 0


@every_backend
@pytest.mark.parametrize("ncomp", [1, 3])
def test_cholesky_matches_amg_and_exact(ncomp, backend, monkeypatch):
    monkeypatch.setattr(cholesky, "CHOLESKY_BACKENDS", (backend,))
    shape = (8, 6, 5)
    L = laplacian_3d(*shape)
    A = sp.kron(L, sp.identity(ncomp)).tocsr() + sp.kron(L, np.ones((ncomp, ncomp)) * 0.1).tocsr()
    rng = np.random.default_rng(1)
    fixed = np.arange(0, A.shape[0], 17)
    b = rng.standard_normal((A.shape[0], 2))
    order = tensor_nested_dissection(np.arange(np.prod(shape)).reshape(shape))
    direct = OperatorSolver(A, fixed, ncomp=ncomp, order=order, method="direct", tol=1e-10)
    amg = OperatorSolver(A, fixed, ncomp=ncomp, method="amg", tol=1e-10)
    xd = direct.solve(b)
    assert direct.uses == "direct" and direct.iterations == 0 and direct._chol.backend == backend
    xa = amg.solve(b)
    assert amg.uses == "amg"
    free = np.setdiff1d(np.arange(A.shape[0]), fixed)
    exact = np.zeros_like(b)
    exact[free] = np.linalg.solve(A[free][:, free].toarray(), b[free])
    assert np.abs(xd - exact).max() < 1e-10 * np.abs(exact).max()
    assert np.abs(xa - exact).max() < 1e-7 * np.abs(exact).max()
    assert np.all(xd[fixed] == 0)


@every_backend
def test_not_positive_definite_falls_back_to_amg(backend, monkeypatch):
    monkeypatch.setattr(cholesky, "CHOLESKY_BACKENDS", (backend,))
    A = laplacian_3d(4, 4, 4) - 2.5 * sp.identity(64)  # indefinite
    s = OperatorSolver(A.tocsr(), np.zeros(0, int), method="direct")
    assert not s.factorize() and s.uses == "amg"


def test_missing_package_falls_back_to_amg(monkeypatch):
    def no_package(*a, **k):
        raise ImportError("no cvxopt")
    monkeypatch.setattr(cholesky, "CholeskySolver", no_package)
    A = laplacian_3d(5, 4, 4)
    s = OperatorSolver(A, np.zeros(0, int), method="direct", tol=1e-10)
    b = np.ones(A.shape[0])
    x = s.solve(b)
    assert s.uses == "amg" and s.iterations > 0
    assert np.linalg.norm(A @ x - b) < 1e-9 * np.linalg.norm(b)


def test_bad_method_is_a_config_error():
    with pytest.raises(ConfigError, match="elastic_solver"):
        SliderBody(coarse_body(), cache=False, elastic_solver="lu")


@pytest.fixture(scope="module")
def bodies():
    return {m: SliderBody(coarse_body(), cache=False, elastic_solver=m, thermal_solver=m)
            for m in ("amg", "auto")}


def abs_field(grid, h0, amp):
    X, Y = grid.mesh()
    return AbsLoad(htc=h0 * (1 + amp * np.cos(np.pi * X / grid.length) ** 2), grid=grid,
                   sink_temperature=310.0)


def test_auto_factorizes_at_the_second_abs_load_with_the_same_numbers(bodies):
    amg, auto = bodies["amg"], bodies["auto"]
    grid = ABSGrid.uniform(amg.body.length, amg.body.width, 31, 25)
    for i, (h0, amp) in enumerate([(1e5, 0.5), (1.2e5, 0.8), (1.25e5, 0.8)]):
        load = abs_field(grid, h0, amp)
        a, b = amg.solve(0.04, load), auto.solve(0.04, load)
        expect = "amg" if (i == 0 or not cholmod_available()) else "direct"
        assert auto._elastic_solver.uses == expect
        assert (max(v for k, v in b.iterations.items() if k.startswith("elastic")) == 0) == (expect == "direct")
        dT = np.abs(a.temperature - b.temperature).max()
        assert dT < 1e-7 * (a.temperature.max() - auto.ambient_temperature)
        du = np.abs(a.displacement - b.displacement).max()
        assert du < 1e-6 * np.abs(a.displacement).max()
        assert b.heat["balance_error"] < 1e-8
    assert amg._elastic_solver.uses == "amg"


def test_expect_resolves_factorizes_at_once():
    body = SliderBody(coarse_body(), cache=False)
    body.expect_resolves()
    sol = body.solve(0.02, AbsLoad(htc=1e5))
    expect = "direct" if cholmod_available() else "amg"
    assert body._elastic_solver.uses == expect
    assert sol.summary()["peak_protrusion_nm"] > 0


@needs_cholmod
def test_refresh_preconditions_with_the_stale_factor_then_refactorizes():
    shape = (8, 7, 6)
    L = laplacian_3d(*shape)
    n = L.shape[0]
    order = tensor_nested_dissection(np.arange(n).reshape(shape))
    s = OperatorSolver(L + sp.identity(n), np.zeros(0, int), order=order, method="direct", tol=1e-12)
    b = np.random.default_rng(2).standard_normal(n)
    s.solve(b)
    for scale, refactor in ((1.02, False), (3.0, True)):  # a near operator, then a far one
        A = (L + scale * sp.identity(n)).tocsr()
        s.refresh(A)
        x = s.solve(b)
        assert 0 < s.iterations
        assert (s.iterations > s.stale_iterations) == refactor
        assert np.linalg.norm(A @ x - b) < 1e-11 * np.linalg.norm(b)
    s.refresh(A)
    s.solve(b)  # the poor contraction above refactorized this operator: exact solve
    assert s.iterations == 0 and not s._stale


@every_backend
@pytest.mark.parametrize("nested_dissection", [False, True])
def test_backend_solves_one_and_several_right_hand_sides(backend, nested_dissection):
    shape = (7, 5, 4)
    A = laplacian_3d(*shape) + 0.1 * sp.identity(140)
    order = tensor_nested_dissection(np.arange(140).reshape(shape)) if nested_dissection else None
    f = cholesky.CholeskySolver(A, order, backend=backend)
    b = np.random.default_rng(3).standard_normal((140, 3))
    exact = np.linalg.solve(A.toarray(), b)
    assert f.backend == backend and f.factor_s >= 0
    assert np.abs(f.solve(b) - exact).max() < 1e-12 * np.abs(exact).max()
    x1 = f.solve(b[:, 1])
    assert x1.shape == (140,) and np.abs(x1 - exact[:, 1]).max() < 1e-12 * np.abs(exact).max()


def test_backend_preference_and_none(monkeypatch):
    assert set(cholesky.CHOLESKY_BACKENDS) == {"cvxopt", "scikit-sparse"}
    monkeypatch.setattr(cholesky, "CHOLESKY_BACKENDS", ("no-such-binding", "cvxopt"))
    monkeypatch.setitem(cholesky._BACKEND_MODULES, "no-such-binding", "no_such_module_xyz")
    assert cholesky.cholesky_backend() == ("cvxopt" if cholesky._module_imports("cvxopt") else None)
    monkeypatch.setattr(cholesky, "CHOLESKY_BACKENDS", ("no-such-binding",))
    monkeypatch.setitem(cholesky._BACKEND_MODULES, "no-such-binding", "no_such_module_xyz")
    assert cholesky.cholesky_backend() is None and not cholmod_available()
    with pytest.raises(ImportError, match="tfc.direct."):
        cholesky.CholeskySolver(sp.identity(3).tocsr())


@needs_cholmod
def test_zero_right_hand_side_column_is_zero():
    A = laplacian_3d(5, 4, 3)
    s = OperatorSolver(A, np.array([0]), method="direct", tol=1e-12)
    b = np.zeros((A.shape[0], 2))
    b[1:, 1] = 1.0
    x = s.solve(b)
    assert np.all(x[:, 0] == 0) and np.linalg.norm(A[1:, 1:] @ x[1:, 1] - b[1:, 1]) < 1e-11 * np.linalg.norm(b)


def test_environment_pins_the_backend_or_turns_the_direct_path_off(monkeypatch):
    """TFC_CHOLESKY=none gives the AMG path whatever is installed; a binding's name is used when it
    imports; anything else is a clear error naming the variable and the choices."""
    monkeypatch.setenv("TFC_CHOLESKY", "none")
    assert cholesky.cholesky_backend() is None
    for name in cholesky.CHOLESKY_BACKENDS:
        monkeypatch.setenv("TFC_CHOLESKY", name)
        assert cholesky.cholesky_backend() == (name if cholesky._module_imports(name) else None)
    monkeypatch.setenv("TFC_CHOLESKY", "mumps")
    with pytest.raises(ConfigError, match="TFC_CHOLESKY.*cvxopt, scikit-sparse or none"):
        cholesky.cholesky_backend()
