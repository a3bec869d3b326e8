"""Asperity contact models GW / CEB / KE (spec §3): quadrature, tables, per-cell API."""
import math
import time

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import erfc

from tfc.contact.asperity import (CEB, CONTACT_MODELS, GW, KE, asperity_contact, asperity_pressure,
                                  asperity_pressure_derivative, build_table, make_model,
                                  segment_integral)
from tfc.contact.roughness import ContactMaterial, equivalent_surface_from_materials, moments_from_summary
from tfc.errors import ConfigError, CrashError

Q = lambda x: 0.5 * erfc(x / math.sqrt(2))
phi = lambda x: np.exp(-0.5 * x * x) / math.sqrt(2 * math.pi)


def surface(disk=(1.486e-9, 3.765e-6, 7.071e12), H=2.5e9):
    return equivalent_surface_from_materials([moments_from_summary(0.643e-9, 7.147e-6, 8.849e12),
                                              moments_from_summary(*disk)],
                                             ContactMaterial(450e9, 0.21), ContactMaterial(100e9, 0.20, H))


def test_registry_names():
    assert set(CONTACT_MODELS.names()) == {"none", "gw", "ceb", "ke"}
    with pytest.raises(ConfigError) as e:
        make_model("kee")
    assert "did you mean 'ke'" in str(e.value)


def test_closed_forms_integer_exponents():
    """Φ_0 = Q(l) − Q(u), Φ_1 = φ(l) − φ(u) − d[Q(l) − Q(u)] (spec §3.4), and ∂Φ_1/∂d = −Φ_0."""
    d = np.linspace(-3, 6, 91)
    U = 6.0
    v1, g1 = segment_integral(d, 1.0, 0.0, math.inf, U)
    ex1 = phi(d) - phi(U) - d * (Q(d) - Q(U))
    ok = ex1 > 1e-8
    assert np.max(np.abs(v1 - ex1)[ok] / ex1[ok]) < 1e-12
    assert np.allclose(g1, -(Q(d) - Q(U)), rtol=1e-12, atol=1e-300)
    # Φ_0 on an interior band [d+a, d+b]
    a, b = 0.3, 1.7
    v0, _ = segment_integral(d, 0.0, a, b, U)
    hi = np.minimum(d + b, U)
    ex0 = np.where(d + a < U, Q(d + a) - Q(hi), 0.0)
    assert np.allclose(v0, ex0, rtol=1e-12, atol=1e-16)


def test_fractional_exponent_against_adaptive_quadrature():
    for alpha in (1.5, 1.425, 1.263):
        for d in (-2.0, 0.0, 1.3, 4.0):
            ref = quad(lambda t: t ** alpha * phi(d + t), 0, 6 - d, epsabs=0, epsrel=1e-13, limit=200)[0]
            v, g = segment_integral(np.array([d]), alpha, 0.0, math.inf, 6.0)
            assert v[0] == pytest.approx(ref, rel=1e-12)
            gref = quad(lambda t: -t ** alpha * (d + t) * phi(d + t), 0, 6 - d, epsabs=0, epsrel=1e-13,
                        limit=200)[0] - (6 - d) ** alpha * phi(6.0)
            assert g[0] == pytest.approx(gref, rel=1e-10)


def test_gw_equals_classical_form():
    """GW pressure = (4/3) E R^½ σ_s^{3/2} η F_{3/2}(d*), area = π R σ_s η F_1(d*) (spec §3.3)."""
    s = surface()
    d = np.array([0.2, 1.0, 2.5, 4.0]) * s.sigma_s
    p, a = asperity_pressure("gw", s, d, reference="asperity")
    for di, pi, ai in zip(d, p, a):
        ds = di / s.sigma_s
        F15 = quad(lambda t: t ** 1.5 * phi(ds + t), 0, 6 - ds, epsrel=1e-13, epsabs=0)[0]
        F1 = quad(lambda t: t * phi(ds + t), 0, 6 - ds, epsrel=1e-13, epsabs=0)[0]
        assert pi == pytest.approx(4 / 3 * s.E * math.sqrt(s.R) * s.sigma_s ** 1.5 * s.eta * F15, rel=1e-9)
        assert ai == pytest.approx(math.pi * s.R * s.sigma_s * s.eta * F1, rel=1e-9)


