"""Asperity adhesion of a rough equivalent surface against a flat: IDMT, CEB-IDMT, KE-IDMT (spec §5.5).

The dissertation names the models (improved DMT of Chang, Etsion & Bogy, J. Tribol. 110 (1988) 50;
KE-IDMT of Kogut & Etsion, J. Colloid Interface Sci. 261 (2003) 372) without their integrals (spec
§5.5 "TBC", Appendix B.5). The closed forms of those papers are not reproduced here; instead the
DMT-type construction they describe is derived and integrated directly, with the *modified*
intermolecular stress of spec §5.3 as the interaction law (so the stress vanishes where the
surfaces touch and no contact-distance singularity arises):

.. math:: P(z) = \\frac{8\\Delta\\gamma}{3\\varepsilon}\\,\\Pi(z/\\varepsilon),\\qquad
          \\Pi(x) = (1+x)^{-3} - (1+x)^{-9},\\qquad \\int_0^\\infty P\\,dz = \\Delta\\gamma .

**Interaction range.** A summit's surface interacts where its gap to the flat is below δ_r
(default :func:`interaction_range`: the gap where P is 1 % of its peak, 5.38 ε). Beyond it the
attraction is no longer localised on one summit: it is the long-range 1/h³ attraction of the
whole body, which the flat law carries (:meth:`AsperityAdhesion.long_range_part`). With
:math:`n(x) = \\tfrac43(1+x)^{-2} - \\tfrac13(1+x)^{-8} = W(x\\varepsilon)/\\Delta\\gamma`, :math:`c = \\delta_r/\\varepsilon`:

**Single asperity** (summit radius R, interference ω = u − d; ω < 0 is a gap δ = −ω),
:math:`F = 2\\pi\\int_{a}^{r_c} P(z(r))\\,r\\,dr = 2\\pi R\\Delta\\gamma\\,f` over the exterior r > a of the
contact circle where z(r) < δ_r (inside, z = 0 and P(0) = 0):

* Non-contacting (ω ≤ 0), Derjaguin's approximation :math:`z = \\delta + r^2/2R` (exact for R ≫ ε):
  :math:`f = n(\\delta/\\varepsilon) - n(c)` for δ < δ_r, 0 beyond.
* Elastic contact (IDMT): Hertz exterior gap (Johnson 1985, §3.4), with :math:`a^2 = R\\omega`,
  :math:`z = (a^2/R)\\,G(r/a)`, :math:`G(\\rho) = \\tfrac{\\rho^2}2 - 1 + \\tfrac1\\pi[(2-\\rho^2)\\arcsin\\tfrac1\\rho + \\sqrt{\\rho^2-1}]`,
  :math:`f_H(w; c) = \\tfrac83\\,w\\int_1^{\\rho_c} \\Pi(w\\,G(\\rho))\\,\\rho\\,d\\rho`, :math:`wG(\\rho_c) = c`,
  :math:`w = a^2/(R\\varepsilon)`, :math:`f_H(0^+) = 1 - n(c)` (continuous with the non-contacting
  branch), tabulated once per c (composite Gauss–Legendre, see :func:`_fh_values`).
* CEB-IDMT: elastic (Hertz) below ω_c; above, the fully plastic asperity of CEB (volume
  conservation, :math:`a^2 = R(2\\omega-\\omega_c)`) is a sphere of radius R flattened on the contact
  circle, exterior gap :math:`z = (r^2-a^2)/2R`, for which the integral is exact: f = 1 − n(c).
* KE-IDMT: the contact radius from the Kogut–Etsion area fits (spec §3.3 eq. 9,
  :math:`a^2/R = \\omega_c\\,\\hat A(\\omega/\\omega_c)` with Â = ω/ω_c, 0.93(ω/ω_c)^1.136,
  0.94(ω/ω_c)^1.146, 2ω/ω_c in the four ranges) and the elastically deformed Hertz-type exterior
  with that radius: :math:`f = f_H(\\omega_c\\hat A/\\varepsilon; c)`.

**Population** (Gaussian summits, density η, truncated at ±u*_max; spec §3.5), the summit part

.. math:: p_s(d) = 2\\pi R\\Delta\\gamma\\,\\eta\\int_{-u^*_{max}-d^*}^{u^*_{max}-d^*} f(t\\sigma_s)\\,\\varphi_N(d^*+t)\\,dt,
          \\qquad d^* = d/\\sigma_s,

tabulated on a uniform d* grid with exact derivative tables (cubic Hermite); it is exactly 0 for
:math:`d \\ge u^*_{max}\\sigma_s + \\delta_r` and bounded by the summit-height tail
:math:`2\\pi R\\Delta\\gamma\\eta(1-n(c))\\,Q((d-\\delta_r)/\\sigma_s)`. The rough stress is
:math:`p = P_{lr}(FH) + p_s(d)` with the flat law :math:`P_{lr}` at the mean-surface-plane spacing
FH = d + y_s + t (its tangent below δ_r). σ → 0 gives the flat law wherever FH > y_s + δ_r.
"""
from __future__ import annotations

