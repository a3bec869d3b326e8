"""Importer fidelity (issues 13.9, 17.3): every run.dat / TFCrun.dat setting tfc understands is honoured
(use_imf with the file's Hamaker constants, altitude, humidity, ModelType), the rest named in a warning."""
import logging
import math
from pathlib import Path

import numpy as np
import pytest

from tfc.air import isa_pressure

from tfc.airbearing.setup import solve_static
from tfc.assembly import cml_case, cml_static_problem, operating_conditions
from tfc.geometry.cml import cml_to_case_dict, read_run_dat

REF = Path(__file__).resolve().parents[2] / ".." / "shared" / "reference"
TFC, FTD = REF / "cml-femto-tfc", REF / "cml-femto-flyingtd"
needs_ref = pytest.mark.skipif(not (TFC.is_dir() and FTD.is_dir()), reason="../shared/reference absent")


def _edit(src: Path, dst: Path, edit) -> Path:
    lines = src.read_bytes().decode("latin-1").split("\n")
    dst.write_bytes("\n".join(edit(lines)).encode("latin-1"))
    return dst


def _after(label: str, values: str):
    def edit(ls):
        i = next(k for k, t in enumerate(ls) if t.strip().startswith(label))
        ls[i + 1] = values
        return ls
    return edit


@needs_ref
def test_use_imf_becomes_the_wu_bogy_intermolecular_force_with_the_files_constants():
    c = cml_to_case_dict(FTD / "Rail.dat", FTD / "Run.dat")
    it = c["interface"]
    assert it["adhesion_model"] == "intermolecular" and it["adhesion_form"] == "original"
    assert it["contact_model"] == "none" and it["hamaker_J"] == pytest.approx(1e-19)
    # ε = (2B/15A)^(1/6) with the file's ConstantB = 1e-76 J m^6 (spec §5.2 eq. 5)
    assert it["contact_distance_nm"] == pytest.approx((2e-76 / 15e-19) ** (1 / 6) * 1e9, rel=1e-9)
    assert "interface" not in cml_to_case_dict(TFC / "rail.dat", TFC / "run.dat")  # use_imf = 0


@needs_ref
def test_imf_lowers_the_flying_td_slider_by_the_files_force(tmp_path):
    """Static balance with the file's IMF: its force is the integral of A/(6πh³) − B/(45πh⁹), and FH drops."""
    off = _edit(FTD / "Run.dat", tmp_path / "Run.dat", _after("output_shear", "  0              0              1"))
    results = {}
    for name, run in (("imf", FTD / "Run.dat"), ("no-imf", off)):
        pb = cml_static_problem(FTD / "Rail.dat", run)
        pb.nx = pb.ny = 49
        pb.grid_kind = "graded"  # one grid for both (an adaptive grid adapts to each solution)
        results[name] = solve_static(pb)[1]
    r = results["imf"]
    h = r.spacing
    law = 1e-19 / (6 * math.pi * h**3) - 1e-76 / (45 * math.pi * h**9)
    assert r.adhesion_force == pytest.approx(r.grid.integrate(law), rel=1e-9)
    assert r.adhesion_force > 0 and results["no-imf"].summary().get("adhesion_mN", 0.0) == 0.0
    dfh = (r.fh - results["no-imf"].fh) * 1e9
    assert -0.1 < dfh < -0.01, dfh  # 49² graded: −0.051 nm; 129² adaptive: −0.037 nm; CML: ~0.034 nm


@needs_ref
def test_altitude_humidity_and_custom_air_follow_the_file(tmp_path):
    run = _edit(TFC / "run.dat", tmp_path / "run.dat", _after("altitudes", "   3.0000E+003"))
    c = cml_to_case_dict(TFC / "rail.dat", run)
    assert c["air"]["altitude_m"] == 3000.0
    case = cml_case(TFC / "rail.dat", run)
    cond = operating_conditions(case)
    assert cond.p0 == pytest.approx(isa_pressure(3000.0))
    assert cond.mean_free_path == pytest.approx(68.636e-9 * 101325.0 / isa_pressure(3000.0), rel=1e-4)
    # humidity only with do_humidity = 1 (CML's switch)
    hum = _edit(TFC / "run.dat", tmp_path / "run_h.dat", _after("do_humidity", "  1              25.000000      50.000000"))
    assert cml_to_case_dict(TFC / "rail.dat", hum)["air"]["humidity_percent"] == 50.0
    assert "humidity_percent" not in cml_to_case_dict(TFC / "rail.dat", TFC / "run.dat")["air"]
    # custom air (use_standard_air = 0) at an altitude: the file's al at its p0, scaled to the ISA p0
    both = _edit(run, tmp_path / "run_c.dat", _after("output_shear", "  0              0              0"))
    rd = read_run_dat(both)
    cond = operating_conditions(cml_case(TFC / "rail.dat", both))
    assert cond.mean_free_path == pytest.approx(rd.mean_free_path * rd.p0 / isa_pressure(3000.0), rel=1e-9)
    assert cond.viscosity == pytest.approx(rd.viscosity)


@needs_ref
@pytest.mark.parametrize("model_type, law", [(1, "constant"), (2, "boundary-scattering"), (7, None)])
def test_tfcrun_model_type_sets_the_mean_free_path_law(tmp_path, caplog, model_type, law):
    t = _edit(TFC / "TFCrun.dat", tmp_path / "TFCrun.dat", _after("ModelType", str(model_type)))
    with caplog.at_level(logging.WARNING, logger="tfc.geometry.cml"):
        c = cml_to_case_dict(TFC / "rail.dat", TFC / "run.dat", t)
    assert c["heat"].get("mean_free_path_law") == law
    assert ("ModelType = 7" in caplog.text) is (law is None)


@needs_ref
def test_unused_settings_are_named_in_one_warning(caplog):
    with caplog.at_level(logging.WARNING, logger="tfc.geometry.cml"):
        cml_to_case_dict(FTD / "Rail.dat", FTD / "Run.dat", FTD / "TFCrun.dat")
    text = caplog.text
    for label in ("ischeme", "akmax", "emax", "adaptive-grid parameters", "mesh refinement in x",
                  "db file", "SBL_params"):
        assert label in text, label
    # honoured settings are not listed as unused (res(ohms) is the electric stage's resistance)
    for label in ("use_imf", "temperature", "ModelType =", "altitudes", "heater resistance"):
        assert f"Run.dat: {label}" not in text and f"TFCrun.dat: {label}" not in text


def test_cml_case_goes_through_the_schema(tmp_path):
    if not TFC.is_dir():
        pytest.skip("../shared/reference absent")
    bad = _edit(TFC / "run.dat", tmp_path / "run.dat", _after("RPMs", "   0.0000E+000"))
    from tfc.errors import ConfigError

    with pytest.raises(ConfigError) as e:
        cml_case(TFC / "rail.dat", bad)
    assert "disk.rpm" in e.value.paths()
    np.testing.assert_equal(read_run_dat(TFC / "run.dat").use_imf, 0)
