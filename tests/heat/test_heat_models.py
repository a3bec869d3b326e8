"""HDI heat-transfer models (spec §7): hand values, limits, options."""
from __future__ import annotations

import logging
import math

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from tfc.air import custom_air, standard_air
from tfc.errors import ConfigError
from tfc.geometry.grid import ABSGrid
from tfc.heat import HEAT_KEYS, HEAT_MODELS, HeatOptions, abs_thermal_load

P0 = 101325.0
T0 = 298.15
# CML-style air (spec §7.9 defaults): k, gamma, Pr; lambda0 = 63.5 nm, mu = 1.806e-5 Pa s
AIR = custom_air(P0, 63.5e-9, 1.806e-5, T0, conductivity=0.0261, gamma=1.4, prandtl=0.707)

H = 10e-9          # spacing, m
P = 2 * P0         # pressure, Pa  -> lambda = 31.75 nm
LAM = 31.75e-9
UX, UY = 20.0, 0.0
GX, GY = -2.0e11, 5.0e10   # pressure gradient, Pa/m
B09 = 2 * (2 - 0.9) / 0.9 * 1.4 / 2.4 / 0.707   # = 2.016868...
SHAPE = (3, 4)


def load(model, **opts):
    options = HeatOptions(model=model, **opts)
    return abs_thermal_load(spacing=np.full(SHAPE, H), pressure=np.full(SHAPE, P), air=AIR,
                            disk_temperature=T0, disk_velocity=(UX, UY),
                            pressure_gradient=(np.full(SHAPE, GX), np.full(SHAPE, GY)),
                            options=options)


def test_registry_has_the_four_models():
    assert HEAT_MODELS.names() == ["zhang", "chen", "ju", "zhou"]
    assert "did you mean 'chen'" in str(HEAT_MODELS.check("chem", "heat.model"))


def test_jump_coefficient_cml_value():
    assert load("chen").jump_coefficient == pytest.approx(2.0169, abs=1e-4)
    assert B09 == pytest.approx(2.016868, abs=1e-6)


def test_conduction_coefficient_hand_value():
    # h_conv = k / (h + 2 b lambda) = 0.0261 / (10e-9 + 2 * 2.016835 * 31.75e-9)
    expect = 0.0261 / (10e-9 + 2 * B09 * 31.75e-9)
    assert expect == pytest.approx(1.89033e5, rel=1e-5)
    for model in ("zhang", "chen", "zhou"):
        opts = {"zhou_xi": 1.0} if model == "zhou" else {}
        ld = load(model, **opts)
        assert ld.htc == pytest.approx(np.full(SHAPE, expect), rel=1e-12)
        assert np.all(ld.sink_temperature == T0)
        assert ld.mean_free_path == pytest.approx(np.full(SHAPE, LAM), rel=1e-12)


def test_zhang_flux_hand_value():
    d_b, d_a = H + 2 * B09 * LAM, H + 2 * 1.0 * LAM
    q_c = 1.806e-5 * (20.0**2) * H / (2 * d_a**2)
    q_p = -H**3 * (20.0 * GX) / (6 * d_b * d_a) + H**3 * (GX**2 + GY**2) / (24 * 1.806e-5)
    ld = load("zhang")
    assert ld.q_couette == pytest.approx(np.full(SHAPE, q_c), rel=1e-12)
    assert ld.q_poiseuille == pytest.approx(np.full(SHAPE, q_p), rel=1e-12)
    assert ld.surface_source == pytest.approx(np.full(SHAPE, 2 * (q_c + q_p)), rel=1e-12)
    # numbers: q_C = 1.806e-5 * 400 * 10e-9 / (2 * (73.5e-9)^2) = 6686.1 W/m2 (a = 1)
    assert q_c == pytest.approx(6686.1, rel=1e-5)


def test_chen_flux_hand_value():
    a, b, lam, h = 1.0, B09, LAM, H
    d_b, d_a = h + 2 * b * lam, h + 2 * a * lam
    q_c = 1.806e-5 * 400.0 * h / (2 * d_a**2)
    q_p = (-h * (a * h * lam + b * h * lam + 2 * a * b * lam**2) * (20.0 * GX) / (6 * d_b * d_a)
           + a * h**2 * lam * (GX**2 + GY**2) / (4 * 1.806e-5))
    ld = load("chen")
    assert ld.q_couette[0, 0] == pytest.approx(q_c, rel=1e-12)
    assert ld.q_poiseuille[0, 0] == pytest.approx(q_p, rel=1e-12)
    assert ld.surface_source[1, 2] == pytest.approx(2 * (q_c + q_p), rel=1e-12)


