"""Rough-surface statistics of the equivalent surface (spec §2).

McCool's spectral-moment route (spec §2.2–§2.4): the moments ``m0, m2, m4`` of each surface (from a
measured profile, or from its summary ``(σ, R, η)``) are summed (spec §2.3), and the asperity
parameters of the equivalent Gaussian surface follow as

.. math::

    R = 0.375\\sqrt{\\pi/m_4},\\qquad \\eta = \\frac{m_4}{6\\pi\\sqrt3\\,m_2},\\qquad
    \\sigma_s = \\sqrt{\\sigma^2 - \\frac{3.717\\times10^{-4}}{\\eta^2R^2}},\\qquad
    y_s = \\frac{0.045944}{\\eta R}.

Material combination (spec §2.5): :math:`E = [(1-\\nu_s^2)/E_s + (1-\\nu_d^2)/E_d]^{-1}`,
:math:`K = 0.454 + 0.410\\nu` (ν of the softer material); critical interference and plasticity index
(spec §2.6): :math:`\\omega_c = (\\pi K H/2E)^2R`, :math:`\\psi = (2E/\\pi KH)\\sqrt{\\sigma_s/R}`;
glide height (spec §2.7, Appendix A.13) :math:`3\\sigma` of the combined surface by default.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np

from tfc.errors import ConfigError, Problem

log = logging.getLogger(__name__)

#: McCool constant in σ_s (spec §2.4): 3.717e-4 = 0.8968 · 0.140625 / (108 π).
C_SIGMA_S = 3.717e-4
#: McCool constant in y_s (spec §2.4).
C_YS = 0.045944
#: smallest admissible bandwidth parameter α = m0 m4 / m2² of an isotropic Gaussian surface
#: (Nayak 1971: α ≥ 1.5; McCool's σ_s needs α > 0.8968).
ALPHA_MIN = 1.5


@dataclass(frozen=True)
class SpectralMoments:
    """Spectral moments of one profile or of a sum of surfaces (spec §2.2).

    Attributes
    ----------
    m0 : float
        Mean square height :math:`\\langle z^2\\rangle` (m²).
    m2 : float
        Mean square slope :math:`\\langle z'^2\\rangle` (dimensionless).
    m4 : float
        Mean square curvature :math:`\\langle z''^2\\rangle` (m⁻²).
    dx : float or None
        Sampling interval of the measurement (m); the parameters depend on it (spec §2.1).
    length : float or None
        Scan length (m).
    """

    m0: float
    m2: float
    m4: float
    dx: float | None = None
    length: float | None = None

    @property
    def alpha(self) -> float:
        """Bandwidth parameter :math:`\\alpha_b = m_0m_4/m_2^2`."""
        return self.m0 * self.m4 / self.m2 ** 2

    def __add__(self, other: "SpectralMoments") -> "SpectralMoments":
        return combine_moments(self, other)


def spectral_moments(z, dx: float, detrend: str = "mean") -> SpectralMoments:
    """Spectral moments of a uniformly sampled profile (spec §2.2, RECON discretisation).

    .. math::

        m_0 = \\overline{z^2},\\quad m_2 = \\overline{\\Big(\\frac{z_{k+1}-z_{k-1}}{2\\Delta x}\\Big)^2},\\quad
        m_4 = \\overline{\\Big(\\frac{z_{k+1}-2z_k+z_{k-1}}{\\Delta x^2}\\Big)^2}

    (central differences, means over the interior points).

    Parameters
    ----------
    z : array_like, shape (N,)
        Heights (m), N ≥ 5.
    dx : float
        Sampling interval (m), recorded in the result.
    detrend : {"mean", "line"}
        Remove the mean, or a least-squares line.
    """
    z = np.asarray(z, dtype=float).ravel()
    problems = []
    if z.size < 5:
        problems.append(Problem("profile", "needs at least 5 samples", int(z.size)))
    if not (np.isfinite(dx) and dx > 0):
        problems.append(Problem("profile.dx", "sampling interval must be > 0", dx))
    if detrend not in ("mean", "line"):
        problems.append(Problem("profile.detrend", "allowed: 'mean', 'line'", detrend))
    if z.size and not np.all(np.isfinite(z)):
        problems.append(Problem("profile", "heights must be finite", None))
    if problems:
        raise ConfigError(problems)
    if detrend == "line":
        k = np.arange(z.size, dtype=float)
        coef = np.polyfit(k, z, 1)
        z = z - np.polyval(coef, k)
    else:
        z = z - z.mean()
    d1 = (z[2:] - z[:-2]) / (2.0 * dx)
    d2 = (z[2:] - 2.0 * z[1:-1] + z[:-2]) / dx ** 2
    return SpectralMoments(float(np.mean(z * z)), float(np.mean(d1 * d1)), float(np.mean(d2 * d2)),
                           dx=float(dx), length=float(dx * (z.size - 1)))


def moments_from_summary(sigma: float, R: float, eta: float, path: str = "surface") -> SpectralMoments:
    """Invert spec §2.4 for one surface given by ``(σ, R, η)`` (spec §2.3, DERIVED).

    .. math:: m_0 = \\sigma^2,\\quad m_4 = 0.140625\\,\\pi/R^2,\\quad m_2 = m_4/(6\\pi\\sqrt3\\,\\eta).
    """
    problems = [Problem(f"{path}.{n}", "must be a finite number > 0", v)
                for n, v in (("sigma", sigma), ("R", R), ("eta", eta))
                if not (isinstance(v, (int, float, np.floating)) and math.isfinite(v) and v > 0)]
    if problems:
        raise ConfigError(problems)
    m4 = 0.375 ** 2 * math.pi / R ** 2
    m2 = m4 / (6.0 * math.pi * math.sqrt(3.0) * eta)
    return SpectralMoments(sigma ** 2, m2, m4)


def combine_moments(*moments: SpectralMoments) -> SpectralMoments:
    """Equivalent surface of several rough surfaces: moments add (spec §2.3)."""
    if not moments:
        raise ConfigError([Problem("surfaces", "at least one surface is required", None)])
    dxs = {m.dx for m in moments if m.dx is not None}
    return SpectralMoments(sum(m.m0 for m in moments), sum(m.m2 for m in moments),
                           sum(m.m4 for m in moments),
                           dx=min(dxs) if dxs else None)


def hertz_modulus(E_s: float, nu_s: float, E_d: float, nu_d: float) -> float:
    """Hertz composite modulus :math:`E = [(1-\\nu_s^2)/E_s + (1-\\nu_d^2)/E_d]^{-1}` (spec §2.5), Pa."""
    return 1.0 / ((1.0 - nu_s ** 2) / E_s + (1.0 - nu_d ** 2) / E_d)


def hardness_factor(nu: float) -> float:
    """Hardness factor :math:`K = 0.454 + 0.410\\,\\nu` (ν of the softer material, spec §2.5)."""
    return 0.454 + 0.410 * nu


@dataclass(frozen=True)
class ContactMaterial:
    """An isotropic material: Young's modulus ``E`` (Pa), Poisson ratio ``nu``, hardness ``H`` (Pa or None)."""

    E: float
    nu: float
    H: float | None = None


