"""Slider EOM (spec §9.2, §9.3, §12.5, A.8, A.9): modal analysis, free response, frames."""
import math

import numpy as np
import pytest
from scipy.linalg import eigh

from tfc.dynamics.newmark import NewmarkParameters, newmark_linear
from tfc.dynamics.slider_eom import (ActuatorMotion, RigidSlider, SliderEOM, Suspension,
                                     generalized_from_abs_fields, generalized_from_point_forces,
                                     generalized_from_resultants, jacobian_about, modal_analysis,
                                     offtrack_downtrack, point_jacobian, disk_direction)
from tfc.errors import ConfigError
from tfc.geometry.grid import ABSGrid


def test_box_inertia_reproduces_table_6_2():
    b = RigidSlider.pico()
    assert b.mass == pytest.approx(1.59e-6, rel=1e-3)
    assert b.I_pitch == pytest.approx(2.19e-13, rel=5e-3)     # J = M(L² + T²)/12


def test_modal_1dof_hand_values():
    m, k, c = 2e-6, 3e5, 1e-3
    r = modal_analysis([[m]], [[c]], [[k]])
    wn = math.sqrt(k / m)
    zeta = c / (2 * math.sqrt(k * m))
    assert r.frequencies_hz[0] == pytest.approx(wn / (2 * math.pi), rel=1e-12)
    assert r.damping_ratios[0] == pytest.approx(zeta, rel=1e-10)
    assert r.damped_frequencies_hz[0] == pytest.approx(wn * math.sqrt(1 - zeta ** 2) / (2 * math.pi), rel=1e-12)


def _three_dof_system(alpha=2e3, beta=2e-8):
    """Femto slider on Table 5.1 springs with a dense symmetric air-bearing Jacobian."""
    body = RigidSlider.femto()
    eom = SliderEOM(body, Suspension.table_5_1(c_z=0, c_pitch=0, c_roll=0), ndof=3)
    Jab = -np.array([[2.0e6, -150.0, 20.0], [-150.0, 0.09, 0.001], [20.0, 0.001, 0.05]])
    M, C0, K = eom.linearized(ab_jacobian=Jab)
    C = alpha * M + beta * K
    return M, C, K


def test_modal_3dof_matches_generalized_eigenproblem_and_rayleigh_damping():
    M, C, K = _three_dof_system()
    w2, _ = eigh(K, M)
    w = np.sqrt(w2)
    r = modal_analysis(M, C, K)
    assert np.allclose(r.frequencies_hz, w / (2 * np.pi), rtol=1e-9)
    assert np.allclose(r.damping_ratios, 2e3 / (2 * w) + 2e-8 * w / 2, rtol=1e-8)
    r0 = modal_analysis(M, np.zeros((3, 3)), K)
    assert np.allclose(r0.damping_ratios, 0.0, atol=1e-9)


def _fit_peaks(t, x):
    i = np.flatnonzero((x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:])) + 1
    a, b, c = x[i - 1], x[i], x[i + 1]
    dt = t[1] - t[0]
    off = 0.5 * (a - c) / (a - 2 * b + c)            # parabolic interpolation of each maximum
    tp = t[i] + off * dt
    xp = b - 0.25 * (a - c) * off
    return tp, xp


@pytest.mark.parametrize("mode", [0, 1, 2])
def test_free_response_newmark_matches_modes(mode):
    """Free response of the linearised 3-DOF system from one mode shape (Rayleigh damping keeps
    the modes real): the period between interpolated peaks and the logarithmic decrement give
    f_d and ζ. Tolerance: Newmark's period error (ω h)²/12 (h = T/400 → 2.1e-5), the parabolic
    peak interpolation error O((ω h)²/ζ-free) ~ 1e-5, and no numerical damping (γ = 1/2)."""
    M, C, K = _three_dof_system()
    w2, V = eigh(K, M)
    r = modal_analysis(M, C, K)
    fd = r.damped_frequencies_hz[mode]
    zeta = r.damping_ratios[mode]
    T = 1 / fd
    h = T / 400
    q0 = V[:, mode] / np.max(np.abs(V[:, mode]))
    res = newmark_linear(M, C, K, q0 * 1e-9, np.zeros(3), 0.0, 12 * T, h,
                         params=NewmarkParameters(rtol=1e-12, atol=1e-24))
    eta = res.q @ (M @ V[:, mode])                       # modal coordinate
    tp, xp = _fit_peaks(res.t, eta)
    tp, xp = tp[1:], xp[1:]
    period = np.mean(np.diff(tp))
    n = len(xp) - 1
    delta = math.log(xp[0] / xp[-1]) / n
    zeta_fit = delta / math.sqrt(4 * math.pi ** 2 + delta ** 2)
    wh = 2 * math.pi * h / T
    assert 1 / period == pytest.approx(fd, rel=3 * wh ** 2 / 12 + 1e-5)
    assert zeta_fit == pytest.approx(zeta, rel=2e-3, abs=2e-5)