import functools
import logging
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from tfc.contact.asperity import _gauss_legendre01, _hermite_coefficients, _phi
from tfc.contact.roughness import SurfaceParameters
from tfc.errors import ConfigError, Problem

if TYPE_CHECKING:
    from scipy.interpolate import CubicSpline

from .intermolecular import AdhesionStress, IntermolecularAdhesion

log = logging.getLogger(__name__)

_W_MIN, _W_MAX = 1e-8, 1e7

#: fraction of the peak intermolecular stress that defines the default interaction range
RANGE_FRACTION = 0.01


def hertz_exterior_gap(rho):
    """:math:`G(\\rho)`: Hertz gap outside the contact circle in units of :math:`a^2/R` (ρ = r/a ≥ 1)."""
    rho = np.maximum(np.asarray(rho, dtype=float), 1.0)
    return 0.5 * rho ** 2 - 1.0 + ((2.0 - rho ** 2) * np.arcsin(1.0 / rho) + np.sqrt(rho ** 2 - 1.0)) / math.pi


def _pi_law(x):
    y = 1.0 / (1.0 + x)
    y3 = y ** 3
    return y3 - y3 ** 3


def _n_law(x):
    """:math:`W/\\Delta\\gamma = \\tfrac43 y^2 - \\tfrac13 y^8`, y = 1/(1+x), x = gap/ε (work beyond the gap)."""
    y2 = 1.0 / (1.0 + np.asarray(x, dtype=float)) ** 2
    return (4.0 / 3.0) * y2 - (1.0 / 3.0) * y2 ** 4


def interaction_range(eps: float, fraction: float = RANGE_FRACTION) -> float:
    """Gap δ_r (m) beyond which the modified intermolecular stress is below ``fraction`` of its peak.

    Solves :math:`\\Pi(\\delta_r/\\varepsilon) = \\text{fraction}\\cdot\\Pi_{max}` on the decaying branch
    (:math:`\\Pi_{max} = \\Pi(3^{1/6}-1)`); δ_r = 5.38 ε for the default 1 %.
    """
    from scipy.optimize import brentq
    if not (0 < fraction < 1):
        raise ConfigError([Problem("interface.adhesion_range_fraction", "must lie in (0, 1)", fraction)])
    x0 = 3.0 ** (1.0 / 6.0) - 1.0
    target = fraction * float(_pi_law(x0))
    return eps * brentq(lambda x: float(_pi_law(x)) - target, x0, 1e4, xtol=1e-14, rtol=1e-14)


def _tau_cut(w: np.ndarray, c: float, tmax: np.ndarray) -> np.ndarray:
    """τ_c with w·G(1+τ_c²) = c (G increases monotonically from 0 at τ = 0); bisection, vectorised."""
    lo = np.zeros_like(w)
    hi = tmax.copy()
    inside = w * hertz_exterior_gap(1.0 + hi * hi) <= c
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        below = w * hertz_exterior_gap(1.0 + mid * mid) < c
        lo = np.where(below, mid, lo)
        hi = np.where(below, hi, mid)
    return np.where(inside, tmax, 0.5 * (lo + hi))


def _fh_values(w: np.ndarray, c: float | None = None) -> np.ndarray:
    """:math:`f_H(w; c)` by composite Gauss–Legendre in τ = √(ρ−1) (smooth: G ∝ τ³ at the contact edge).

    Only the part of the exterior where the gap z = εwG is below the interaction range cε counts
    (``c=None``: no cut). Geometric panels in τ (ratio ≈ 1.14) up to the cut or up to where
    :math:`\\Pi(wG) \\lesssim 10^{-15}` relative to its peak; 16 nodes per panel (relative error < 1e-12,
    checked in the tests against adaptive quadrature).
    """
    w = np.atleast_1d(np.asarray(w, dtype=float))
    xg, wg = _gauss_legendre01(16)
    rho_max = 200.0 * (np.sqrt(2.0 / w) + w ** (-2.0 / 3.0) + 1.0)
    tmax = np.sqrt(rho_max - 1.0)
    if c is not None:
        tmax = _tau_cut(w, float(c), tmax)
    frac = np.concatenate([[0.0], np.geomspace(1e-7, 1.0, 140)])
    out = np.zeros_like(w)
    for a, b in zip(frac[:-1], frac[1:]):
        lo = a * tmax
        hw = (b - a) * tmax
        tau = lo[:, None] + hw[:, None] * xg[None, :]
        rho = 1.0 + tau * tau
        f = _pi_law(w[:, None] * hertz_exterior_gap(rho)) * rho * 2.0 * tau
        out += hw * np.einsum("ij,j->i", f, wg)
    return 8.0 / 3.0 * w * out