def test_ju_flux_hand_value():
    rg = 8.314462618 / 28.9644e-3
    rho = 2 * P0 / (rg * T0)
    cbar = math.sqrt(8 * rg * T0 / math.pi)
    q = 0.125 * rho * 400.0 * cbar * 2 * LAM / (H + 2 * LAM)
    b1 = 2 * (2 - 1.0) / 1.0 * 1.4 / 2.4 / 0.707
    ld = load("ju")
    assert ld.options.sigma_t == 1.0          # spec §7.7
    assert ld.jump_coefficient == pytest.approx(b1, rel=1e-12)
    assert ld.htc[0, 0] == pytest.approx(0.0261 / (H + 2 * b1 * LAM), rel=1e-12)
    assert ld.q_couette[0, 0] == pytest.approx(q, rel=1e-12)
    assert np.all(ld.q_poiseuille == 0.0)      # Ju has no Poiseuille term
    assert ld.surface_source[0, 0] == pytest.approx(2 * q, rel=1e-12)


def test_ju_couette_free_molecular_and_continuum_limits():
    # free molecular (h << lambda): q -> rho U^2 cbar / 8 ; continuum with mu = rho cbar lam/2:
    # q -> mu U^2 / (2 h)
    air = standard_air(T0)
    rho = air.density
    cbar = air.mean_molecular_speed
    opts = HeatOptions(model="ju", minimum_spacing=1e-15)
    fm = abs_thermal_load(spacing=np.array([1e-13]), pressure=np.array([P0]), air=air,
                          disk_temperature=T0, disk_velocity=(10.0, 0.0), options=opts)
    assert fm.q_couette[0] == pytest.approx(rho * 100.0 * cbar / 8, rel=1e-5)
    h = 1e-2
    co = abs_thermal_load(spacing=np.array([h]), pressure=np.array([P0]), air=air,
                          disk_temperature=T0, disk_velocity=(10.0, 0.0), options=opts)
    mu_kin = 0.5 * rho * cbar * air.mean_free_path
    assert co.q_couette[0] == pytest.approx(mu_kin * 100.0 / (2 * h), rel=1e-3)


def test_zhou_with_xi_1_at_T0_equals_chen_and_zhang():
    for viscous in ("chen", "zhang"):
        for omega in (0.5, 0.75, 1.0):
            z = load("zhou", zhou_xi=1.0, zhou_omega=omega, zhou_viscous=viscous)
            c = load(viscous)
            for name in ("htc", "surface_source", "q_couette", "q_poiseuille", "mean_free_path"):
                assert np.array_equal(getattr(z, name), getattr(c, name)), name


def test_zhou_vss_hand_value_with_reference_temperature():
    air = custom_air(P0, 63.5e-9, 1.806e-5, 323.15)   # ambient 50 °C
    opts = HeatOptions(model="zhou", zhou_molecule="vss", zhou_reference_temperature=T0,
                       zhou_reference_mean_free_path=63.5e-9)
    ld = abs_thermal_load(spacing=np.full(SHAPE, H), pressure=np.full(SHAPE, P), air=air,
                          disk_temperature=323.15, disk_velocity=(0.0, 0.0),
                          pressure_gradient=(0.0, 0.0), options=opts)
    lam = 0.8244 * (323.15 / 298.15) ** (0.75 + 0.5) * 63.5e-9 * P0 / P
    assert ld.mean_free_path[0, 0] == pytest.approx(lam, rel=1e-12)
    assert ld.htc[0, 0] == pytest.approx(0.0261 / (H + 2 * B09 * lam), rel=1e-12)
    assert np.all(ld.surface_source == 0.0)   # U = 0 and no gradient


def test_zhou_molecules_and_custom_values():
    assert load("zhou", zhou_molecule="vhs").mean_free_path[0, 0] == pytest.approx(0.75 * LAM)
    assert load("zhou", zhou_molecule="hs").mean_free_path[0, 0] == pytest.approx(LAM)
    assert load("zhou", zhou_xi=0.8).mean_free_path[0, 0] == pytest.approx(0.8 * LAM)
    # smaller lambda -> larger film coefficient
    assert load("zhou").htc[0, 0] > load("chen").htc[0, 0]


