"""Coupled 3-DOF slider on a flat disk without contact (spec §9.1, §9.3): it settles to the static
flying attitude, and small free oscillations agree with the modal analysis of the linearized
system (static stiffness + squeeze-film damping + mass/inertia + suspension)."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.optimize import least_squares

from tfc.airbearing.setup import make_grid
from tfc.assembly import static_problem
from tfc.airbearing.steady import StaticAirBearing
from tfc.dynamics.coupled import CoupledSlider, dynamic_suspension
from tfc.dynamics.newmark import NewmarkParameters
from tfc.dynamics.slider_eom import RigidSlider, Suspension


@pytest.fixture(scope="module")
def mtp_static(mtp_case):
    pb = static_problem(mtp_case)
    grid = make_grid(pb.slider, 25, 25, "graded")
    ab = StaticAirBearing(pb.slider, grid, pb.conditions, pb.slip_model)
    res = ab.solve_attitude(pb.suspension, pb.initial, tol=1e-8)
    return pb, ab, res


def _slider(pb, ab, res, body=None, newmark=None, **springs):
    body = body or RigidSlider.femto()
    cs = CoupledSlider(ab, body, dynamic_suspension(pb.suspension, **springs), pb.suspension, None,
                       newmark=newmark)
    cs.reference_from_static(res)
    return cs


def test_settles_to_the_static_solution(mtp_static):
    """From a perturbed attitude the slider returns to the static flying attitude (FH within
    0.01 nm). The step is the spec's largest (1 µs), which leaves the ~300 kHz pitch mode with
    ω·Δt ≈ 2, unresolved; Newmark's γ = 0.6 (β = (γ + ½)²/4) damps it numerically, while the
    equilibrium does not depend on the integrator."""
    pb, ab, res = mtp_static
    t51 = Suspension.table_5_1()
    g = 0.6
    nm = NewmarkParameters(beta=(g + 0.5) ** 2 / 4, gamma=g, solver="quasi-newton", rtol=1e-12,
                           atol=[1e-14, 1e-11, 1e-11], max_iter=12, max_halvings=6)
    cs = _slider(pb, ab, res, newmark=nm, k_z=t51.k_z, c_z=t51.c_z, k_pitch=t51.k_pitch, k_roll=t51.k_roll,
                 c_pitch=t51.c_pitch, c_roll=t51.c_roll)
    r = cs.run(300e-6, 1e-6, perturbation=np.array([0.5e-9, 5e-6, 1e-6]))
    h = r.history
    fh_static = cs._ref_info["fh_transducer"]
    late = h["t"] > 250e-6
    assert abs(h["fh_transducer"][-1] - fh_static) < 0.01e-9
    assert abs(np.mean(h["fh_transducer"][late]) - fh_static) < 0.01e-9
    assert abs(h["pitch"][-1] - res.pitch) < 0.05e-6
    assert abs(h["roll"][-1] - res.roll) < 0.05e-6
    assert np.max(np.abs(h["fh_transducer"][1:20] - fh_static)) > 0.05e-9     # it did move
    assert r.summary()["mean_iterations_per_step"] < 6


def test_static_flying_attitude_is_a_rest_state_with_the_shear_moment(mtp_static):
    """The static balance includes the moment of the air shear about the pivot (lever: the slider
    thickness, default); the 3-DOF equations carry the same moment (the shear at the ABS, −h_abs F_x,
    and the in-plane reaction at the pivot, −h_top F_x), so the slider started at the static attitude
    stays there (to 1e-12 µrad). Without the pivot's reaction (moment arm h_abs only) it pitches by 3.3 µrad
    and the transducer spacing moves 0.5 nm within these 20 µs."""
    from tfc.dynamics.slider_eom import pivot_reaction

    pb, ab, res = mtp_static
    assert ab.shear_moment and res.shear_x > 0
    t51 = Suspension.table_5_1()
    cs = _slider(pb, ab, res, k_z=t51.k_z, c_z=t51.c_z, k_pitch=t51.k_pitch, k_roll=t51.k_roll,
                 c_pitch=t51.c_pitch, c_roll=t51.c_roll)
    r = cs.run(20e-6, 1e-6)
    h = r.history
    assert np.max(np.abs(h["pitch"] - res.pitch)) < 2e-3 * 1e-6
    assert np.max(np.abs(h["fh_transducer"] - cs._ref_info["fh_transducer"])) < 1e-4 * 1e-9
    # the pivot's share of the shear moment is what the static balance needs of it
    b = cs.body
    dq = pivot_reaction(b, res.shear_x, res.shear_y)
    assert dq[0] == pytest.approx(-b.h_top * res.shear_x) and dq[0] < 0
    assert b.h_abs + b.h_top == pytest.approx(ab.pivot_height, rel=1e-9)


def _fit_eigenvalue(t, Y, lam0):
    """Least-squares fit of Re(A e^{λt}) + c per channel (variable projection over the
    amplitudes; c takes up the small mean shift of the film's quadratic nonlinearity)."""
    Y = Y / np.max(np.abs(Y))

    def resid(x):
        E = np.exp((x[0] + 1j * x[1]) * t)
        B = np.stack([E.real, -E.imag, np.ones_like(t)], 1)
        coef, *_ = np.linalg.lstsq(B, Y.T, rcond=None)
        return (Y.T - B @ coef).ravel()

    s = least_squares(resid, [lam0.real, lam0.imag], x_scale=[1e-2 * lam0.imag, 1e-2 * lam0.imag])
    return s.x[0] + 1j * s.x[1]


def _free_response(cs, mode, periods=5, per_period=100, modes=None, amplitude=0.2e-9):
    """Free oscillation started on a mode (q₀ = Re φ, q̇₀ = Re λφ and, for film modes, the
    film's part Re ψ of the eigenvector) → (eigenvalue, fitted eigenvalue)."""
    m = modes if modes is not None else cs.modes()
    lam0, phi = m.eigenvalues[mode], m.shapes[:, mode]
    amp = amplitude / max(abs(phi[0]), 1e-30)
    T = 2 * np.pi / lam0.imag
    dt = T / per_period
    p = None if modes is None else cs.p_ref + np.real(m.pressure_shapes[..., mode]) * amp
    r = cs.run(periods * per_period * dt, dt, perturbation=np.real(phi) * amp,
               velocity=np.real(lam0 * phi) * amp, pressure=p)
    h = r.history
    Y = np.stack([(h["z"] - cs.q_ref[0]) / 1e-9, (h["pitch"] - cs.q_ref[1]) / 1e-6,
                  (h["roll"] - cs.q_ref[2]) / 1e-6])
    return lam0, _fit_eigenvalue(h["t"], Y, lam0)


def _scaled(factor):
    b = RigidSlider.femto()
    return replace(b, mass=b.mass * factor, I_pitch=b.I_pitch * factor, I_roll=b.I_roll * factor,
                   I_yaw=b.I_yaw * factor)


def test_free_response_matches_modal_analysis(mtp_static):
    """With the body scaled so that the modes lie far below the film's relaxation rate U/L
    (the regime where a stiffness + damping matrix represents the air bearing), the fitted
    eigenvalues of the nonlinear coupled run agree with :func:`modal_analysis`; the agreement
    improves toward the quasi-static limit (observed frequency error 0.47 % → 0.017 % for a 10×
    heavier body; damping ratio 1.5 % → 0.1 %)."""
    pb, ab, res = mtp_static
    cs = _slider(pb, ab, res, body=_scaled(1e5))
    for mode in (0, 1):
        lam0, lam = _free_response(cs, mode)
        f_err = abs(lam) / abs(lam0) - 1.0
        z0, z = -lam0.real / abs(lam0), -lam.real / abs(lam)
        assert abs(f_err) < 2e-3, (mode, lam0, lam)
        assert abs(z - z0) < 0.02 * abs(z0) + 1e-4, (mode, z0, z)
    cs4 = _slider(pb, ab, res, body=_scaled(1e4))
    lam0_4, lam_4 = _free_response(cs4, 0)
    lam0_5, lam_5 = _free_response(cs, 0)
    e4 = abs(lam_4 - lam0_4) / abs(lam0_4)
    e5 = abs(lam_5 - lam0_5) / abs(lam0_5)
    assert e5 < e4 / 5.0, (e4, e5)


def test_free_response_at_the_real_mass_matches_the_film_modes(mtp_static):
    """At the real slider mass (squeeze number ~1e7) the film is a compressible gas spring: the
    quasi-static analysis (static K + squeeze C) finds no lightly damped mode below 200 kHz,
    whereas the eigen-analysis with the film's linearized state (:meth:`film_modes`) finds the
    first pitch, roll and second pitch modes (observed 120.6 / 124.5 / 316.1 kHz, ζ = 2.6 / 1.5 /
    0.52 %), and the nonlinear coupled run started on each mode rings and decays at its
    eigenvalue. The remaining frequency error is Newmark's period elongation (ωΔt)²/12 = 3.3e-4 at
    100 steps a period (observed 3.3e-4, order 2.0 in Δt); damping ratios agree to 0.3 %."""
    pb, ab, res = mtp_static
    cs = _slider(pb, ab, res)
    qs = cs.modes()
    assert not np.any((qs.damping_ratios < 0.2) & (qs.frequencies_hz < 200e3)), qs.summary()
    fm = cs.film_modes()
    assert np.all(fm.damping_ratios > 0) and np.all(fm.damping_ratios < 0.05), fm.summary()
    assert 80e3 < fm.frequencies_hz[0] < 200e3 and fm.frequencies_hz[2] > 2 * fm.frequencies_hz[0]
    errors = {}
    for mode in (0, 1, 2):
        lam0, lam = _free_response(cs, mode, periods=4, modes=fm, amplitude=0.0125e-9)
        f_err = abs(lam) / abs(lam0) - 1.0
        z0, z = -lam0.real / abs(lam0), -lam.real / abs(lam)
        assert abs(f_err) < 1e-3, (mode, lam0, lam)
        assert abs(z - z0) < 0.01 * z0, (mode, z0, z)
        errors[mode] = f_err
    lam0, lam = _free_response(cs, 0, periods=4, per_period=50, modes=fm, amplitude=0.0125e-9)
    order = np.log2((abs(lam) / abs(lam0) - 1.0) / errors[0])
    assert abs(order - 2.0) < 0.2, (order, errors)
    assert abs(errors[0] + (2 * np.pi / 100) ** 2 / 12) < 0.1 * abs(errors[0])


def test_film_modes_reduce_to_the_quasi_static_modes_for_a_heavy_body(mtp_static):
    """For a 10⁵-scaled body the modes lie far below the film's relaxation rate and the film's
    pressure follows the attitude: the film-state eigen-analysis then agrees with the quasi-static
    one (observed 250.68 vs 250.60 Hz, 320.72 vs 320.67 Hz); the dense eigen-solver and the
    shift-invert Arnoldi path give the same modes."""
    pb, ab, res = mtp_static
    cs = _slider(pb, ab, res, body=_scaled(1e5))
    fm, qs = cs.film_modes(), cs.modes()
    light = np.flatnonzero((qs.damping_ratios > 0) & (qs.damping_ratios < 0.2))[:2]
    assert np.allclose(fm.frequencies_hz[:2], qs.frequencies_hz[light], rtol=1e-3)
    assert np.allclose(fm.damping_ratios[:2], qs.damping_ratios[light], rtol=0.02)
    sparse = cs.film_modes(dense_limit=0, band_hz=(50.0, 5e3))
    assert np.allclose(sparse.eigenvalues, fm.eigenvalues, rtol=1e-8)


def test_six_dof_film_modes_keep_the_air_bearing_modes(mtp_static):
    """The in-plane coordinates of the 6-DOF slider couple to the film only through the
    suspension. Without in-plane springs the air-bearing modes are the 3-DOF ones and carry no
    in-plane motion; with the Table 5.1 in-plane springs the suspension modes (observed 7.58 and
    7.97 kHz, participation 1.0) are reported besides them, and the air-bearing modes move by
    < 0.1 %. (The identity with the 3-DOF modes holds for the balance without the shear moment
    about the pivot: with it the 3-DOF slider is held at the pivot in plane, the free 6-DOF one is not.)"""
    pb, ab, res = mtp_static
    ab = StaticAirBearing(pb.slider, ab.grid, pb.conditions, pb.slip_model, shear_moment=False)
    res = ab.solve_attitude(pb.suspension, pb.initial, tol=1e-8)
    t51 = Suspension.table_5_1()
    springs = dict(k_z=t51.k_z, c_z=t51.c_z, k_pitch=t51.k_pitch, k_roll=t51.k_roll, c_pitch=t51.c_pitch,
                   c_roll=t51.c_roll)
    three = _slider(pb, ab, res, **springs).film_modes()

    def six(**extra):
        cs6 = CoupledSlider(ab, RigidSlider.femto(), dynamic_suspension(pb.suspension, **springs, **extra),
                            pb.suspension, None, ndof=6)
        cs6.reference_from_static(res)
        return cs6.film_modes()

    free = six()
    assert np.allclose(free.eigenvalues, three.eigenvalues, rtol=1e-9)
    assert np.max(np.abs(free.shapes[3:])) < 1e-9
    held = six(k_x=t51.k_x, k_y=t51.k_y, k_yaw=t51.k_yaw, c_x=t51.c_x, c_y=t51.c_y, c_yaw=t51.c_yaw)
    inplane = held.participation > 0.9
    assert inplane.any() and np.all(held.frequencies_hz[inplane] < 30e3)
    assert np.allclose(held.frequencies_hz[~inplane], three.frequencies_hz, rtol=0.01)


def test_linearized_air_bearing_at_the_mass_centre(mtp_static):
    """Vertical damping and the direct stiffnesses are positive; moving the matrices to G is
    the congruence J_G = S J T (checked against a direct finite difference of the static
    force about G)."""
    from tfc.airbearing.conditions import Attitude

    pb, ab, res = mtp_static
    cs = _slider(pb, ab, res)
    _, C, K = cs.linearized()
    assert C[0, 0] > 0
    assert K[0, 0] > 0 and K[1, 1] > 0 and K[2, 2] > 0
    b = cs.body
    dz = 1e-12
    f = []
    for s in (1, -1):
        q = cs.q_ref.copy()
        q[0] += s * dz
        sol = ab.solve_pressure(cs.attitude(q), None, res.pressure)
        dp = (sol.p - ab.cond.p0) * ab.cv_area
        X, Y = ab.X, ab.Y
        # with the shear's moment about the pivot (default; 3-DOF: all of it)
        f.append(np.array([dp.sum(), (dp * (b.x_g - X)).sum(), (dp * (b.y_g - Y)).sum()])
                 + np.r_[0.0, ab.shear_torques(sol)])
    col = (f[0] - f[1]) / (2 * dz)
    assert np.allclose(col, cs.J_ab[:, 0], rtol=1e-4, atol=1e-6 * abs(col[0]))


def test_the_tangent_changes_the_iteration_not_the_solution(mtp_static):
    """The coupling tangent ("film": the implicit step's sensitivity; "static": the static
    stiffness + squeeze damping of the brief) only changes the convergence of the per-step
    quasi-Newton iteration, not the converged trajectory."""
    pb, ab, res = mtp_static
    runs = {}
    for tangent in ("film", "static"):
        cs = CoupledSlider(ab, RigidSlider.femto(), dynamic_suspension(pb.suspension), pb.suspension, None,
                           tangent=tangent)
        cs.reference_from_static(res)
        runs[tangent] = cs.run(3e-6, 1e-7, perturbation=np.array([0.3e-9, 2e-6, 0.0]))
    a, b = runs["film"].history, runs["static"].history
    # agreement to the per-step tolerance: the committed film is that of the last evaluated
    # iterate, within one correction (≤ atol = 1e-14 m) of the accepted q (observed 2e-4 nm)
    assert np.max(np.abs(a["fh_transducer"] - b["fh_transducer"])) < 1e-3 * 1e-9
    assert np.max(np.abs(a["pitch"] - b["pitch"])) < 1e-3 * 1e-6
    assert runs["film"].summary()["mean_iterations_per_step"] <= runs["static"].summary()["mean_iterations_per_step"]