@functools.lru_cache(maxsize=16)
def _fh_spline(c: float | None) -> CubicSpline:
    from scipy.interpolate import CubicSpline  # here: at the top it would double `tfc check`'s start-up

    lw = np.linspace(math.log(_W_MIN), math.log(_W_MAX), 321)
    return CubicSpline(lw, np.log(_fh_values(np.exp(lw), c)))


def hertz_adhesion_factor(w, range_eps: float | None = None) -> np.ndarray:
    """:math:`f_H(w) = F/(2\\pi R\\Delta\\gamma)` of an elastic (Hertz) asperity, :math:`w = a^2/(R\\varepsilon)`.

    ``range_eps``: interaction range δ_r/ε (only gaps below it count); None: the whole exterior.
    → 1 − W(δ_r)/Δγ as w → 0 (DMT; 1 without a range); computed once per range by quadrature and
    interpolated (cubic spline in log–log); w is clipped to [1e-8, 1e7].
    """
    w = np.asarray(w, dtype=float)
    lw = np.log(np.clip(w, _W_MIN, _W_MAX))
    return np.exp(_fh_spline(None if range_eps is None else float(range_eps))(lw))


def noncontact_factor(delta, eps: float, range_: float | None = None):
    """Derjaguin factor of a non-contacting asperity at gap δ ≥ 0, interaction restricted to gaps < δ_r.

    :math:`f = n(\\delta/\\varepsilon) - n(\\delta_r/\\varepsilon)` for δ < δ_r, 0 beyond, with
    :math:`n(x) = \\tfrac43(1+x)^{-2} - \\tfrac13(1+x)^{-8}` (``range_=None``: δ_r = ∞, f = n).
    """
    delta = np.maximum(np.asarray(delta, dtype=float), 0.0)
    f = _n_law(delta / eps)
    if range_ is None:
        return f
    return np.where(delta < range_, f - float(_n_law(range_ / eps)), 0.0)


def ke_area_factor(r):
    """KE real-area fit Â(ω/ω_c) = A/(πRω_c) (spec §3.3 eq. 9 integrand)."""
    r = np.asarray(r, dtype=float)
    return np.where(r < 1.0, r, np.where(r < 6.0, 0.93 * r ** 1.136,
                                         np.where(r < 110.0, 0.94 * r ** 1.146, 2.0 * r)))


@dataclass
class _AdhTable:
    d0: float
    h: float
    coef: np.ndarray            # (n-1, 4)
    d_top: float                # d* beyond which no summit reaches within the range: p = 0
    f_lo: float
    g_lo: float

    def evaluate(self, dstar, derivative=True):
        d = np.asarray(dstar, dtype=float)
        x = (d - self.d0) / self.h
        n = self.coef.shape[0]
        k = np.clip(np.floor(x), 0, n - 1).astype(np.intp)
        s = x - k
        c = self.coef[k]
        v = c[..., 0] + s * (c[..., 1] + s * (c[..., 2] + s * c[..., 3]))
        dv = (c[..., 1] + s * (2 * c[..., 2] + 3 * s * c[..., 3])) / self.h if derivative else None
        top = d >= self.d_top
        v = np.where(top, 0.0, v)
        if derivative:
            dv = np.where(top, 0.0, dv)
        lo = x < 0
        if np.any(lo):
            v = np.where(lo, self.f_lo + self.g_lo * (d - self.d0), v)
            if derivative:
                dv = np.where(lo, self.g_lo, dv)
        return v, dv