@dataclass(frozen=True)
class SurfaceParameters:
    """Equivalent rough surface and material combination (SI; spec §2.4–§2.7).

    Attributes
    ----------
    sigma, sigma_s, R, eta, y_s : float
        RMS surface height (m), RMS summit height (m), summit radius (m), summit density (m⁻²),
        summit-mean offset (m).
    E, H, K : float
        Hertz modulus (Pa), hardness of the softer material (Pa), hardness factor.
    omega_c, psi : float
        Critical interference (m), plasticity index.
    glide_height : float
        Glide height (m), ``glide_factor`` × σ of the surface selected by ``glide_reference``.
    moments : SpectralMoments
        Summed moments.
    """

    sigma: float
    R: float
    eta: float
    sigma_s: float
    y_s: float
    E: float
    H: float
    K: float
    omega_c: float
    psi: float
    glide_height: float
    moments: SpectralMoments | None = None
    lube_thickness: float = 0.0

    @property
    def alpha(self) -> float:
        """Bandwidth parameter of the equivalent surface."""
        return self.moments.alpha if self.moments is not None else float("nan")

    def separation(self, fh, reference: str = "surface"):
        """Separation of the mean asperity planes, :math:`d = FH - y_s - t` (spec §3.2, A.14).

        ``reference="surface"``: ``fh`` is measured between the mean *surface* planes (ch. 2);
        ``reference="asperity"``: ``fh`` already is ``d`` (ch. 3) and is returned unchanged.
        """
        if reference == "surface":
            return np.asarray(fh, dtype=float) - self.y_s - self.lube_thickness
        if reference == "asperity":
            return np.asarray(fh, dtype=float)
        raise ConfigError([Problem("reference", "allowed: 'surface', 'asperity'", reference)])

    def summary(self) -> dict:
        """Display-unit summary (unit in every key)."""
        return {
            "sigma_nm": self.sigma * 1e9,
            "R_um": self.R * 1e6,
            "eta_per_um2": self.eta * 1e-12,
            "sigma_s_nm": self.sigma_s * 1e9,
            "y_s_nm": self.y_s * 1e9,
            "psi": self.psi,
            "glide_height_nm": self.glide_height * 1e9,
            "E_GPa": self.E * 1e-9,
            "H_GPa": self.H * 1e-9,
            "K": self.K,
            "omega_c_nm": self.omega_c * 1e9,
            "alpha": self.alpha,
        }