def test_full_accommodation_gives_larger_coefficient():
    assert np.all(load("chen", thermal_accommodation=1.0).htc >
                  load("chen", thermal_accommodation=0.9).htc)


def test_continuum_limit_is_k_over_h():
    h = 1e-2   # h >> lambda: 2 b lambda / h = 2.6e-5
    for model in HEAT_MODELS.names():
        ld = abs_thermal_load(model, spacing=np.full(SHAPE, h), pressure=np.full(SHAPE, P0),
                              air=AIR, disk_temperature=T0, disk_velocity=(0.0, 0.0),
                              pressure_gradient=(0.0, 0.0))
        assert ld.htc == pytest.approx(np.full(SHAPE, 0.0261 / h), rel=5e-5)
    # slip Couette -> mu U^2 / (2 h), Zhang Poiseuille -> continuum h^3 |grad p|^2 / (24 mu) - ...
    ld = abs_thermal_load("zhang", spacing=np.array([h]), pressure=np.array([P0]), air=AIR,
                          disk_temperature=T0, disk_velocity=(5.0, 0.0), pressure_gradient=(0.0, 0.0))
    assert ld.q_couette[0] == pytest.approx(1.806e-5 * 25.0 / (2 * h), rel=5e-5)


def test_viscous_terms_vanish_without_motion_or_gradient():
    for model in HEAT_MODELS.names():
        ld = abs_thermal_load(model, spacing=np.full(SHAPE, H), pressure=np.full(SHAPE, P), air=AIR,
                              disk_temperature=T0, disk_velocity=(0.0, 0.0),
                              pressure_gradient=(np.zeros(SHAPE), np.zeros(SHAPE)))
        assert np.all(ld.surface_source == 0.0) and np.all(ld.q_viscous == 0.0)


def test_viscous_switches():
    both = load("zhang")
    off = load("zhang", viscous_couette=False, viscous_poiseuille=False)
    only_c = load("zhang", viscous_poiseuille=False)
    assert np.all(off.surface_source == 0.0)
    assert only_c.surface_source == pytest.approx(2 * both.q_couette, rel=1e-12)
    assert np.array_equal(off.htc, both.htc)


def test_couette_slip_as_printed_uses_b():
    ld = load("chen", couette_slip="temperature-jump", viscous_poiseuille=False)
    assert ld.q_couette[0, 0] == pytest.approx(1.806e-5 * 400 * H / (2 * (H + 2 * B09 * LAM) ** 2),
                                               rel=1e-12)


def test_source_factor_and_flux_mapping():
    ld = load("chen", viscous_source_factor=1.0)
    t_s = np.full(SHAPE, T0 + 30.0)
    # with f_v = 1 the Robin data reproduce q_ABS of spec §7.1 exactly
    q_abs = -0.0261 * 30.0 / (H + 2 * B09 * LAM) + ld.q_viscous
    assert ld.flux(t_s) == pytest.approx(q_abs, rel=1e-12)
    assert load("chen").surface_source == pytest.approx(2 * ld.surface_source, rel=1e-12)


def _slip_flow_wall_flux(h, lam, a, b, mu, k, u, g, n=1601):
    """Independent check: finite-difference solution of the slip-flow momentum and energy
    equations across the film (disk z=0 moving at u, slider z=h at rest, walls at the same
    temperature); returns the heat flux into the slider -k dT/dz(h)."""
    z = np.linspace(0.0, h, n)
    dz = z[1] - z[0]

    def solve(rhs, coef):  # y'' = rhs, y(0) - coef y'(0) = c0, y(h) + coef y'(h) = c1
        main = np.full(n, -2.0)
        A = sp.diags([np.ones(n - 1), main, np.ones(n - 1)], [-1, 0, 1], format="lil") / dz**2
        f = rhs * np.ones(n)
        A[0, :] = 0
        A[0, 0:3] = np.array([1.0, 0.0, 0.0]) - coef * np.array([-1.5, 2.0, -0.5]) / dz
        A[n - 1, :] = 0
        A[n - 1, n - 3:] = np.array([0.0, 0.0, 1.0]) + coef * np.array([0.5, -2.0, 1.5]) / dz
        return A.tocsr(), f

    A, f = solve(g / mu, a * lam)
    f[0], f[-1] = u, 0.0
    vel = spla.spsolve(A, f)
    du = np.gradient(vel, dz, edge_order=2)
    A, f = solve(0.0, b * lam)
    f = -mu * du**2 / k
    f[0], f[-1] = 0.0, 0.0
    temp = spla.spsolve(A, f)
    dT = (0.5 * temp[-3] - 2.0 * temp[-2] + 1.5 * temp[-1]) / dz
    return -k * dT


