"""Newmark-β integrator (spec §9.1, §9.8, B.7): energy, order, forced response, subdivision."""
import numpy as np
import pytest

from tfc.dynamics.newmark import NewmarkIntegrator, NewmarkParameters, newmark_linear
from tfc.dynamics.slider_eom import forced_response_1dof
from tfc.errors import ConfigError, ConvergenceError


def test_energy_conserved_undamped_linear_2dof():
    """Average acceleration conserves ½vᵀMv + ½qᵀKq exactly for linear undamped systems."""
    M = np.diag([2.0, 1.0])
    K = np.array([[600.0, -200.0], [-200.0, 200.0]])
    C = np.zeros((2, 2))
    # coarse step (ω_max h ≈ 1.4): energy still exact, only the period is distorted
    res = newmark_linear(M, C, K, [1e-3, -2e-3], [0.0, 0.3], 0.0, 7.0, 0.07,
                         params=NewmarkParameters(rtol=1e-13, atol=1e-20))
    E = 0.5 * np.einsum("ti,ij,tj->t", res.v, M, res.v) + 0.5 * np.einsum("ti,ij,tj->t", res.q, K, res.q)
    assert np.max(np.abs(E - E[0])) / E[0] < 1e-11


def test_gamma_above_half_dissipates():
    M, K, C = np.eye(1), np.eye(1) * 100.0, np.zeros((1, 1))
    res = newmark_linear(M, C, K, [1.0], [0.0], 0.0, 10.0, 0.05,
                         params=NewmarkParameters(beta=0.3025, gamma=0.6))
    E = 0.5 * res.v[:, 0] ** 2 + 50.0 * res.q[:, 0] ** 2
    assert E[-1] < 0.9 * E[0]


def _damped_exact(t, x0, v0, wn, zeta):
    wd = wn * np.sqrt(1 - zeta ** 2)
    A = x0
    B = (v0 + zeta * wn * x0) / wd
    return np.exp(-zeta * wn * t) * (A * np.cos(wd * t) + B * np.sin(wd * t))


@pytest.mark.parametrize("solver", ["newton", "quasi-newton"])
def test_second_order_convergence(solver):
    """Observed order of the displacement error at t = 1 s for a damped oscillator ≈ 2."""
    m, k, zeta = 1.0, (2 * np.pi * 2.0) ** 2, 0.05
    wn = np.sqrt(k / m)
    c = 2 * zeta * wn * m
    errs = []
    hs = [1 / 100, 1 / 200, 1 / 400, 1 / 800]
    for h in hs:
        if solver == "newton":
            res = newmark_linear([[m]], [[c]], [[k]], [1.0], [0.0], 0.0, 1.0, h)
        else:
            integ = NewmarkIntegrator([[m]], lambda q, v, t: -k * q - c * v, None,
                                      NewmarkParameters(solver="quasi-newton", rtol=1e-13, atol=1e-15))
            res = integ.integrate([1.0], [0.0], 0.0, 1.0, h)
        errs.append(np.max(np.abs(res.q[:, 0] - _damped_exact(res.t, 1.0, 0.0, wn, zeta))))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(np.abs(orders - 2.0) < 0.05), orders


def test_fd_newton_nonlinear_duffing_order():
    """FD-Jacobian Newton on a Duffing oscillator: order 2 against a fine reference."""
    k, k3 = 100.0, 5e4

    def f(q, v, t):
        return -k * q - k3 * q ** 3 - 0.2 * v

    sols = {}
    for h in [1 / 200, 1 / 400, 1 / 800, 1 / 6400]:
        integ = NewmarkIntegrator([[1.0]], f, None, NewmarkParameters(rtol=1e-12, atol=1e-14))
        sols[h] = integ.integrate([0.05], [0.0], 0.0, 0.5, h).q[-1, 0]
    ref = sols[1 / 6400]
    e = [abs(sols[h] - ref) for h in [1 / 200, 1 / 400, 1 / 800]]
    orders = np.log2(np.array(e[:-1]) / np.array(e[1:]))
    assert np.all(np.abs(orders - 2.0) < 0.15), orders


def test_forced_response_matches_spec_9_8():
    """Steady-state amplitude and phase of a harmonically forced 1-DOF vs spec §9.8 [D 5.4]."""
    m, fn, zeta, F0 = 2e-6, 3000.0, 0.05, 1e-3
    K = m * (2 * np.pi * fn) ** 2
    c = 2 * zeta * np.sqrt(K * m)
    for f in [0.6 * fn, 1.0 * fn, 1.7 * fn]:
        w = 2 * np.pi * f
        T = 1 / f
        h = T / 100
        n_per = 60
        res = newmark_linear([[m]], [[c]], [[K]], [0.0], [0.0], 0.0, n_per * T, h,
                             f_ext=lambda t: np.array([F0 * np.cos(w * t)]),
                             params=NewmarkParameters(rtol=1e-12, atol=1e-20))
        sel = res.t > (n_per - 10) * T
        t, x = res.t[sel], res.q[sel, 0]
        A = np.column_stack([np.cos(w * t), np.sin(w * t), np.ones_like(t)])
        (a_c, a_s, _), *_ = np.linalg.lstsq(A, x, rcond=None)
        amp = np.hypot(a_c, a_s)
        phase = np.arctan2(a_s, a_c)        # x = X cos(wt - phase)
        X, ph = forced_response_1dof(F0, K, f, fn, zeta)
        # transient decays as exp(-ζ ω_n t): after 50 forcing periods (f ≤ 1.7 fn) it is < 3e-5 of
        # its start; Newmark's relative frequency error (ωh)²/12 ≈ 3e-4 (h = T/100) bounds the rest.
        # error budget: δr/r = (ωh)²/12 propagated through dX/dr and dφ/dr, plus 1e-3
        dr = (w * h) ** 2 / 12 * (f / fn)
        r = f / fn
        D = (1 - r * r) ** 2 + (2 * zeta * r) ** 2
        dlnX_dr = abs(2 * r * (1 - r * r) - 4 * zeta ** 2 * r) / D
        dphi_dr = 2 * zeta * (1 + r * r) / D
        assert abs(amp / X - 1) < 1e-3 + 1.5 * dlnX_dr * dr
        assert abs(phase - ph) < 1e-3 + 1.5 * dphi_dr * dr


