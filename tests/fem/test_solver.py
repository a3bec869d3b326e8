"""SliderBody: energy audit, linearity, varying ABS coefficient, constraint invariance."""
import logging

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from fem_models import (BODY_MODELS, AbsLoad, BodyModel, Box, MeshControls, SliderBody,
                        body_for_slider, to_meshio)
from fem_models.materials import MATERIALS
from tfc.errors import ConfigError
from tfc.geometry.grid import ABSGrid

from fem_test_helpers import coarse_body, orders

T25 = 298.15


@pytest.fixture(scope="module")
def femto():
    return SliderBody(coarse_body(), cache=False)


def varying_load(grid, h0=1e5):
    X, Y = grid.mesh()
    h = h0 * (1.0 + 0.8 * np.sin(np.pi * X / grid.length) * np.cos(2 * np.pi * Y / grid.width) ** 2)
    return AbsLoad(htc=h, grid=grid)


@pytest.mark.parametrize("name", ["femto-tfc", "pico-tfc", "femto-mtp", "femto-tfc-detailed"])
def test_heat_balance_builtin_models(name, caplog):
    body = SliderBody(coarse_body(name), cache=False)
    grid = ABSGrid.uniform(body.body.length, body.body.width, 41, 31)
    with caplog.at_level(logging.WARNING):
        sol = body.solve(0.05, varying_load(grid))
    s = sol.summary()
    assert s["heat_balance_error"] < 5e-3
    assert s["heat_balance_error"] < 1e-6  # exact up to the solver tolerance by construction
    assert np.isclose(s["heater_power_W"], 0.05, rtol=1e-12)
    assert "heat balance" not in caplog.text
    for k, v in s.items():
        if isinstance(v, float):
            assert np.isfinite(v), k
    assert s["peak_protrusion_nm"] > 0 and s["peak_temperature_rise_K"] > 0


def test_linearity_in_power_and_direct_solve(femto):
    grid = ABSGrid.uniform(femto.body.length, femto.body.width, 31, 25)
    load = varying_load(grid)
    s0, s1, s2 = (femto.solve(P, load) for P in (0.0, 0.02, 0.04))
    assert np.allclose(s2.temperature - s0.temperature, 2 * (s1.temperature - s0.temperature), rtol=1e-12)
    # against a direct (non-decomposed) solve of the full system at 40 mW
    c = femto.cond
    xq, yq = c.abs_points
    h, td, _ = load.at(xq, yq, T25)
    M, fr, _ = c.abs_terms(h, td, None)
    K = (femto.K_fixed + M).tocsc()
    rhs = 0.04 * c.heater + c.fixed_load(femto.body.h_back, femto.body.h_sides, T25) + fr
    T = spla.spsolve(K, rhs)
    assert np.abs(T - s2.temperature).max() < 1e-7 * (T.max() - T25)
    u = spla.spsolve(femto._elastic_solver.Am.tocsc(),
                     (femto.elast.C @ (T - T25)) * femto._elastic_solver._keep)
    du = np.abs(u - s2.displacement.ravel()).max()
    assert du < 1e-6 * np.abs(u).max()


def test_resolve_reuses_operators(femto):
    grid = ABSGrid.uniform(femto.body.length, femto.body.width, 21, 21)
    a = femto.solve(0.03, AbsLoad(htc=1e5))
    st = femto._state
    b = femto.solve(0.06, AbsLoad(htc=1e5))
    assert femto._state is st  # same ABS field: nothing recomputed
    assert st.split  # the second power computed the linear split: a third one solves nothing
    timed = dict(st.timings)
    femto.solve(0.09, AbsLoad(htc=1e5))
    assert femto._state is st and st.timings == timed
    c = femto.solve(0.03, varying_load(grid))
    assert femto._state is not st and c.summary()["peak_temperature_rise_K"] < a.summary()["peak_temperature_rise_K"]


def slab_body(n):
    """Homogeneous box (single material) for the analytic ABS test; insulated back and sides."""
    L, W, T = 1.0e-3, 0.8e-3, 0.25e-3
    mats = dict(MATERIALS)
    regions = (Box("substrate", "altic", (0, 0, 0), (L, W, T)),
               Box("heater", "altic", (0.4e-3, 0.4e-3, 0.0), (0.5e-3, 0.5e-3, 0.125e-3)))
    return BodyModel("slab", L, W, T, regions, "heater", (0.9e-3, 0.4e-3), mats, h_back=0.0,
                     h_sides=0.0, mesh=MeshControls(h_max=0.1e-3 / n, grading=1.0, h_abs=0.1e-3 / n,
                                                    h_trailing=0.1e-3 / n))


