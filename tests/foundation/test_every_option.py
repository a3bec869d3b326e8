"""Every documented option runs (issue 17.2): each registry choice and each CLI option of the case-level
commands on a tiny case. The workflow commands share --set/--out/--json/--rail/--run/--tfcrun, which
their own tests run; the test below checks that every option of every command is covered somewhere here
or named as covered there, so an option added later without a run fails this file."""
import json
from pathlib import Path

import numpy as np
import pytest

from tfc.airbearing.flow_factors import SLIP_MODELS
from tfc.airbearing.setup import GRID_KINDS, solve_static
from tfc.assembly import static_problem
from tfc.airbearing.steady import FACE_MODELS
from tfc.cli import build_parser, main
from tfc.config import load_case
from tfc.config.physics import air_properties
from tfc.errors import ConfigError

REF = Path(__file__).resolve().parents[2] / ".." / "shared" / "reference"
TINY = ["--grid", "33x33", "--no-vtu", "--no-png"]


def _static(capsys, tmp_path, *extra):
    assert main(["static", "builtin:femto-tfc", "--out", str(tmp_path), "--json", *TINY, *extra]) == 0
    s = json.loads(capsys.readouterr().out)
    assert np.isfinite(s["fh_nm"]) and s["fh_nm"] > 0
    return s


def _subparsers():
    parser = build_parser()
    return parser._subparsers._group_actions[0].choices


def _options(cmd):
    return {opt for a in _subparsers()[cmd]._actions for opt in a.option_strings if opt.startswith("--")} - {"--help"}


# every option of every command and where it runs (this file, or the named test)
COVERED = {
    "static": {"--grid", "--grid-kind", "--slip-model", "--face-model", "--no-vtu", "--no-png", "--set", "--out",
               "--json", "--rail", "--run",
               "--roots", "--no-shear-moment"},     # tests/airbearing/test_static_cli.py, test_shear_moment.py
    "thermal": {"--power-mW", "--abs-htc-W-m2K", "--abs-htc-file", "--constraint", "--grid", "--mesh-resolution",
                "--no-vtu", "--no-png", "--set", "--out", "--json", "--voltage-V"},
    "check": {"--set", "--json"},
    "list": {"--json"},
    "convert-cml": {"--tfcrun", "--output", "--name", "--force", "--json"},   # tests/geometry/test_geometry_cml.py
    "contact-curves": {"--out", "--json", "--set"},                          # tests/contact/test_contact_cli.py
    "export-cml": {"--output", "--force", "--set", "--json"},                # below
    "fit-body": {"--free", "--power-mW", "--target", "--verify"} | {"--set", "--out", "--json", "--rail", "--run",
                                                                    "--tfcrun"},  # tests/fem/test_calibration.py
}
WORKFLOW_OPTIONS = {"--set", "--out", "--json"}  # tests/workflows, tests/dynamics*, tests/sweep
CML_WORKFLOW_OPTIONS = {"--rail", "--run", "--tfcrun"}  # tests/workflows/test_tfc_workflows.py (touch-down)
# tests/sweep/test_sweep_cli.py (--serial, --jobs, --dask-local) and test_sweep_run.py (the cache directory,
# no_cache and keep_failed that --cache, --no-cache and --keep-failed set)
SWEEP_OPTIONS = {"--serial", "--jobs", "--dask-local", "--scheduler", "--cache", "--no-cache", "--keep-failed"}


def test_every_cli_option_is_exercised():
    for cmd in _subparsers():
        opts = _options(cmd)
        covered = COVERED.get(cmd, WORKFLOW_OPTIONS | CML_WORKFLOW_OPTIONS | SWEEP_OPTIONS)
        missing = opts - covered - {"-o"}
        assert not missing, f"tfc {cmd}: options without a run in the tests: {sorted(missing)}"


@pytest.mark.parametrize("slip", SLIP_MODELS.names())
def test_static_runs_with_every_slip_model(capsys, tmp_path, slip):
    s = _static(capsys, tmp_path, "--slip-model", slip)
    assert s["slip_model"] == slip


@pytest.mark.parametrize("face", FACE_MODELS)
@pytest.mark.parametrize("kind", GRID_KINDS)
def test_static_runs_with_every_face_model_and_grid_kind(capsys, tmp_path, face, kind):
    # --face-model average crashed in the bordered Newton (issue 17.2)
    _static(capsys, tmp_path, "--face-model", face, "--grid-kind", kind, "--set", "disk.rpm=7000")


def test_static_pngs_and_vtu(tmp_path, capsys):
    assert main(["static", "builtin:femto-tfc", "--grid", "33x33", "--out", str(tmp_path), "--json"]) == 0
    run = Path(json.loads(capsys.readouterr().out)["run_dir"])
    assert (run / "abs.vtu").is_file() and (run / "pressure.png").is_file()


@pytest.mark.skipif(not (REF / "cml-femto-tfc").is_dir(), reason="../shared/reference absent")
def test_static_from_cml_files(tmp_path, capsys):
    ref = REF / "cml-femto-tfc"
    assert main(["static", "--rail", str(ref / "rail.dat"), "--run", str(ref / "run.dat"), "--out", str(tmp_path),
                 "--json", *TINY]) == 0
    assert json.loads(capsys.readouterr().out)["fh_nm"] > 0


CONTACT = ["none", "gw", "ceb", "ke"]
ADHESION = ["none", "intermolecular", "idmt", "ceb-idmt", "ke-idmt"]