def test_rotating_frame_terms_vanish_without_actuator_rotation():
    body = RigidSlider.femto()
    rng = np.random.default_rng(0)
    q, qd = rng.normal(size=6) * 1e-6, rng.normal(size=6) * 1e-2
    eom0 = SliderEOM(body, Suspension.table_5_1(), ndof=6)
    assert np.all(eom0.rotating_frame_forces(q, qd) == 0.0)
    eom = SliderEOM(body, Suspension.table_5_1(), ndof=6,
                    motion=ActuatorMotion(omega_s=30.0, a_s=2e3, r=0.04))
    f = eom.rotating_frame_forces(q, qd)
    assert np.all(np.abs(f[[1, 2, 3, 4, 5]]) > 0) and f[0] == 0.0
    # centrifugal force on the nominal position: m ω² r along +x (pivot at -r on the x axis)
    f0 = SliderEOM(body, Suspension.table_5_1(), ndof=6,
                   motion=ActuatorMotion(omega_s=30.0, r=0.04)).rotating_frame_forces(np.zeros(6), np.zeros(6))
    assert f0[3] == pytest.approx(body.mass * 900.0 * 0.04, rel=1e-12) and abs(f0[4]) < 1e-30
    # Coriolis force does no work; the linearised velocity terms form a gyroscopic (skew) matrix
    qd_inplane = np.array([0, 0, 0, 0.3, -0.2, 0.0])
    fv = eom.rotating_frame_forces(np.zeros(6), qd_inplane) - eom.rotating_frame_forces(np.zeros(6), np.zeros(6))
    assert abs(fv @ qd_inplane) < 1e-18
    _, C, _ = eom.linearized()
    G = C - eom.C_susp
    assert np.allclose(G, -G.T, atol=1e-25) and np.max(np.abs(G)) > 0
    # Euler's gyroscopic products do no work either
    g = eom0.gyroscopic_forces(q, qd)
    assert abs(g @ qd) < 1e-12 * np.max(np.abs(g)) * np.max(np.abs(qd))
    with pytest.raises(ConfigError):
        SliderEOM(body, Suspension.table_5_1(), ndof=3, motion=ActuatorMotion(omega_s=1.0))


@pytest.mark.parametrize("skew_deg", [0.0, 6.65, -12.0])
def test_frame_consistency_static_inplane_deflection(skew_deg):
    """A constant friction-like force along the disk velocity e_t = (cos ψ, -sin ψ), applied at G's
    in-plane position with the load point at G (h_top = 0), deflects G by F/k along e_t: with
    isotropic in-plane springs the trailing-edge centre moves purely down-track (eq. 3 as a
    rotation), while the printed "+ +" rows would not."""
    body = RigidSlider.femto()
    body = RigidSlider(**{**body.__dict__, "h_top": 0.0})
    k = 1.4e3
    eom = SliderEOM(body, Suspension.table_5_1(k_x=k, k_y=k), ndof=6)
    Jab = -np.diag([2e6, 0.09, 0.05])
    M, C, K = eom.linearized(ab_jacobian=Jab)
    psi = math.radians(skew_deg)
    F = 3e-3
    fx, fy = F * disk_direction(psi)
    Q = generalized_from_resultants(body, 0.0, 0.0, 0.0, fx, fy, 0.0)
    q = np.linalg.solve(K, Q)
    assert q[3] == pytest.approx(fx / k, rel=1e-12) and q[4] == pytest.approx(fy / k, rel=1e-12, abs=1e-30)
    # the in-plane force acts in the ABS plane below G: pitch moment -h_abs fx resisted by K_θθ
    assert q[1] == pytest.approx(-body.h_abs * fx / K[1, 1], rel=1e-9)
    off, down = offtrack_downtrack(q[3], q[4], q[5], 0.5 * body.length, psi)
    assert down == pytest.approx(F / k, rel=1e-9) and abs(off) < 1e-12 * F / k
    if skew_deg:
        _, down_lit = offtrack_downtrack(q[3], q[4], q[5], 0.5 * body.length, psi, literal=True)
        assert abs(down_lit - F / k) > 1e-3 * F / k


