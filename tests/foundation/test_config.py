"""Case configuration: loading, SI conversion, and clear errors for bad input."""
import copy
import math

import pytest

from tfc.config import builtin_case_names, load_case, validate_case
from tfc.errors import ConfigError, InputFileError

BASE = {
    "case": {"name": "t"},
    "slider": "builtin:femto-tfc",
    "suspension": {"preload_gf": 2.5, "offset_x_mm": 0.05, "pitch_torque_uNm": 0.32},
    "disk": {"rpm": 7200.0, "radius_mm": 27.0, "skew_deg": 5.5},
    "air": {"temperature_C": 25.0},
}

NATIVE = {
    "length_mm": 1.0, "width_mm": 0.8, "thickness_mm": 0.3, "base_recess_um": 2.0,
    "rails": [{"name": "pad", "points_mm": [[0.1, 0.1], [0.9, 0.1], [0.9, 0.7], [0.1, 0.7]], "recess_um": 0.0}],
    "points_of_interest": [{"name": "transducer", "x_mm": 0.95, "y_mm": 0.4}],
}


def with_(path, value, base=BASE):
    d = copy.deepcopy(base)
    node = d
    parts = path.split(".")
    for p in parts[:-1]:
        node = node.setdefault(p, {})
    if value is DELETE:
        node.pop(parts[-1])
    else:
        node[parts[-1]] = value
    return d


DELETE = object()


def test_builtin_cases_load_and_convert_to_si():
    assert {"femto-tfc", "pico-tfc", "femto-mtp"} <= set(builtin_case_names())
    for name in builtin_case_names():
        case = load_case(f"builtin:{name}")
        assert case.suspension.preload > 0 and case.slider.length > 0


def test_si_conversion_once_at_load():
    case = validate_case(BASE)
    assert case.suspension.preload == pytest.approx(2.5 * 9.80665e-3)
    assert case.suspension.offset_x == pytest.approx(5e-5)
    assert case.suspension.pitch_torque == pytest.approx(3.2e-7)
    assert case.disk.omega == pytest.approx(7200 * 2 * math.pi / 60)  # rad/s
    assert case.disk.radius == pytest.approx(0.027)
    assert case.disk.skew == pytest.approx(math.radians(5.5))
    assert case.air.temperature == pytest.approx(298.15)
    assert case.solver.initial_fh == pytest.approx(10e-9)
    assert case.disk.temperature is None  # means: the ambient temperature
    # display form keeps the user's units and fills defaults
    r = case.resolved()
    assert r["suspension"]["preload_gf"] == 2.5 and r["solver"]["slip_model"] == "fk-wb2"
    assert r["slider"]["length_mm"] == pytest.approx(0.85)


def test_same_config_same_hash_and_overrides_change_it():
    a, b = validate_case(BASE), validate_case(copy.deepcopy(BASE))
    assert a.hash() == b.hash()
    c = load_case(BASE, overrides={"disk.rpm": 5400})
    assert c.disk.omega == pytest.approx(5400 * 2 * math.pi / 60) and c.hash() != a.hash()


def test_resolved_config_reloads_to_the_same_case():
    case = validate_case(BASE)
    again = validate_case(case.resolved())
    assert again.hash() == case.hash()
    assert again.slider.length == case.slider.length


def test_native_slider_geometry_loads():
    case = validate_case(with_("slider", NATIVE))
    assert case.slider.length == pytest.approx(1e-3) and len(case.slider.rails) == 1


def test_every_problem_is_reported_at_once():
    bad = with_("suspension.preload_gf", -1.0)
    bad["disk"]["rmp"] = 7200
    bad["solver"] = {"slip_model": "fk2", "grid_nx": 4}
    with pytest.raises(ConfigError) as e:
        validate_case(bad)
    assert set(e.value.paths()) >= {"suspension.preload_gf", "disk.rmp", "solver.slip_model", "solver.grid_nx"}


