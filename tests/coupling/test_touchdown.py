"""Touch-down power search (tfc.coupling.touchdown, spec §8.2)."""
from __future__ import annotations

import math

import pytest

from tfc.coupling import TouchdownNotFoundError, find_touchdown
from tfc.coupling.touchdown import value_tolerance
from tfc.errors import ConvergenceError, CrashError


class Counted:
    """An 'expensive' spacing function that counts its calls."""

    def __init__(self, fn):
        self.fn, self.calls = fn, []

    def __call__(self, p):
        self.calls.append(p)
        return self.fn(p)


def linear(p):           # 10 nm at 0 W, -0.1 nm per mW: touch-down at 100 mW
    return 10e-9 - 0.1e-9 * (p / 1e-3)


def saturating(p):       # convex, decreasing: FH = 12 nm * exp(-P / 60 mW) - 2 nm
    return 12e-9 * math.exp(-p / 0.060) - 2e-9


P_SAT = 0.060 * math.log(6.0)   # exact root of `saturating`


def test_linear_root_within_power_tolerance():
    f = Counted(linear)
    res = find_touchdown(f, 0.05, 0.15, tol=1e-4)
    lo, hi = res.bracket
    assert hi - lo <= 1e-4 and lo <= 0.1 <= hi
    assert abs(res.power - 0.1) <= 1e-4
    assert res.value == linear(res.power) and res.value <= 0.0
    assert abs(res.value) <= 0.1e-9 * 0.1 + 1e-18        # f within slope * tol of threshold
    assert res.estimate == pytest.approx(0.1, abs=1e-9)
    assert len(f.calls) == len(set(f.calls)) == len(res.evaluations)   # cached: no repeats
    assert len(f.calls) <= 5          # exact secant on a line, then one step across it


def test_convex_function_and_threshold():
    f = Counted(saturating)
    res = find_touchdown(f, 0.0, 0.2, tol=1e-5)
    assert abs(res.power - P_SAT) <= 1e-5 and res.value <= 0.0
    # Anderson-Bjorck regula falsi: fewer calls than bisection (2 + log2(0.2 / 1e-5) = 17)
    assert len(res.evaluations) <= 12
    # non-zero threshold (contact onset at 1 nm)
    root = 0.060 * math.log(12.0 / 3.0)
    res = find_touchdown(saturating, 0.0, 0.2, threshold=1e-9, tol=1e-5)
    assert abs(res.power - root) <= 1e-5 and res.value <= 1e-9
    assert res.summary()["threshold_nm"] == pytest.approx(1.0)


def test_bracket_expansion_upward():
    f = Counted(linear)
    res = find_touchdown(f, 0.0, 0.02, bracket_step=0.01, tol=1e-4)
    assert abs(res.power - 0.1) <= 1e-4
    # powers tried while bracketing: 0, 0.02, 0.03, 0.05, 0.09, 0.17
    assert f.calls[:6] == pytest.approx([0.0, 0.02, 0.03, 0.05, 0.09, 0.17])


def test_bracket_moves_down_when_lo_already_touches():
    res = find_touchdown(linear, 0.15, 0.2, tol=1e-4)
    assert abs(res.power - 0.1) <= 1e-4
    assert res.bracket[0] < 0.1 <= res.bracket[1]


def test_no_touchdown_below_max_power():
    with pytest.raises(TouchdownNotFoundError, match="maximum power 300 mW") as e:
        find_touchdown(lambda p: 5e-9, 0.0, 0.05, max_power=0.3)
    assert isinstance(e.value, ConvergenceError) and e.value.history
    assert e.value.history[-1]["power_mW"] == pytest.approx(300.0)


def test_contact_already_at_zero_power():
    with pytest.raises(TouchdownNotFoundError, match="minimum power"):
        find_touchdown(lambda p: -1e-9, 0.0, 0.05)


def test_crash_counts_as_contact():
    def f(p):
        if p > 0.1:
            raise CrashError("spacing <= 0")
        return linear(p)

    res = find_touchdown(f, 0.0, 0.3, tol=1e-4)
    assert 0.1 - 1e-4 <= res.power <= 0.1 + 1e-4
    assert any(e.crashed for e in res.evaluations)
    with pytest.raises(CrashError):
        find_touchdown(f, 0.0, 0.3, crash_is_contact=False)


def test_value_tolerance_stops_early():
    res = find_touchdown(linear, 0.0, 0.3, tol=1e-9, value_tol=0.05e-9)
    assert abs(res.value) <= 0.05e-9


def test_max_iter_exhausted():
    with pytest.raises(ConvergenceError, match="still wider"):
        find_touchdown(saturating, 0.0, 0.2, tol=1e-12, max_iter=3)


def test_step_function_uses_bisection_safeguard():
    # a discontinuous drop (e.g. a contact snap) at 77 mW: secant points are useless
    res = find_touchdown(lambda p: 5e-9 if p < 0.077 else -3e-9, 0.0, 0.2, tol=1e-4)
    assert abs(res.power - 0.077) <= 1e-4
    assert len(res.evaluations) < 30


def test_bad_arguments():
    with pytest.raises(ValueError):
        find_touchdown(linear, 0.2, 0.1)
    with pytest.raises(ValueError):
        find_touchdown(linear, 0.0, 0.1, tol=0.0)
    with pytest.raises(ValueError):
        find_touchdown(lambda p: float("nan"), 0.0, 0.1)


