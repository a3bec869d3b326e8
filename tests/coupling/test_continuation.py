"""Power continuation (tfc.coupling.continuation): nearest start, step halving, known failures."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from tfc.coupling.continuation import PathValues, PowerPath, PowerUnreachableError
from tfc.errors import ConvergenceError, CrashError


@dataclass
class _Point:
    power: float
    start: float | None


class _Model:
    """A loop that crashes when started more than `reach` W away, and beyond `end` W always."""

    def __init__(self, reach=0.008, end=0.05, stall=None):
        self.reach, self.end, self.stall, self.calls = reach, end, stall, []

    def equilibrium(self, power, warm=None, heat_options=None, predict_from=None):
        start = 0.0 if warm is None else warm.power
        self.calls.append((power, start))
        if power > self.end:
            raise CrashError("spacing <= 0")
        if self.stall is not None and abs(power - self.stall) < 1e-12:
            raise ConvergenceError("TFC coupling", [1.0, 0.5], "stalled")
        if abs(power - start) > self.reach:
            raise CrashError("first attitude solve crashed")
        return _Point(power, None if warm is None else warm.power)


def test_cold_start_far_away_reached_by_halving_from_zero():
    m = _Model()
    path = PowerPath(m)
    pt = path.solve(0.035)
    assert pt.power == 0.035
    assert 0.0 in path.points            # the unheated state first
    assert all(abs(b - a) <= m.reach for a, b in zip(sorted(path.points), sorted(path.points)[1:]))
    # a second request starts from the nearest converged power
    path.solve(0.04)
    assert m.calls[-1] == (0.04, 0.035)


def test_crash_after_halving_is_recorded_and_never_solved_again():
    m = _Model(end=0.045)
    path = PowerPath(m, min_step=1e-4)
    path.solve(0.04)
    with pytest.raises(PowerUnreachableError) as e:
        path.solve(0.05)
    assert isinstance(e.value, CrashError) and e.value.reason == "crash"
    assert 0.045 < e.value.failed_power <= 0.045 + 2e-4 and e.value.reached <= 0.045
    n = len(m.calls)
    with pytest.raises(PowerUnreachableError, match="known crash"):
        path.solve(0.06)
    assert len(m.calls) == n             # the known failure is not re-solved
    values = PathValues(path, lambda p: 1.0)
    assert values[e.value.failed_power] is None and values[0.04] == 1.0


def test_non_convergence_halves_too():
    class Stalling(_Model):
        def equilibrium(self, power, warm=None, heat_options=None, predict_from=None):
            if warm is not None and power - warm.power > 0.01:
                self.calls.append((power, warm.power))
                raise ConvergenceError("TFC coupling", [1.0, 0.5], "stalled")
            return super().equilibrium(power, warm, heat_options)

    m = Stalling(reach=1.0)
    path = PowerPath(m)
    assert path.solve(0.03).power == 0.03
    assert (0.03, 0.0) in m.calls and (0.015, 0.0) in m.calls


def test_bad_arguments():
    with pytest.raises(ValueError):
        PowerPath(_Model(), min_step=0.0)
    with pytest.raises(ValueError):
        PowerPath(_Model(), max_failures=-1)


def test_a_failure_is_retried_only_from_a_closer_start():
    """A crash of a too-long step (reach 8 mW) is not a property of the branch: once a closer
    point has converged the same power is tried again from there; from the same start, never."""
    m = _Model(reach=0.008, end=1.0)
    path = PowerPath(m, max_failures=0)          # no halving: the first failure is final
    path.solve(0.0)
    with pytest.raises(PowerUnreachableError):
        path.solve(0.02)
    n = len(m.calls)
    with pytest.raises(PowerUnreachableError, match="known crash"):
        path.solve(0.03)                          # would start from 0 mW again
    assert len(m.calls) == n
    path.solve(0.006)
    path.solve(0.012)
    assert path.solve(0.02).power == 0.02         # from 12 mW it is reachable


def test_steps_shrink_toward_the_end_of_the_branch():
    m = _Model(reach=1.0, end=0.0432)
    path = PowerPath(m, min_step=5e-5)
    path.solve(0.04)
    with pytest.raises(PowerUnreachableError) as e:
        path.solve(0.05)
    # the last converged power is within two minimum steps of the end of the branch
    assert 0.0432 - 1e-4 <= e.value.reached <= 0.0432 < e.value.failed_power <= 0.0432 + 1e-4


def test_scan_crossing_refines_the_crossing_interval():
    """A convex spacing curve s(P) = 10 nm · exp(−P/30 mW): its 1 nm crossing at 30 ln 10 mW
    = 69.08 mW; a 10 mW scan refined 5× interpolates it to the chord error of a 2 mW interval."""
    import math

    from tfc.coupling.continuation import scan_crossing

    path = PowerPath(_Model(reach=0.011, end=1.0))
    s = lambda pt: 10e-9 * math.exp(-pt.power / 0.030)   # noqa: E731
    exact = 0.030 * math.log(10.0)
    coarse = scan_crossing(PowerPath(_Model(reach=0.011, end=1.0)), 0.010, 0.2, s, 1e-9, refine=1)
    fine = scan_crossing(path, 0.010, 0.2, s, 1e-9)
    assert coarse.ended_by == fine.ended_by == "crossing"
    assert abs(fine.power - exact) < 0.2 * abs(coarse.power - exact) and abs(fine.power - exact) < 2e-5
    assert sorted(path.points) == pytest.approx(sorted([0.01 * k for k in range(8)] + [0.062, 0.064, 0.066, 0.068]))
    # a branch that ends above the threshold: no crossing, the last flying power is reported
    end = scan_crossing(PowerPath(_Model(reach=0.011, end=0.045), min_step=1e-4), 0.010, 0.2, s, 1e-9)
    assert end.power is None and end.ended_by == "crash" and 0.044 < end.last_flying <= 0.045


def test_linear_start_predictor_of_the_coupled_loop():
    """The start of a power between or beyond two converged ones lies on their line; beyond one
    step of extrapolation (or at equal powers) it is the nearest point's state."""
    from types import SimpleNamespace

    from tfc.coupling.loop import _predicted_start

    def point(P, fh, a):
        return SimpleNamespace(power=P, protrusion=np.full((3, 3), a),
                               static=SimpleNamespace(fh=fh, pitch=100e-6 + P * 1e-3, roll=-2e-6))

    p1, p2 = point(0.03, 3e-9, 9e-9), point(0.02, 4.5e-9, 7e-9)
    att, a0 = _predicted_start(0.04, p1, p2)          # one step beyond: extrapolated
    assert att.h_tec == pytest.approx(1.5e-9) and np.allclose(a0, 11e-9)
    assert att.pitch == pytest.approx(100e-6 + 0.04e-3)
    att, a0 = _predicted_start(0.025, p1, p2)         # between: interpolated
    assert att.h_tec == pytest.approx(3.75e-9) and np.allclose(a0, 8e-9)
    att, a0 = _predicted_start(0.05, p1, p2)          # two steps beyond: the nearest point
    assert att.h_tec == 3e-9 and np.allclose(a0, 9e-9)
    att, a0 = _predicted_start(0.04, p1, point(0.03, 1e-9, 1e-9))
    assert att.h_tec == 3e-9 and np.allclose(a0, 9e-9)
