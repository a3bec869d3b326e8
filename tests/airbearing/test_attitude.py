"""Flying attitude (spec §6.6): equilibrium, stiffness, crash and non-convergence, CML femto."""
import numpy as np
import pytest

from tfc.airbearing import Attitude, OperatingConditions, StaticAirBearing, SuspensionLoad
from tfc.airbearing.gridgen import graded_grid
from tfc.errors import ConvergenceError, CrashError
from tfc.geometry.grid import ABSGrid

from .conftest import cml_femto_or_skip

COND = OperatingConditions(omega=1000.0, radius=0.02, skew=0.1)
STRAIGHT = OperatingConditions(omega=10.0 / 1e4, radius=1e4, skew=0.0)


def _solver(slider, n=33, model="fk-wb2", cond=COND):
    return StaticAirBearing(slider, graded_grid(slider, n, n), cond, model)


@pytest.mark.parametrize("method", ["bordered", "nested"])
def test_equilibrium_and_tolerance(two_rail_slider, method):
    ab = _solver(two_rail_slider)
    susp = SuspensionLoad(preload=20e-3, offset_x=20e-6, pitch_torque=0.2e-6, roll_torque=0.05e-6)
    r = ab.solve_attitude(susp, Attitude(20e-9, 100e-6, 0.0), tol=1e-8, method=method)
    assert r.history[-1]["residual"] < 1e-8
    F, Mp, Mr = ab.forces(r.pressure, 0.5 * ab.L + 20e-6, 0.5 * ab.W)
    assert F == pytest.approx(20e-3, rel=1e-8)
    # with the moment of the shear about the pivot, lever = slider thickness (on by default)
    zl = two_rail_slider.thickness
    assert ab.pivot_height == zl > 0
    assert Mp + 0.2e-6 - zl * r.shear_x == pytest.approx(0.0, abs=1e-8 * 20e-3 * ab.L)
    assert Mr + 0.05e-6 - zl * r.shear_y == pytest.approx(0.0, abs=1e-8 * 20e-3 * ab.W)
    s = r.summary()
    for key in ("fh_nm", "poi_fh_nm", "pitch_urad", "roll_urad", "min_spacing_nm", "min_spacing_x_mm",
                "min_spacing_y_mm", "load_gf", "iterations", "grid", "wall_s"):
        assert key in s
    assert s["grid"] == "33x33" and s["load_gf"] == pytest.approx(20e-3 / 9.80665e-3, rel=1e-6)
    assert r.min_spacing == pytest.approx(r.spacing.min())
    assert r.force_positive + r.force_negative == pytest.approx(r.load, rel=1e-12)
    assert all(np.isfinite(v) for v in s.values() if isinstance(v, float))


def test_symmetric_slider_flies_without_roll(two_rail_slider):
    ab = _solver(two_rail_slider, cond=STRAIGHT, model="fk")
    r = ab.solve_attitude(SuspensionLoad(preload=10e-3), Attitude(30e-9, 100e-6, 0.0), tol=1e-9)
    assert abs(r.roll) < 1e-3 * abs(r.pitch)


def test_stiffness_matches_finite_differences(two_rail_slider):
    ab = _solver(two_rail_slider, n=25)
    susp = SuspensionLoad(preload=20e-3)
    r = ab.solve_attitude(susp, Attitude(20e-9, 100e-6, 0.0), tol=1e-9)
    xp, yp = ab.load_point(susp)
    q0 = np.array([r.fh, r.pitch, r.roll])
    steps = np.array([1e-11, 1e-8, 1e-8])
    fd = np.zeros((3, 3))
    for k in range(3):
        dq = np.zeros(3)
        dq[k] = steps[k]
        fp = ab.forces(ab.solve_pressure(Attitude(*(q0 + dq)), p_init=r.pressure).p, xp, yp)
        fm = ab.forces(ab.solve_pressure(Attitude(*(q0 - dq)), p_init=r.pressure).p, xp, yp)
        fd[:, k] = (fp - fm) / (2 * steps[k])
    scale = np.abs(fd).max(axis=1, keepdims=True)
    np.testing.assert_allclose(r.stiffness / scale, fd / scale, atol=2e-5)
    assert r.stiffness[0, 0] < 0      # the air force falls as the slider rises


