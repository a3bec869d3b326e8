"""The coupled TFC loop and the touch-down search on a built-in slider (coarse settings)."""
import numpy as np
import pytest

from tfc.config import load_case
from tfc.config.loader import validate_table
from tfc.assembly import coupled_loop
from tfc.workflows.touchdown import PROTOCOL, run_touchdown

COARSE = {"solver.grid_nx": 49, "solver.grid_ny": 49, "body.overrides": {"mesh_resolution": 0.4}}


@pytest.fixture(scope="module")
def model():
    return coupled_loop(load_case("builtin:femto-tfc", COARSE))


def test_zero_power_reproduces_the_static_solution_exactly(model):
    static = model.static()
    pt = model.equilibrium(0.0)
    assert np.all(pt.protrusion == 0.0)
    assert pt.static.fh == static.fh and pt.static.pitch == static.pitch and pt.static.roll == static.roll
    np.testing.assert_array_equal(pt.static.pressure, static.pressure)


def test_loop_converges_with_energy_audit_and_tolerances(model):
    pt = model.equilibrium(0.02)
    assert pt.iterations <= 6
    assert pt.heat_balance_errors and max(pt.heat_balance_errors) < 5e-3  # every FE solve
    last = pt.history[-1]
    assert abs(last["d_fh_nm"]) < 0.01 and abs(last["d_pitch_urad"]) < 0.1
    # the heater lowers the transducer and the protrusion peaks near it
    static = model.static()
    assert pt.transducer_fh < static.poi_fh[0]
    g = pt.static.grid
    i, j = np.unravel_index(np.argmax(pt.protrusion), pt.protrusion.shape)
    tr = model.case.slider.transducer
    assert abs(g.x[i] - tr.x) < 60e-6 and abs(g.y[j] - tr.y) < 60e-6
    row = pt.row()
    assert row["abs_heat_W"] > 0 and row["max_abs_temperature_C"] > 25.0
    assert all(np.isfinite(v) for v in row.values())


def test_warm_start_converges_faster_or_equal(model):
    cold = model.equilibrium(0.03)
    warm = model.equilibrium(0.03, warm=cold)
    assert warm.iterations <= cold.iterations
    assert abs(warm.transducer_fh - cold.transducer_fh) < 0.02e-9


#: the touch-down threshold of these searches: the quick start's 1 nm contact onset
#: (docs/tfc_loop.md). The re-laid built-in bodies (issue #12 item 5, heaters in the sourced
#: 0.5-1.0 K/mW) protrude about half as much per mW as the earlier ones, and the last nanometre to
#: the mean planes' contact costs several hundred mW against the air bearing on this coarse grid
#: (minimum spacing 0.05 nm at 400 mW, the search's default ceiling), so the 0-nm crossing is out of
#: a cheap test's reach; the search's mechanics are the same for any threshold.
THRESHOLD_NM = 1.0


def test_touchdown_search_lands_on_the_threshold(model):
    _, proto = validate_table(PROTOCOL, {"powers_mW": [0.0, 40.0, 80.0, 120.0], "tolerance_mW": 0.2,
                                         "threshold_nm": THRESHOLD_NM})
    out = run_touchdown(model.case, proto, model)
    P = out.touchdown_power
    assert P is not None and 0.08 < P < 0.2   # the re-laid femto body reaches 1 nm at ~0.1-0.13 W
    # the reported power is an end of the final bracket, within the power tolerance of the crossing
    # (near 1 nm the spacing falls ~0.02 nm/mW: the 0.05 nm value stop alone ended 2 mW short of it)
    lo, hi = out.search["bracket_low_mW"], out.search["bracket_high_mW"]
    assert P * 1e3 in (pytest.approx(lo), pytest.approx(hi))
    assert abs(P * 1e3 - out.search["touchdown_estimate_mW"]) <= 0.2
    assert out.search["termination"] == "crossing"
    # its minimum spacing within the value tolerance of the threshold, by the local slope
    ms = out.touchdown_point.static.min_spacing
    assert abs(ms - THRESHOLD_NM * 1e-9) <= 0.2 * 0.03e-9
    assert out.efficiency_nm_per_mW() > 0


