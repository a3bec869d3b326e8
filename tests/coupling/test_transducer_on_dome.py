"""Every built-in body puts the transducer on the protrusion dome (issue #12 item 5).

Near touch-down the transducer must be the slider's closest point: its spacing within 0.3 nm of
the minimum spacing, the minimum spacing at the transducer and the protrusion dome peaking there
(the old layout's heater, 7 µm ahead of a cool writer block, peaked the dome 8.4 µm ahead of the
transducer, which then flew 4 nm above the touching point). Also checked: the flying protrusion
efficiency and the heater temperature rise at touch-down lie in the ranges docs/fem.md sources
("Built-in bodies"). Coarse settings (49² or 65² air bearing, mesh resolution 0.5, 4 mW
search tolerance) keep each case to a handful of coupled equilibria.
"""
import numpy as np
import pytest

from tfc.config import load_case
from tfc.config.loader import validate_table
from tfc.assembly import coupled_loop
from tfc.workflows.touchdown import PROTOCOL, min_spacing_location, run_touchdown

#: (built-in case, body model, air-bearing grid): the detailed body runs on the femto-tfc case; the
#: 1.25 mm pico slider gets 65² for air-bearing cells near the trailing edge as small as the
#: femto sliders' at 49² (the transducer spacing is interpolated between nodes, so cells much
#: wider than the dome's top would bias it)
BUILTINS = [("femto-tfc", "femto-tfc", 49), ("pico-tfc", "pico-tfc", 65), ("femto-mtp", "femto-mtp", 49),
            ("femto-tfc", "femto-tfc-detailed", 49)]


def dome_peak(pt, case, half_window=40e-6):
    """(x, y) of the highest protrusion on the FE ABS nodes of the air-bearing level (recess
    below 0.1 µm: the pads that can touch) within ``half_window`` of the transducer."""
    sol, s, tr = pt.body, pt.static, case.slider.transducer
    bm = sol.body_mesh
    X, Y = np.meshgrid(bm.x, bm.y, indexing="ij")
    near = (np.abs(X - tr.x) <= half_window) & (np.abs(Y - tr.y) <= half_window)
    level = s.grid.interpolate(s.recess, X, Y) < 0.1e-6
    prot = np.where(near & level, sol.abs_protrusion, -np.inf)
    i, j = np.unravel_index(int(np.argmax(prot)), prot.shape)
    return bm.x[i], bm.y[j]


#: heater peak rise per mW in flight, K/mW: the CML group's ANSYS models of femto sliders put
#: the heater at 0.71 K/mW (CML TFC Code Manual, Zheng & Bogy, CML 2009, §4.5: 3.544 K above
#: 25 C at 5 mW), the transducer (ECS) of the flying-td slider at 0.67 K/mW at 10 mW down to
#: 0.46 K/mW at 75 mW (Flying Touchdown Code Manual, Sakhalkar, CML 2020, §1.4; tfc's femto-cml
#: reproduces it, test_heater_temperature_sources.py) and its static-td sensor without an air
#: bearing at 0.85 K/mW; the heater runs hotter than the ABS in front of it, so 0.5–1.0 K/mW
#: (docs/fem.md, "Published ranges")
HEATER_RISE_K_PER_MW = (0.5, 1.0)


def assert_flying_ranges(point, model, power_mW):
    """A coupled point's flying protrusion efficiency in 0.1–0.3 nm/mW and its heater's peak rise
    in HEATER_RISE_K_PER_MW (K/mW; docs/fem.md, "Published ranges")."""
    # efficiency: spec §13's 0.1–0.2 nm/mW; the CML ANSYS model's 0.166 nm/mW at 70 mW
    # (../shared/reference, ansys_protrusion_70mW.npz); the FE body at sub-nm spacing runs above
    eff = float(point.protrusion.max()) * 1e9 / power_mW
    assert 0.1 <= eff <= 0.3, eff
    bm = point.body.body_mesh
    heater = np.unique(bm.mesh.t[:, bm.region_id == bm.region_names.index(model.body.body.heater)])
    rise_K_per_mW = float(point.body.temperature[heater].max() - point.body.ambient_temperature) / power_mW
    assert HEATER_RISE_K_PER_MW[0] <= rise_K_per_mW <= HEATER_RISE_K_PER_MW[1], rise_K_per_mW