@pytest.mark.parametrize("gx", [0.0, -3e11, 2e11])
def test_zhang_terms_match_slip_flow_solution(gx):
    # Zhang's viscous terms (with the Couette slip coefficient a) equal the wall heat flux of the
    # Navier-Stokes slip-flow solution with temperature jump (docs/heat.md, spec Appendix A.6(b))
    a = 1.3
    opts = HeatOptions(model="zhang", momentum_accommodation=2 / (1 + a))
    ld = abs_thermal_load(spacing=np.array([H]), pressure=np.array([P]), air=AIR,
                          disk_temperature=T0, disk_velocity=(UX, 0.0),
                          pressure_gradient=(np.array([gx]), np.array([0.0])), options=opts)
    ref = _slip_flow_wall_flux(H, LAM, a, B09, 1.806e-5, 0.0261, UX, gx)
    assert ld.q_viscous[0] == pytest.approx(ref, rel=2e-4)


def test_vectorized_over_fields_matches_pointwise():
    rng = np.random.default_rng(1)
    h = rng.uniform(2e-9, 200e-9, SHAPE)
    p = rng.uniform(0.5 * P0, 8 * P0, SHAPE)
    ux, uy = rng.uniform(5, 25, SHAPE), rng.uniform(-5, 5, SHAPE)
    gx, gy = rng.normal(0, 1e11, SHAPE), rng.normal(0, 1e11, SHAPE)
    td = rng.uniform(290, 310, SHAPE)
    for model in HEAT_MODELS.names():
        field = abs_thermal_load(model, spacing=h, pressure=p, air=AIR, disk_temperature=td,
                                 disk_velocity=(ux, uy), pressure_gradient=(gx, gy))
        for i, j in [(0, 0), (2, 3), (1, 2)]:
            pt = abs_thermal_load(model, spacing=np.array([h[i, j]]), pressure=np.array([p[i, j]]),
                                  air=AIR, disk_temperature=td[i, j],
                                  disk_velocity=(ux[i, j], uy[i, j]),
                                  pressure_gradient=(gx[i, j], gy[i, j]))
            assert field.htc[i, j] == pytest.approx(pt.htc[0], rel=1e-13)
            assert field.surface_source[i, j] == pytest.approx(pt.surface_source[0], rel=1e-12)
            assert field.sink_temperature[i, j] == td[i, j]


def test_gradient_from_grid():
    grid = ABSGrid.uniform(1e-3, 0.7e-3, 11, 9)
    x, y = grid.mesh()
    p = P0 + 1e8 * x + 3e7 * y
    ld = abs_thermal_load("zhang", spacing=np.full(grid.shape, 50e-9), pressure=p, air=AIR,
                          disk_temperature=T0, disk_velocity=(0.0, 0.0), grid=grid)
    lam = 63.5e-9 * P0 / p
    h = 50e-9
    q_p = h**3 * (1e16 + 9e14) / (24 * 1.806e-5)
    assert ld.q_poiseuille == pytest.approx(np.full(grid.shape, q_p), rel=1e-9)
    assert ld.htc == pytest.approx(0.0261 / (h + 2 * B09 * lam), rel=1e-12)
    s = ld.summary()
    assert s["conductance_W_K"] == pytest.approx(grid.integrate(ld.htc), rel=1e-12)
    assert s["surface_source_power_mW"] == pytest.approx(grid.integrate(ld.surface_source) * 1e3)


def test_poiseuille_needs_gradient_or_grid():
    with pytest.raises(ValueError, match="pressure_gradient or grid"):
        abs_thermal_load("chen", spacing=np.full(SHAPE, H), pressure=np.full(SHAPE, P), air=AIR,
                         disk_temperature=T0, disk_velocity=(20.0, 0.0))


