"""Adhesion (spec §5): intermolecular law, ε, work of adhesion, IDMT family, Tabor, net, friction."""
import dataclasses
import logging
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq
from scipy.special import erfc

from tfc.adhesion import (ADHESION_MODELS, CEBIDMT, IDMT, KEIDMT, IntermolecularAdhesion, NoAdhesion,
                          adhesion_stress, contact_distance, coulomb_friction, hertz_adhesion_factor,
                          make_adhesion_model, net_adhesion_stress, sliding_direction, tabor_parameter)
from tfc.adhesion.asperity_adhesion import _fh_values, _pi_law, hertz_exterior_gap, interaction_range, \
    noncontact_factor
from tfc.contact.roughness import ContactMaterial, equivalent_surface_from_materials, moments_from_summary
from tfc.errors import ConfigError

A_DLC = 1.80e-19        # spec §5.2 (DLC)
DG = 0.08               # Δγ ≈ 2γ, γ ≈ 0.04 J/m²


def surface(disk=(1.066e-9, 8.431e-6, 5.683e12)):
    return equivalent_surface_from_materials([moments_from_summary(0.643e-9, 7.147e-6, 8.849e12),
                                              moments_from_summary(*disk)],
                                             ContactMaterial(450e9, 0.21), ContactMaterial(100e9, 0.20, 2.5e9))


def test_contact_distance_from_A_and_dgamma():
    eps = contact_distance(A_DLC, DG)
    assert eps == pytest.approx(math.sqrt(A_DLC / (16 * math.pi * DG)))
    m = IntermolecularAdhesion(hamaker=A_DLC, dgamma=DG)
    assert m.eps == pytest.approx(eps)
    # ε = (2B/15A)^{1/6} with the derived B
    assert (2 * m.B / (15 * m.A)) ** (1 / 6) == pytest.approx(eps, rel=1e-14)
    m2 = IntermolecularAdhesion(dgamma=DG, eps=0.3e-9)
    assert m2.A == pytest.approx(16 * math.pi * 0.09e-18 * DG)
    with pytest.raises(ConfigError):
        IntermolecularAdhesion(hamaker=A_DLC, dgamma=DG, eps=0.3e-9)   # inconsistent triple
    with pytest.raises(ConfigError):
        IntermolecularAdhesion(hamaker=A_DLC)


def test_zero_at_contact_work_of_adhesion_and_maximum():
    m = IntermolecularAdhesion(hamaker=A_DLC, eps=0.3e-9)
    assert m.stress(np.array([0.0]))[0] == 0.0                         # h = ε
    assert m.pressure_h(m.eps) == pytest.approx(0.0, abs=1e-6)
    W = m.eps * quad(lambda x: float(m.stress(np.array([x * m.eps]))[0]), 0, np.inf, epsabs=0, epsrel=1e-12,
                     limit=200)[0]
    assert W == pytest.approx(m.A / (16 * math.pi * m.eps ** 2), rel=1e-9)   # Appendix A.22
    assert W == pytest.approx(m.dgamma, rel=1e-9)
    fh_max = (3 ** (1 / 6) - 1) * m.eps
    assert m.stress(np.array([fh_max]))[0] == pytest.approx(m.max_stress, rel=1e-12)
    fh = np.linspace(0, 5e-9, 2001)
    assert m.stress(fh).max() <= m.max_stress * (1 + 1e-12)
    # modified form = 8Δγ/(3ε)[...]
    x = m.eps / (fh + m.eps)
    assert np.allclose(m.stress(fh), 8 * m.dgamma / (3 * m.eps) * (x ** 3 - x ** 9), rtol=1e-12, atol=0)
    # derivative
    r = m.evaluate(fh[1:-1])
    fd = (m.stress(fh[1:-1] + 1e-15) - m.stress(fh[1:-1] - 1e-15)) / 2e-15
    assert np.allclose(r.dstress, fd, rtol=1e-5, atol=1e-6 * abs(fd).max())