@pytest.mark.parametrize("name", ["gw", "ceb", "ke"])
def test_table_interpolation_accuracy_and_derivative(name):
    s = surface()
    m = make_model(name)
    lt, at = m.terms(s.psi, s.K)
    from tfc.contact.asperity import terms_integral
    rng = np.random.default_rng(1)
    dstar = rng.uniform(-2.9, 5.0, 400)
    L, A, dL, dA = m.table(s).evaluate(dstar)
    Lx, dLx = terms_integral(dstar, lt, s.psi, 6.0)
    Ax, dAx = terms_integral(dstar, at, s.psi, 6.0)
    assert np.max(np.abs(L / Lx - 1)) < 1e-7
    assert np.max(np.abs(A / Ax - 1)) < 1e-7
    # derivative of the interpolant: kinks of the truncation (d* = u_max − nβ) cost accuracy locally
    assert np.allclose(dL, dLx, rtol=1e-3, atol=1e-7 * np.abs(dLx).max())
    assert np.allclose(dA, dAx, rtol=1e-3, atol=1e-7 * np.abs(dAx).max())
    # physical derivative vs central differences of the interpolant
    fh = np.linspace(s.y_s + 0.3e-9, s.y_s + 6e-9, 50)
    r = asperity_contact(name, s, fh)
    e = 1e-13
    pp, _ = asperity_pressure(name, s, fh + e)
    pm, _ = asperity_pressure(name, s, fh - e)
    assert np.allclose(r.dpressure, (pp - pm) / (2 * e), rtol=1e-4, atol=1e-3 * np.abs(r.dpressure).max())
    assert np.all(r.dpressure <= 0)


def test_table_convergence_with_grid():
    """Hermite tables with exact derivatives: interpolation error falls like h⁴."""
    s = surface()
    lt, at = KE().terms(s.psi, s.K)
    from tfc.contact.asperity import terms_integral
    x = np.linspace(0.01, 4.5, 301)
    ex, _ = terms_integral(x, lt, s.psi, 6.0)
    errs = []
    ns = (51, 101, 201)
    for n in ns:
        L, *_ = build_table(lt, at, s.psi, n=n).evaluate(x)
        errs.append(np.max(np.abs(L - ex) / ex))
    order = np.polyfit(np.log([1.0 / (n - 1) for n in ns]), np.log(errs), 1)[0]
    assert order > 3.0


@pytest.mark.parametrize("psi_disk", [(1.486e-9, 3.765e-6, 7.071e12), (1.066e-9, 8.431e-6, 5.683e12),
                                      (0.123e-9, 14.204e-6, 18.163e12)])
@pytest.mark.parametrize("name", ["gw", "ceb", "ke"])
def test_monotone_in_separation(name, psi_disk):
    """Despite the KE fits' jumps at ω/ω_c = 1, 6, 110, load and area decrease monotonically."""
    for H in (2.5e9, 0.3e9, 0.05e9):  # ψ from ~0.4 to ~40 (deep into the KE plastic ranges)
        s = surface(psi_disk, H)
        d = np.linspace(-3 * s.sigma_s, 7 * s.sigma_s, 20001)
        p, a = asperity_pressure(name, s, d, reference="asperity")
        assert np.all(np.diff(p) <= 0) and np.all(np.diff(a) <= 0)
        assert np.all(np.isfinite(p)) and np.all(p >= 0) and np.all(a >= 0)
        assert p[-1] == 0 and a[-1] == 0


def test_ke_fit_jumps_exist():
    """The per-asperity KE fits are discontinuous by a few per cent (load up at 1, 6, 110; area down at 1)."""
    K = 0.536
    assert 1.03 * 1 ** 1.425 / 1.0 - 1 == pytest.approx(0.03)
    assert 1.4 * 6 ** 1.263 / (1.03 * 6 ** 1.425) - 1 == pytest.approx(0.017, abs=0.003)
    assert (3 / K * 110) / (1.4 * 110 ** 1.263) > 1
    assert 0.93 < 1 and 0.94 * 6 ** 1.146 > 0.93 * 6 ** 1.136


