"""Time-dependent Reynolds equation (spec §6.1 with σ∂(PH)/∂T): steady limit, parallel-plate
squeeze film against the closed form (observed spatial order), observed temporal orders of BDF2
and backward Euler, and the squeeze-damping linearization against finite differences."""
from __future__ import annotations

import math

import numpy as np
import pytest

from tfc.airbearing.conditions import Attitude, OperatingConditions
from tfc.airbearing.setup import make_grid
from tfc.assembly import static_problem
from tfc.airbearing.steady import StaticAirBearing
from tfc.airbearing.transient import TransientAirBearing
from tfc.geometry.grid import ABSGrid

from .conftest import FlatSlider


def _rect_poisson_integral(a: float, b: float, terms: int = 401) -> float:
    """∫u dA of ∇²u = −1 on (0,a)×(0,b), u = 0 on the boundary (double sine series)."""
    m = np.arange(1, terms + 1, 2, dtype=float)[:, None]
    n = np.arange(1, terms + 1, 2, dtype=float)[None, :]
    return float(np.sum(64.0 * a * b / (math.pi ** 6 * m * m * n * n * (m * m / a ** 2 + n * n / b ** 2))))


def test_transient_converges_to_static_pressure(mtp_case):
    pb = static_problem(mtp_case)
    grid = make_grid(pb.slider, 33, 33, "graded")
    ab = StaticAirBearing(pb.slider, grid, pb.conditions, pb.slip_model)
    res = ab.solve_attitude(pb.suspension, pb.initial)
    att = Attitude(res.fh, res.pitch, res.roll)
    ab.tol = 1e-12
    p_static = ab.solve_pressure(att, p_init=res.pressure).p
    tr = TransientAirBearing(ab, tol=1e-12)
    state = tr.state_from_pressure(None, att)          # start from ambient pressure
    dt = 1e-7
    for _ in range(160):
        sol = tr.step(state, dt, att)
        state = sol.state
        dt *= 1.12
    err = np.max(np.abs(sol.p - p_static)) / pb.conditions.p0
    assert err < 1e-9
    # at steady state the time term vanishes: one more step needs no Newton correction
    assert tr.step(state, 1e-7, att).iterations == 0


@pytest.mark.parametrize("scheme", ["bdf2", "bdf1"])
def test_incompressible_squeeze_film_matches_closed_form(scheme):
    """Parallel plates approaching at V with Δp ≪ p0: F = 12 μ V/h³ ∫u dA (∇²u = −1).

    The spatial error of the discrete squeeze force decreases with the observed order 2."""
    L, W, h0, V = 1.0e-3, 0.8e-3, 2.0e-6, 1e-6
    mu, p0 = 1.8e-5, 101325.0
    cond = OperatingConditions(omega=0.0, radius=0.02, p0=p0, mean_free_path=1e-15, viscosity=mu)
    exact = 12.0 * mu * V / h0 ** 3 * _rect_poisson_integral(L, W)
    errs = []
    for n in (9, 17, 33):
        grid = ABSGrid.uniform(L, W, n, int(round(0.8 * (n - 1))) + 1)
        ab = StaticAirBearing(FlatSlider(L, W), grid, cond, "continuum")
        tr = TransientAirBearing(ab, scheme=scheme, tol=1e-13)
        att0 = Attitude(h0, 0.0, 0.0)
        p_qs = tr.squeeze_source_pressure(np.full(grid.shape, p0), att0, np.array([-V, 0.0, 0.0]))
        state = tr.state_from_pressure(p_qs, att0)
        dt, nsteps = 2e-4, 5          # h changes by 1e-3·h0 in all: compressibility negligible
        for k in range(1, nsteps + 1):
            sol = tr.step(state, dt, Attitude(h0 - V * dt * k, 0.0, 0.0))
            state = sol.state
        h_end = h0 - V * dt * nsteps
        F = grid.integrate(sol.p - p0) * (h_end / h0) ** 3   # back to h0 (F ∝ 1/h³)
        assert np.max(sol.p - p0) < 1e-4 * p0
        errs.append(abs(F - exact) / exact)
    order = math.log2(errs[0] / errs[1]), math.log2(errs[1] / errs[2])
    assert errs[-1] < 5e-3                  # observed: 6.6e-2, 1.6e-2, 4.0e-3
    assert 1.8 < order[0] < 2.3 and 1.8 < order[1] < 2.3, (errs, order)   # observed 2.08, 1.98