@pytest.mark.parametrize("contact", CONTACT)
@pytest.mark.parametrize("adhesion", ADHESION)
def test_static_balance_with_every_contact_and_adhesion_model(contact, adhesion):
    from tfc.adhesion import ADHESION_MODELS
    from tfc.contact.asperity import CONTACT_MODELS

    assert set(CONTACT) == set(CONTACT_MODELS.names()) and set(ADHESION) == set(ADHESION_MODELS.names())
    over = {"solver.grid_nx": 25, "solver.grid_ny": 25, "interface.contact_model": contact,
            "interface.adhesion_model": adhesion}
    try:
        case = load_case("builtin:femto-mtp", over)
    except ConfigError as e:  # a combination the interface rejects must say why, by field
        assert any(p.path.startswith("interface") for p in e.problems), e
        return
    _, res = solve_static(static_problem(case))
    assert np.isfinite(res.fh) and res.fh > 0


def _flying_state():
    case = load_case("builtin:femto-tfc", {"solver.grid_nx": 25, "solver.grid_ny": 25})
    _, res = solve_static(static_problem(case))
    X, Y = res.grid.mesh()
    U = static_problem(case).conditions.velocity(X, Y, case.slider.length, case.slider.width)
    return case, res, U


def test_every_heat_model_mean_free_path_law_and_choice_runs():
    from tfc.air import MFP_LAWS
    from tfc.heat import HEAT_MODELS, HeatOptions, abs_thermal_load

    case, res, U = _flying_state()
    air = air_properties(case)
    ran = 0
    for model in HEAT_MODELS.names():
        for law in [None, *MFP_LAWS.names()]:
            for extra in ({}, {"couette_slip": "temperature-jump"}, {"viscous_heating": False},
                          {"zhou_molecule": "hs", "zhou_viscous": "zhang"}):
                d = {"model": model, **extra, **({} if law is None else {"mean_free_path_law": law})}
                try:
                    opts = HeatOptions.from_dict(d)
                except ConfigError as e:  # documented exclusions (e.g. Zhou's own law) name their field
                    assert all(p.path.startswith("heat.") for p in e.problems), e
                    continue
                load = abs_thermal_load(spacing=res.spacing, pressure=res.pressure, air=air, disk_temperature=298.15,
                                        disk_velocity=U, grid=res.grid, options=opts)
                assert np.all(np.isfinite(load.htc)) and np.all(load.htc > 0)
                ran += 1
    assert ran >= len(HEAT_MODELS.names()) * len(MFP_LAWS.names())


def test_air_property_sources_run(capsys, tmp_path):
    for kind in ("standard", "table-7.3", "custom"):
        _static(capsys, tmp_path, "--set", f"air.properties={kind!r}")


@pytest.mark.slow
def test_thermal_options(tmp_path, capsys):
    base = ["thermal", "builtin:femto-tfc", "--power-mW", "10", "--grid", "11x11", "--mesh-resolution", "0.5",
            "--out", str(tmp_path), "--json"]
    np.savez(tmp_path / "htc.npz", x_m=np.linspace(0, 0.85e-3, 5), y_m=np.linspace(0, 0.7e-3, 4),
             htc_W_m2K=np.full((5, 4), 1e5))
    for extra in (["--abs-htc-W-m2K", "1e5", "--no-vtu", "--no-png", "--constraint", "free"],
                  ["--abs-htc-file", str(tmp_path / "htc.npz"), "--constraint", "back-clamped",
                   "--set", "air.temperature_C=30"]):  # PNG and VTU on
        assert main([*base, *extra]) == 0
        assert json.loads(capsys.readouterr().out)["peak_protrusion_nm"] > 0
    volt = [a for a in base if a not in ("--power-mW", "10")]
    assert main([*volt, "--voltage-V", "0.5", "--abs-htc-W-m2K", "1e5", "--no-vtu", "--no-png"]) == 0
    assert json.loads(capsys.readouterr().out)["peak_protrusion_nm"] > 0


def test_export_cml_options(tmp_path, capsys):
    args = ["export-cml", "builtin:femto-tfc", "--output", str(tmp_path), "--set", "disk.rpm=7200", "--json"]
    assert main(args) == 0
    capsys.readouterr()
    assert (tmp_path / "rail.dat").is_file() and (tmp_path / "run.dat").is_file()
    assert main(args) == 2                      # refuses to overwrite without --force
    capsys.readouterr()
    assert main([*args, "--force"]) == 0


@pytest.mark.slow
@pytest.mark.parametrize("case, body", [("femto-tfc", "femto-tfc"), ("pico-tfc", "pico-tfc"), ("femto-mtp", "femto-mtp"),
                                        ("femto-tfc", "femto-tfc-detailed"), ("femto-tfc", "femto-cml"),
                                        ("femto-tfc", "auto")])
def test_every_body_model_builds_and_solves(tmp_path, capsys, case, body):
    from fem_models.body import BODY_MODELS

    assert {"femto-tfc", "pico-tfc", "femto-mtp", "femto-tfc-detailed", "femto-cml"} >= set(BODY_MODELS.names())
    assert main(["thermal", f"builtin:{case}", "--power-mW", "10", "--grid", "11x11", "--mesh-resolution", "0.5",
                 "--no-vtu", "--no-png", "--set", f"body.model={body!r}", "--out", str(tmp_path), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["peak_protrusion_nm"] > 0


def test_check_and_list(capsys):
    assert main(["check", "builtin:pico-tfc", "--json", "--set", "disk.rpm=5400"]) == 0
    assert json.loads(capsys.readouterr().out)["resolved"]["disk"]["rpm"] == 5400
    assert main(["list", "--json"]) == 0
    listing = json.loads(capsys.readouterr().out)
    assert any(k.startswith("body models") for k in listing)