def equivalent_surface(moments: SpectralMoments | list, E: float, H: float, nu_soft: float, *,
                       glide_sigma: float | None = None, glide_factor: float = 3.0,
                       lube_thickness: float = 0.0, path: str = "interface") -> SurfaceParameters:
    """Asperity parameters of the equivalent surface (spec §2.4–§2.7).

    Parameters
    ----------
    moments : SpectralMoments or list of SpectralMoments
        Moments of the equivalent surface, or of the individual surfaces (summed here, spec §2.3).
    E : float
        Hertz modulus (Pa), e.g. from :func:`hertz_modulus`.
    H : float
        Hardness of the softer material (Pa).
    nu_soft : float
        Poisson ratio of the softer material (for K, spec §2.5).
    glide_sigma : float, optional
        σ used for the glide height; default the combined σ (spec §2.7, Appendix A.13).
    glide_factor : float
        Glide height = ``glide_factor`` · σ (3 in the spec).
    lube_thickness : float
        Lubricant thickness t (m) in :math:`d = FH - y_s - t` (spec §3.2).

    Raises
    ------
    ConfigError
        Non-positive moments or moduli, bandwidth :math:`\\alpha_b < 1.5` (not an isotropic
        Gaussian surface), or :math:`\\sigma^2 \\le 3.717\\times10^{-4}/(\\eta R)^2` (spec §2.4 validity).
    """
    if isinstance(moments, (list, tuple)):
        moments = combine_moments(*moments)
    problems = []
    for n, v in (("m0", moments.m0), ("m2", moments.m2), ("m4", moments.m4)):
        if not (math.isfinite(v) and v > 0):
            problems.append(Problem(f"{path}.moments.{n}", "must be finite and > 0", v))
    for n, v in (("E", E), ("H", H)):
        if not (v is not None and math.isfinite(v) and v > 0):
            problems.append(Problem(f"{path}.{n}", "must be finite and > 0 (Pa)", v))
    if not (-1.0 < nu_soft < 0.5):
        problems.append(Problem(f"{path}.nu", "Poisson ratio must lie in (-1, 0.5)", nu_soft))
    if not (lube_thickness >= 0):
        problems.append(Problem(f"{path}.lube_thickness", "must be >= 0", lube_thickness))
    if problems:
        raise ConfigError(problems)
    m0, m2, m4 = moments.m0, moments.m2, moments.m4
    sigma = math.sqrt(m0)
    R = 0.375 * math.sqrt(math.pi / m4)
    eta = m4 / (6.0 * math.pi * math.sqrt(3.0) * m2)
    alpha = moments.alpha
    var_s = m0 - C_SIGMA_S / (eta * R) ** 2
    if alpha < ALPHA_MIN or var_s <= 0.0:
        raise ConfigError([Problem(f"{path}.roughness",
                                   f"bandwidth alpha = m0*m4/m2^2 = {alpha:.4g} must be >= {ALPHA_MIN} "
                                   f"(and sigma^2 > 3.717e-4/(eta R)^2) for an isotropic Gaussian "
                                   f"surface (spec §2.4); sigma={sigma:.4g} m, R={R:.4g} m, "
                                   f"eta={eta:.4g} 1/m^2", alpha)])
    sigma_s = math.sqrt(var_s)
    y_s = C_YS / (eta * R)
    K = hardness_factor(nu_soft)
    omega_c = (math.pi * K * H / (2.0 * E)) ** 2 * R
    psi = 2.0 * E / (math.pi * K * H) * math.sqrt(sigma_s / R)
    gh = glide_factor * (sigma if glide_sigma is None else glide_sigma)
    log.debug("equivalent surface: sigma=%.4g R=%.4g eta=%.4g psi=%.4g", sigma, R, eta, psi)
    return SurfaceParameters(sigma=sigma, R=R, eta=eta, sigma_s=sigma_s, y_s=y_s, E=E, H=H, K=K,
                             omega_c=omega_c, psi=psi, glide_height=gh, moments=moments,
                             lube_thickness=lube_thickness)


def equivalent_surface_from_materials(surfaces: list[SpectralMoments], slider: ContactMaterial, disk: ContactMaterial,
                                      *, softer: str = "auto", glide: str = "combined",
                                      glide_factor: float = 3.0, lube_thickness: float = 0.0,
                                      hardness: float | None = None,
                                      path: str = "interface") -> SurfaceParameters:
    """Spec §2.8 procedure from per-surface moments and the slider/disk materials.

    ``surfaces[0]`` is the slider, the last one the disk (for ``glide="disk"``).
    ``softer``: ``"slider"``, ``"disk"`` or ``"auto"`` (the smaller Young's modulus, spec §2.5).
    ``hardness`` overrides the softer material's ``H``.
    """
    problems = []
    if softer not in ("auto", "slider", "disk"):
        problems.append(Problem(f"{path}.softer", "allowed: 'auto', 'slider', 'disk'", softer))
    if glide not in ("combined", "disk"):
        problems.append(Problem(f"{path}.glide_reference", "allowed: 'combined', 'disk'", glide))
    if problems:
        raise ConfigError(problems)
    if softer == "auto":
        softer = "disk" if disk.E <= slider.E else "slider"
    soft = disk if softer == "disk" else slider
    H = hardness if hardness is not None else soft.H
    E = hertz_modulus(slider.E, slider.nu, disk.E, disk.nu)
    gs = math.sqrt(surfaces[-1].m0) if glide == "disk" else None
    return equivalent_surface(list(surfaces), E, H, soft.nu, glide_sigma=gs, glide_factor=glide_factor,
                              lube_thickness=lube_thickness, path=path)