def test_viscous_heating_needs_velocity():
    with pytest.raises(ValueError, match="disk_velocity"):
        abs_thermal_load("ju", spacing=np.full(SHAPE, H), pressure=np.full(SHAPE, P), air=AIR,
                         disk_temperature=T0)
    off = HeatOptions(model="chen", viscous_couette=False, viscous_poiseuille=False)
    ld = abs_thermal_load(spacing=np.full(SHAPE, H), pressure=np.full(SHAPE, P), air=AIR,
                          disk_temperature=T0, options=off)
    assert np.all(ld.surface_source == 0.0)


def test_boundary_scattering_law():
    ld = load("chen", mean_free_path_law="boundary-scattering")
    lam_m = LAM * 0.0 + (0.75 * H - 0.5 * H * math.log(H / LAM))   # h < lambda branch
    assert ld.mean_free_path[0, 0] == pytest.approx(lam_m, rel=1e-12)
    assert ld.htc[0, 0] > load("chen").htc[0, 0]


def test_small_and_negative_spacing_never_nan():
    h = np.array([[-2e-9, 0.0, 1e-12, 5e-9]])
    for law in ("constant", "boundary-scattering"):
        ld = abs_thermal_load("chen", spacing=h, pressure=np.full(h.shape, P), air=AIR,
                              disk_temperature=T0, disk_velocity=(20.0, 0.0),
                              pressure_gradient=(np.full(h.shape, GX), 0.0),
                              options=HeatOptions(mean_free_path_law=law))
        assert np.all(np.isfinite(ld.htc)) and np.all(np.isfinite(ld.surface_source))
        assert ld.clipped_nodes == 3
        assert ld.htc[0, 0] == ld.htc[0, 1] == ld.htc[0, 2]


def test_conduction_flux_and_summary_units():
    ld = abs_thermal_load("chen", spacing=np.full(SHAPE, H), pressure=np.full(SHAPE, P), air=AIR,
                          disk_temperature=T0, slider_temperature=T0 + 10.0,
                          disk_velocity=(UX, UY),
                          pressure_gradient=(np.full(SHAPE, GX), np.full(SHAPE, GY)))
    assert ld.conduction_flux == pytest.approx(-ld.htc * 10.0, rel=1e-12)
    s = ld.summary()
    assert s["model"] == "chen" and s["thermal_accommodation"] == 0.9
    assert s["htc_max_W_m2K"] == pytest.approx(ld.htc.max())
    assert s["sink_temperature_min_C"] == pytest.approx(25.0)


# ---- options ---------------------------------------------------------------------------------
def test_from_dict_display_units_and_defaults():
    o = HeatOptions.from_dict({"model": "zhou", "zhou_molecule": "hs",
                               "zhou_reference_temperature_C": 25.0,
                               "zhou_reference_mean_free_path_nm": 63.5, "viscous_heating": False})
    assert o.zhou_reference_temperature == pytest.approx(298.15)
    assert o.zhou_reference_mean_free_path == pytest.approx(63.5e-9)
    assert not o.viscous_couette and not o.viscous_poiseuille
    assert o.law == "zhou" and o.xi_omega == (1.0, 0.5)
    o = HeatOptions.from_dict({"viscous_heating": False, "viscous_couette": True})
    assert o.viscous_couette and not o.viscous_poiseuille
    o = HeatOptions.from_dict({"model": "ju", "viscous_heating": True})
    assert o.viscous_couette and not o.viscous_poiseuille and o.sigma_t == 1.0
    o = HeatOptions.from_dict(None)
    assert o.model == "chen" and o.sigma_t == 0.9 and o.law == "constant"
    assert set(o.resolved()) <= set(HEAT_KEYS) | {"zhou_xi", "zhou_omega"}


def test_from_dict_reports_every_problem_with_suggestions():
    with pytest.raises(ConfigError) as e:
        HeatOptions.from_dict({"model": "chen", "thermal_acommodation": 0.9,
                               "momentum_accommodation": 1.5, "mean_free_path_law": "zhuo",
                               "viscous_heating": "yes", "couette_slip": "momentm"})
    msg = str(e.value)
    assert "did you mean 'thermal_accommodation'" in msg
    assert "did you mean 'zhou'" in msg and "did you mean 'momentum'" in msg
    assert set(e.value.paths()) == {"heat.thermal_acommodation", "heat.momentum_accommodation",
                                    "heat.mean_free_path_law", "heat.viscous_heating",
                                    "heat.couette_slip"}