def _hardening(k3):
    def f(q, v, t):
        return -1.0 * q - k3 * q ** 3
    return f


def test_subdivision_triggers_on_hard_nonlinearity():
    """Fixed-point iteration contracts only while k_eff β h²/m < 1: at large amplitude of a
    hardening spring (k_eff = 1 + 3 k3 q²) the step is halved, and the halved step equals two
    converged half steps of a Newton solve."""
    k3 = 4e4
    h = 0.01
    params = NewmarkParameters(solver="fixed-point", rtol=1e-12, atol=1e-15, max_iter=40)
    integ = NewmarkIntegrator([[1.0]], _hardening(k3), None, params)
    res = integ.integrate([0.5], [0.0], 0.0, 0.2, h)     # k_eff β h² = 0.75 → 1.9 near q = 0.5
    assert res.summary()["subdivided_steps"] > 0 and np.all(np.isfinite(res.q))
    # redo the first subdivided step: fixed point must subdivide ...
    k0 = int(np.flatnonzero(res.halvings)[0])
    t0, q0, v0, a0 = res.t[k0], res.q[k0], res.v[k0], res.a[k0]
    q1, v1, a1, info = integ.step(t0, q0, v0, a0, h)
    assert info.halvings >= 1 and info.substeps >= 2
    # ... and reproduce Newton on the same substeps
    newton = NewmarkIntegrator([[1.0]], _hardening(k3),
                               lambda q, v, t: (np.diag(1 + 3 * k3 * q ** 2), None),
                               NewmarkParameters(rtol=1e-12, atol=1e-15, max_halvings=0))
    hs = h / info.substeps
    q, v, a = q0, v0, a0
    for k in range(info.substeps):
        q, v, a, _ = newton.step(t0 + k * hs, q, v, a, hs)
    assert abs(q[0] - q1[0]) < 1e-10 and abs(v[0] - v1[0]) < 1e-8


def test_subdivision_limit_raises_convergence_error():
    params = NewmarkParameters(solver="fixed-point", max_iter=5, max_halvings=1)
    integ = NewmarkIntegrator([[1.0]], lambda q, v, t: -1e6 * q, None, params)
    with pytest.raises(ConvergenceError) as ei:
        integ.integrate([1.0], [0.0], 0.0, 0.1, 0.05)
    assert ei.value.history and "halvings" in str(ei.value)


def test_parameter_validation():
    with pytest.raises(ConfigError) as ei:
        NewmarkParameters(beta=0.1, gamma=0.5, solver="newtn")
    msg = str(ei.value)
    assert "newmark.beta" in msg and "did you mean 'newton'" in msg
    with pytest.raises(ConfigError):
        NewmarkParameters(gamma=0.4)
    with pytest.raises(ConfigError):
        NewmarkIntegrator([[1.0, 0.0], [0.0, -1.0]], lambda q, v, t: 0 * q)


def test_contraction_stop_ends_within_tolerance_with_fewer_evaluations():
    """``stop="contraction"`` (Hairer & Wanner's rule θ/(1-θ)·e_k <= 1) ends a step one force
    evaluation earlier than the correction test, and the iterate it keeps is still within the
    tolerance of the fully converged step (quasi-Newton from a linear tangent on a Duffing
    oscillator: each step contracts ~10²×, as the coupled film tangent does)."""
    k, k3, c = 100.0, 5e4, 0.2

    def f(q, v, t):
        return -k * q - k3 * q ** 3 - c * v

    def tangent(q, v, t):           # the linear part only: Broyden corrects the cubic stiffness
        return np.array([[k + 3 * k3 * 0.04 ** 2]]), np.array([[c]])

    atol = 1e-9
    runs = {}
    for stop, tol in (("correction", atol), ("contraction", atol), ("correction", 1e-15)):
        integ = NewmarkIntegrator([[1.0]], f, tangent, NewmarkParameters(solver="quasi-newton", rtol=1e-14,
                                                                         atol=tol, stop=stop))
        steps = []
        for q0, v0 in ((0.05, 0.0), (0.03, 1.0), (-0.04, -0.5), (0.0, 2.0)):
            q1, v1, a1, info = integ.step(0.0, [q0], [v0], integ.initial_acceleration([q0], [v0], 0.0), 1e-2)
            steps.append((q1[0], info.force_evaluations))
        runs[(stop, tol)] = steps
    ref = runs[("correction", 1e-15)]
    for stop in ("correction", "contraction"):
        assert all(abs(s[0] - r[0]) <= atol for s, r in zip(runs[(stop, atol)], ref)), stop
    evals = {stop: sum(s[1] for s in runs[(stop, atol)]) for stop in ("correction", "contraction")}
    assert evals["contraction"] < evals["correction"], evals


def test_stop_validation():
    with pytest.raises(ConfigError) as ei:
        NewmarkParameters(stop="contractoin")
    assert "newmark.stop" in str(ei.value) and "did you mean 'contraction'" in str(ei.value)
    with pytest.raises(ConfigError):
        NewmarkParameters(max_accepted_correction=0.5)