def test_use_stiffness_torques(two_rail_slider):
    ab = _solver(two_rail_slider, n=25)
    susp = SuspensionLoad(preload=20e-3, use_stiffness=True, pitch_static=150e-6, roll_static=10e-6,
                          pitch_stiffness=1e-3, roll_stiffness=1e-3, pitch_torque=5.0)  # torque ignored
    r = ab.solve_attitude(susp, Attitude(20e-9, 100e-6, 0.0), tol=1e-9)
    _, Mp, Mr = ab.forces(r.pressure, *ab.load_point(susp))
    zl = ab.pivot_height   # the shear moment about the pivot (default)
    assert Mp + (150e-6 - r.pitch) * 1e-3 - zl * r.shear_x == pytest.approx(0, abs=1e-8 * 20e-3 * ab.L)
    assert Mr + (10e-6 - r.roll) * 1e-3 - zl * r.shear_y == pytest.approx(0, abs=1e-8 * 20e-3 * ab.W)


def test_attitude_grid_convergence(smooth_slider):
    s = smooth_slider
    cond = OperatingConditions(omega=150.0, radius=0.02, skew=0.05)
    susp = SuspensionLoad(preload=12e-3, offset_x=50e-6)
    out = {}
    for n in (17, 33, 65):
        ab = StaticAirBearing(s, ABSGrid.uniform(s.length, s.width, n, n), cond, "first-order")
        r = ab.solve_attitude(susp, Attitude(126e-9, 30e-6, 15e-6), tol=1e-10)
        out[n] = np.array([r.fh, r.pitch, r.roll])
    e1, e2 = np.abs(out[17] - out[33]), np.abs(out[33] - out[65])
    orders = np.log2(e1 / e2)
    # second order (observed: fh 2.35, pitch 1.83, roll 1.63 on 17/33/65)
    assert np.all(orders > 1.5) and np.all(orders < 2.5), orders
    assert 1.8 < orders[:2].mean() < 2.2, orders
    assert e2[0] / out[65][0] < 2e-3


def test_crash_raises_with_history(two_rail_slider):
    ab = _solver(two_rail_slider, n=17)
    with pytest.raises(CrashError) as exc:
        ab.solve_attitude(SuspensionLoad(preload=50.0), Attitude(20e-9, 100e-6, 0.0))
    assert len(exc.value.history) >= 2


def test_nonconvergence_raises_with_history(two_rail_slider):
    ab = _solver(two_rail_slider, n=17)
    with pytest.raises(ConvergenceError) as exc:
        ab.solve_attitude(SuspensionLoad(preload=20e-3), Attitude(20e-9, 100e-6, 0.0), max_iterations=1)
    assert len(exc.value.history) == 2 and exc.value.what == "static attitude"
    with pytest.raises(ConvergenceError) as exc:
        ab.solve_attitude(SuspensionLoad(preload=20e-3), Attitude(20e-9, 100e-6, 0.0), max_iterations=1,
                          method="nested")
    assert len(exc.value.history) == 2 and exc.value.what == "static attitude"