def test_crash_past_the_crossing_is_approached_from_the_flying_side():
    """No flying point below the threshold (the solver crashes at spacing <= 0, as without a
    contact model): the reported power flies, within the value tolerance, termination crossing."""
    f = Counted(lambda p: (_ for _ in ()).throw(CrashError("spacing <= 0")) if linear(p) <= 0 else linear(p))
    res = find_touchdown(f, 0.0, 0.3, tol=1e-4, value_tol=0.05e-9)
    assert res.termination == "crossing"
    assert res.value is not None and 0.0 < res.value <= 0.05e-9
    assert res.estimate == pytest.approx(0.1, abs=1e-6)
    assert len(f.calls) <= 8    # secant on the flying points, not bisection toward the crash


def test_known_values_are_never_recomputed():
    known = {0.0: linear(0.0), 0.06: linear(0.06), 0.12: None}
    f = Counted(linear)
    res = find_touchdown(f, 0.06, 0.12, tol=1e-4, known=known)
    assert not set(f.calls) & set(known)
    assert abs(res.power - 0.1) <= 1e-4
    assert res.summary()["termination"] == "crossing"


def test_fold_is_reported_as_fold_not_touchdown():
    """Spacing 1 nm + 10 nm·sqrt(1 − P/0.1 W) has a vertical tangent at 0.1 W where it is still
    1 nm above the threshold; beyond, no flying state: termination fold, a flying power."""
    def f(p):
        if p >= 0.1:
            raise CrashError("no flying state")
        return 1e-9 + 10e-9 * math.sqrt(1.0 - p / 0.1)

    res = find_touchdown(f, 0.0, 0.15, tol=1e-4, value_tol=0.05e-9)
    assert res.termination == "fold"
    assert 0.1 - 1e-4 <= res.power < 0.1 and res.value > 1e-9


def test_crash_far_above_the_threshold_is_crash_after_halving():
    def f(p):
        if p > 0.05:
            raise CrashError("numerical crash")
        return linear(p)

    res = find_touchdown(f, 0.0, 0.15, tol=1e-4, value_tol=0.05e-9)
    assert res.termination == "crash-after-halving"
    assert res.power <= 0.05 and res.value == pytest.approx(linear(res.power))


def test_bracketing_stops_at_a_flying_power_within_the_value_tolerance():
    """A slowly closing branch that ends by a crash just past its crossing (the quick start's
    last 0.4 nm): the expansion reaches a flying power 0.03 nm above the threshold and stops
    there instead of stepping past it into crashes."""
    def f(p):
        if p > 0.121:
            raise CrashError("touched")
        return 0.03e-9 + 0.5e-9 * (0.120 - p) / 0.030

    # at a 2 mW power tolerance: 0.03 nm is within it by the branch's 0.017 nm/mW slope
    g = Counted(f)
    res = find_touchdown(g, 0.060, 0.090, value_tol=0.05e-9, tol=2e-3)
    assert res.power == pytest.approx(0.120) and res.value == pytest.approx(0.03e-9)
    assert res.termination == "crossing" and max(g.calls) == pytest.approx(0.120)
    assert res.bracket == (res.power, res.power)
    # at 0.1 mW it is not (1.8 mW short of the crossing): the search goes on to the end of the
    # branch, 0.8 mW short of the crossing, and says the branch ended there
    res = find_touchdown(f, 0.060, 0.090, value_tol=0.05e-9, tol=1e-4)
    assert 0.121 - 1e-4 <= res.power <= 0.121 and res.termination == "crash-after-halving"


def test_value_tolerance_is_the_power_tolerance_by_the_local_slope():
    """tfc.coupling.touchdown.value_tolerance: min(value_tol, |secant slope to the nearest other
    flying point| * tol); value_tol itself without a second point; crashes are not points."""
    pts = {0.08: 1.5e-9, 0.10: 1.0e-9, 0.12: None}          # 0.025 nm/mW
    assert value_tolerance(0.05e-9, 0.5e-3, 0.10, pts) == pytest.approx(0.025e-9 * 0.5)
    assert value_tolerance(0.05e-9, 4e-3, 0.10, pts) == 0.05e-9
    assert value_tolerance(0.05e-9, 0.5e-3, 0.10, {0.10: 1e-9, 0.12: None}) == 0.05e-9
    assert value_tolerance(None, 0.5e-3, 0.10, pts) is None


def test_slowly_closing_spacing_is_searched_to_the_power_tolerance():
    """Near a 1 nm onset the spacing falls ~0.026 nm/mW: a sweep point 0.039 nm above the
    threshold (within the 0.05 nm value tolerance) lies 1.5 mW short of the crossing; with a
    0.5 mW power tolerance the search must not stop there (it did: the compare-heat-models
    touch-down powers then depended on the sweep's powers by ~1.4 mW)."""
    th, pc = 1e-9, 0.1015

    def f(p):
        if p > 0.1030:
            raise CrashError("touched")
        return th + 0.026e-9 * (pc - p) / 1e-3 + 0.002e-9 * ((pc - p) / 1e-3) ** 2

    known = {0.08: f(0.08), 0.10: f(0.10), 0.12: None}
    res = find_touchdown(Counted(f), 0.10, 0.12, threshold=th, tol=0.5e-3, value_tol=0.05e-9, known=known)
    assert abs(res.power - pc) <= 0.5e-3 and res.termination == "crossing"