@pytest.mark.slow
@pytest.mark.parametrize("case_name, body_name, n", BUILTINS)
def test_transducer_is_the_close_point_near_touchdown(case_name, body_name, n):
    case = load_case(f"builtin:{case_name}", {"solver.grid_nx": n, "solver.grid_ny": n, "body.model": body_name,
                                              "body.overrides": {"mesh_resolution": 0.5}})
    model = coupled_loop(case)
    # touch-down as the quick start takes it, at a 1 nm minimum spacing (the contact onset of a
    # smooth disk's roughness, docs/tfc_loop.md): with the heaters in the sourced range the last
    # nanometre to 0 nm costs 100-200 mW more against the air bearing (femto-tfc 280 mW, pico-tfc
    # 218 mW, femto-mtp beyond 400 mW at these settings, docs/fem.md)
    _, proto = validate_table(PROTOCOL, {"powers_mW": [0.0, 60.0, 120.0, 180.0, 240.0],
                                         "tolerance_mW": 4.0, "criterion": "min-spacing",
                                         "threshold_nm": 1.0})
    out = run_touchdown(case, proto, model)
    td, tr = out.touchdown_point, case.slider.transducer
    unheated = min(p.static.min_spacing for p in out.points if p.power == 0.0)
    assert td is not None and td.static.min_spacing < 0.25 * unheated  # near touch-down

    loc = min_spacing_location(td)
    assert -0.05 <= loc["transducer_minus_min_spacing_nm"] <= 0.3
    # the closest point is at the transducer (a few air-bearing cells at most)
    assert abs(loc["min_spacing_x_mm"] * 1e-3 - tr.x) <= 8e-6
    assert abs(loc["min_spacing_y_mm"] * 1e-3 - tr.y) <= 8e-6
    # ... because the dome peaks there
    # (within 3 µm, or one FE node spacing where the nodes are coarser: the peak is a node)
    xp, yp = dome_peak(td, case)
    bm = td.body.body_mesh
    dx, dy = (float(np.max(np.diff(c)[max(0, k - 1):k + 1])) for c, k in
              ((bm.x, int(np.searchsorted(bm.x, tr.x))), (bm.y, int(np.searchsorted(bm.y, tr.y)))))
    assert abs(xp - tr.x) <= max(3e-6, dx) + 1e-12 and abs(yp - tr.y) <= max(3e-6, dy) + 1e-12

    # flying protrusion efficiency and heater rise at touch-down in the published ranges
    assert_flying_ranges(td, model, td.power * 1e3)


@pytest.mark.parametrize("body_name", ["femto-tfc", "pico-tfc", "femto-mtp", "femto-tfc-detailed"])
def test_builtin_heater_sits_in_the_transducer_stack(body_name):
    """The layout behind the property above (cheap, no solve): the heater film lies inside the
    transducer stack's envelope, within half a micrometre of the transducer along x — or, on the
    detailed stack, in the read gap between its NiFe shields (2.75 µm ahead of the transducer at
    the stack's centre), where the effective bodies' 0.1 µm read gap puts it too."""
    from fem_models import BODY_MODELS

    make = BODY_MODELS.get(body_name)
    L, W = make().length, make().width
    xt, yt = L - 15e-6, W / 2
    body = make((xt, yt))
    h = body.heater_box
    stack = [r for r in body.regions if r.name not in ("substrate", "overcoat", "heater")]
    x0, x1 = min(r.lo[0] for r in stack), max(r.hi[0] for r in stack)
    assert x0 < h.lo[0] and h.hi[0] < x1
    if body_name == "femto-tfc-detailed":
        assert body.region("shield1").hi[0] < h.lo[0] and h.hi[0] < body.region("shield2").lo[0]
    else:
        assert abs(0.5 * (h.lo[0] + h.hi[0]) - xt) <= 0.5e-6
    assert np.isclose(0.5 * (h.lo[1] + h.hi[1]), yt)
    assert h.lo[2] >= 3e-6  # a few µm behind the ABS


@pytest.mark.parametrize("name, body_name, power_mW, n, resolution",
                         [("femto-tfc", "femto-tfc", 110.0, 33, 0.4), ("femto-mtp", "femto-mtp", 140.0, 33, 0.4),
                          ("pico-tfc", "pico-tfc", 120.0, 49, 0.5), ("femto-tfc", "femto-tfc-detailed", 110.0, 33, 0.4)])