def test_negative_spacing_policies_and_original_form():
    z = IntermolecularAdhesion(hamaker=A_DLC, eps=0.3e-9)
    f = IntermolecularAdhesion(hamaker=A_DLC, eps=0.3e-9, negative="formula")
    fh = np.array([-1e-9, -0.2e-9, -0.1e-9, 0.0])
    assert np.all(z.stress(fh) == 0)
    pf = f.stress(fh)
    assert np.all(np.isfinite(pf)) and pf[2] < 0 and pf[0] == pf[1]    # repulsion, floored at ε/2
    o = IntermolecularAdhesion(hamaker=A_DLC, eps=0.3e-9, form="original")
    assert o.stress(np.array([0.3e-9]))[0] == pytest.approx(0.0, abs=1e-3)
    assert o.stress(np.array([1e-9]))[0] == pytest.approx(float(o.pressure_h(1e-9)))
    assert np.all(np.isfinite(o.stress(np.array([0.0, -1e-9]))))
    assert o.stress(np.array([0.2e-9]))[0] < 0          # Wu–Bogy repulsion inside the contact distance
    assert o.stress(np.array([-1e-9]))[0] == 0.0        # negative spacing: zero (default policy)


def test_hertz_adhesion_factor():
    """f_H → 1 (DMT, 2πRΔγ) as the interference vanishes; agrees with adaptive quadrature."""
    assert hertz_adhesion_factor(1e-8) == pytest.approx(1.0, abs=1e-6)
    assert noncontact_factor(0.0, 0.3e-9) == pytest.approx(1.0)
    for w in (1e-3, 0.5, 20.0, 800.0):
        ref = 8 / 3 * w * quad(lambda s: _pi_law(w * float(hertz_exterior_gap(1 + s))) * (1 + s), 0, np.inf,
                               epsabs=0, epsrel=1e-12, limit=500)[0]
        assert float(hertz_adhesion_factor(w)) == pytest.approx(ref, rel=1e-8)
    assert hertz_exterior_gap(1.0) == pytest.approx(0.0, abs=1e-15)
    rho = np.array([50.0, 200.0])
    assert np.allclose(hertz_exterior_gap(rho), rho ** 2 / 2 - 1 + 4 / (3 * math.pi * rho), rtol=1e-6)


def test_interaction_range_and_cut_factors():
    """δ_r: the gap where the stress is 1 % of its peak; the range-limited factors agree with quadrature."""
    eps = 0.3e-9
    dr = interaction_range(eps)
    x0 = 3 ** (1 / 6) - 1
    assert float(_pi_law(dr / eps)) == pytest.approx(0.01 * float(_pi_law(x0)), rel=1e-10)
    assert dr / eps == pytest.approx(5.38, abs=0.01)
    c = dr / eps
    n_c = 4 / 3 / (1 + c) ** 2 - 1 / 3 / (1 + c) ** 8
    # non-contacting: W(δ) − W(δ_r), continuous (zero) at δ_r, zero beyond
    assert noncontact_factor(0.0, eps, dr) == pytest.approx(1 - n_c)
    assert noncontact_factor(dr * (1 - 1e-12), eps, dr) == pytest.approx(0.0, abs=1e-10)
    assert noncontact_factor(2 * dr, eps, dr) == 0.0
    # contacting (Hertz exterior, gaps < δ_r only) vs adaptive quadrature, and f_H(0+) = 1 − n(c)
    assert float(hertz_adhesion_factor(1e-8, c)) == pytest.approx(1 - n_c, rel=1e-6)
    for w in (1e-3, 0.5, 20.0, 800.0):
        rho_c = brentq(lambda r: w * float(hertz_exterior_gap(r)) - c, 1.0, 1e6, xtol=1e-14)
        ref = 8 / 3 * w * quad(lambda r: _pi_law(w * float(hertz_exterior_gap(r))) * r, 1.0, rho_c,
                               epsabs=0, epsrel=1e-12, limit=500)[0]
        assert float(hertz_adhesion_factor(w, c)) == pytest.approx(ref, rel=1e-8)
        assert float(hertz_adhesion_factor(w, c)) < float(hertz_adhesion_factor(w))
    # CEB plastic (flattened sphere): 2πR ∫_0^{δ_r} P = 2πR(Δγ − W(δ_r)), exact
    assert CEBIDMT(hamaker=A_DLC, eps=eps).plastic_factor() == pytest.approx(1 - n_c, rel=1e-14)


