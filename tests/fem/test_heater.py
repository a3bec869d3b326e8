"""Electric stage of the heater (fem_models.heater) and the ambient-temperature mechanics."""
import numpy as np
import pytest
from skfem import Basis, ElementHex1

from fem_models import AbsLoad, Box, SliderBody
from fem_models.heater import DEFAULT_RESISTIVITY, DEFAULT_TCR, HeaterSpec, heater_electrics, solve_potential
from fem_models.materials import MATERIALS
from tfc.config import load_case
from tfc.config.schema import BODY
from tfc.errors import ConfigError
from tfc.geometry.grid import ABSGrid

from fem_test_helpers import box_mesh, coarse_body, graded, orders, scalar_errors

T25 = 298.15
HOMOGENEOUS = {r: "altic" for r in ("overcoat", "writer", "shield", "pole", "coil", "heater")}


@pytest.fixture(scope="module")
def femto_bodies():
    body = coarse_body()
    return {src: SliderBody(body, cache=False, heater=HeaterSpec(source=src)) for src in ("uniform", "joule")}


def bar_mesh():
    """A resistor bar 3 × 20 × 2 µm (x, y, z), current along y, on a graded (non-uniform) mesh."""
    t, w, h = 3e-6, 20e-6, 2e-6
    bm = box_mesh(graded(0, t, 2), graded(0, w, 7), graded(0, h, 3))
    return bm, Box("heater", "heater", (0.0, 0.0, 0.0), (t, w, h)), (t, w, h)


def test_uniform_bar_against_closed_form_resistor():
    bm, box, (t, w, h) = bar_mesh()
    rho = 1.3e-6
    el = heater_electrics(bm, box, HeaterSpec(resistivity=rho))
    R = rho * w / (t * h)
    assert el.resistance == pytest.approx(R, rel=1e-10)
    for V in (0.5, 2.0):  # the assembled Joule power ∫ σ|∇φ|² = V²/R
        assert el.joule_power(V) == pytest.approx(V ** 2 / R, rel=1e-10)
    assert el.lead_current_unit == pytest.approx(1.0 / R, rel=1e-10)  # FE reaction current I = V/R
    assert el.potential.min() == 0.0 and el.potential.max() == 1.0
    # a given resistance fixes the film resistivity: ρ = R t h / w
    el2 = heater_electrics(bm, box, HeaterSpec(resistance=80.0))
    assert el2.resistance == pytest.approx(80.0, rel=1e-12)
    assert el2.resistivity == pytest.approx(80.0 * t * h / w, rel=1e-10)
    assert el2.joule_power(1.0) == pytest.approx(1.0 / 80.0, rel=1e-10)


def test_full_leads_give_the_uniform_source_and_partial_leads_crowd_the_current():
    bm, box, (t, w, h) = bar_mesh()
    full = heater_electrics(bm, box, HeaterSpec())
    assert full.joule_load.sum() == pytest.approx(1.0, abs=1e-14)
    assert np.abs(full.joule_load - full.uniform_load).max() < 1e-12 * full.uniform_load.max()
    part = heater_electrics(bm, box, HeaterSpec(contact_fraction=0.5))
    assert part.joule_load.sum() == pytest.approx(1.0, abs=1e-14)
    # a smaller contact: more resistance than ρ w/(t h), and a non-uniform Joule density
    assert part.resistance > full.resistance * 1.003  # spreading resistance at the contacts (+0.6 %)
    assert np.abs(part.joule_load - part.uniform_load).max() > 0.01 * part.uniform_load.max()
    assert part.joule_power(1.0) == pytest.approx(1.0 / part.resistance, rel=1e-10)
    assert part.lead_current_unit == pytest.approx(1.0 / part.resistance, rel=1e-10)


