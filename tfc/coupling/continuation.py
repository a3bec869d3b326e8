"""Power continuation of the coupled TFC loop: every power reached from the nearest converged one.

A coupled equilibrium at heater power P is found by the fixed-point loop of
:class:`~tfc.coupling.loop.CoupledTFC`, started from a converged neighbour. Started too far away
(a cold start at 35 mW, or 40 mW from 30 mW near touch-down) the first air-bearing solve on the
neighbour's attitude with the new, larger protrusion can crash although a flying equilibrium
exists: the equilibrium at 40 mW is reached from 39.92 mW. :class:`PowerPath` therefore

1. starts from the converged power nearest to the target (the unheated state, solved first, when
   none exists yet),
2. steps toward the target, and on a crash (:class:`~tfc.errors.CrashError`) or a coupling that
   does not converge halves the step and retries from the last converged point; after a success
   it keeps the step (at most the remaining distance), so that next to the end of the flying
   branch the steps shrink toward it as in a bisection,
3. gives up after ``max_failures`` failures in a row or when the step falls below ``min_step``, and
   then records the power that failed and the converged power it was started from, so that it
   is never solved again from there: a later request at or above it fails at once unless a
   converged point closer to it exists by then.

Every converged point, the intermediate ones included, is kept in :attr:`PowerPath.points`;
every failure in :attr:`PowerPath.failures`. Workflows over powers (touch-down, heat-model
comparison, protrusion export, power sweeps) use one path per case and heat model.
"""
from __future__ import annotations

import itertools
import logging
import math
from dataclasses import dataclass
from typing import Any, Callable, Iterator, Mapping

from ..errors import ConvergenceError, CrashError

log = logging.getLogger(__name__)


class PowerUnreachableError(CrashError):
    """No flying equilibrium was reached at a power after step halving (or a known failure).

    Attributes
    ----------
    power : float
        The requested power (W).
    failed_power : float
        The smallest power that failed on the way (W).
    reached : float | None
        The largest converged power on the way (W), ``None`` if none.
    reason : str
        ``"crash"`` or ``"no convergence"``.
    """

    def __init__(self, message: str, *, power: float, failed_power: float, reached: float | None,
                 reason: str, history: list | None = None):
        super().__init__(message, history)
        self.power, self.failed_power, self.reached, self.reason = power, failed_power, reached, reason


@dataclass
class Failure:
    """A power where the loop failed after halving: ``reason`` "crash" or "no convergence"."""

    power: float
    reason: str
    message: str
    reached: float | None

    def summary(self) -> dict[str, Any]:
        return {"power_mW": self.power * 1e3, "reason": self.reason, "message": self.message,
                "reached_mW": None if self.reached is None else self.reached * 1e3}


class PowerPath:
    """Converged equilibria of one case and heat model along the heater power.

    Parameters
    ----------
    model : CoupledTFC
    heat_options : HeatOptions, optional
        Heat model of this path (default: the case's).
    max_failures : int
        Failed steps in a row allowed before a request gives up (each halves the step).
    min_step : float
        Smallest continuation step (W); a failure at a smaller step ends the request.
    start_power : float
        Power solved first (cold) when the path is empty (W), default 0.
    """

    def __init__(self, model, heat_options=None, *, max_failures: int = 6, min_step: float = 5e-5,
                 start_power: float = 0.0):
        if max_failures < 0:
            raise ValueError(f"max_failures must be >= 0, got {max_failures!r}")
        if not (min_step > 0 and math.isfinite(min_step)):
            raise ValueError(f"min_step must be > 0, got {min_step!r}")
        self.model = model
        self.heat_options = heat_options
        self.max_failures = int(max_failures)
        self.min_step = float(min_step)
        self.start_power = float(start_power)
        self.points: dict[float, Any] = {}
        self.failures: dict[float, Failure] = {}
        self.solves = 0

    # ---------------------------------------------------------------------------------------
    def nearest(self, power: float):
        """The converged point nearest in power (the lower one on a tie), ``None`` if none."""
        if not self.points:
            return None
        P = min(self.points, key=lambda q: (abs(q - power), q))
        return self.points[P]

    def known_failure(self, power: float) -> Failure | None:
        """A recorded failure at or below ``power`` that would be started from the same converged
        point again (none converged since between its start and ``power``): not solved again."""
        for F in sorted(self.failures):
            fl = self.failures[F]
            start = -math.inf if fl.reached is None else fl.reached
            if F <= power and not any(start < q <= power for q in self.points):
                return fl
        return None

    def flying(self) -> list:
        """Converged points sorted by power."""
        return [self.points[P] for P in sorted(self.points)]

    def _equilibrium(self, power: float, warm):
        """The equilibrium at ``power`` from ``warm``, with the converged point next nearest to
        ``power`` as the second point of the loop's linear start predictor
        (:meth:`~tfc.coupling.loop.CoupledTFC.equilibrium`)."""
        self.solves += 1
        if warm is None:
            return self.model.equilibrium(power, None, heat_options=self.heat_options)
        others = [q for q in self.points if q != warm.power]
        second = self.points[min(others, key=lambda q: (abs(q - power), q))] if others else None
        return self.model.equilibrium(power, warm, heat_options=self.heat_options, predict_from=second)

    def solve(self, power: float):
        """Converged :class:`~tfc.coupling.loop.TFCPoint` at ``power`` (W), by continuation.

        Raises
        ------
        PowerUnreachableError
            After halving (or at once for a recorded failure); a
            :class:`~tfc.errors.CrashError`, so callers that treat a crash as contact keep
            working.
        """
        power = float(power)
        if power in self.points:
            return self.points[power]
        known = self.known_failure(power)
        if known is not None:
            raise PowerUnreachableError(
                f"{power * 1e3:.4g} mW: no flying equilibrium (known {known.reason} at "
                f"{known.power * 1e3:.4g} mW after step halving)", power=power, failed_power=known.power,
                reached=known.reached, reason=known.reason)
        if not self.points and power != self.start_power:
            self.solve(self.start_power)
        cur = self.nearest(power)
        if cur is None:    # power is the start power: a cold start
            try:
                pt = self._equilibrium(power, None)
            except ConvergenceError as exc:   # CrashError is not one: caught below
                raise self._fail(power, power, None, "no convergence", exc) from exc
            except CrashError as exc:
                raise self._fail(power, power, None, "crash", exc) from exc
            self.points[power] = pt
            return pt
        step = power - cur.power
        failures = 0
        while True:
            q = power if abs(power - cur.power) <= abs(step) else cur.power + step
            try:
                pt = self._equilibrium(q, cur)
            except (CrashError, ConvergenceError) as exc:
                reason = "crash" if isinstance(exc, CrashError) else "no convergence"
                failures += 1
                if failures > self.max_failures or abs(step) / 2 < self.min_step:
                    raise self._fail(power, q, cur.power, reason, exc) from exc
                log.info("P = %.4g mW from %.4g mW: %s; halving the step to %.4g mW", q * 1e3,
                         cur.power * 1e3, reason, abs(step) * 0.5e3)
                step *= 0.5
                continue
            self.points[q] = pt
            cur = pt
            if q == power:
                return pt
            failures = 0   # the step that worked is kept (clipped to the remaining distance above)

    def _fail(self, power: float, failed: float, reached: float | None, reason: str,
              exc: Exception) -> PowerUnreachableError:
        self.failures[failed] = Failure(failed, reason, str(exc).splitlines()[0], reached)
        msg = (f"{power * 1e3:.4g} mW: no flying equilibrium ({reason} at {failed * 1e3:.4g} mW"
               + ("" if reached is None else f", last converged {reached * 1e3:.4g} mW") + " after step halving)")
        log.info("%s", msg)
        return PowerUnreachableError(msg, power=power, failed_power=failed, reached=reached, reason=reason,
                                     history=getattr(exc, "history", None))