class AsperityAdhesion:
    """Base class of the IDMT family (spec §5.5); see the module docstring for the derivation.

    The stress is the flat intermolecular law at the mean-surface-plane spacing (the long-range
    part) plus the summit part :meth:`asperity_part` (summits within the interaction range only).

    Parameters
    ----------
    hamaker, dgamma, eps : float
        Two of A (J), Δγ (J/m²), ε (m) (as :class:`IntermolecularAdhesion`).
    u_max : float
        Summit-height truncation ±u*_max (spec §3.5).
    adhesion_range : float, optional
        δ_r (m): a summit's surface interacts where its gap is below δ_r. Default: the gap at which
        the intermolecular stress has fallen to 1 % of its peak (:func:`interaction_range`, 5.38 ε).
    long_range : {"flat", "none"}
        Add the flat (smooth-surface) intermolecular stress at the mean-surface-plane spacing
        (default) or give the summit part alone.
    table_points : int
        d* grid size.
    """

    name = "idmt"
    #: μ_T bound of the model's own validity: DMT-type (interaction outside an unaltered profile),
    #: the DMT regime μ_T < 1 of spec §5.4
    tabor_limit = 1.0

    def __init__(self, hamaker=None, dgamma=None, eps=None, *, u_max: float = 6.0, d_min: float = -3.0,
                 adhesion_range: float | None = None, long_range: str = "flat",
                 table_points: int = 1501, path: str = "interface"):
        law = IntermolecularAdhesion(hamaker, dgamma, eps, path=path)
        self.flat = law
        self.A, self.dgamma, self.eps = law.A, law.dgamma, law.eps
        problems = []
        if not (u_max > 0):
            problems.append(Problem(f"{path}.u_max", "must be > 0", u_max))
        if adhesion_range is None:
            adhesion_range = interaction_range(self.eps)
        if not (math.isfinite(adhesion_range) and adhesion_range > 0):
            problems.append(Problem(f"{path}.adhesion_range_nm", "must be finite and > 0", adhesion_range * 1e9))
        if long_range not in ("flat", "none"):
            problems.append(Problem(f"{path}.adhesion_long_range", "allowed: 'flat', 'none'", long_range))
        if problems:
            raise ConfigError(problems)
        self.range = float(adhesion_range)
        self.long_range = long_range
        self.u_max, self.d_min, self.table_points = float(u_max), float(d_min), int(table_points)

    @property
    def range_eps(self) -> float:
        """δ_r/ε."""
        return self.range / self.eps

    # per-asperity force factor f(ω) for ω > 0 (contacting); subclasses override
    def contact_factor(self, omega, surface: SurfaceParameters):
        return hertz_adhesion_factor(np.asarray(omega) / self.eps, self.range_eps)

    def plastic_factor(self) -> float:
        """The factor f of a flattened (fully plastic) sphere: exterior gap (r² − a²)/2R, 1 − W(δ_r)/Δγ."""
        return 1.0 - float(_n_law(self.range_eps))

    def breakpoints(self, surface: SurfaceParameters) -> list[float]:
        """Interference values (units of σ_s) where f has kinks or jumps."""
        return []

    def asperity_factor(self, omega, surface: SurfaceParameters):
        """:math:`f(\\omega) = F/(2\\pi R\\Delta\\gamma)` for any interference ω (m); 0 for gaps ≥ δ_r."""
        omega = np.asarray(omega, dtype=float)
        out = noncontact_factor(-omega, self.eps, self.range)
        pos = omega > 0
        if np.any(pos):
            out = np.where(pos, self.contact_factor(np.where(pos, omega, 0.0), surface), out)
        return out

    def scale(self, surface: SurfaceParameters) -> float:
        """2πRΔγη (Pa)."""
        return 2.0 * math.pi * surface.R * self.dgamma * surface.eta

    def table(self, surface: SurfaceParameters) -> _AdhTable:
        key = (self.name, round(surface.sigma_s, 18), round(surface.R, 15), round(surface.omega_c, 18),
               self.eps, self.range, self.u_max, self.d_min, self.table_points)
        return _adh_table_cached(key, self, surface)

    def _build(self, surface: SurfaceParameters) -> _AdhTable:
        U = self.u_max
        ss = surface.sigma_s
        r_star = self.range / ss
        d_top = U + r_star                       # the highest summit (u* = U) is at gap δ_r
        grid = np.linspace(self.d_min, d_top, self.table_points)
        cuts = sorted({-r_star, 0.0, *[b for b in self.breakpoints(surface) if b > 0]})
        xg, wg = _gauss_legendre01(24)
        val = np.zeros_like(grid)
        der = np.zeros_like(grid)
        lo_all = -U - grid
        hi_all = U - grid
        edges = cuts + [math.inf]                # f = 0 below t = −δ_r/σ_s
        for a, b in zip(edges[:-1], edges[1:]):
            lo = np.maximum(lo_all, a)
            hi = np.minimum(hi_all, b)
            width = np.maximum(hi - lo, 0.0)
            wmax = float(width.max())
            if wmax <= 0:
                continue
            npan = max(1, int(math.ceil(wmax / 0.2)))
            hp = width / npan
            for k in range(npan):
                t = lo[:, None] + (k + xg[None, :]) * hp[:, None]
                f = self.asperity_factor(t * ss, surface)
                ph = _phi(grid[:, None] + t)
                val += hp * np.einsum("ij,j->i", f * ph, wg)
                der -= hp * np.einsum("ij,j->i", f * ph * (grid[:, None] + t), wg)
        # moving truncation bounds ±U − d* (f is continuous at −δ_r, where it vanishes)
        der -= self.asperity_factor((U - grid) * ss, surface) * _phi(U)
        der += self.asperity_factor((-U - grid) * ss, surface) * _phi(-U)
        val[-1], der[-1] = 0.0, 0.0
        h = grid[1] - grid[0]
        coef = _hermite_coefficients(val, der, h, limit=False)
        return _AdhTable(float(grid[0]), float(h), coef, float(d_top), float(val[0]), float(der[0]))

    def asperity_part(self, surface: SurfaceParameters, separation, derivative: bool = True) -> AdhesionStress:
        """Summit part of the stress (Pa) at separations ``d`` of the mean asperity planes (m)."""
        d = np.asarray(separation, dtype=float)
        v, dv = self.table(surface).evaluate(d / surface.sigma_s, derivative)
        sc = self.scale(surface)
        return AdhesionStress(sc * v, sc / surface.sigma_s * dv if derivative else None)

    def evaluate(self, surface: SurfaceParameters, separation, derivative: bool = True) -> AdhesionStress:
        """Adhesion stress (Pa) at separations ``d`` of the mean asperity planes (m): summit part plus
        the flat law at the mean-surface-plane spacing d + y_s + t (``long_range="flat"``)."""
        a = self.asperity_part(surface, separation, derivative)
        if self.long_range == "none":
            return a
        f = self.long_range_part(np.asarray(separation, dtype=float) + surface.y_s + surface.lube_thickness,
                                 derivative)
        return AdhesionStress(a.stress + f.stress, a.dstress + f.dstress if derivative else None)

    def long_range_part(self, fh, derivative: bool = True) -> AdhesionStress:
        """Flat law at the mean-surface-plane spacing FH for FH ≥ δ_r; below, its tangent at δ_r (C¹).

        Inside the interaction range the summits carry the short-range attraction; the tangent keeps
        the background smooth (no kink where the flat law drops to zero at FH = 0).
        """
        fh = np.asarray(fh, dtype=float)
        hc = self.range
        f = self.flat.evaluate(np.maximum(fh, hc), True)
        below = fh < hc
        stress = np.where(below, f.stress + f.dstress * (fh - hc), f.stress)
        return AdhesionStress(stress, f.dstress if derivative else None)