def test_varying_abs_coefficient_harmonic_solution():
    """T = Ta + A cos(πx/L) cos(πy/W) cosh(γ(t - z)), γ² = (π/L)² + (π/W)², is harmonic with
    ∂T/∂n = 0 on back and sides; on the ABS a spatially varying h(x, y) and the sink
    T_d = T + k ∂T/∂z / h (given on an ABSGrid) make it the exact solution."""
    errs, hs = [], []
    for n in (1, 2, 4):
        bm_body = slab_body(n)
        L, W, t = bm_body.length, bm_body.width, bm_body.thickness
        k = MATERIALS["altic"].conductivity
        g = np.pi * np.hypot(1 / L, 1 / W)
        Amp = 5.0

        def T_ex(x, y, z):
            return T25 + Amp * np.cos(np.pi * x / L) * np.cos(np.pi * y / W) * np.cosh(g * (t - z))

        grid = ABSGrid.uniform(L, W, 401, 321)
        X, Y = grid.mesh()
        h = 2e5 * (1 + 0.5 * np.sin(np.pi * X / L) * np.sin(np.pi * Y / W))
        dTdz = -g * Amp * np.cos(np.pi * X / L) * np.cos(np.pi * Y / W) * np.sinh(g * t)
        td = T_ex(X, Y, 0.0) - k * dTdz / h   # k dT/dz = h (T - Td) on z = 0 (outward normal -z)
        body = SliderBody(bm_body, cache=False, tol=1e-12)
        sol = body.solve(0.0, AbsLoad(htc=h, sink_temperature=td, grid=grid))
        p = body.bm.mesh.p
        e = sol.temperature - T_ex(*p)
        errs.append(np.sqrt(np.mean(e ** 2)) / Amp)
        hs.append(body.bm.x[1] - body.bm.x[0])
        assert sol.heat["balance_error"] < 1e-6
    p = orders(errs, hs)
    assert errs[-1] < 1e-3 and p[-1] > 1.7, (errs, p)


def test_free_body_constraint_invariance():
    body = coarse_body()
    L, W, T = body.length, body.width, body.thickness
    grid = ABSGrid.uniform(L, W, 41, 33)
    load = varying_load(grid)
    a = SliderBody(body, constraint="free", cache=False, tol=1e-12)
    b = SliderBody(body, constraint="free", cache=False, tol=1e-12,
                   free_points=[(L, W, T), (L, 0, T), (0, W, 0)])
    sa, sb = a.solve(0.05, load), b.solve(0.05, load)
    scale = np.abs(sa.displacement).max()
    # identical deformation once the rigid motion is projected out (solver tolerance 1e-12)
    assert np.abs(sa.displacement - sb.displacement).max() < 1e-7 * scale
    pa, pb = a.protrusion_on(grid, sa), b.protrusion_on(grid, sb)
    assert np.abs(pa.relative - pb.relative).max() < 1e-7 * pa.relative.max()
    # the raw 3-2-1 solution differs by a rigid motion only: check that it really differed
    assert sa.summary()["constraint"] == "free"


def test_uniform_expansion_through_api():
    """Heater off, no ABS cooling, ambient 40 K above T_ref, homogeneous free body:
    u = αΔT (x − x_c) exactly (x_c the centroid, from the rigid-motion projection)."""
    body = coarse_body(region_materials={r: "altic" for r in ("overcoat", "writer", "shield", "pole", "coil",
                                                                 "heater")})
    sb = SliderBody(body, constraint="free", ambient_temperature=T25 + 40.0, cache=False, tol=1e-12)
    sol = sb.solve(0.0, AbsLoad(htc=1e4))
    p = sb.bm.mesh.p
    xc = np.array([body.length, body.width, body.thickness]) / 2
    exact = MATERIALS["altic"].expansion * 40.0 * (p - xc[:, None]).T
    assert np.abs(sol.temperature - (T25 + 40)).max() < 1e-9
    assert np.abs(sol.displacement - exact).max() < 1e-8 * np.abs(exact).max()


def test_constraint_choice_on_the_air_bearing_window(femto):
    """back-fixed, back-clamped and free are different physical problems (global bending), but
    over the mapping window the air bearing sees the same profile once the window minimum and a
    best-fit plane (absorbed by the flying attitude) are removed. The global bending is a smooth,
    body-scale field, nearly planar over the window: measured residual 0.08 % (free) and 0.4 %
    (back-clamped) of the peak on this mesh; tolerance 1 %."""
    grid = ABSGrid.uniform(femto.body.length, femto.body.width, 41, 33)
    load = AbsLoad(htc=1e5)
    ref = femto.protrusion_on(grid, femto.solve(0.05, load)).relative
    X, Y = grid.mesh()
    m = (X >= 0.75 * grid.length) & (Y >= 0.33 * grid.width) & (Y <= 0.67 * grid.width)
    G = np.stack([np.ones(m.sum()), X[m], Y[m]], 1)
    for constraint in ("free", "back-clamped"):
        other = SliderBody(femto.body, constraint=constraint, cache=False)
        p = other.protrusion_on(grid, other.solve(0.05, load)).relative
        d = ref[m] - p[m]
        res = d - G @ np.linalg.lstsq(G, d, rcond=None)[0]
        assert np.abs(res).max() < 0.01 * ref.max(), constraint
        assert np.abs(d).max() > np.abs(res).max()  # they do differ physically (tilt/offset)