@pytest.mark.parametrize("d, path", [
    ({"model": "chn"}, "heat.model"),
    ({"thermal_accommodation": 0.0}, "heat.thermal_accommodation"),
    ({"thermal_accommodation": 1.2}, "heat.thermal_accommodation"),
    ({"thermal_accommodation": True}, "heat.thermal_accommodation"),
    ({"model": "ju", "viscous_poiseuille": True}, "heat.viscous_poiseuille"),
    ({"model": "zhou", "zhou_molecule": "vsss"}, "heat.zhou_molecule"),
    ({"model": "zhou", "mean_free_path_law": "constant"}, "heat.mean_free_path_law"),
    ({"model": "zhou", "zhou_xi": -1.0}, "heat.zhou_xi"),
    ({"model": "zhou", "zhou_reference_temperature_C": -300.0}, "heat.zhou_reference_temperature_C"),
    ({"minimum_spacing_nm": 0.0}, "heat.minimum_spacing_nm"),
    ({"viscous_source_factor": -1.0}, "heat.viscous_source_factor"),
    ({"zhou_viscous": "ju"}, "heat.zhou_viscous"),
])
def test_option_errors(d, path):
    with pytest.raises(ConfigError) as e:
        HeatOptions.from_dict(d)
    assert path in e.value.paths()


def test_zhou_keys_for_other_models_warn(caplog):
    with caplog.at_level(logging.WARNING, logger="tfc.heat.options"):
        o = HeatOptions.from_dict({"model": "chen", "zhou_xi": 0.8})
    assert o.model == "chen" and "zhou_xi" in caplog.text


def test_constructor_validates():
    with pytest.raises(ConfigError):
        HeatOptions(model="zhang", momentum_accommodation=0.0)
    with pytest.raises(ConfigError, match="did you mean 'zhang'"):
        HeatOptions(model="zang")


# ---- properties over the whole input range -----------------------------------------------------
from hypothesis import given, settings, strategies as st  # noqa: E402


@settings(max_examples=60, deadline=None)
@given(h=st.floats(2e-10, 1e-5), p=st.floats(1e4, 1e7), sigma=st.floats(0.05, 1.0),
       alpha=st.floats(0.05, 1.0), u=st.floats(0.0, 50.0), g=st.floats(-1e12, 1e12),
       model=st.sampled_from(["zhang", "chen", "ju", "zhou"]),
       law=st.sampled_from([None, "boundary-scattering"]))
def test_fluxes_finite_and_bounded(h, p, sigma, alpha, u, g, model, law):
    if model == "zhou":
        law = None
    opts = HeatOptions(model=model, thermal_accommodation=sigma, momentum_accommodation=alpha,
                       mean_free_path_law=law)
    hs = np.array([h, 1.5 * h])
    ld = abs_thermal_load(spacing=hs, pressure=np.full(2, p), air=AIR, disk_temperature=T0,
                          disk_velocity=(u, 0.0), pressure_gradient=(g, 0.0), options=opts)
    assert np.all(np.isfinite(ld.htc)) and np.all(np.isfinite(ld.surface_source))
    assert np.all(ld.htc > 0) and np.all(ld.htc < 0.0261 / hs)   # rarefaction lowers conduction
    assert ld.htc[1] < ld.htc[0]                                 # decreasing with spacing
    assert np.all(ld.q_couette >= 0)


def test_continuum_conduction_has_no_temperature_jump():
    jump = load("zhang")
    cont = load("zhang", conduction="continuum")
    np.testing.assert_allclose(cont.htc, AIR.conductivity / H, rtol=1e-14)
    assert np.all(cont.htc > jump.htc)
    np.testing.assert_array_equal(cont.surface_source, jump.surface_source)   # viscous terms unchanged
    assert HeatOptions.from_dict({"model": "zhang", "conduction": "continuum"}).resolved()["conduction"] == "continuum"
    with pytest.raises(ConfigError, match="heat.conduction"):
        HeatOptions.from_dict({"conduction": "continum"})
