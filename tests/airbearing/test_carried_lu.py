"""The coupled loop's static Newton on a carried LU (issue 18): GMRES preconditioned with the
previous attitude solve's factorization gives the same attitude, stiffness and pressure as
plain Newton, with fewer factorizations; where GMRES cannot converge it factorizes instead."""
import numpy as np
import pytest

import tfc.airbearing.krylov as krylov
import tfc.airbearing.reynolds as reynolds
import tfc.airbearing.steady as steady
from tfc.airbearing.conditions import Attitude
from tfc.assembly import coupled_loop
from tfc.config import load_case

COARSE = {"solver.grid_nx": 49, "solver.grid_ny": 49, "body.overrides": {"mesh_resolution": 0.4}}


@pytest.fixture(scope="module")
def loop():
    model = coupled_loop(load_case("builtin:femto-tfc", COARSE))
    start = model.static()
    X, Y = model.grid.mesh()
    tr = model.case.slider.transducer
    bump = 3e-9 * np.exp(-((X - tr.x) ** 2 + (Y - tr.y) ** 2) / (2 * (40e-6) ** 2))  # a 3 nm dome
    return model, start, bump


def _count_factorizations(monkeypatch):
    calls = [0]
    real = reynolds.factorize

    def counted(*a, **k):
        calls[0] += 1
        return real(*a, **k)
    monkeypatch.setattr(reynolds, "factorize", counted)
    monkeypatch.setattr(steady, "factorize", counted)
    return calls


def _solve(model, start, bump, carried):
    ab = model.airbearing
    ab._carried = carried
    return ab.solve_attitude(model.suspension, Attitude(start.fh, start.pitch, start.roll), bump, start.pressure,
                             tol=model.problem.tolerance, max_iterations=model.problem.max_iterations)


def test_the_coupled_loop_carries_the_lu_and_a_cold_solve_stands_alone(loop):
    model, start, _ = loop
    assert model.airbearing.carry_factorization
    assert model.airbearing._carried is not None   # the last solve's LU, kept for the next one
    assert model.detached().airbearing._carried is None


def test_carried_lu_gives_the_plain_newton_attitude_with_fewer_factorizations(loop, monkeypatch):
    model, start, bump = loop
    ab = model.airbearing
    model.static()                       # the unheated attitude's LU: the one carried
    lu = ab._carried
    calls = _count_factorizations(monkeypatch)
    plain = _solve(model, start, bump, None)
    n_plain = calls[0]
    calls[0] = 0
    carried = _solve(model, start, bump, lu)
    n_carried = calls[0]
    assert n_carried < n_plain
    assert n_carried >= 1                # the stiffness at the converged point: a fresh LU
    assert abs(carried.fh - plain.fh) < 1e-6 * plain.fh
    assert abs(carried.pitch - plain.pitch) < 1e-6 * abs(plain.pitch)
    assert abs(carried.roll - plain.roll) < 1e-6 * abs(plain.pitch)
    np.testing.assert_allclose(carried.pressure, plain.pressure, rtol=1e-6)
    np.testing.assert_allclose(carried.stiffness, plain.stiffness, rtol=1e-4,
                               atol=1e-6 * np.abs(plain.stiffness).max())


def test_a_carried_lu_too_far_off_falls_back_to_factorizing(loop, monkeypatch):
    model, start, bump = loop
    model.static()
    lu = model.airbearing._carried
    plain = _solve(model, start, bump, None)
    monkeypatch.setattr(krylov, "STALE_LU_RESTART", 1)   # GMRES cannot converge in one iteration
    calls = _count_factorizations(monkeypatch)
    fallback = _solve(model, start, bump, lu)
    assert calls[0] >= 2
    assert abs(fallback.fh - plain.fh) < 1e-6 * plain.fh
    assert abs(fallback.pitch - plain.pitch) < 1e-6 * abs(plain.pitch)


def test_stale_lu_gmres_solves_to_its_tolerance_or_says_it_cannot():
    rng = np.random.default_rng(0)
    n = 60
    A = np.eye(n) * 4 + 0.3 * rng.standard_normal((n, n)) / np.sqrt(n)
    M = A + 0.05 * np.diag(rng.standard_normal(n))      # a nearby matrix's exact inverse
    Minv = np.linalg.inv(M)
    b = rng.standard_normal(n)
    x = krylov.stale_lu_gmres(A, b, lambda r: Minv @ r, rtol=1e-10)
    assert x is not None and np.linalg.norm(b - A @ x) <= 1e-10 * np.linalg.norm(b)
    assert krylov.stale_lu_gmres(A, b, lambda r: r, rtol=1e-10, restart=2) is None