def test_asperity_adhesion_population():
    s = surface()
    eps = contact_distance(A_DLC, DG)
    idmt, ceb, ke = (c(hamaker=A_DLC, dgamma=DG) for c in (IDMT, CEBIDMT, KEIDMT))
    dr = idmt.range
    d = np.linspace(0.5, 7.5, 60) * s.sigma_s
    for m in (idmt, ceb, ke):
        r = m.asperity_part(s, d)
        assert np.all(np.isfinite(r.stress)) and np.all(r.stress >= 0)
        assert np.all(np.diff(r.stress) <= 0)                          # attraction falls with separation
        # derivative vs central differences, total = summit part + flat law at d + y_s
        e = 1e-14
        t = m.evaluate(s, d)
        fd = (m.evaluate(s, d + e).stress - m.evaluate(s, d - e).stress) / (2 * e)
        assert np.allclose(t.dstress, fd, rtol=1e-4, atol=1e-6 * abs(fd).max())
        assert np.allclose(t.stress, r.stress + m.long_range_part(d + s.y_s).stress, rtol=1e-13, atol=0)
    # p = 2πRΔγη ∫ f φ over the summits within δ_r (contacting ones above d*), direct quadrature
    for dd in (1.0 * s.sigma_s, 3.0 * s.sigma_s):
        for m in (idmt, ke):
            direct = m.scale(s) * quad(
                lambda u: float(m.asperity_factor((u - dd / s.sigma_s) * s.sigma_s, s)) * math.exp(-u * u / 2)
                / math.sqrt(2 * math.pi), (dd - dr) / s.sigma_s, 6, epsabs=0, epsrel=1e-11, limit=200,
                points=[dd / s.sigma_s + b for b in [0.0] + m.breakpoints(s) if dd / s.sigma_s + b < 6])[0]
            assert m.asperity_part(s, np.array([dd])).stress[0] == pytest.approx(direct, rel=1e-6)
    # CEB-IDMT caps plastic asperities at the flattened-sphere value -> at most IDMT; equal out of contact
    pi, pc = idmt.asperity_part(s, d).stress, ceb.asperity_part(s, d).stress
    assert np.all(pc <= pi * (1 + 1e-9))
    assert pc[-10] == pytest.approx(pi[-10], rel=1e-6)
    # compact support: no summit (u* <= u_max) reaches within δ_r -> exactly zero, continuously
    top = 6.0 * s.sigma_s + dr
    p = idmt.asperity_part(s, np.array([top * (1 - 1e-6), top, 2 * top])).stress
    assert p[1] == 0.0 and p[2] == 0.0 and abs(p[0]) < 1e-12 * idmt.scale(s)
    # the summit-height tail: p ≤ 2πRΔγη (1 − n(δ_r)) Q((d − δ_r)/σ_s)
    dt = np.linspace(dr + s.sigma_s, top, 40)
    bound = idmt.scale(s) * float(noncontact_factor(0.0, eps, dr)) * 0.5 * erfc((dt - dr) / s.sigma_s / math.sqrt(2))
    assert np.all(idmt.asperity_part(s, dt).stress <= bound * (1 + 1e-6) + 1e-300)


def test_rough_adhesion_flat_limit():
    """σ → 0 (summits at one height) gives the flat model wherever the summits are beyond δ_r."""
    s = surface()
    m = KEIDMT(hamaker=A_DLC, dgamma=DG)
    fh = np.geomspace(s.y_s + m.range + 0.05e-9, 100e-9, 50)
    flat = m.flat.stress(fh)
    errs = []
    for k in (0.3, 0.1, 1e-3, 1e-6):
        sk = dataclasses.replace(s, sigma=k * s.sigma, sigma_s=k * s.sigma_s)
        errs.append(np.max(np.abs(adhesion_stress(m, sk, fh).stress / flat - 1.0)))
    assert errs[-1] < 1e-6 and errs[-2] < 1e-6
    assert errs[0] > 1e-3 and errs[1] < errs[0]            # rough differs while σ is finite