def test_shear_sign_and_couette_value(smooth_slider):
    from dataclasses import replace
    s = replace(smooth_slider, crown=0.0, camber=0.0)
    ab = StaticAirBearing(s, ABSGrid.uniform(s.length, s.width, 17, 17), STRAIGHT, "continuum")
    # parallel film: pure Couette flow, p = p0 exactly, tau = mu U/(h + 2 lambda)
    from tfc.airbearing.results import build_result
    sol = ab.solve_pressure(Attitude(50e-9, 0.0, 0.0))
    assert np.abs(sol.p - STRAIGHT.p0).max() < 1e-9 * STRAIGHT.p0
    res = build_result(ab, sol, SuspensionLoad(preload=1e-3), np.zeros((3, 3)), [], 0, 0, 0.0, None)
    U = STRAIGHT.speed
    expect = STRAIGHT.viscosity * U / (50e-9 + 2 * STRAIGHT.mean_free_path) * s.length * s.width
    assert res.shear_x == pytest.approx(expect, rel=1e-6)
    assert res.shear_x > 0             # the disk (moving +x) drags the slider toward +x


def test_cml_femto_coarse():
    ref = cml_femto_or_skip()
    from tfc.geometry.cml import read_rail_dat, read_run_dat
    sl, rd = read_rail_dat(ref / "rail.dat"), read_run_dat(ref / "run.dat")
    cond = OperatingConditions(omega=rd.rpms[0] * np.pi / 30, radius=rd.radii[0], skew=rd.skews[0],
                               p0=101325.0, mean_free_path=68.63e-9, viscosity=1.8372e-5)
    ab = StaticAirBearing(sl, graded_grid(sl, 49, 49), cond, "fk")
    susp = SuspensionLoad(preload=rd.preload, offset_x=rd.xf0, offset_y=rd.yf0,
                          pitch_torque=rd.pitch_torque, roll_torque=rd.roll_torque)
    r = ab.solve_attitude(susp, Attitude(rd.hm, rd.pitch, rd.roll))
    assert r.history[-1]["residual"] < 1e-5
    assert 3e-9 < r.fh < 20e-9 and 30e-6 < r.pitch < 400e-6
    assert 0 < r.min_spacing < r.fh


def test_protrusion_lowers_transducer_and_warm_start(two_rail_slider):
    s = two_rail_slider
    ab = _solver(s, n=33)
    susp = SuspensionLoad(preload=20e-3)
    r0 = ab.solve_attitude(susp, Attitude(20e-9, 100e-6, 0.0))
    bump = 3e-9 * np.exp(-((ab.X - s.length) ** 2 + (ab.Y - 0.15e-3) ** 2) / (40e-6) ** 2)
    r1 = ab.solve_attitude(susp, Attitude(r0.fh, r0.pitch, r0.roll), added_height=bump, p_init=r0.pressure)
    assert r1.poi_fh[0] < r0.poi_fh[0] - 1e-9          # the transducer comes closer to the disk
    assert r1.fh > r0.fh                                 # the air bearing pushes the slider back up
    assert r1.summary()["load_gf"] == pytest.approx(r0.summary()["load_gf"], rel=1e-5)


def test_cml_flyingtd_coarse():
    ref = cml_femto_or_skip().parent / "cml-femto-flyingtd"
    if not (ref / "Rail.dat").exists():
        pytest.skip("flying-td reference absent")
    import dataclasses

    from tfc.airbearing.setup import solve_static
    from tfc.assembly import cml_static_problem
    pb = dataclasses.replace(cml_static_problem(ref / "Rail.dat", ref / "Run.dat"), nx=49, ny=49,
                             grid_kind="graded")
    _, r = solve_static(pb)
    assert r.history[-1]["residual"] < 1e-5 and 2e-9 < r.fh < 30e-9


@pytest.mark.slow
def test_cml_femto_grid_convergence_193_257():
    """Benchmark goal: FH changes < 1 % between the two finest grids (spec §6.5)."""
    ref = cml_femto_or_skip()
    import dataclasses

    from tfc.airbearing.setup import solve_static
    from tfc.assembly import cml_static_problem
    base = dataclasses.replace(cml_static_problem(ref / "rail.dat", ref / "run.dat"), grid_kind="graded")
    fh = [solve_static(dataclasses.replace(base, nx=n, ny=n))[1].fh for n in (193, 257)]
    assert abs(fh[1] - fh[0]) / fh[1] < 0.01