def test_potential_solver_manufactured_orders():
    """Harmonic φ = exp(πx) sin(πy) (Δφ = 0) with Dirichlet data on the whole boundary:
    Q1 converges at order 2 in L2 and 1 in H1 (graded meshes)."""
    def exact(x, y, z):
        return np.exp(np.pi * x) * np.sin(np.pi * y) + 0.0 * z

    def grad_exact(x, y, z):
        e = np.exp(np.pi * x)
        return np.stack([np.pi * e * np.sin(np.pi * y), np.pi * e * np.cos(np.pi * y), 0.0 * z])

    e0, e1, hs = [], [], []
    for n in (4, 8, 16):
        bm = box_mesh(graded(0, 1, n), graded(0, 1, n), graded(0, 0.5, max(2, n // 2)))
        basis = Basis(bm.mesh, ElementHex1())
        D = bm.mesh.boundary_nodes()
        phi, _ = solve_potential(basis, D, exact(*bm.mesh.p[:, D]))
        a, b = scalar_errors(bm, phi, exact, grad_exact)
        e0.append(a)
        e1.append(b)
        hs.append(1.0 / n)
    assert np.all(orders(e0, hs) > 1.8), orders(e0, hs)
    assert np.all(orders(e1, hs) > 0.9), orders(e1, hs)


def test_joule_and_uniform_sources_give_the_same_power(femto_bodies):
    grid = ABSGrid.uniform(0.85e-3, 0.7e-3, 21, 17)
    load = AbsLoad(htc=1e5, grid=grid)
    su, sj = (femto_bodies[s].solve(0.05, load) for s in ("uniform", "joule"))
    assert su.heat["heater_W"] == pytest.approx(0.05, rel=1e-13)
    assert sj.heat["heater_W"] == pytest.approx(su.heat["heater_W"], rel=1e-13)
    assert sj.heat["balance_error"] < 1e-8
    # full-face leads carry a uniform current: the Joule field is the uniform one
    rise = su.temperature.max() - T25
    assert np.abs(sj.temperature - su.temperature).max() < 1e-8 * rise
    # the electric stage on the body mesh: R = ρ w/(t h) of the heater film
    el = femto_bodies["joule"].electrics
    g = el.geometry
    R = DEFAULT_RESISTIVITY * g["film_width_y_um"] / (g["film_thickness_x_um"] * g["film_height_z_um"]) * 1e6
    assert el.resistance == pytest.approx(R, rel=1e-10)


def test_partial_leads_on_the_body_keep_the_power_and_move_the_heat(femto_bodies):
    body = femto_bodies["uniform"].body
    sb = SliderBody(body, cache=False, heater=HeaterSpec(source="joule", contact_fraction=0.3))
    su = femto_bodies["uniform"].solve(0.05, AbsLoad(htc=1e5))
    sj = sb.solve(0.05, AbsLoad(htc=1e5))
    assert sj.heat["heater_W"] == pytest.approx(su.heat["heater_W"], rel=1e-13)
    assert sj.heat["balance_error"] < 1e-8
    # the current crowds at the back-side contacts near the film's y ends: the Joule-weighted
    # mean temperature (what the resistance sees) is no longer the volume mean
    a, b = sj.summary(), su.summary()
    # (on the built-in femto, whose heater sits in the metal stack on the AlTiC, the Joule-weighted
    # mean 0.008 K of a 96 K mean rise, 8e-5 of it, off the volume mean; 0.9 K of 190 K before the
    # re-lay of issue #12 item 5; whole-face leads reproduce the uniform source to 1e-8 of the
    # rise, test above)
    assert abs(a["heater_peak_temperature_C"] - b["heater_peak_temperature_C"]) > 1e-3 * (
        b["heater_peak_temperature_C"] - 25.0)
    assert abs(a["heater_joule_mean_temperature_C"] - a["heater_mean_temperature_C"]) > 1e-5 * (
        a["heater_mean_temperature_C"] - 25.0)
    # snapped to the film's z node planes: 1/3 on the 10 µm tall heater (1/2 on the 4.5 µm one before)
    assert sb.electrics.contact_fraction == pytest.approx(1 / 3)
    assert sb.electrics.resistance > femto_bodies["uniform"].electrics.resistance


def test_heater_report_mean_peak_and_resistance_change(femto_bodies):
    sb = femto_bodies["uniform"]
    s = sb.solve(0.05, AbsLoad(htc=1e5)).summary()
    assert s["heater_peak_temperature_C"] >= s["heater_mean_temperature_C"] > 25.0
    # uniform current: the Joule-weighted mean is the volume mean
    assert s["heater_joule_mean_temperature_C"] == pytest.approx(s["heater_mean_temperature_C"], rel=1e-12)
    drr = DEFAULT_TCR * (s["heater_mean_temperature_C"] - 25.0)
    assert s["heater_resistance_change_percent"] == pytest.approx(100 * drr, rel=1e-12)
    R_hot = s["heater_resistance_ohm"] * (1 + drr)
    assert s["heater_voltage_V"] ** 2 / R_hot == pytest.approx(0.05, rel=1e-12)  # P = V²/R
    # heater off, body at a uniform ambient 40 K above T_ref: ΔR/R = TCR × 40 K exactly
    warm = sb.with_temperatures(ambient_temperature=T25 + 40.0)
    s0 = warm.solve(0.0, AbsLoad(htc=1e5)).summary()
    assert s0["heater_mean_temperature_C"] == pytest.approx(65.0, abs=1e-8)
    assert s0["heater_resistance_change_percent"] == pytest.approx(100 * DEFAULT_TCR * 40.0, rel=1e-9)
    assert s0["heater_voltage_V"] == 0.0


def test_voltage_drive_is_self_consistent_with_the_hot_resistance(femto_bodies):
    sb = femto_bodies["uniform"]
    load = AbsLoad(htc=1e5)
    V = 1.5
    P = sb.power_for_voltage(V, load)
    s = sb.solve(P, load).summary()
    assert s["heater_voltage_V"] == pytest.approx(V, rel=1e-10)  # V = √(P R(T̄(P)))
    assert P < V ** 2 / s["heater_resistance_ohm"]  # the hot film draws less than V²/R₀
    cold = SliderBody(sb.body, cache=False, heater=HeaterSpec(tcr=0.0))
    assert cold.power_for_voltage(V, load) == pytest.approx(V ** 2 / cold.electrics.resistance, rel=1e-12)
    with pytest.raises(ConfigError):
        sb.power_for_voltage(-1.0, load)


def test_heater_settings_through_the_case_schema():
    case = load_case("builtin:femto-tfc", {"body.heater_source": "joule", "body.heater_resistance_ohm": 75.0,
                                           "body.heater_tcr_per_K": 1e-3})
    spec = HeaterSpec.from_section(case.body)
    assert (spec.source, spec.resistance, spec.tcr, spec.contact_fraction) == ("joule", 75.0, 1e-3, 1.0)
    default = HeaterSpec.from_section(load_case("builtin:femto-tfc").body)
    assert default == HeaterSpec()  # the schema defaults are the module's
    assert BODY.field("heater_resistivity_ohm_m").default == DEFAULT_RESISTIVITY
    with pytest.raises(ConfigError) as e:
        load_case("builtin:femto-tfc", {"body.heater_source": "jule", "body.heater_contact_fraction": 0.0})
    text = str(e.value)
    assert "did you mean 'joule'" in text and "body.heater_contact_fraction" in text
    with pytest.raises(ConfigError) as e:
        HeaterSpec(source="ohmic", resistance=-1.0)
    assert {"body.heater_source", "body.heater_resistance_ohm"} <= set(e.value.paths())


def test_joule_source_needs_a_whole_heater_box():
    body = coarse_body()
    hb = body.heater_box
    cut = Box("cut", "alumina_film", hb.lo, (hb.hi[0], 0.5 * (hb.lo[1] + hb.hi[1]), hb.hi[2]))
    from dataclasses import replace
    broken = replace(body, regions=body.regions + (cut,))
    with pytest.raises(ConfigError, match="whole box"):
        SliderBody(broken, cache=False, heater=HeaterSpec(source="joule"))


# ---------------------------------------------------------------------------------------
# ambient temperature: stress-free reference at manufacturing, the drive's ambient changes
# ---------------------------------------------------------------------------------------
def test_ambient_change_expands_a_homogeneous_back_roller_body_free_of_stress():
    """Heater off, disk at ambient, ambient 40 K above T_ref, one material, back-roller supports
    (u_z = 0 on the back, corner (0,0,T) fixed in x, y, corner (0,W,T) in x): the exact solution
    is the stress-free u = αΔT (x − x₁, y − y₁, z − T), so the ABS protrudes uniformly by
    αΔT × thickness and the air bearing sees nothing (window-relative protrusion 0)."""
    body = coarse_body(region_materials=HOMOGENEOUS)
    sb = SliderBody(body, constraint="back-roller", ambient_temperature=T25 + 40.0, cache=False, tol=1e-12)
    sol = sb.solve(0.0, AbsLoad(htc=1e5))
    a = MATERIALS["altic"].expansion * 40.0
    p = sb.bm.mesh.p
    exact = a * (p - np.array([0.0, 0.0, body.thickness])[:, None]).T
    assert np.abs(sol.temperature - (T25 + 40.0)).max() < 1e-9
    assert np.abs(sol.displacement - exact).max() < 1e-8 * np.abs(exact).max()
    assert sol.abs_protrusion == pytest.approx(a * body.thickness, rel=1e-8)
    grid = ABSGrid.uniform(body.length, body.width, 21, 17)
    assert np.abs(sb.protrusion_on(grid, sol).relative).max() < 1e-8 * a * body.thickness
    # the reference temperature, not the ambient, sets the stress-free state
    same = sb.with_temperatures(reference_temperature=T25 + 40.0).solve(0.0, AbsLoad(htc=1e5))
    assert np.abs(same.displacement).max() == 0.0


def test_ambient_change_under_the_cml_back_fixed_constraint():
    """CML "back fixed" also pins the width between the two leading back corners: the uniform
    expansion is then not stress-free; the ABS in the mapping window still moves by αΔT × t
    within 1 % (measured 0.2 %), with a window-relative residue below 0.5 % of it."""
    body = coarse_body(region_materials=HOMOGENEOUS)
    sb = SliderBody(body, constraint="back-fixed", ambient_temperature=T25 + 40.0, cache=False, tol=1e-12)
    sol = sb.solve(0.0, AbsLoad(htc=1e5))
    at = MATERIALS["altic"].expansion * 40.0 * body.thickness
    win = sol.abs_protrusion[sol.window_mask()]
    assert np.abs(win / at - 1).max() < 0.01
    assert sol.relative_protrusion()[sol.window_mask()].max() < 0.005 * at


def test_ambient_change_bends_a_bimaterial_body_as_timoshenko():
    """Two layers (ν = 0), heater off, the drive 50 K above the stress-free temperature, free
    body: the ambient path of SliderBody (T − T_ref uniform, no heater) bends the strip with the
    Timoshenko (1925) bimetal curvature (operator-level check: tests/fem/test_elasticity.py)."""
    from fem_models import BodyModel, MeshControls
    from fem_models.materials import Material
    from test_elasticity import timoshenko_curvature

    L, W, T, h1 = 10e-3, 1e-3, 1e-3, 0.4e-3
    mats = {"a": Material("a", 10.0, 1e9, 0.0, 2e-5), "b": Material("b", 10.0, 2.5e9, 0.0, 0.5e-5)}
    regions = (Box("bottom", "a", (0, 0, 0), (L, W, T)), Box("top", "b", (0, 0, h1), (L, W, T)),
               Box("heater", "a", (0, 0, 0), (0.5e-3, 0.5e-3, 0.2e-3)))
    h = 0.125e-3
    body = BodyModel("strip", L, W, T, regions, "heater", (L / 2, W / 2), mats, h_back=0.0, h_sides=0.0,
                     mesh=MeshControls(h_max=h, h_abs=h, h_trailing=h))
    sb = SliderBody(body, constraint="free", ambient_temperature=T25 + 50.0, cache=False, tol=1e-12)
    sol = sb.solve(0.0, AbsLoad(htc=10.0))
    bm = sb.bm
    j = int(np.argmin(np.abs(bm.y - W / 2)))
    w = sol.displacement[bm.node_id[:, j, 0], 2]
    sel = (bm.x > 0.25 * L) & (bm.x < 0.75 * L)
    kappa = 2 * np.polyfit(bm.x[sel], w[sel], 2)[0]
    exact = timoshenko_curvature(1e9, 2.5e9, h1, T - h1, 2e-5, 0.5e-5, 50.0)
    assert kappa > 0  # the bottom (ABS) layer expands more: the ABS turns convex
    assert kappa == pytest.approx(abs(exact), rel=0.02)  # measured 0.95 % (Q1 at 80 x 9 elements)
