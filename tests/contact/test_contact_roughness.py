"""Roughness statistics (spec §2): McCool moments, inversion, combination, validity."""
import math

import numpy as np
import pytest

from tfc.contact.roughness import (ContactMaterial, SpectralMoments, combine_moments, equivalent_surface,
                                   equivalent_surface_from_materials, hardness_factor, hertz_modulus,
                                   moments_from_summary, spectral_moments)
from tfc.errors import ConfigError

SLIDER = (0.643e-9, 7.147e-6, 8.849e12)
DISK1 = (1.486e-9, 3.765e-6, 7.071e12)


def test_sinusoid_moments_second_order():
    """Central differences of A sin(kx): m2, m4 converge to A²k²/2, A²k⁴/2 at second order."""
    A, lam = 2e-9, 5e-6
    k = 2 * math.pi / lam
    errs2, errs4, dxs = [], [], []
    for n in (64, 128, 256, 512):
        dx = lam / n
        x = np.arange(-1, 4 * n + 1) * dx       # interior points span whole periods exactly
        m = spectral_moments(A * np.sin(k * x), dx)
        assert m.m0 == pytest.approx(A * A / 2, rel=2e-2)
        assert m.dx == dx and m.length == pytest.approx(dx * (x.size - 1))
        errs2.append(abs(m.m2 / (A * A * k * k / 2) - 1))
        errs4.append(abs(m.m4 / (A * A * k ** 4 / 2) - 1))
        dxs.append(dx)
    o2 = np.polyfit(np.log(dxs), np.log(errs2), 1)[0]
    o4 = np.polyfit(np.log(dxs), np.log(errs4), 1)[0]
    assert o2 == pytest.approx(2.0, abs=0.1)
    assert o4 == pytest.approx(2.0, abs=0.1)


def test_line_detrend_removes_slope():
    x = np.arange(1000) * 1e-8
    z = 3e-9 * np.sin(2 * math.pi * x / 1e-6) + 1e-3 * x
    m_line = spectral_moments(z, 1e-8, detrend="line")
    assert m_line.m0 == pytest.approx(4.5e-18, rel=2e-2)


def test_mccool_inversion_roundtrip():
    sigma, R, eta = DISK1
    m = moments_from_summary(sigma, R, eta)
    s = equivalent_surface(m, 85e9, 2.5e9, 0.2)
    assert s.sigma == pytest.approx(sigma, rel=1e-14)
    assert s.R == pytest.approx(R, rel=1e-14)
    assert s.eta == pytest.approx(eta, rel=1e-14)
    # bandwidth forms (spec §2.4, DERIVED)
    assert s.sigma_s ** 2 == pytest.approx((1 - 0.8968 / m.alpha) * m.m0, rel=1e-4)
    assert s.y_s == pytest.approx(4 * m.m2 / math.sqrt(math.pi * m.m4), rel=1e-4)


def test_combined_surfaces_by_hand():
    (s1, R1, e1), (s2, R2, e2) = SLIDER, DISK1
    eq = equivalent_surface([moments_from_summary(*SLIDER), moments_from_summary(*DISK1)], 85e9, 2.5e9, 0.2)
    assert eq.sigma == pytest.approx(math.hypot(s1, s2), rel=1e-14)
    assert eq.R == pytest.approx((R1 ** -2 + R2 ** -2) ** -0.5, rel=1e-14)
    m4 = 0.140625 * math.pi * (R1 ** -2 + R2 ** -2)
    m2 = 0.140625 * math.pi / (6 * math.pi * math.sqrt(3)) * (1 / (R1 ** 2 * e1) + 1 / (R2 ** 2 * e2))
    assert eq.eta == pytest.approx(m4 / (6 * math.pi * math.sqrt(3) * m2), rel=1e-13)
    assert eq.y_s == pytest.approx(0.045944 / (eq.eta * eq.R), rel=1e-14)
    assert eq.sigma_s == pytest.approx(math.sqrt(eq.sigma ** 2 - 3.717e-4 / (eq.eta * eq.R) ** 2), rel=1e-14)
    assert eq.glide_height == pytest.approx(3 * eq.sigma)


def test_materials_psi_and_omega_c():
    E = hertz_modulus(450e9, 0.21, 100e9, 0.20)
    assert E == pytest.approx(1 / ((1 - 0.21 ** 2) / 450e9 + (1 - 0.04) / 100e9))
    assert hardness_factor(0.2) == pytest.approx(0.536)
    s = equivalent_surface_from_materials([moments_from_summary(*SLIDER), moments_from_summary(*DISK1)],
                                          ContactMaterial(450e9, 0.21), ContactMaterial(100e9, 0.20, 2.5e9))
    assert s.K == pytest.approx(0.536) and s.H == 2.5e9 and s.E == pytest.approx(E)
    assert s.omega_c / s.sigma_s == pytest.approx(s.psi ** -2, rel=1e-12)
    assert s.psi == pytest.approx(2 * E / (math.pi * 0.536 * 2.5e9) * math.sqrt(s.sigma_s / s.R), rel=1e-14)
    keys = {"sigma_nm", "R_um", "eta_per_um2", "sigma_s_nm", "y_s_nm", "psi", "glide_height_nm", "E_GPa"}
    assert keys <= set(s.summary())
    # glide on the disk's sigma (Appendix A.13 option)
    sd = equivalent_surface_from_materials([moments_from_summary(*SLIDER), moments_from_summary(*DISK1)],
                                           ContactMaterial(450e9, 0.21), ContactMaterial(100e9, 0.20, 2.5e9), glide="disk")
    assert sd.glide_height == pytest.approx(3 * DISK1[0])
    # separation d = FH - y_s - t (spec §3.2) and the asperity reference
    assert s.separation(5e-9) == pytest.approx(5e-9 - s.y_s)
    assert s.separation(5e-9, reference="asperity") == 5e-9


def test_invalid_bandwidth_and_values():
    # alpha < 1.5: moments of no isotropic Gaussian surface
    bad = SpectralMoments(1e-18, 1e-2, 1e-2 ** 2 / 1e-18 * 1.2)
    with pytest.raises(ConfigError) as e:
        equivalent_surface(bad, 85e9, 2.5e9, 0.2)
    assert "bandwidth" in str(e.value)
    with pytest.raises(ConfigError) as e:
        moments_from_summary(-1.0, 0.0, float("nan"), path="interface.disk")
    assert len(e.value.problems) == 3 and e.value.paths()[0] == "interface.disk.sigma"
    with pytest.raises(ConfigError):
        spectral_moments([1.0, 2.0], 1e-9)
    with pytest.raises(ConfigError):
        combine_moments()