@pytest.mark.parametrize("case", [1, 2, 3])
def test_rough_adhesion_summit_part_vanishes_beyond_glide(case):
    """At FH ≥ glide height + 3σ the summit part is < 1 % of the flat stress (dissertation interfaces)."""
    from tfc.contact.interface_parameters import InterfaceParameters
    ip = InterfaceParameters.from_dict({"preset": f"dissertation-case-{case}", "contact_model": "ke",
                                        "adhesion_model": "ke-idmt"})
    s = ip.surface
    fh = np.geomspace(s.glide_height + 3 * s.sigma, 100e-9, 80)
    flat = ip.make_adhesion("intermolecular").stress(fh)
    for name in ("idmt", "ceb-idmt", "ke-idmt"):
        m = ip.make_adhesion(name)
        part = m.asperity_part(s, s.separation(fh)).stress
        assert np.max(part / flat) < 0.01
        assert np.allclose(adhesion_stress(m, s, fh).stress, flat + part, rtol=1e-13, atol=0)
    # closer in, the summits dominate (the rough interface is stickier near contact)
    near = np.array([s.glide_height])
    assert ip.make_adhesion("ke-idmt").asperity_part(s, s.separation(near)).stress[0] > 0.1 * \
        ip.make_adhesion("intermolecular").stress(near)[0]


def test_tabor_parameter(caplog):
    s = surface()
    eps = contact_distance(A_DLC, DG)
    r = tabor_parameter(s.R, DG, s.E, eps)
    assert r.mu_T == pytest.approx((s.R * DG ** 2 / (s.E ** 2 * eps ** 3)) ** (1 / 3))
    with caplog.at_level(logging.WARNING, logger="tfc.adhesion.tabor"):
        r2 = tabor_parameter(10e-6, 0.1, 1e9, 0.3e-9)
    assert r2.regime in ("Maugis transition", "JKR") and "outside the DMT regime" in caplog.text
    assert tabor_parameter(1e-9, 1e-3, 1e11, 0.3e-9, warn=False).regime == "DMT"
    with pytest.raises(ConfigError):
        tabor_parameter(-1, DG, s.E, eps)


def test_registry_net_and_friction():
    assert ADHESION_MODELS.names() == ["none", "intermolecular", "idmt", "ceb-idmt", "ke-idmt"]
    s = surface()
    fh = np.linspace(0.5e-9, 8e-9, 40)
    for name in ADHESION_MODELS.names():
        m = make_adhesion_model(name, hamaker=A_DLC, dgamma=DG)
        a = adhesion_stress(m, s, fh)
        assert a.stress.shape == fh.shape and np.all(np.isfinite(a.stress))
    net = net_adhesion_stress("ke", make_adhesion_model("ke-idmt", hamaker=A_DLC, dgamma=DG), s, fh)
    assert np.allclose(net.net, net.adhesion - net.contact)
    assert net.net[0] < 0 < net.net[-1]               # net repulsion close in, attraction further out
    assert np.allclose(net.dnet, (net_adhesion_stress("ke", make_adhesion_model("ke-idmt", hamaker=A_DLC, dgamma=DG), s, fh + 1e-14).net
                                  - net_adhesion_stress("ke", make_adhesion_model("ke-idmt", hamaker=A_DLC, dgamma=DG), s, fh - 1e-14).net) / 2e-14,
                       rtol=1e-3, atol=1e-5 * abs(net.dnet).max())
    assert {"min_net_MPa", "max_net_MPa"} <= set(net.summary())
    with pytest.raises(ConfigError):
        make_adhesion_model("idmtt", hamaker=A_DLC, dgamma=DG)
    fr = coulomb_friction(np.array([1e-3, 2e-3, -1e-3]), 0.3, sliding_direction(0.0))
    assert fr.total == pytest.approx((0.9e-3, 0.0))
    fr2 = coulomb_friction(np.array([1.0]), 0.5, sliding_direction(math.radians(30)))
    assert fr2.total[0] == pytest.approx(0.5 * math.cos(math.radians(30)))
    assert fr2.total[1] == pytest.approx(-0.5 * math.sin(math.radians(30)))
    with pytest.raises(ConfigError):
        coulomb_friction(np.ones(2), -0.1)
