"""Every static root in a range of transducer spacings: the all-roots spacing scan (spec §6.6).

:func:`equilibria_in_spacing` balances the pitch and roll moments at each spacing, brackets the sign
changes of the vertical force residual and polishes them with the contact-aware attitude Newton
(:class:`~tfc.airbearing.contact_static.ContactAwareAirBearing`); where the moment-balanced curve
folds in spacing it is traced by pseudo-arclength continuation
(:mod:`tfc.airbearing.rpm_continuation`).
"""
from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from .conditions import Attitude, SuspensionLoad
from .contact_static import ContactAwareAirBearing
from .rpm_continuation import _arclength

log = logging.getLogger(__name__)


@dataclass
class SpacingScan:
    """Result of :func:`equilibria_in_spacing`.

    Attributes
    ----------
    h, force_residual : ndarray
        Scanned transducer spacings h_TEC (m) and the vertical force residual F_tot − F0 (N) with
        the pitch and roll moments balanced (NaN where that inner solve failed).
    pitch, roll : ndarray
        The moment-balanced pitch and roll (rad) at each h.
    roots : list of ContactStaticResult
        Every equilibrium found in the range, sorted by h_TEC (``.stable`` classifies it).
    """

    h: np.ndarray
    force_residual: np.ndarray
    pitch: np.ndarray
    roll: np.ndarray
    roots: list

    def summary(self) -> dict[str, Any]:
        return {"roots": [{"fh_nm": r.fh * 1e9, "pitch_urad": r.pitch * 1e6, "roll_urad": r.roll * 1e6,
                           "min_spacing_nm": r.min_spacing * 1e9, "stable": bool(r.stable),
                           "contact_force_mN": r.contact_force * 1e3, "adhesion_force_mN": r.adhesion_force * 1e3}
                          for r in self.roots],
                "h_range_nm": [float(self.h.min()) * 1e9, float(self.h.max()) * 1e9], "points": int(self.h.size)}


def equilibria_in_spacing(ab: ContactAwareAirBearing, suspension: Any, h_values: Sequence[float], *,
                          initial: Attitude | None = None, added_height: np.ndarray | None = None,
                          tol: float = 1e-7, inner_iterations: int = 30) -> SpacingScan:
    """Every static root in a range of transducer spacings: continuation in spacing (spec §6.6).

    For each h_TEC of ``h_values`` (swept downward, each step warm-started from the last pitch,
    roll and pressure) the pitch and roll moments are balanced by Newton on (θ, φ) with the exact
    2×2 block of the attitude Jacobian, which leaves the vertical force residual
    g(h) = F_tot − F0 on that moment-balanced curve. Every sign change of g between neighbours is
    polished by the full attitude Newton (:meth:`ContactAwareAirBearing.solve_attitude`) started at
    the linear interpolate, and classified (:func:`~tfc.airbearing.contact_static.stability`); a polish
    that lands outside its bracket, or on a root already found, is dropped. Unlike the rpm continuation this finds the
    unstable roots between the flying and contact branches directly, whatever the fold structure,
    as long as neighbouring roots are more than one h step apart.
    """
    susp = SuspensionLoad.from_obj(suspension)
    hs = np.array(sorted({float(h) for h in h_values}, reverse=True))
    if hs.size < 2:
        raise ValueError("h_values needs at least two spacings")
    a0 = initial or Attitude(hs[0], 100e-6, 0.0)
    th, ph = float(a0.pitch), float(a0.roll)
    p = None
    g = np.full(hs.size, np.nan)
    pitch = np.full(hs.size, np.nan)
    roll = np.full(hs.size, np.nan)
    F0 = float(susp.preload)
    for k, h in enumerate(hs):
        ok = False

        def moment_residual(bb):
            r_ = bb["G"][1:]
            return abs(r_[0]) / (F0 * ab.L) + abs(r_[1]) / (F0 * ab.W)

        b = ab.balance(Attitude(h, th, ph), susp, added_height, p)
        p = b["sol"].p
        for _ in range(inner_iterations):
            res0 = moment_residual(b)
            if res0 < 1e-2 * tol:
                ok = True
                break
            try:
                d = np.linalg.solve(b["J"][1:, 1:], -b["G"][1:])
            except np.linalg.LinAlgError:
                break
            # the pitch and roll steps move the leading / outer edges by at most 20 nm; backtrack
            lam = min(1.0, 20e-9 / max(abs(d[0]) * ab.L, abs(d[1]) * ab.W, 1e-30))
            for _ in range(8):
                bt = ab.balance(Attitude(h, th + lam * d[0], ph + lam * d[1]), susp, added_height, p)
                if moment_residual(bt) < res0:
                    break
                lam *= 0.5
            th, ph, b, p = th + lam * d[0], ph + lam * d[1], bt, bt["sol"].p
        if ok:
            g[k], pitch[k], roll[k] = b["G"][0], th, ph
        else:
            log.info("spacing scan: the moment balance did not converge at h_TEC = %.4g nm", h * 1e9)
            th, ph = (pitch[k - 1], roll[k - 1]) if k and np.isfinite(pitch[k - 1]) else (a0.pitch, a0.roll)
    # the moment-balanced curve as a sequence of (h, θ, φ, g): the natural sweep up to its first
    # failure, then (where the curve folds in h: heavy contact) its pseudo-arclength trace
    ok = np.isfinite(g)
    first_bad = int(np.argmin(ok)) if not ok.all() else hs.size
    curve = [(hs[k], pitch[k], roll[k], g[k]) for k in range(first_bad)]
    if first_bad < hs.size and first_bad >= 1:
        log.info("spacing scan: the moment-balanced curve folds near h_TEC = %.4g nm; tracing it by "
                 "pseudo-arclength", hs[first_bad] * 1e9)
        curve += _trace_moment_curve(ab, susp, added_height, curve[-1], hs, tol, p_last=p)
    # the natural points after a failure (a separate piece of the curve) bracket roots among themselves
    tail = [(hs[k], pitch[k], roll[k], g[k]) for k in range(first_bad, hs.size)]
    roots: list = []
    for piece in (curve, tail):
        for a, b in zip(piece[:-1], piece[1:]):
            if not (np.isfinite(a[3]) and np.isfinite(b[3])) or a[3] * b[3] > 0:
                continue
            w = a[3] / (a[3] - b[3]) if a[3] != b[3] else 0.5
            att = Attitude(*(a[i] + w * (b[i] - a[i]) for i in range(3)))
            try:
                res = ab.solve_attitude(susp, att, added_height, tol=tol)
            except Exception as e:             # noqa: BLE001 - a failed polish drops that bracket only
                log.info("spacing scan: no root polished between h_TEC %.4g and %.4g nm (%s)", a[0] * 1e9,
                         b[0] * 1e9, e)
                continue
            lo, hi = min(a[0], b[0]), max(a[0], b[0])
            slack = 0.05 * (hs[0] - hs[-1]) / (hs.size - 1)
            if not (lo - slack <= res.fh <= hi + slack):
                continue
            if any(abs(res.fh - q.fh) < 1e-4 * (hs[0] - hs[-1]) and abs(res.pitch - q.pitch) < 1e-3 * abs(q.pitch)
                   for q in roots):
                continue
            roots.append(res)
    return SpacingScan(hs, g, pitch, roll, sorted(roots, key=lambda r: r.fh))


