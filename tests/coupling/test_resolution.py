"""Richardson grid-error estimates (tfc.coupling.resolution) on manufactured sequences."""
import pytest

import math

from tfc.coupling.resolution import (coarse_grid_size, difference_error, estimates_table, observed_richardson,
                                     richardson_error)


@pytest.mark.parametrize("order", [1.0, 2.0])
def test_richardson_error_is_exact_for_a_pure_power_law(order):
    q = lambda h: 6.5 + 3.0 * h ** order   # noqa: E731 - q(h) = q_exact + C h^p
    h = 1.0 / 96
    for r in (2.0, 1.5):
        est = richardson_error(q(h), q(r * h), r, order)
        assert est == pytest.approx(abs(q(h) - 6.5), rel=1e-12)
    # assuming a lower order than the true one over-estimates the error (the safe side)
    assert richardson_error(q(h), q(2 * h), 2.0, 0.5 * order) > abs(q(h) - 6.5)
    with pytest.raises(ValueError):
        richardson_error(1.0, 2.0, 1.0, order)


def test_coarse_grid_sizes_are_nested():
    assert [coarse_grid_size(n, 2) for n in (193, 97, 49, 33, 11)] == [97, 49, 25, 17, 9]
    assert coarse_grid_size(97, 3) == 33


def _est(fine, ab, body=None):
    e = {"power_mW": 20.0, "order": 1.0, "fine": {"fh_transducer_nm": fine},
         "air_bearing": {"discretization": "49x49", "ratio": 2.0, "coarse": {"fh_transducer_nm": ab}}}
    if body is not None:
        e["body"] = {"discretization": "9180 FE dofs", "ratio": 1.5, "coarse": {"fh_transducer_nm": body}}
    return e


def test_difference_error_cancels_a_common_grid_error():
    # both models carry the same +0.35 nm coarse-grid shift: their difference has no grid error
    a, b = _est(6.98, 7.33), _est(6.79, 7.14)
    assert difference_error(a, b) == pytest.approx(0.0, abs=1e-12)
    # a 0.01 nm change of the difference between grids, r = 2, p = 1: 0.01 nm
    assert difference_error(_est(6.98, 7.34), b) == pytest.approx(0.01)
    # the FE companion adds its own term with its own ratio (1.5: 1/(1.5 - 1) = 2)
    assert difference_error(_est(6.98, 7.33, 7.10), _est(6.79, 7.14, 6.90)) == pytest.approx(0.02)
    # a failed companion leaves the difference error unknown
    failed = _est(6.98, 7.33)
    failed["air_bearing"] = {"discretization": "49x49", "ratio": 2.0, "failed": "crash"}
    assert difference_error(failed, b) is None


def test_estimates_table_has_one_row_per_estimate():
    e = _est(6.98, 7.33)
    e["fine"].update(min_spacing_nm=5.0, peak_protrusion_nm=7.0, pitch_urad=117.0)
    e["air_bearing"]["coarse"].update(min_spacing_nm=5.1, peak_protrusion_nm=7.1, pitch_urad=116.0)
    cols, rows = estimates_table([e])
    assert len(rows) == 1 and len(rows[0]) == len(cols)
    assert rows[0][cols.index("air_bearing_coarse_fh_transducer_nm")] == 7.33


def test_an_unavailable_fe_companion_leaves_the_air_bearing_difference_error():
    a, b = _est(6.98, 7.34), _est(6.79, 7.14)
    for e in (a, b):
        e["body"] = {"discretization": None, "unavailable": "aspect limit"}
    assert difference_error(a, b) == pytest.approx(0.01)


def test_a_component_order_overrides_the_common_one():
    # the FE companion at order 2 (grid_check_order_body): a 0.01 nm change of the difference,
    # ratio 1.5 -> 0.01 / (1.5² - 1) = 0.008 nm (0.02 at order 1); the air-bearing part is 0
    a, b = _est(6.98, 7.33, 7.10), _est(6.79, 7.14, 6.90)
    for e in (a, b):
        e["body"]["order"] = 2.0
    assert difference_error(a, b) == pytest.approx(0.01 / 1.25)


@pytest.mark.parametrize("true_order", [0.7, 1.0, 1.6])
def test_three_levels_observe_the_order_of_a_pure_power_law(true_order):
    # q(h) = q_exact + C h^p on h, √2 h, 2 h: the observed order is p and the estimate the fine
    # result's true error, whatever order was assumed above it
    q = lambda h: 6.5 - 2.0 * h ** true_order   # noqa: E731
    h, s = 1.0 / 192, math.sqrt(2.0)
    err, p = observed_richardson(q(h), q(s * h), q(2 * h), s, order=2.0)
    assert p == pytest.approx(true_order, rel=1e-10)
    assert err == pytest.approx(abs(q(h) - 6.5), rel=1e-10)
    # where the two-level estimate at the assumed order 2 under-states the error p < 2 makes
    if true_order < 2.0:
        assert richardson_error(q(h), q(2 * h), 2.0, 2.0) < 0.8 * err


def test_an_observed_order_above_the_assumed_one_is_capped():
    # true order 3, assumed 1: the estimate stays the assumed order's (conservative) one
    q = lambda h: 1.0 + 5.0 * h ** 3   # noqa: E731
    h, s = 0.01, math.sqrt(2.0)
    err, p = observed_richardson(q(h), q(s * h), q(2 * h), s, order=1.0)
    assert p == pytest.approx(3.0, rel=1e-10)
    assert err == pytest.approx(richardson_error(q(h), q(s * h), s, 1.0), rel=1e-12)
    assert err > abs(q(h) - 1.0)


@pytest.mark.parametrize("fine, mid, coarse, expected", [
    (0.964, 0.8922, 0.9953, 0.0516),   # the quick start's air bearing at 193² / 137² / 97² (min
                                       # spacing, nm): oscillating, half the range of the three
    (1.0, 1.1, 1.02, 0.05),            # oscillating, the spread above the two-level estimate (0.02)
    (1.0, 0.98, 1.3, 0.3),             # ... below it (0.16): the coarse level at p = 1, 0.3 / (2 − 1)
    (1.0, 1.2, 1.25, 0.25),            # not converging (|ε_c| < |ε_f|): the two-level estimate
])
def test_a_non_monotone_sequence_has_no_observed_order(fine, mid, coarse, expected):
    err, p = observed_richardson(fine, mid, coarse, math.sqrt(2.0), order=1.0)
    assert p is None
    assert err == pytest.approx(expected, abs=1e-4)
    assert observed_richardson(1.0, 1.0, 1.0, 2.0, 1.0) == (0.0, None)
    with pytest.raises(ValueError):
        observed_richardson(1.0, 1.1, 1.3, 1.0, 1.0)


def test_difference_error_uses_three_levels_where_both_have_them():
    # differences 0.19 (fine), 0.2 (middle), 0.21 (coarse): order 0 would be no convergence;
    # 0.19, 0.20, 0.2141 converge at order 1 (ε ratio √2) with error 0.01/(√2 − 1)
    s = math.sqrt(2.0)
    a, b = _est(6.98, 7.33), _est(6.79, 7.33 - 0.19 - 0.01 - 0.01 * s)
    for e, m in ((a, 7.20), (b, 7.00)):
        e["air_bearing"].update(middle={"fh_transducer_nm": m}, step=s)
    assert difference_error(a, b) == pytest.approx(0.01 / (s - 1.0), rel=1e-9)