def test_generalized_forces_fields_points_and_signs():
    body = RigidSlider.femto()
    grid = ABSGrid.uniform(body.length, body.width, 41, 31)
    X, Y = np.meshgrid(grid.x, grid.y, indexing="ij")
    p = 1e5 * (1 + X / body.length) * (1 + 0.3 * Y / body.width)
    sx, sy = 50.0 + 0 * X, -20.0 * Y / body.width
    Q = generalized_from_abs_fields(grid, body, p, sx, sy)
    A = grid.cv_area.ravel()
    rho = np.column_stack([X.ravel() - body.x_g, Y.ravel() - body.y_g, np.full(A.size, body.h_abs)])
    F = np.column_stack([sx.ravel() * A, sy.ravel() * A, -p.ravel() * A])
    assert np.allclose(Q, generalized_from_point_forces(rho, F), rtol=1e-12)
    # pressure rising toward the trailing edge pushes the trailing edge up: pitch moment < 0
    assert Q[0] > 0 and Q[1] < 0
    # a point force at the leading edge away from the disk raises pitch; at the inner edge, roll
    q_le = generalized_from_point_forces([[-body.x_g, 0.0, body.h_abs]], [[0, 0, -1.0]])
    q_in = generalized_from_point_forces([[0.0, -body.y_g, body.h_abs]], [[0, 0, -1.0]])
    assert q_le[1] > 0 and q_in[2] > 0


def test_spacing_kinematics_and_jacobian_transport():
    # the spacing change at an ABS point is -u_z = z + θ (x_g - x) + φ (y_g - y)
    body = RigidSlider.femto()
    x, y = 0.8e-3, 0.1e-3
    q = np.array([3e-9, 50e-6, -20e-6, 1e-7, 2e-7, 1e-5])
    u = point_jacobian([x - body.x_g, y - body.y_g, body.h_abs]) @ q
    assert -u[2] == pytest.approx(q[0] + q[1] * (body.x_g - x) + q[2] * (body.y_g - y), rel=1e-12)
    # a linear air-bearing law about a reference point, moved to G, equals the direct Jacobian
    xr, yr = 0.2e-3, 0.5e-3
    Jr = -np.array([[1e6, -80.0, 10.0], [-60.0, 0.05, 0.002], [12.0, 0.001, 0.04]])
    T = np.array([[1, body.x_g - xr, body.y_g - yr], [0, 1, 0], [0, 0, 1]])
    Jg = np.zeros((3, 3))
    for j in range(3):
        dq = np.zeros(3)
        dq[j] = 1.0
        Jg[:, j] = T.T @ (Jr @ (T @ dq))
    assert np.allclose(jacobian_about(Jr, xr, yr, body.x_g, body.y_g), Jg, rtol=1e-12)


def test_three_dof_preload_offset_moment_and_suspension_matrix():
    body = RigidSlider.femto()
    s = Suspension.table_5_1(offset_x=20e-6, offset_y=-10e-6, M_pitch0=-6.4e-6)
    eom = SliderEOM(body, s, ndof=3)
    # preload toward the disk at the load point: Q = -F0 (1, x_g - x_L, y_g - y_L) = F0(-1, ox, oy)
    assert np.allclose(eom.Q_susp0, [-s.F0, s.F0 * 20e-6 - 6.4e-6, -s.F0 * 10e-6], rtol=1e-12)
    a = np.array([1.0, -20e-6, 10e-6])
    assert np.allclose(eom.K_susp, s.k_z * np.outer(a, a) + np.diag([0, s.k_pitch, s.k_roll]), rtol=1e-12)


