"""Shown = used: the air a case's record and `tfc check` show is the air the solvers use (issues 17.1, 20.2)."""
import json

import pytest


from tfc.assembly import operating_conditions, static_problem
from tfc.cli import main
from tfc.config import load_case
from tfc.config.loader import validate_case
from tfc.errors import ConfigError


def _used(case):
    c = operating_conditions(case)
    return c.p0, c.mean_free_path * 1e9, c.viscosity


def _shown(case):
    a = case.resolved()["derived"]["air"]
    return a["p0_Pa"], a["mean_free_path_nm"], a["viscosity_Pa_s"]


@pytest.mark.parametrize("overrides", [
    {},
    {"air.p0_Pa": 70000.0},
    {"air.altitude_m": 3000.0},
    {"air.humidity_percent": 60.0},
    {"air.temperature_C": 60.0, "air.altitude_m": 1500.0, "air.humidity_percent": 30.0},
    {"air.properties": "custom"},
    {"air.properties": "custom", "air.p0_Pa": 70000.0},
    {"air.properties": "custom", "air.mean_free_path_nm": 60.0, "air.viscosity_Pa_s": 1.8e-5,
     "air.altitude_m": 2000.0},
    {"air.properties": "table-7.3", "air.temperature_C": 50.0},
])
def test_what_is_shown_is_what_the_solver_uses(overrides):
    case = load_case("builtin:femto-tfc", overrides)
    assert _shown(case) == pytest.approx(_used(case), rel=1e-14)
    pb = static_problem(case)
    assert (pb.conditions.p0, pb.conditions.mean_free_path * 1e9) == pytest.approx(_shown(case)[:2], rel=1e-14)
    origin = case.resolved()["derived"]["air"]["origin"]
    assert set(origin) >= {"p0_Pa", "mean_free_path_nm", "viscosity_Pa_s", "conductivity_W_mK"}


def test_standard_air_at_25C_is_cmls_standard_air():
    a = load_case("builtin:femto-tfc").resolved()["derived"]["air"]
    assert a["mean_free_path_nm"] == pytest.approx(68.636, abs=1e-3)
    assert a["viscosity_Pa_s"] == pytest.approx(1.8372e-5, rel=1e-4) and a["p0_Pa"] == 101325.0
    assert "hard-sphere" in a["origin"]["mean_free_path_nm"] and "Sutherland" in a["origin"]["viscosity_Pa_s"]
    assert a["origin"]["p0_Pa"].startswith("ISA")


def test_p0_scales_the_mean_free_path_and_origins_name_the_override():
    base = load_case("builtin:femto-tfc")
    low = load_case("builtin:femto-tfc", {"air.p0_Pa": 70000.0})
    # λ ∝ 1/p at fixed T, for standard and for custom air
    assert _used(low)[1] == pytest.approx(_used(base)[1] * 101325.0 / 70000.0, rel=1e-12)
    c0 = load_case("builtin:femto-tfc", {"air.properties": "custom"})
    c1 = load_case("builtin:femto-tfc", {"air.properties": "custom", "air.p0_Pa": 70000.0})
    assert _used(c0)[1] == pytest.approx(63.5) and _used(c1)[1] == pytest.approx(63.5 * 101325.0 / 70000.0)
    assert low.resolved()["derived"]["air"]["origin"]["p0_Pa"] == "--set override"
    assert "default" in c0.resolved()["derived"]["air"]["origin"]["viscosity_Pa_s"]


def test_altitude_gives_the_isa_pressure():
    case = load_case("builtin:femto-tfc", {"air.altitude_m": 3000.0})
    assert _used(case)[0] == pytest.approx(70108.5, rel=3e-5)


@pytest.mark.parametrize("overrides, path", [
    ({"air.mean_free_path_nm": 60.0}, "air.mean_free_path_nm"),          # standard air computes λ
    ({"air.viscosity_Pa_s": 1.8e-5}, "air.viscosity_Pa_s"),
    ({"air.properties": "table-7.3", "air.temperature_C": 30.0, "air.prandtl": 0.7}, "air.prandtl"),
    ({"air.p0_Pa": 70000.0, "air.altitude_m": 3000.0}, "air.p0_Pa"),      # one source of p0
    ({"air.properties": "custom", "air.humidity_percent": 50.0}, "air.humidity_percent"),
    ({"air.altitude_m": 20000.0}, "air.altitude_m"),
    ({"air.humidity_percent": 120.0}, "air.humidity_percent"),
    ({"air.humidity_percent": 100.0, "air.temperature_C": 101.0}, "air.humidity_percent"),  # vapour > p0
])
def test_values_that_would_be_shown_but_not_used_are_errors(overrides, path):
    with pytest.raises(ConfigError) as e:
        load_case("builtin:femto-tfc", overrides)
    assert path in e.value.paths()


def test_resolved_with_derived_reloads_to_the_same_case():
    case = load_case("builtin:femto-tfc", {"air.altitude_m": 1000.0, "air.humidity_percent": 40.0})
    again = validate_case(case.resolved())
    assert again.hash() == case.hash() and _used(again) == _used(case)


def test_tfc_check_prints_the_air_used(capsys):
    assert main(["check", "builtin:femto-tfc", "--set", "air.p0_Pa=70000", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["air_used"]["p0_Pa"] == 70000.0
    assert out["air_used"]["mean_free_path_nm"] == pytest.approx(68.636 * 101325 / 70000, rel=1e-4)
    assert main(["check", "builtin:femto-tfc"]) == 0
    text = capsys.readouterr().out
    assert "[derived.air]" in text and "air used: mean_free_path" in text and "68.6358 nm" in text