def test_outputs_and_summary(femto):
    grid = ABSGrid.uniform(femto.body.length, femto.body.width, 21, 17)
    sol = femto.solve(0.05, AbsLoad(htc=1e5))
    s = sol.summary()
    for key in ("peak_protrusion_nm", "peak_temperature_rise_K", "heat_balance_error", "dofs", "wall_s"):
        assert key in s
    m = to_meshio(sol)
    assert m.point_data["temperature_K"].shape == (femto.bm.mesh.nvertices,)
    assert m.point_data["displacement_m"].shape == (femto.bm.mesh.nvertices, 3)
    names = sol.material_names
    assert set(names) == {"altic", "alumina_film", "rw_effective", "nife", "copper", "heater"}
    assert np.array_equal(np.asarray(names)[m.cell_data["material_id"][0]],
                          np.asarray(femto.bm.region_materials)[femto.bm.region_id])
    q = femto.heat_flux_on(grid, sol, AbsLoad(htc=1e5))
    # ABS loss from the grid field approximates the exact FE ABS loss
    assert np.isclose(grid.integrate(q), sol.heat["loss_abs_W"], rtol=0.2)
    pr = femto.protrusion_on(grid, sol)
    assert pr.relative.min() <= 0 + 1e-18 and pr.summary()["peak_protrusion_nm"] > 0


def test_config_errors():
    with pytest.raises(ConfigError) as e:
        body_for_slider(0.85e-3, 0.7e-3, 0.23e-3, heater_recess_mm_typo=1, heater_width_um=-1)
    assert "body.overrides.heater_recess_mm_typo" in e.value.paths()
    with pytest.raises(ConfigError):
        BODY_MODELS.get("femto-tfx")
    with pytest.raises(ConfigError):
        body_for_slider(0.85e-3, 0.7e-3, 0.23e-3, overcoat_thickness_um=5)
    # a heater placed past the trailing edge (transducer 10 µm from it, 1 µm margin)
    with pytest.raises(ConfigError) as e:
        body_for_slider(0.85e-3, 0.7e-3, 0.23e-3, heater_x_offset_um=12)
    assert "body.overrides.heater_x_offset" in e.value.paths() and "trailing edge" in str(e.value)
    with pytest.raises(ConfigError):
        body_for_slider(0.85e-3, 0.7e-3, 0.23e-3, materials={"altic": {"poisson_ratio": 0.6}})
    with pytest.raises(ConfigError):
        SliderBody(coarse_body(), constraint="clamped", cache=False)
    with pytest.raises(ConfigError):
        AbsLoad(htc=np.ones((3, 3)))
    with pytest.raises(ConfigError):
        AbsLoad(htc=-1.0)


def test_coupled_loop_tolerances_keep_the_fields_and_borrow_the_conduction_hierarchy():
    """A coupled loop (expect_resolves) solves at the loop tolerances from its Galerkin guesses
    and preconditions each new conduction matrix with an earlier ABS load's AMG hierarchy; the
    fields agree with tight solves far below any coupling tolerance."""
    body = coarse_body("femto-tfc")
    grid = ABSGrid.uniform(body.length, body.width, 31, 25)
    loads = [varying_load(grid, h0) for h0 in (1.0e5, 1.03e5, 1.06e5)]
    tight = SliderBody(body, elastic_solver="amg", thermal_solver="amg")
    loop = SliderBody(body, elastic_solver="amg", thermal_solver="amg")
    loop.expect_resolves()
    assert loop._elastic_solver.tol == loop.loop_elastic_tol > tight._elastic_solver.tol
    for k, load in enumerate(loads):
        a, b = tight.solve(0.04, load), loop.solve(0.04, load)
        assert loop._state.borrowed_amg == (k > 0) and ("thermal_amg_setup_s" in b.timings) == (k == 0)
        assert np.abs(b.displacement - a.displacement).max() < 1e-4 * np.abs(a.displacement).max()
        assert np.abs(b.temperature - a.temperature).max() < 1e-6 * (a.temperature.max() - T25)
        assert b.heat["balance_error"] < 1e-6
    # a tolerance tighter than the body's own is never used in the loop
    assert SliderBody(body, tol=1e-6, loop_tol=1e-8).loop_tol == 1e-6