# (dotted path to change, new value, expected problem path, expected message fragment)
BAD = [
    ("suspension.preload_gf", 0.0, "suspension.preload_gf", "allowed: > 0 gf"),
    ("suspension.preload_gf", -2.0, "suspension.preload_gf", "out of range"),
    ("suspension.preload_gf", "2.5", "suspension.preload_gf", "expected a number in gf"),
    ("suspension.preload_gf", DELETE, "suspension.preload_gf", "is required"),
    ("suspension.preload", 2.5, "suspension.preload", "did you mean 'preload_gf'"),
    ("suspension.pitch_stiffness_uNm_rad", -1.0, "suspension.pitch_stiffness_uNm_rad", ">= 0"),
    ("suspension.use_stiffness", 1, "suspension.use_stiffness", "expected true or false"),
    ("suspension.offset_x_mm", 0.6, "suspension.offset_x_mm", "outside the slider"),
    ("disk.rpm", -7200.0, "disk.rpm", "> 0 rpm"),
    ("disk.rmp", 7200.0, "disk.rmp", "did you mean 'rpm'"),
    ("disk.radius_mm", DELETE, "disk.radius_mm", "is required"),
    ("disk.skew_deg", 90.0, "disk.skew_deg", "<= 45 deg"),
    ("disk.temperature_C", -300.0, "disk.temperature_C", "> -273.15 C"),
    ("air.temperature_C", -274.0, "air.temperature_C", "out of range"),
    ("air.mean_free_path_nm", 0.0, "air.mean_free_path_nm", "> 0 nm"),
    ("air.viscosity_Pa_s", float("nan"), "air.viscosity_Pa_s", "must be finite"),
    ("air.gamma", 0.9, "air.gamma", "> 1"),
    ("air.propertes", "standard", "air.propertes", "did you mean 'properties'"),
    ("air.properties", "ideal", "air.properties", "allowed: standard, table-7.3, custom"),
    ("solver.slip_model", "fukui", "solver.slip_model", "allowed:"),
    ("solver.slip_model", "fk-wb", "solver.slip_model", "did you mean"),
    ("solver.grid_nx", 193.5, "solver.grid_nx", "expected an integer"),
    ("solver.grid_ny", 3, "solver.grid_ny", ">= 9"),
    ("solver.tolerance", 0.5, "solver.tolerance", "<= 0.01"),
    ("solver.grid", "adapted", "solver.grid", "allowed: graded, uniform, adaptive"),
    ("heat.model", "chem", "heat.model", "did you mean 'chen'"),
    ("heat.thermal_accommodation", 1.5, "heat.thermal_accommodation", "1.5 is out of range; allowed: > 0 and <= 1"),
    ("interface.contact_model", "gww", "interface.contact_model", "did you mean 'gw'"),
    ("outputs.vtu", "yes", "outputs.vtu", "expected true or false"),
    ("disks", {"rpm": 1.0}, "disks", "did you mean 'disk'"),
    ("disk", 7200, "disk", "must be a table"),
    ("slider", "femto-tfc", "slider", "must be 'builtin:NAME'"),
    ("slider", "builtin:femto-tcf", "slider.builtin", "did you mean 'femto-tfc'"),
    ("slider", {"builtin": "femto-tfc", "rail_file": "rail.dat"}, "slider", "exactly one of"),
    ("slider", {"rail_file": "/nonexistent/rail.dat"}, "slider.rail_file", "cannot read the file"),
]


@pytest.mark.parametrize("path, value, where, fragment", BAD, ids=[f"{b[0]}={b[1]!r}" for b in BAD])
def test_bad_configuration_names_field_and_allowed_values(path, value, where, fragment):
    with pytest.raises(ConfigError) as e:
        validate_case(with_(path, value))
    problems = {p.path: p.message for p in e.value.problems}
    assert where in problems, f"expected a problem at {where}, got {problems}"
    assert fragment in problems[where], problems[where]


NATIVE_BAD = [
    ("length_mm", -1.0, "slider.length_mm"),
    ("width_mm", 0.0, "slider.width_mm"),
    ("rails", [{"name": "out", "points_mm": [[0.1, 0.1], [1.5, 0.1], [0.9, 0.7]], "recess_um": 0.0}],
     "slider.rails[0].points_mm"),
    ("rails", [{"name": "two", "points_mm": [[0.1, 0.1], [0.9, 0.1]], "recess_um": 0.0}], "slider.rails[0].points_mm"),
    ("points_of_interest", [{"name": "td", "x_mm": 2.0, "y_mm": 0.4}], "slider.points_of_interest[0]"),
]


@pytest.mark.parametrize("key, value, where", NATIVE_BAD, ids=[b[0] for b in NATIVE_BAD])
def test_bad_native_geometry_names_the_field(key, value, where):
    with pytest.raises(ConfigError) as e:
        validate_case(with_("slider", dict(NATIVE, **{key: value})))
    assert any(p.path.startswith(where) for p in e.value.problems), e.value.paths()


def test_case_file_errors_name_the_file(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[disk]\nrpm = = 3\n")
    with pytest.raises(InputFileError) as e:
        load_case(p)
    assert "bad.toml" in str(e.value) and "line 2" in str(e.value)
    with pytest.raises(InputFileError, match="no such file"):
        load_case(tmp_path / "missing.toml")
    with pytest.raises(ConfigError, match="did you mean 'femto-tfc'"):
        load_case("builtin:femto-tf")


def test_table_air_properties_only_inside_the_table():
    bad = with_("air", {"properties": "table-7.3", "temperature_C": 90.0})
    with pytest.raises(ConfigError) as e:
        validate_case(bad)
    assert e.value.problems[0].path == "air.temperature_C" and "Table 7.3" in e.value.problems[0].message
    case = validate_case(with_("air", {"properties": "table-7.3", "temperature_C": 50.0}))
    from tfc.config.physics import air_properties

    assert air_properties(case).conductivity == pytest.approx(0.02816, rel=1e-6)