def test_models_coincide_for_small_psi():
    """ψ small: ω_c = σ_s/ψ² beyond the truncation, every asperity elastic: GW = CEB = KE (spec §2.6, §3.3)."""
    s = surface((0.123e-9, 14.204e-6, 18.163e12), H=25e9)  # ψ ≈ 0.04
    assert s.psi ** -2 > 6
    d = np.linspace(0.0, 6.0, 200) * s.sigma_s
    pg, ag = asperity_pressure("gw", s, d, reference="asperity")
    for name in ("ceb", "ke"):
        p, a = asperity_pressure(name, s, d, reference="asperity")
        assert np.allclose(p, pg, rtol=1e-9, atol=1e-12 * pg.max())
        assert np.allclose(a, ag, rtol=1e-9, atol=1e-12 * ag.max())
    # moderate psi: CEB >= GW-elastic? CEB plastic load per asperity < Hertz for large ω; KE between
    s2 = surface(H=0.3e9)
    pk, _ = asperity_pressure("ke", s2, d, reference="asperity")
    pg2, _ = asperity_pressure("gw", s2, d, reference="asperity")
    assert np.all(pk[:150] < pg2[:150])


def test_ceb_area_upper_switch():
    s = surface(H=0.3e9)
    d = np.linspace(0, 5, 50) * s.sigma_s
    _, a_inf = CEB().evaluate(s, d).pressure, CEB().evaluate(s, d).area_fraction
    a6 = CEB(area_upper="6wc").evaluate(s, d).area_fraction
    assert np.all(a6 <= a_inf + 1e-300) and np.any(a6 < a_inf)
    with pytest.raises(ConfigError):
        CEB(area_upper="7")


def test_per_cell_api_shapes_and_policies():
    s = surface()
    fh = np.full((4, 3), 3e-9)
    fh[0, 0] = 0.5e-9  # d < 0
    p, a = asperity_pressure("ke", s, fh)
    assert p.shape == (4, 3) and a.shape == (4, 3) and np.all(np.isfinite(p))
    dp, da = asperity_pressure_derivative("ke", s, fh)
    assert dp.shape == (4, 3) and np.all(dp <= 0)
    r = asperity_contact("ke", s, fh)
    assert r.outside_validity == 1 and "max_pressure_MPa" in r.summary()
    with pytest.raises(CrashError):
        KE(below_zero="error").evaluate(s, s.separation(fh))
    rc = KE(below_zero="clamp").evaluate(s, s.separation(fh))
    assert rc.dpressure[0, 0] == 0.0
    z = asperity_contact("none", s, fh)
    assert np.all(z.pressure == 0) and np.all(z.dpressure == 0)
    # far outside the table: linear continuation, finite and monotone
    pfar, _ = asperity_pressure("gw", s, np.array([-50e-9, -40e-9]), reference="asperity")
    assert np.all(np.isfinite(pfar)) and pfar[0] > pfar[1]


def test_throughput():
    """Spec §3.5 look-up speed (benchmark asserts ≥ 1e7/s on an idle core; here a loose floor)."""
    s = surface()
    m = make_model("ke")
    fh = np.random.default_rng(0).uniform(0, 8e-9, 1_000_000)
    m.evaluate(s, fh[:10])
    best = 0.0
    for _ in range(3):
        t = time.perf_counter()
        m.evaluate(s, fh, derivative=False)
        best = max(best, fh.size / (time.perf_counter() - t))
    assert best > 2e6


def test_pad_on_abs_grid_with_pitch():
    """Spec §3.6 scenario: 30 µm × 30 µm pad, min separation 2 nm, pitch in the field (GW and KE)."""
    from tfc.geometry.grid import ABSGrid
    s = surface()
    g = ABSGrid.uniform(30e-6, 30e-6, 61, 61)
    X = g.x[:, None] * np.ones((1, g.ny))
    totals = {}
    for name in ("gw", "ke"):
        forces = []
        for pitch in (0.0, 50e-6, 200e-6):
            d = 2e-9 + pitch * (g.x[-1] - X)         # trailing edge (x = L) lowest
            p, _ = asperity_pressure(name, s, d, reference="asperity")
            forces.append(float(g.integrate(p)))
        totals[name] = forces
        # uniform separation: total = p(d) × pad area exactly
        p0, _ = asperity_pressure(name, s, np.array([2e-9]), reference="asperity")
        assert forces[0] == pytest.approx(p0[0] * 30e-6 * 30e-6, rel=1e-12)
        assert forces[0] > forces[1] > forces[2] > 0   # pitch lifts most of the pad
    # ψ ≈ 0.84: few asperities beyond ω_c at d = 2 nm, KE (1.03 (ω/ω_c)^1.425 just above ω_c) ≈ GW
    assert totals["ke"][0] == pytest.approx(totals["gw"][0], rel=0.05)
