"""Touch-down heater power search (spec §8.2).

The touch-down power is the smallest heater power at which the static minimum spacing reaches
the contact threshold (spec §8.2: zero spacing, or a configurable contact-onset value).  Given
an expensive, decreasing function ``f(power) -> minimum spacing`` (one coupled TFC solve per
call, reached by power continuation, :mod:`tfc.coupling.continuation`), :func:`find_touchdown`

1. brackets the crossing ``f = threshold``, starting from the values it already knows (a sweep's
   points and crash, ``known``; a known value is never recomputed): it checks
   ``f(lo) > threshold`` (moving ``lo`` down toward ``min_power`` if needed) and
   ``f(hi) <= threshold`` or a crash at ``hi`` (moving ``hi`` up by a growing step up to
   ``max_power``), and stops at a flying power within ``value_tol`` above the threshold
   (a step beyond it would only cost crashes near the end of the flying branch);
2. refines the bracket. With flying points on both sides: regula falsi with the Anderson–Björck
   weighting of an end kept twice (N. Anderson & Å. Björck, BIT 13:253, 1973; the Illinois factor
   1/2 of M. Dowell & P. Jarratt, BIT 11:168, 1971, where that factor is not positive). With a
   crash at the upper end (no contact model: the solver crashes as the spacing reaches zero):
   the crossing predicted from the spacing-vs-power curve of the flying points (inverse
   quadratic interpolation of P(f) on the last three, secant on two). Both are safeguarded by
   bisection (an unknown value, a prediction beyond the crash, or a bracket that failed to halve
   in three steps) and keep their points at least ``tol/2`` inside the bracket; the search stops
   when the bracket is narrower than the power tolerance or ``|f - threshold| <= value_tol``
   where that value also puts the power within ``tol`` of the crossing by the local slope
   (:func:`value_tolerance`): where the spacing falls slowly, 0.05 nm can be several mW.

The result is always a flying (evaluated, not crashed) power, with how the search ended
(:attr:`TouchdownResult.termination`: ``crossing``, ``fold``, ``crash-after-halving``).  Every
evaluation is cached and recorded.  A :class:`~tfc.errors.CrashError` raised by ``f`` (the
slider touched the disk with no contact model) counts as "at or past touch-down" when
``crash_is_contact`` is true.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

from ..errors import ConvergenceError, CrashError
from ..progress import progress

log = logging.getLogger(__name__)


class TouchdownNotFoundError(ConvergenceError):
    """No touch-down inside the allowed power range (or contact already at the minimum power)."""


@dataclass
class Evaluation:
    """One evaluation of the spacing function: power (W), value (m, ``None`` after a crash)."""

    power: float
    value: float | None
    crashed: bool = False

    def summary(self) -> dict[str, Any]:
        return {"power_mW": self.power * 1e3,
                "min_spacing_nm": None if self.value is None else self.value * 1e9,
                "crashed": self.crashed}


@dataclass
class TouchdownResult:
    """Outcome of :func:`find_touchdown`.

    Attributes
    ----------
    power : float
        Touch-down power (W): the smallest evaluated power with ``f <= threshold``, within
        ``tol`` of the crossing, or the evaluated power where ``|f - threshold| <= value_tol``
        stopped the search.
    value : float | None
        ``f(power)`` (m); ``None`` if that evaluation crashed.
    bracket : (float, float)
        Final bracket ``(P_lo, P_hi)`` with ``f(P_lo) > threshold >= f(P_hi)``; ``P_lo = P_hi``
        when the bracketing reached a flying power within ``value_tol`` above the threshold
        (never stepped past it).
    estimate : float
        Linear interpolation of the crossing inside the final bracket (W).
    evaluations : list of Evaluation
        Every call of ``f``, in order.
    iterations : int
        Refinement steps after bracketing.
    threshold : float
    termination : str
        How the search ended: ``"crossing"`` (flying points on both sides of the threshold, or
        the last flying point within ``value_tol`` of it / the crossing extrapolated from the
        flying points inside the final bracket), ``"fold"`` (the flying branch ends above the
        threshold with the spacing falling ever faster: a turning point) or
        ``"crash-after-halving"`` (the branch ends above the threshold without that signature).
        ``power`` is always a flying (evaluated, not crashed) power.
    """

    power: float
    value: float | None
    bracket: tuple[float, float]
    estimate: float
    evaluations: list[Evaluation] = field(default_factory=list)
    iterations: int = 0
    threshold: float = 0.0
    termination: str = "crossing"

    def summary(self) -> dict[str, Any]:
        return {
            "touchdown_power_mW": self.power * 1e3,
            "touchdown_estimate_mW": self.estimate * 1e3,
            "min_spacing_at_touchdown_nm": None if self.value is None else self.value * 1e9,
            "threshold_nm": self.threshold * 1e9,
            "bracket_low_mW": self.bracket[0] * 1e3,
            "bracket_high_mW": self.bracket[1] * 1e3,
            "evaluations": len(self.evaluations),
            "iterations": self.iterations,
            "termination": self.termination,
        }


def _shrink(f_new: float | None, f_old: float | None) -> float:
    """Anderson–Björck factor m = 1 − f_new/f_old for the end kept twice (0.5 if m <= 0 or
    unknown: the Illinois factor)."""
    if f_new is None or f_old is None or f_old == 0.0:
        return 0.5
    m = 1.0 - f_new / f_old
    return m if m > 0.0 else 0.5


def predict_crossing(pts: list[tuple[float, float]]) -> float | None:
    """Power where the spacing-vs-power curve through the flying points reaches the threshold:
    inverse quadratic interpolation P(φ) at φ = 0 on the last three points (secant on two),
    ``None`` when the points do not decrease."""
    pts = pts[-3:]
    if len(pts) < 2:
        return None
    P = [p for p, _ in pts]
    v = [x for _, x in pts]
    if any(v[k + 1] >= v[k] for k in range(len(v) - 1)):
        return None
    if len(pts) == 3:
        (p0, p1, p2), (f0, f1, f2) = P, v
        c = (p0 * f1 * f2 / ((f0 - f1) * (f0 - f2)) + p1 * f0 * f2 / ((f1 - f0) * (f1 - f2))
             + p2 * f0 * f1 / ((f2 - f0) * (f2 - f1)))
        lin = P[-1] + v[-1] * (P[-1] - P[-2]) / (v[-2] - v[-1])
        # trust the quadratic only when it agrees with the secant on the side of the last point
        if math.isfinite(c) and c > P[-1] and abs(c - lin) <= 0.5 * (lin - P[-1]):
            return c
        return lin
    return P[-1] + v[-1] * (P[-1] - P[-2]) / (v[-2] - v[-1])


def _slope(pts: list[tuple[float, float]]) -> float | None:
    """−dφ/dP of the last two flying points (> 0 for a decreasing curve)."""
    if len(pts) < 2 or pts[-1][0] == pts[-2][0]:
        return None
    s = -(pts[-1][1] - pts[-2][1]) / (pts[-1][0] - pts[-2][0])
    return s if s > 0 else None


def value_tolerance(value_tol: float | None, tol: float, power: float,
                    points: Mapping[float, float | None]) -> float | None:
    r"""The spacing tolerance that stops a search at ``power``.

    ``value_tol``, lowered to ``s · tol`` where the spacing falls slowly there, so that a stop on
    the value never reports a power farther than the power tolerance from the crossing:

    .. math:: |f(P) - f_{th}| \le \min(\text{value\_tol},\; s\,\text{tol}),\qquad
              s = \left|\frac{f(P) - f(Q)}{P - Q}\right|,

    with ``Q`` the evaluated flying power nearest to ``P`` (the local secant slope; ``points``:
    power → value, ``None`` for a crash). ``value_tol`` itself where no second point is known.
    Near 1 nm the minimum spacing falls only ~0.03 nm/mW (docs/tfc_loop.md): a fixed 0.05 nm
    would stop up to ~2 mW from the crossing whatever the power tolerance asks.
    """
    if value_tol is None:
        return None
    v = points.get(power)
    others = [(abs(q - power), q) for q, w in points.items() if w is not None and q != power]
    if v is None or not others:
        return value_tol
    q = min(others)[1]
    return min(value_tol, abs((v - points[q]) / (power - q)) * tol)


FOLD_STEEPENING = 3.0  #: last-secant slope / mean slope above which the branch end is a fold


def _steepening(pts: list[tuple[float, float]]) -> bool:
    """The spacing falls ``FOLD_STEEPENING`` times faster at the branch end than on average:
    the signature of a turning point (vertical tangent of power vs spacing)."""
    s = _slope(pts)
    if s is None or len(pts) < 3 or pts[-1][0] == pts[0][0]:
        return False
    mean = -(pts[-1][1] - pts[0][1]) / (pts[-1][0] - pts[0][0])
    return mean > 0 and s > FOLD_STEEPENING * mean


def find_touchdown(f: Callable[[float], float], lo: float, hi: float, *, threshold: float = 0.0,
                   tol: float = 1e-4, value_tol: float | None = None, max_iter: int = 40,
                   bracket_step: float | None = None, growth: float = 2.0,
                   max_power: float | None = None, min_power: float = 0.0,
                   crash_is_contact: bool = True, what: str = "touch-down search",
                   logger: logging.Logger | None = None,
                   known: Mapping[float, float | None] | None = None) -> TouchdownResult:
    """Heater power where the minimum spacing ``f(power)`` falls to ``threshold`` (spec §8.2).

    Parameters
    ----------
    f : callable ``power (W) -> minimum spacing (m)``
        Decreasing in power; expensive (each call is cached).
    lo, hi : float
        Initial bracket guess (W), ``min_power <= lo < hi``.
    threshold : float
        Contact criterion on the minimum spacing (m), default 0.
    tol : float
        Power tolerance (W), default 1e-4 W = 0.1 mW: the final bracket is narrower than this.
    value_tol : float, optional
        Also stop when ``|f - threshold| <= value_tol`` (m), lowered where the spacing falls so
        slowly that this would be more than ``tol`` from the crossing (:func:`value_tolerance`).
    max_iter : int
        Maximum refinement steps (bracketing steps are limited by ``max_power``).
    bracket_step : float, optional
        First expansion step (W); default ``hi - lo``.  Steps grow by ``growth``.
    max_power : float, optional
        Largest power tried (W); default ``10 * hi``.
    min_power : float
        Smallest power tried when moving ``lo`` down (W), default 0.
    crash_is_contact : bool
        Treat a :class:`~tfc.errors.CrashError` from ``f`` as ``f <= threshold``.
    known : mapping power -> value or None, optional
        Values of ``f`` known without calling it (``None``: a crash), e.g. a sweep's points and
        the intermediate points of a continuation. The mapping is re-read before every step, so
        points that ``f`` adds on its way (continuation steps) tighten the bracket too.

    Raises
    ------
    TouchdownNotFoundError
        No crossing in ``[min_power, max_power]`` (a :class:`~tfc.errors.ConvergenceError`
        subclass, with the evaluations as history).
    ConvergenceError
        The bracket did not shrink to ``tol`` within ``max_iter`` steps.
    """
    lo, hi = float(lo), float(hi)
    if not (math.isfinite(lo) and math.isfinite(hi) and min_power <= lo < hi):
        raise ValueError(f"need min_power <= lo < hi, got lo={lo!r}, hi={hi!r}, "
                         f"min_power={min_power!r}")
    if not (tol > 0 and math.isfinite(tol)):
        raise ValueError(f"tol must be > 0, got {tol!r}")
    if growth < 1.0:
        raise ValueError(f"growth must be >= 1, got {growth!r}")
    max_power = 10.0 * hi if max_power is None else float(max_power)
    if max_power < hi:
        raise ValueError(f"max_power ({max_power}) must be >= hi ({hi})")
    step = float(bracket_step) if bracket_step is not None else hi - lo
    if not step > 0:
        raise ValueError(f"bracket_step must be > 0, got {bracket_step!r}")
    logger = logger or log
    cache: dict[float, Evaluation] = {}
    evaluations: list[Evaluation] = []

    def refresh() -> None:
        """Merge the externally known values (never call f where the value is known)."""
        for p, v in (known or {}).items():
            p = float(p)
            if p not in cache:
                ev = Evaluation(p, None if v is None else float(v), crashed=v is None)
                cache[p] = ev
                evaluations.append(ev)

    def flying_above() -> list[tuple[float, float]]:
        """(power, f - threshold) of the flying evaluations above the threshold, by power."""
        return sorted((e.power, e.value - threshold) for e in cache.values()
                      if e.value is not None and e.value - threshold > 0.0)

    def tighten(a, fa, b, fb):
        """The narrowest bracket the known values give: a the largest power above threshold
        below b, b the smallest power at/past it (or crashed) above a."""
        for e in cache.values():
            v = None if e.value is None else e.value - threshold
            if v is not None and v > 0.0 and a < e.power < b:
                a, fa = e.power, v
        for e in cache.values():
            v = None if e.value is None else e.value - threshold
            if (v is None or v <= 0.0) and a < e.power < b:
                b, fb = e.power, v
        return a, fa, b, fb

    refresh()

    with progress(what, logger=logger) as prog:
        def phi(p: float) -> float | None:
            """f(p) - threshold (cached); None when f crashed (treated as <= 0)."""
            if p in cache:
                ev = cache[p]
            else:
                try:
                    v = float(f(p))
                    if not math.isfinite(v):
                        raise ValueError(f"{what}: f({p!r}) returned {v!r}")
                    ev = Evaluation(p, v)
                except CrashError:
                    if not crash_is_contact:
                        raise
                    ev = Evaluation(p, None, crashed=True)
                cache[p] = ev
                evaluations.append(ev)
                shown = "crash" if ev.value is None else f"{ev.value * 1e9:.4f} nm"
                prog.step(f"P={p * 1e3:.4f} mW: min spacing {shown}")
            return None if ev.value is None else ev.value - threshold

        def hist() -> list[dict]:
            return [e.summary() for e in evaluations]

        def below(v: float | None) -> bool:
            return v is None or v <= 0.0

        # ---- bracket ----------------------------------------------------------------------
        f_lo = phi(lo)
        refresh()
        down = step
        while below(f_lo):
            if lo <= min_power:
                raise TouchdownNotFoundError(what, hist(), f"the minimum spacing is already at "
                                             f"or below the threshold at the minimum power "
                                             f"{min_power * 1e3:g} mW")
            hi = lo
            lo = max(min_power, lo - down)
            down *= growth
            f_lo = phi(lo)
        def close_enough(p: float, v: float | None) -> bool:
            """``v = f(p) - threshold`` is within the value tolerance at ``p``."""
            if value_tol is None or v is None:
                return False
            return abs(v) <= value_tolerance(value_tol, tol, p, {e.power: e.value for e in cache.values()})

        f_hi = phi(hi)
        while not below(f_hi):
            if close_enough(hi, f_hi):
                break    # flies within the value tolerance of the threshold: no step past it
            if hi >= max_power:
                raise TouchdownNotFoundError(what, hist(), f"no touch-down up to the maximum power "
                                             f"{max_power * 1e3:g} mW (minimum spacing there "
                                             f"{(f_hi + threshold) * 1e9:.4g} nm)")
            lo, f_lo = hi, f_hi
            hi = min(max_power, hi + step)
            step *= growth
            f_hi = phi(hi)
            refresh()
        if below(f_hi):
            lo, f_lo, hi, f_hi = tighten(lo, f_lo, hi, f_hi)
        else:   # the expansion stopped at a flying power within value_tol: a bracket of width 0
            lo, f_lo = hi, f_hi

        # ---- refine ---------------------------------------------------------------------------
        # a: the largest power above the threshold; b: the smallest power at or past it, a
        # flying point (f <= threshold) or a crash. Flying on both sides: Anderson-Björck regula
        # falsi. A crash at b: the crossing is predicted from the flying points above the
        # threshold (inverse quadratic / secant in f, spec §8.2), safeguarded by bisection.
        a, fa, b, fb = lo, f_lo, hi, f_hi   # fa > 0 >= fb (fb None: crashed)
        assert fa is not None
        side = 0            # which end was kept in the last step (+1: a, -1: b)
        fa_w, fb_w = fa, fb  # Illinois-weighted end values
        widths = [b - a]
        it = 0
        chosen: float | None = None

        while b - a > tol:
            if close_enough(b, fb):
                chosen = b
                break
            if fb is None and close_enough(a, fa):
                chosen = a     # approached from the flying side, within the value tolerance
                break
            if it >= max_iter:
                raise ConvergenceError(what, hist(), f"bracket [{a * 1e3:.4f}, {b * 1e3:.4f}] mW "
                                       f"still wider than {tol * 1e3:g} mW after {max_iter} steps")
            it += 1
            refresh()
            w = b - a
            margin = min(0.5 * tol, 0.25 * w)
            stuck = len(widths) >= 4 and widths[-1] > 0.5 * widths[-4]
            c = None
            if fb is not None:
                if fb_w is not None and fa_w is not None and fa_w != fb_w:
                    c = b - fb_w * (b - a) / (fb_w - fa_w)
            else:
                c = predict_crossing([(p, v) for p, v in flying_above() if p <= a])
                if c is not None and c >= b - margin:
                    c = None   # predicted beyond the crash: bisect toward it
            if c is None or not math.isfinite(c) or stuck:
                c = 0.5 * (a + b)
                bisect = True
            else:
                # keep the secant point at least tol/2 inside the bracket, so that a point next
                # to an end closes the bracket from the other side on the following step
                c = min(max(c, a + margin), b - margin)
                bisect = False
            fc = phi(c)
            refresh()
            if below(fc):
                if not bisect and side == -1 and fa_w is not None and fb is not None:
                    fa_w *= _shrink(fc, fb)   # the a end was kept twice in a row
                b, fb = c, fc
                fb_w = fc
                side = -1 if not bisect else 0
                if bisect:
                    fa_w = fa
            else:
                if not bisect and side == 1 and fb_w is not None:
                    fb_w *= _shrink(fc, fa)
                a, fa = c, fc
                fa_w = fc
                side = 1 if not bisect else 0
                if bisect:
                    fb_w = fb
            a, fa, b, fb = tighten(a, fa, b, fb)
            widths.append(b - a)
            if close_enough(c, fc) and (fc is not None and (fc <= 0.0 or fb is None)):
                chosen = c   # within the value tolerance of the threshold
                break

    flying_pts = [(p, v) for p, v in flying_above() if p <= a]
    if fb is not None:
        termination = "crossing"
        estimate = b - fb * (b - a) / (fb - fa) if fa != fb else 0.5 * (a + b)
        estimate = min(max(estimate, a), b)
        power = b if chosen is None else chosen
    else:
        # never report a crash: the touch-down is the last flying power of the bracket
        power = a
        slope = _slope(flying_pts)
        estimate = a + fa / slope if slope else a
        if close_enough(a, fa) or estimate <= b:
            termination = "crossing"     # the extrapolated crossing lies inside the final bracket
        elif _steepening(flying_pts):
            termination = "fold"         # the flying branch turns before it reaches the threshold
        else:
            termination = "crash-after-halving"
    ev = cache[power]
    # the caller states the power it reports; this line states how the search ended
    logger.info("%s ended by %s: bracket %.4f-%.4f mW, crossing estimate %.4f mW, %d evaluations",
                what, termination, a * 1e3, b * 1e3, estimate * 1e3, len(evaluations))
    return TouchdownResult(power=power, value=ev.value, bracket=(a, b), estimate=estimate,
                           evaluations=evaluations, iterations=it, threshold=threshold,
                           termination=termination)