_TABLES: dict = {}


def _adh_table_cached(key, model: AsperityAdhesion, surface: SurfaceParameters) -> _AdhTable:
    tab = _TABLES.get(key)
    if tab is None:
        if len(_TABLES) > 64:
            _TABLES.clear()
        log.debug("building %s adhesion table", model.name)
        tab = _TABLES[key] = model._build(surface)
    return tab


class IDMT(AsperityAdhesion):
    """IDMT: Hertz profile for every contacting asperity (Chang, Etsion & Bogy 1988, elastic branch)."""

    name = "idmt"


class CEBIDMT(AsperityAdhesion):
    """CEB-IDMT: Hertz below ω_c, flattened plastic sphere above (Chang, Etsion & Bogy 1988)."""

    name = "ceb-idmt"

    def breakpoints(self, surface):
        return [surface.omega_c / surface.sigma_s]

    def contact_factor(self, omega, surface):
        omega = np.asarray(omega, dtype=float)
        return np.where(omega < surface.omega_c, hertz_adhesion_factor(omega / self.eps, self.range_eps),
                        self.plastic_factor())


class KEIDMT(AsperityAdhesion):
    """KE-IDMT: contact radius from the Kogut–Etsion fits, Hertz-type exterior (Kogut & Etsion 2003)."""

    name = "ke-idmt"

    def breakpoints(self, surface):
        b = surface.omega_c / surface.sigma_s
        return [b, 6 * b, 110 * b]

    def contact_factor(self, omega, surface):
        wc = surface.omega_c
        return hertz_adhesion_factor(wc * ke_area_factor(np.asarray(omega, dtype=float) / wc) / self.eps,
                                     self.range_eps)