def test_contact_onset_comes_before_the_mean_planes_touch(model):
    case = load_case("builtin:femto-tfc", {**COARSE, "interface.contact_model": "gw"})
    onset_model = coupled_loop(case, body=model.body)
    assert onset_model.contact_aware
    _, proto = validate_table(PROTOCOL, {"powers_mW": [0.0, 30.0, 60.0], "tolerance_mW": 0.5,
                                         "criterion": "contact-onset"})
    out = run_touchdown(case, proto, onset_model)
    assert 0.0 < out.touchdown_power
    td = out.touchdown_point.static
    assert td.contact_force < 1e-3 * onset_model.suspension.preload  # last power before onset
    assert td.min_spacing > 0.0
    # the mean planes have not touched there, nor a tolerance above it: the contact-free loop at
    # the onset power (and past it) still flies with a positive minimum spacing, so its 0-nm
    # touch-down lies higher (on the re-laid body above the 400 mW a search would try, see
    # THRESHOLD_NM)
    from tfc.coupling.continuation import PowerPath

    path = PowerPath(model)
    for q in (out.touchdown_power, out.touchdown_power + 0.5e-3):
        assert path.solve(q).static.min_spacing > 0.0


@pytest.mark.slow
@pytest.mark.parametrize("slider", ["femto-tfc", "pico-tfc", "femto-mtp"])
def test_quick_start_settings_converge_in_six_iterations(slider):
    """Issue acceptance: the loop converges on the built-in sliders in <= 6 iterations at the
    quick-start settings (read from workflows/touchdown_femto.toml)."""
    from pathlib import Path

    from tfc.workflows import load_workflow

    doc, _ = load_workflow(Path(__file__).resolve().parents[2] / "workflows" / "touchdown_femto.toml")
    m = coupled_loop(load_case(f"builtin:{slider}", doc["overrides"]))
    pt = m.equilibrium(0.02)
    assert pt.iterations <= 6
    assert max(pt.heat_balance_errors) < 5e-3
    assert pt.static.min_spacing > 0 and pt.protrusion.max() > 1e-9


@pytest.mark.slow
def test_touchdown_search_agrees_with_a_dense_power_scan(model):
    """Issue acceptance (coarse stand-in for the 97²/129²/193² quick start, see the report):
    the reported power's min spacing is within 0.05 nm of the threshold (the quick start's 1 nm,
    see THRESHOLD_NM), the search says `crossing`, and it lies within the 0.1 mW power tolerance
    of the crossing of a 0.25 mW scan on a power path of its own (+ 0.05 mW for the scan's
    linear interpolation and the two paths' coupling tolerances)."""
    from tfc.coupling.continuation import PowerPath, PowerUnreachableError

    _, proto = validate_table(PROTOCOL, {"powers_mW": [0.0, 40.0, 80.0, 120.0], "tolerance_mW": 0.1,
                                         "threshold_nm": THRESHOLD_NM})
    out = run_touchdown(model.case, proto, model)
    P, ms = out.touchdown_power, out.touchdown_point.static.min_spacing
    thr = THRESHOLD_NM * 1e-9
    assert out.search["termination"] == "crossing"
    assert abs(ms - thr) <= 0.05e-9
    path = PowerPath(model, min_step=2e-5)
    scan = []
    for q in np.arange(np.floor(P * 4e3) / 4e3 - 1.0e-3, P + 1.25e-3, 0.25e-3):
        try:
            scan.append((q, path.solve(q).static.min_spacing - thr))
        except PowerUnreachableError:
            break
    (pa, va), (pb, vb) = next((a, b) for a, b in zip(scan, scan[1:]) if a[1] > 0.0 >= b[1])
    crossing = pa + va * (pb - pa) / (va - vb)
    assert abs(P - crossing) <= 0.15e-3, (P, crossing, scan)