def test_builtin_efficiency_and_heater_rise_in_the_documented_ranges(name, body_name, power_mW, n, resolution):
    """One coupled equilibrium near touch-down (33² air bearing, mesh resolution 0.4; the 1.25 mm
    pico slider 49² and 0.5, which its thin film elements need), reached by power continuation: the
    unheated transducer FH in 8–13 nm (the CML flying-td case flies 10.25 nm, docs/fem.md), the
    flying protrusion efficiency in 0.1–0.3 nm/mW (published 0.1–0.2, the ANSYS example 0.166;
    the FE body at sub-nanometre spacing runs slightly above) and the heater's rise in the sourced
    0.5–1.0 K/mW (docs/fem.md, "Published ranges"; see HEATER_RISE_K_PER_MW). Measured:
    0.138 / 0.149 / 0.128 / 0.144 nm/mW, 0.70 / 0.78 / 0.70 / 0.82 K/mW (femto-tfc at 110 mW,
    femto-mtp at 140, pico-tfc at 120, femto-tfc-detailed on the femto-tfc case at 110; the
    calibrated femto-cml's heater runs 0.74–0.87 K/mW, docs/fem.md)."""
    from tfc.coupling.continuation import PowerPath

    case = load_case(f"builtin:{name}", {"solver.grid_nx": n, "solver.grid_ny": n, "body.model": body_name,
                                         "body.overrides": {"mesh_resolution": resolution},
                                         "coupling.spacing_on": "surface"})
    model = coupled_loop(case)
    path = PowerPath(model)
    assert 8e-9 <= path.solve(0.0).transducer_fh <= 13e-9  # unheated
    pt = path.solve(power_mW * 1e-3)
    assert pt.transducer_fh < 2e-9  # near touch-down
    assert_flying_ranges(pt, model, power_mW)
    # the transducer on the dome of the continuous surface too (the quick start's spacing_on =
    # "surface": the minimum over the FE ABS nodes, not the air-bearing nodes): the 0.1 µm read gap
    # of every re-laid body (the 3 µm gap left pico-tfc and femto-mtp 0.51-0.85 nm above a NiFe ridge)
    # (femto-mtp's 1.0 µm pole and 24 x 12 µm heater: 0.21 nm, its closest point the pole's trailing
    # edge 1.05 µm behind the transducer; with femto-tfc's 1.5 µm pole and a 16 x 14 µm heater 0.42 nm)
    gap = min_spacing_location(pt)["transducer_minus_min_spacing_nm"]
    assert -0.05 <= gap <= 0.3, gap


def _fe_node_spacing_gap(body_overrides, pitch=110e-6, power_mW=50.0, htc=1e6):
    """Transducer spacing minus the minimum spacing over the FE ABS nodes of the femto-tfc
    trailing pad (nm), for the body alone under a uniform ABS coefficient at the attitude of the
    quick start's touch-down (pitch 110 µrad: the spacing falls 0.11 nm per µm toward the
    trailing edge). The FE nodes sample the dome finer than any air-bearing grid (0.1–1 µm along
    x at the transducer), so a ridge the 193² grid sees (1.5 µm cells) is seen here too."""
    from fem_models import AbsLoad, BODY_MODELS, SliderBody

    xt, yt = 0.835e-3, 0.35e-3   # the femto-tfc slider's transducer (L − 15 µm, W/2)
    body = SliderBody(BODY_MODELS.get("femto-tfc")((xt, yt), mesh_resolution=0.5, **body_overrides),
                      cache=False)
    sol = body.solve(power_mW * 1e-3, AbsLoad(htc=htc))
    bm = sol.body_mesh
    X, Y = np.meshgrid(bm.x, bm.y, indexing="ij")
    h = pitch * (xt - X) - sol.relative_protrusion()   # spacing up to a constant
    pad = (X >= xt - 20e-6) & (X <= 0.845e-3) & (np.abs(Y - yt) <= 20e-6)   # the pad ends at 0.845 mm
    j = int(np.argmin(np.abs(bm.y - yt)))
    return (np.interp(xt, bm.x, h[:, j]) - h[pad].min()) * 1e9


def test_femto_tfc_transducer_is_the_closest_fe_node_of_the_pad():
    """The quick start's body at production sampling, cheaply (one FE solve, no air bearing):
    the transducer between the shield and the pole across the 0.1 µm read gap is within
    0.3 nm of the pad's closest point (measured 0.13 nm; 0.10 nm before the heater re-lay of
    issue #12 item 5); the 3 µm gap of the other effective bodies leaves it in a valley between
    two NiFe ridges and the trailing ridge 1.5 µm behind it closer to the disk by more (measured
    0.54 nm; 0.64 nm before) — the 0.40 nm the 193² quick start showed with the 3 µm gap."""
    assert _fe_node_spacing_gap({}) <= 0.3
    assert _fe_node_spacing_gap({"pole_gap_um": 3.0}) > 0.3