class _MomentCurve:
    """The moment balance M_p + T_p = 0, M_r + T_r = 0 at a given h_TEC as a continuation problem
    in λ = h_TEC (nm), x = (θL, φW) (nm of edge motion), residual scaled by (F0 L, F0 W)."""

    def __init__(self, ab, susp, added_height, p):
        self.ab, self.susp, self.added, self.p = ab, susp, added_height, p
        F0 = float(susp.preload)
        self.rs = np.array([F0 * ab.L, F0 * ab.W])
        self.xs = np.array([1e-9 / ab.L, 1e-9 / ab.W])     # (θ, φ) = xs * x
        self.g: dict = {}                                  # (λ, x) → the force residual F_tot − F0

    def attitude(self, x, lam) -> Attitude:
        return Attitude(float(lam) * 1e-9, float(x[0] * self.xs[0]), float(x[1] * self.xs[1]))

    def evaluate(self, x, lam, want_lam=False):
        b = self.ab.balance(self.attitude(x, lam), self.susp, self.added, self.p)
        self.p = b["sol"].p
        self.g[(float(lam), float(x[0]), float(x[1]))] = float(b["G"][0])
        J = b["J"]
        r = b["G"][1:] / self.rs
        Jx = J[1:, 1:] * self.xs[None, :] / self.rs[:, None]
        Jl = J[1:, 0] * 1e-9 / self.rs
        return r, Jx, Jl


def _trace_moment_curve(ab, susp, added_height, start, hs, tol, p_last=None, max_steps=None):
    """Pseudo-arclength trace (:func:`_arclength`) of the moment-balanced curve from ``start`` =
    (h, θ, φ, g) toward smaller h, through its folds, while h stays in the scan's range
    → [(h, θ, φ, g), ...] (the start excluded)."""
    prob = _MomentCurve(ab, susp, added_height, p_last)
    x0 = np.array([start[1], start[2]]) / prob.xs
    dh = float(hs[0] - hs[-1]) * 1e9 / (hs.size - 1)
    lo, hi = float(hs[-1]) * 1e9, float(hs[0]) * 1e9
    ys = _arclength(prob, x0, float(start[0]) * 1e9, lo - 1e-9 * dh, hi + 1e-9 * dh, -1.0, ds=0.5 * dh,
                    ds_min=1e-4 * dh, ds_max=dh, max_steps=max_steps or 6 * hs.size, tol=1e-2 * tol)
    out = []
    for x, lam in ys[1:]:
        gk = prob.g.get((float(lam), float(x[0]), float(x[1])))
        if gk is None:
            continue
        a = prob.attitude(x, lam)
        out.append((a.h_tec, a.pitch, a.roll, gk))
    return out


__all__ = ["SpacingScan", "equilibria_in_spacing"]