def test_minimum_spacing_is_that_of_the_continuous_surface(model):
    """With ``[coupling] spacing_on = "surface"`` the reported minimum and transducer spacings are
    those of the attitude plane + recess − Q1 FE protrusion (tfc.coupling.surface_spacing; the
    default, "grid", keeps the air-bearing nodes' minimum): no sample of that surface near the transducer
    lies below the reported minimum (a bilinear field minus a plane on a flat pad takes its
    minimum at an FE node), the air bearing's node minimum lies above it, and the transducer's
    spacing is the surface's at the transducer."""
    from scipy.interpolate import RegularGridInterpolator

    grid_pt = model.equilibrium(0.03)
    model = coupled_loop(load_case("builtin:femto-tfc", {**COARSE, "coupling.spacing_on": "surface"}))
    pt = model.equilibrium(0.03)
    assert grid_pt.static.min_spacing == pytest.approx(float(grid_pt.static.spacing.min()), abs=0.0)
    s, bm, slider = pt.static, pt.body.body_mesh, model.problem.slider
    delta = RegularGridInterpolator((bm.x, bm.y), pt.body.abs_protrusion - (pt.protrusion_raw - pt.protrusion).mean())
    tr = model.case.slider.transducer
    x = np.linspace(tr.x - 15e-6, min(tr.x + 15e-6, slider.length), 601)
    y = np.linspace(tr.y - 15e-6, tr.y + 15e-6, 601)
    X, Y = np.meshgrid(x, y, indexing="ij")
    h = (s.fh + s.pitch * (slider.length - X) + s.roll * (0.5 * slider.width - Y)
         + slider.surface_offset(X, Y) - delta(np.stack([X, Y], axis=-1)))
    assert s.min_spacing <= h.min() + 1e-13
    assert h.min() - s.min_spacing < 1e-12          # the minimum is at an FE node near the transducer
    field_on_grid = pt.protrusion_raw - (pt.protrusion_raw - pt.protrusion).mean()
    assert s.min_spacing < float((s.spacing + s.added_height - field_on_grid).min())
    ht = (s.fh + s.pitch * (slider.length - tr.x) + s.roll * (0.5 * slider.width - tr.y)
          + float(slider.surface_offset(np.array([tr.x]), np.array([tr.y]))[0]) - float(delta([(tr.x, tr.y)])[0]))
    # (the window minimum here is that of the iterate flown on, the last FE solution's differs by the
    # loop's last increment, ~1e-15 m)
    assert pt.transducer_fh == pytest.approx(ht, abs=1e-13) and pt.transducer_fh >= s.min_spacing


def test_inexact_fe_solves_reach_the_same_equilibrium_with_fewer_cg_iterations(monkeypatch):
    """The loop's FE solves to 1 % of its last step (FE_FORCING): the same fixed point within the
    coupling tolerance, the same coupling iterations, fewer CG iterations; and a loose solve is
    never cached as the body's field of that load and power. (On the AMG-PCG path, whatever
    Cholesky extra is installed: a factorized operator solves exactly.)"""
    from fem_models import AbsLoad
    from fem_models.cholesky import BACKEND_ENV

    monkeypatch.setenv(BACKEND_ENV, "none")

    results = {}
    for inexact in (False, True):
        m = coupled_loop(load_case("builtin:femto-tfc", COARSE))
        m._fe_inexact = inexact
        cg = []
        solve = m.body.solve

        def counted(power, load, **kw):
            sol = solve(power, load, **kw)
            cg.append(sum(sol.iterations.get(k, 0) for k in ("thermal_power", "elastic_power")))
            return sol

        m.body.solve = counted
        pts = [m.equilibrium(0.0)]
        for P in (0.02, 0.04):
            pts.append(m.equilibrium(P, warm=pts[-1]))
        results[inexact] = (pts, sum(cg))
    (exact, cg_exact), (loose, cg_loose) = results[False], results[True]
    assert cg_loose < 0.8 * cg_exact
    tol = m.case.coupling.fh_tolerance
    for a, b in zip(exact, loose):
        assert a.iterations == b.iterations
        assert abs(a.transducer_fh - b.transducer_fh) < tol
        assert b.heat_balance_errors[-1] < 1e-4
    # the body: a loose solve is not cached; a tolerance tighter than the body's changes nothing
    body = m.body
    load = AbsLoad(htc=2e5)
    exact_sol = body.solve(0.03, load)
    assert np.array_equal(body.solve(0.03, load, tolerance=1e-14).displacement, exact_sol.displacement)
    body._state = None
    rough = body.solve(0.03, load, tolerance=1e-3)
    again = body.solve(0.03, load)
    assert not np.array_equal(rough.displacement, again.displacement)
    assert np.abs(again.displacement - exact_sol.displacement).max() < 1e-4 * np.abs(exact_sol.displacement).max()