def test_newmark_coupling_with_an_external_force_callback():
    """The plug-in path of the later air-bearing coupling: an external generalized force callback
    with only an approximate tangent (quasi-Newton) reproduces the exact linear solution."""
    body = RigidSlider.femto()
    eom = SliderEOM(body, Suspension.table_5_1(), ndof=3)
    Jab = -np.array([[2.0e6, -150.0, 20.0], [-150.0, 0.09, 0.001], [20.0, 0.001, 0.05]])
    Dab = -np.diag([0.05, 1e-8, 5e-9])
    Q_ab0 = -eom.Q_susp0                     # the air bearing carries the preload at q = 0

    def air(q, qd, t):
        return Q_ab0 + Jab @ q + Dab @ qd

    integ = eom.integrator(air, lambda q, qd, t: (-0.8 * Jab, -0.8 * Dab),
                           NewmarkParameters(solver="quasi-newton", rtol=1e-12,
                                             atol=[1e-21, 1e-18, 1e-18]))
    q0 = np.array([2e-9, 5e-6, -3e-6])
    h, t_end = 2e-8, 4e-5
    res = integ.integrate(q0, np.zeros(3), 0.0, t_end, h)
    M, C, K = eom.linearized(Jab, Dab)
    ref = newmark_linear(M, C, K, q0, np.zeros(3), 0.0, t_end, h,
                         params=NewmarkParameters(rtol=1e-13, atol=[1e-22, 1e-19, 1e-19]))
    scale = np.max(np.abs(ref.q), axis=0)
    assert np.max(np.abs(res.q - ref.q) / scale) < 1e-7
    assert res.summary()["mean_iterations_per_step"] < 10


@pytest.mark.parametrize("a_s", [0.0, 400.0])
def test_rotating_frame_free_body_moves_straight_in_the_inertial_frame(a_s):
    """With no springs and no forces, G seen from the rotating suspension frame must trace a
    straight line at constant speed once mapped back to the inertial frame: this fixes the signs of
    the Coriolis, centrifugal and Euler terms together (A.8 a). Newmark error O(h²)."""
    body = RigidSlider.femto()
    w0, r = 40.0, 0.03
    eom = SliderEOM(body, Suspension(F0=0.0), ndof=6, motion=ActuatorMotion(omega_s=w0, a_s=a_s, r=r))
    v_rel = np.array([0.2, -0.1])
    q0 = np.zeros(6)
    qd0 = np.zeros(6)
    qd0[3:5] = v_rel
    T = 0.02                                   # frame turns by ≈ 0.8 rad (+ a_s T²/2)
    hs = [T / 400, T / 800]
    errs = []
    for h in hs:
        res = eom.integrator(params=NewmarkParameters(rtol=1e-13, atol=1e-16)).integrate(q0, qd0, 0.0, T, h)
        ang = w0 * res.t + 0.5 * a_s * res.t ** 2
        Rx, Ry = r + res.q[:, 3], res.q[:, 4]
        X = np.cos(ang) * Rx - np.sin(ang) * Ry
        Y = np.sin(ang) * Rx + np.cos(ang) * Ry
        V0 = v_rel + w0 * np.array([0.0, r])          # inertial velocity: u̇ + Ω × R at t = 0
        errs.append(max(np.max(np.abs(X - (r + V0[0] * res.t))), np.max(np.abs(Y - V0[1] * res.t))))
        assert np.allclose(res.q[:, :3], 0.0, atol=1e-18)
    assert errs[-1] < 1e-4 * np.hypot(*V0) * T
    assert np.log2(errs[0] / errs[1]) == pytest.approx(2.0, abs=0.1)
    lit = SliderEOM(body, Suspension(F0=0.0), ndof=6,
                    motion=ActuatorMotion(omega_s=w0, a_s=a_s, r=r, literal_signs=True))
    res = lit.integrator(params=NewmarkParameters(rtol=1e-13, atol=1e-16)).integrate(q0, qd0, 0.0, T, T / 800)
    ang = w0 * res.t + 0.5 * a_s * res.t ** 2
    X = np.cos(ang) * (r + res.q[:, 3]) - np.sin(ang) * res.q[:, 4]
    assert np.max(np.abs(X - (r + V0[0] * res.t))) > 100 * errs[-1]       # printed signs are not inertial