def _oscillating_run(scheme: str, nsteps: int, grid, ab_args) -> float:
    ab = StaticAirBearing(*ab_args[:1], grid, *ab_args[1:])
    tr = TransientAirBearing(ab, scheme=scheme, tol=1e-13)
    h0, th0, A, f = 60e-9, 150e-6, 0.3, 40e3
    T = 1.0 / f
    pss = ab.solve_pressure(Attitude(h0, th0, 0.0)).p
    state = tr.state_from_pressure(pss, Attitude(h0, th0, 0.0))
    dt = T / nsteps
    out = []
    for k in range(1, nsteps + 1):
        t = k * dt
        att = Attitude(h0 * (1.0 + A * math.sin(math.pi * f * t) ** 2), th0, 0.0)
        sol = tr.step(state, dt, att)
        state = sol.state
        if k % (nsteps // 20) == 0:
            out.append(grid.integrate(sol.p - ab.cond.p0))
    return np.array(out)          # load at t = T/20, 2T/20, ..., T


@pytest.mark.parametrize("scheme,expected", [("bdf2", 2.0), ("bdf1", 1.0)])
def test_observed_order_in_time_compressible_sliding_squeeze(scheme, expected):
    """A sliding, compressible, rarefied (FK) inclined-plate bearing whose spacing oscillates by
    30 %: the force after one period converges in Δt with the scheme's order (Richardson against
    a run with a 16× finer step)."""
    L, W = 1.0e-3, 0.8e-3
    cond = OperatingConditions(omega=1000.0, radius=0.01, p0=101325.0, mean_free_path=65e-9,
                               viscosity=1.8e-5)
    grid = ABSGrid.uniform(L, W, 17, 13)
    args = (FlatSlider(L, W), cond, "fk")
    ref = _oscillating_run(scheme, 640, grid, args)
    e = [np.max(np.abs(_oscillating_run(scheme, n, grid, args) - ref)) for n in (20, 40, 80)]
    orders = [math.log2(e[0] / e[1]), math.log2(e[1] / e[2])]
    assert abs(orders[1] - expected) < 0.2, (e, orders)


def test_squeeze_damping_matches_slow_forced_oscillation(mtp_case):
    """The linearized damping equals the out-of-phase force of the full transient solver under a
    slow prescribed oscillation of each attitude coordinate (first order in the frequency)."""
    pb = static_problem(mtp_case)
    grid = make_grid(pb.slider, 21, 21, "graded")
    ab = StaticAirBearing(pb.slider, grid, pb.conditions, pb.slip_model)
    res = ab.solve_attitude(pb.suspension, pb.initial)
    tr = TransientAirBearing(ab, tol=1e-12)
    att = Attitude(res.fh, res.pitch, res.roll)
    xp, yp = ab.load_point(pb.suspension)
    D = tr.squeeze_damping(res.pressure, att, xp, yp)
    f, nper, nsteps = 50.0, 2, 200                 # 50 Hz: far below the film's relaxation rate
    w = 2 * math.pi * f
    amp = np.array([0.02e-9, 0.2e-6, 0.2e-6])
    q0 = np.array(att.as_tuple())
    for k in range(3):
        state = tr.state_from_pressure(res.pressure, att)
        dt = nper / f / nsteps
        t = dt * np.arange(1, nsteps + 1)
        F = np.empty((nsteps, 3))
        for i, ti in enumerate(t):
            q = q0.copy()
            q[k] += amp[k] * math.sin(w * ti)
            sol = tr.step(state, dt, Attitude(*q))
            state = sol.state
            F[i] = ab.forces(sol.p, xp, yp)
        sel = t > 1.0 / f                           # skip the start-up period
        B = np.stack([np.sin(w * t[sel]), np.cos(w * t[sel]), np.ones(sel.sum())], 1)
        coef, *_ = np.linalg.lstsq(B, F[sel], rcond=None)
        D_dyn = coef[1] / (amp[k] * w)             # cos part: force ∝ velocity
        scale = np.max(np.abs(D[:, k]))
        assert np.allclose(D_dyn, D[:, k], rtol=0.02, atol=0.02 * scale), (k, D_dyn, D[:, k])
    assert D[0, 0] < 0                              # the squeeze film opposes the motion


def test_face_spacing_is_the_static_solvers_on_kept_parts(mtp_case):
    """The transient film's face spacings are the static solver's face/segment spacings (an
    override's clamp included), floored, exactly; the static solver keeps the added height's parts
    for the last array only (a new array is never given an older one's parts)."""
    pb = static_problem(mtp_case)
    grid = make_grid(pb.slider, 33, 33, "graded")

    class Clamped(StaticAirBearing):
        def face_spacing(self, attitude, added_height=None):
            return np.maximum(super().face_spacing(attitude, added_height), 6e-9)

    ref = StaticAirBearing(pb.slider, grid, pb.conditions, pb.slip_model)
    att = Attitude(8e-9, 120e-6, 1e-6)
    rng = np.random.default_rng(3)
    for kind in (StaticAirBearing, Clamped):
        ab = kind(pb.slider, grid, pb.conditions, pb.slip_model)
        tr = TransientAirBearing(ab)
        assert ab._kept_added is not None and ref._kept_added is None
        for added in (None, 2e-9 * rng.random(grid.shape), 3e-9 * rng.random(grid.shape)):
            for _ in range(2):   # the second call on the same array uses the kept parts
                got = tr.face_spacing(att, added)
                hf = ref.face_spacing(att, added)
                if kind is Clamped:
                    hf = np.maximum(hf, 6e-9)
                want = np.maximum(hf, tr.h_floor)
                if ab.face_model == "series":
                    assert np.array_equal(got[0], want)
                    assert np.array_equal(got[1], np.maximum(ref.segment_spacing(att, added), tr.h_floor))
                else:
                    assert np.array_equal(got, want)
