"""Native [slider] tables: from_dict / to_dict round trip and every kind of bad geometry."""
from __future__ import annotations

import copy

import numpy as np
import pytest
import tomli_w

from tfc.toml_io import parse_toml
from tfc.errors import ConfigError
from tfc.geometry.builtin_sliders import BUILTIN_SLIDERS, builtin_slider
from tfc.geometry.slider import SliderGeometry
from tfc.geometry.slider_config import slider_from_config


def good() -> dict:
    return {
        "name": "test slider",
        "length_mm": 0.85, "width_mm": 0.70, "thickness_mm": 0.23,
        "base_recess_um": 2.0, "taper_length_um": 50.0, "taper_angle_mrad": 2.0,
        "crown_nm": 10.0, "camber_nm": 3.0, "twist_nm": -1.0,
        "rails": [
            {"name": "leading pad", "points_mm": [[0.05, 0.05], [0.2, 0.05], [0.2, 0.65], [0.05, 0.65]],
             "recess_um": 0.0, "walls": [1, 1, 1, 1]},
            {"name": "ramp", "points_mm": [[0.3, 0.1], [0.5, 0.1], [0.5, 0.3], [0.3, 0.3]],
             "ramp_recess_um": [1.0, 0.5, 0.2]},
            {"name": "trailing pad", "points_mm": [[0.7, 0.3], [0.84, 0.3], [0.84, 0.4], [0.7, 0.4]],
             "recess_um": 0.0},
        ],
        "points_of_interest": [{"name": "transducer", "x_mm": 0.835, "y_mm": 0.35}],
        "wall_profiles": [{"name": "soft", "distance_um": [0.0, 5.0, 10.0], "recess_um": [0.0, 0.5, 2.0]}],
    }


def test_from_dict_values_in_si():
    g = SliderGeometry.from_dict(good())
    assert g.length == pytest.approx(0.85e-3) and g.width == pytest.approx(0.70e-3)
    assert g.base_recess == pytest.approx(2e-6)
    assert g.taper_length == pytest.approx(50e-6) and g.taper_angle == pytest.approx(2e-3)
    assert g.crown == pytest.approx(10e-9) and g.twist == pytest.approx(-1e-9)
    assert g.rails[1].ramp_recess == pytest.approx((1e-6, 0.5e-6, 0.2e-6))
    assert g.rails[0].walls.tolist() == [1, 1, 1, 1]
    np.testing.assert_allclose(g.wall_profiles[0].distances, [0, 5e-6, 10e-6])
    assert g.transducer.name == "transducer" and g.transducer.x == pytest.approx(0.835e-3)


def test_round_trip_dict_and_toml():
    g = SliderGeometry.from_dict(good())
    d = g.to_dict()
    g2 = SliderGeometry.from_dict(parse_toml(tomli_w.dumps({"slider": d}))["slider"])
    assert g2.to_dict() == d
    for a, b in zip(g.rails, g2.rails):
        np.testing.assert_allclose(a.points, b.points, rtol=1e-14)
    x = np.linspace(0, g.length, 57)[:, None]
    y = np.linspace(0, g.width, 43)[None, :]
    np.testing.assert_allclose(g.surface_offset(x, y), g2.surface_offset(x, y), rtol=0, atol=1e-18)


@pytest.mark.parametrize("name", BUILTIN_SLIDERS.names())
def test_round_trip_builtin(name):
    g = builtin_slider(name)
    g2 = SliderGeometry.from_dict(g.to_dict())
    x = np.linspace(0, g.length, 41)[:, None]
    y = np.linspace(0, g.width, 37)[None, :]
    np.testing.assert_allclose(g.surface_offset(x, y), g2.surface_offset(x, y), rtol=0, atol=1e-18)


def test_defaults_and_empty_rails():
    g = SliderGeometry.from_dict({"length_mm": 1.0, "width_mm": 1.0, "thickness_mm": 0.3})
    assert g.base_recess == pytest.approx(3e-6) and g.rails == [] and g.crown == 0.0


def _bad(mutate) -> ConfigError:
    d = good()
    mutate(d)
    with pytest.raises(ConfigError) as ei:
        SliderGeometry.from_dict(d)
    return ei.value


def _has(err: ConfigError, path: str, *words: str) -> None:
    for p in err.problems:
        if p.path == path and all(w in p.message for w in words):
            return
    raise AssertionError(f"no problem at {path} with {words}: {[str(p) for p in err.problems]}")


def test_bad_rail_outside_slider():
    e = _bad(lambda d: d["rails"][2]["points_mm"].__setitem__(1, [1.2, 0.3]))
    _has(e, "slider.rails[2].points_mm[1]", "outside the slider outline")


def test_bad_negative_length():
    e = _bad(lambda d: d.__setitem__("length_mm", -0.85))
    _has(e, "slider.length_mm", "positive")