class PathValues(Mapping):
    """Live mapping power → ``measure(point)`` of a path's converged points, ``None`` at its
    failures (the ``known`` values of :func:`~tfc.coupling.touchdown.find_touchdown`)."""

    def __init__(self, path: PowerPath, measure: Callable[[Any], float]):
        self.path, self.measure = path, measure

    def _items(self) -> dict[float, float | None]:
        out: dict[float, float | None] = {P: None for P in self.path.failures}
        out.update({P: float(self.measure(pt)) for P, pt in self.path.points.items()})
        return out

    def __getitem__(self, power: float) -> float | None:
        return self._items()[power]

    def __iter__(self) -> Iterator[float]:
        return iter(self._items())

    def __len__(self) -> int:
        return len(self._items())


@dataclass
class ScanCrossing:
    """Where a dense power scan crosses the threshold (:func:`scan_crossing`).

    Attributes
    ----------
    power : float | None
        Crossing power (W): linear interpolation of ``measure`` between the last scan point above
        the threshold and the first one at or below it; ``None`` when the flying branch ends
        (crash after halving) above the threshold.
    last_flying : float
        Largest converged power of the scan above the threshold (W), whose value is
        ``last_value`` (m).
    ended_by : str
        ``"crossing"`` or the failure reason at the branch end (``"crash"``, ``"no convergence"``).
    points : list of (power W, value m)
        Every converged point of the scan (the continuation's intermediate ones included).
    """

    power: float | None
    last_flying: float
    last_value: float
    ended_by: str
    points: list


def scan_crossing(path: PowerPath, step: float, max_power: float, measure: Callable[[Any], float],
                  threshold: float = 0.0, refine: int = 5) -> ScanCrossing:
    """Dense power scan ``0, step, 2·step, …`` along ``path`` (each point from the previous one,
    halving on a crash) until ``measure`` reaches ``threshold`` or the branch ends: the reference
    a touch-down search is checked against (issue #13 verification).

    The interval that brackets the crossing is scanned again at ``step / refine`` (from its
    lower end), and the crossing interpolated linearly in power between the two points that
    bracket it: the chord error, ∝ curvature × (step/refine)², is then negligible (femto-tfc at
    97², a 10 mW step unrefined: 0.4 mW on 63 mW). Near a branch end the continuation's halved
    steps are scan points too, so the last interval there is as fine as ``path.min_step``.
    """
    if not step > 0:
        raise ValueError(f"step must be > 0, got {step!r}")
    ended_by = "crossing"
    k = 0
    while True:
        P = min(k * step, max_power)
        try:
            pt = path.solve(P)
        except PowerUnreachableError as exc:
            ended_by = exc.reason
            break
        if measure(pt) <= threshold:
            lo = (k - 1) * step
            for j in range(1, refine if k > 0 else 0):   # the crossing interval at step / refine
                q = lo + j * step / refine
                try:
                    if measure(path.solve(q)) <= threshold:
                        break
                except PowerUnreachableError:
                    break
            break
        if P >= max_power:
            break
        k += 1
    pts = sorted((q, float(measure(p))) for q, p in path.points.items())
    crossing = None
    for (p0, v0), (p1, v1) in itertools.pairwise(pts):
        if v0 > threshold >= v1:
            crossing = p0 + (v0 - threshold) * (p1 - p0) / (v0 - v1)
            break
    above = [(q, v) for q, v in pts if v > threshold]
    last = above[-1] if above else pts[-1]
    return ScanCrossing(crossing, last[0], last[1], ended_by if crossing is None else "crossing", pts)