def test_bad_polygon_too_few_points():
    e = _bad(lambda d: d["rails"][1].update(points_mm=[[0.3, 0.1], [0.5, 0.1]], recess_um=1.0,
                                            ramp_recess_um=None) or d["rails"][1].pop("ramp_recess_um"))
    _has(e, "slider.rails[1].points_mm", "at least 3 points", "got 2")


def test_bad_point_not_a_number():
    e = _bad(lambda d: d["rails"][0]["points_mm"].__setitem__(3, [0.05, "x"]))
    _has(e, "slider.rails[0].points_mm[3]", "pair [x, y]")


def test_bad_unknown_key_with_suggestion():
    e = _bad(lambda d: d.__setitem__("crwon_nm", 5.0))
    _has(e, "slider.crwon_nm", "unknown key", "did you mean 'crown_nm'")
    e = _bad(lambda d: d["rails"][0].__setitem__("recces_um", 0.1))
    _has(e, "slider.rails[0].recces_um", "did you mean 'recess_um'")


def test_bad_both_or_no_recess():
    e = _bad(lambda d: d["rails"][2].__setitem__("ramp_recess_um", [0, 0, 0]))
    _has(e, "slider.rails[2]", "exactly one of recess_um")
    e = _bad(lambda d: d["rails"][2].pop("recess_um"))
    _has(e, "slider.rails[2]", "missing recess")


def test_bad_ramp_needs_three_values():
    e = _bad(lambda d: d["rails"][1].__setitem__("ramp_recess_um", [1.0, 0.5]))
    _has(e, "slider.rails[1].ramp_recess_um", "expected 3 numbers")


def test_bad_poi_outside():
    e = _bad(lambda d: d["points_of_interest"][0].__setitem__("x_mm", 0.95))
    _has(e, "slider.points_of_interest[0]", "outside the slider outline")


def test_bad_wall_index_and_profile():
    e = _bad(lambda d: d["rails"][0].__setitem__("walls", [1, 2, 1, 1]))
    _has(e, "slider.rails[0].walls[1]", "wall index 2 does not exist")
    e = _bad(lambda d: d["wall_profiles"][0].__setitem__("distance_um", [0.0, 5.0, 4.0]))
    _has(e, "slider.wall_profiles[0].distance_um", "strictly increasing")


def test_bad_negative_values_and_taper():
    e = _bad(lambda d: d.update(base_recess_um=-1.0, taper_length_um=2000.0, taper_angle_mrad=-1.0))
    _has(e, "slider.base_recess_um", ">= 0")
    _has(e, "slider.taper_length_um", "exceeds the slider length")
    _has(e, "slider.taper_angle_mrad", ">= 0")


def test_bad_missing_required_and_zero_area():
    e = _bad(lambda d: d.pop("width_mm"))
    _has(e, "slider.width_mm", "missing required")
    e = _bad(lambda d: d["rails"][2].__setitem__("points_mm", [[0.7, 0.3], [0.8, 0.3], [0.75, 0.3]]))
    _has(e, "slider.rails[2].points_mm", "zero area")


def test_all_problems_listed_at_once_with_input_indices():
    def mutate(d):
        d["rails"][0]["points_mm"][0] = ["a", 1]           # rails[0] fails to parse
        d["rails"][2]["points_mm"][2] = [2.0, 0.4]         # rails[2] outside: index must stay 2
        d["thickness_mm"] = 0.0
        d["points_of_interest"][0]["y_mm"] = -1.0
        d["colour"] = "red"
    e = _bad(mutate)
    paths = e.paths()
    for p in ("slider.rails[0].points_mm[0]", "slider.rails[2].points_mm[2]", "slider.thickness_mm",
              "slider.points_of_interest[0]", "slider.colour"):
        assert p in paths, paths
    assert len(paths) == 5


def test_builtin_and_rail_file_forms(tmp_path):
    g = SliderGeometry.from_dict({"builtin": "femto-mtp", "params": {"pad_width_um": 80}})
    assert g.name == "femto-mtp"
    assert slider_from_config("builtin:pico-tfc").length == pytest.approx(1.25e-3)
    with pytest.raises(ConfigError) as ei:
        SliderGeometry.from_dict({"builtin": "femto-tfc", "length_mm": 1.0})
    assert "slider.length_mm" in ei.value.paths()
    with pytest.raises(ConfigError) as ei:
        SliderGeometry.from_dict({"rail_file": "nope.dat"}, base_dir=tmp_path)
    assert ei.value.paths() == ["slider.rail_file"]


def test_validate_on_objects():
    g = SliderGeometry.from_dict(good())
    bad = copy.deepcopy(g)
    bad.rails[0].points[0] = [-1e-3, 0.0]
    bad.width = float("nan")
    with pytest.raises(ConfigError) as ei:
        bad.validate()
    assert "slider.width_mm" in ei.value.paths()
    assert g.validate() is g
