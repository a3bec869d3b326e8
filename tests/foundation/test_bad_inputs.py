"""Bad input, as a hostile user types it (issue 20): every case exits 2 with a message naming the
field, the value or the allowed range, prints no traceback and leaves no file behind.

The cases run in-process through ``tfc.cli.main`` and fail during validation (before any solver
or run record exists), so the whole table takes seconds. The OS and resource cases (a full disk,
an unwritable output, too little memory, a corrupt mesh cache) follow the table.
"""
from __future__ import annotations

import errno
import json
import logging
import time
from pathlib import Path

import numpy as np
import pytest

from tfc.cli import main

REPO = Path(__file__).resolve().parents[2]
WF = REPO / "workflows"
TD = str(WF / "touchdown_femto.toml")
EXPORT = str(WF / "export_protrusion_femto.toml")
AMBIENT = str(WF / "ambient_sweep_femto.toml")
COMPARE = str(WF / "compare_heat_models_femto.toml")
TWO_DOF = str(WF / "two_dof_ono_yamane.toml")
FEMTO = "builtin:femto-tfc"

# (argv with OUT for the output root, substrings the message must contain)
CASE_SETS = [
    # disk
    ("disk.rpm=0", ["disk.rpm", "> 0 rpm"]),
    ("disk.rpm=-7200", ["disk.rpm", "-7200", "allowed"]),
    ("disk.rpm=nan", ["disk.rpm", "finite"]),
    ("disk.rpm=inf", ["disk.rpm", "finite"]),
    ("disk.rpm=1e9", ["disk.rpm", "30000"]),
    ("disk.rpm='fast'", ["disk.rpm", "expected a number"]),
    ("disk.rpm=true", ["disk.rpm", "expected a number"]),
    ("disk.rpmm=7200", ["disk.rpmm", "did you mean", "rpm"]),
    ("disk.radius_mm=0", ["disk.radius_mm", "> 0 mm"]),
    ("disk.radius_mm=500", ["disk.radius_mm", "100 mm"]),
    ("disk.radius_mm=nan", ["disk.radius_mm", "finite"]),
    ("disk.skew_deg=90", ["disk.skew_deg", "45"]),
    ("disk.temperature_C=-300", ["disk.temperature_C", "-273.15"]),
    # suspension
    ("suspension.preload_gf=0", ["suspension.preload_gf", "> 0 gf"]),
    ("suspension.preload_gf=-2.5", ["suspension.preload_gf", "-2.5"]),
    ("suspension.preload_gf=500", ["suspension.preload_gf", "50 gf"]),
    ("suspension.preload_gf=nan", ["suspension.preload_gf", "finite"]),
    ("suspension.preload_gf='heavy'", ["suspension.preload_gf", "expected a number"]),
    ("suspension.offset_x_mm=50", ["suspension.offset_x_mm", "outside the slider"]),
    ("suspension.offset_y_mm=-50", ["suspension.offset_y_mm", "outside the slider"]),
    ("suspension.pitch_stiffness_uNm_rad=-1", ["suspension.pitch_stiffness_uNm_rad", ">= 0"]),
    ("suspension.use_stiffness=true", ["suspension.use_stiffness", "stiffness"]),
    ("suspension.preloadd_gf=2", ["suspension.preloadd_gf", "did you mean"]),
    # air
    ("air.properties='stndard'", ["air.properties", "did you mean", "standard"]),
    ("air.temperature_C=nan", ["air.temperature_C", "finite"]),
    ("air.temperature_C=1e6", ["air.temperature_C", "400"]),
    ("air.humidity_percent=150", ["air.humidity_percent", "100"]),
    ("air.humidity_percent=-5", ["air.humidity_percent", ">= 0"]),
    ("air.altitude_m=20000", ["air.altitude_m", "11000"]),
    ("air.p0_Pa=-1", ["air.p0_Pa", "> 0 Pa"]),
    ("air.p0_Pa=nan", ["air.p0_Pa", "finite"]),
    ("air.mean_free_path_nm=60", ["air.mean_free_path_nm", "custom"]),
    ("air.gamma=3", ["air.gamma", "1.67"]),
    ("air.viscosity=1e-5", ["air.viscosity", "did you mean"]),
    # solver
    ("solver.grid_nx=5", ["solver.grid_nx", ">= 9"]),
    ("solver.grid_nx=100000", ["solver.grid_nx", "2049"]),
    ("solver.grid_ny=4.5", ["solver.grid_ny", "integer"]),
    ("solver.grid='unifrm'", ["solver.grid", "did you mean", "uniform"]),
    ("solver.slip_model='fk2'", ["solver.slip_model", "allowed"]),
    ("solver.tolerance=-1", ["solver.tolerance", "> 0"]),
    ("solver.tolerance=nan", ["solver.tolerance", "finite"]),
    ("solver.max_iterations=0", ["solver.max_iterations", ">= 1"]),
    ("solver.initial_pitch_urad=1e6", ["solver.initial_pitch_urad", "5000"]),
    # heat
    ("heat.model='zhng'", ["heat.model", "did you mean", "zhang"]),
    ("heat.thermal_accommodation=2", ["heat.thermal_accommodation", "1"]),
    ("heat.thermal_accommodation=nan", ["heat.thermal_accommodation", "finite"]),
    ("heat.viscous_heating='yes'", ["heat.viscous_heating", "true or false"]),
    # body
    ("body.overrides={heater_recess_umm=2}", ["body.overrides.heater_recess_umm", "did you mean", "heater_recess_um"]),
    ("body.overrides={mesh_resolutoin=1}", ["body.overrides.mesh_resolutoin", "did you mean", "mesh_resolution"]),
    ("body.reference_temperature_C=nan", ["body.reference_temperature_C", "finite"]),
    ("body.heater_tcr_per_K=1", ["body.heater_tcr_per_K", "0.1"]),
    ("body.heater_contact_fraction=-0.5", ["body.heater_contact_fraction", "-0.5", "allowed"]),
    ("body.model='nosuchbody'", ["body.model", "nosuchbody"]),
    # coupling
    ("coupling.window_x=[0.9, 0.8]", ["coupling.window_x", "from < to"]),
    ("coupling.window_x=[]", ["coupling.window_x", "empty"]),
    ("coupling.window_y=[nan, 1.0]", ["coupling.window_y", "finite"]),
    ("coupling.window_y=[0.2, 1.5]", ["coupling.window_y[1]", "<= 1"]),
    ("coupling.max_iterations=0", ["coupling.max_iterations", ">= 1"]),
    ("coupling.relaxation='aitkn'", ["coupling.relaxation", "did you mean"]),
    ("coupling.relaxation_factor=1.5", ["coupling.relaxation_factor", "1"]),
    ("coupling.mapping_nx=1", ["coupling.mapping_nx", ">= 2"]),
    # interface, outputs, sections
    ("interface.contact_model='gw2'", ["interface.contact_model", "allowed"]),
    ("interface.slider_poisson=0.7", ["interface.slider_poisson", "0.5"]),
    ("outputs.vtu='yes'", ["outputs.vtu", "true or false"]),
    ("discs.rpm=7200", ["discs", "unknown section", "disk"]),
    ("case.nmae='x'", ["case.nmae", "did you mean"]),
]

THERMAL = ["thermal", FEMTO, "--power-mW", "10"]   # a valid thermal command line
# other command lines: (argv, substrings of the message, id), run with --out OUT
COMMAND_LINES = [
    (["static", FEMTO, "--grid", "5x5"], ["--grid", "5x5", "9x9"], "grid-5x5"),
    (["static", FEMTO, "--grid", "100000x100000"], ["--grid", "100000x100000", "GiB"], "grid-memory"),
    (["static", FEMTO, "--grid", "abc"], ["--grid", "abc"], "grid-text"),
    (["static", FEMTO, "--slip-model", "fk3"], ["--slip-model", "fk3"], "slip-model"),
    (["static"], ["CASE", "--rail"], "static-no-case"),
    (["static", FEMTO, "--rail", "r.dat", "--run", "u.dat"], ["CASE", "not both"], "static-case-and-cml"),
    (["static", "builtin:femto-tfcc"], ["femto-tfcc", "femto-tfc"], "builtin-typo"),
    (["static", "no_such_case.toml"], ["no_such_case.toml"], "missing-case-file"),
    (["static", FEMTO, "--set", "disk.rpm"], ["--set", "FIELD=VALUE"], "set-syntax"),
    (["thermal", FEMTO, "--power-mW", "1e9"], ["--power-mW", "2000 mW"], "thermal-1e9-mW"),
    (["thermal", FEMTO, "--power-mW", "-5"], ["--power-mW", "-5"], "thermal-negative"),
    (["thermal", FEMTO, "--power-mW", "nan"], ["--power-mW", "nan"], "thermal-nan"),
    ([*THERMAL, "--mesh-resolution", "0"], ["--mesh-resolution", "> 0"], "thermal-mesh-resolution"),
    ([*THERMAL, "--grid", "2x2"], ["--grid", "3 nodes"], "thermal-grid"),
    ([*THERMAL, "--grid", "100000x100000"], ["--grid", "GiB"], "thermal-grid-memory"),
    ([*THERMAL, "--abs-htc-W-m2K", "-1"], ["--abs-htc-W-m2K", ">= 0"], "thermal-htc"),
    ([*THERMAL, "--set", "body.overrides={heater_recess_umm=2}"],
     ["heater_recess_umm", "did you mean"], "thermal-body-typo"),
    ([*THERMAL, "--set", "body.overrides={mesh_resolution=1000}"], ["mesh_resolution", "GiB"], "thermal-mesh-memory"),
    (["export-protrusion", TD], ["workflow", "tfc touchdown"], "wrong-workflow-kind"),
    (["touchdown", "--rail", "r.dat"], ["--rail/--run", "both"], "cml-half"),
]
# workflow files with one bad --set: (command, file) -> [(FIELD=VALUE, substrings, id)], run with --out OUT
WORKFLOW_SETS = {
    ("touchdown", TD): [
        ("touchdown.powers_mW=[]", ["touchdown.powers_mW", "empty"], "td-empty-powers"),
        ("touchdown.powers_mW=[0.0, nan]", ["touchdown.powers_mW", "finite"], "td-nan-power"),
        ("touchdown.powers_mW=[-1.0, 10.0]", ["touchdown.powers_mW[0]", ">= 0 mW"], "td-negative-power"),
        ("touchdown.powers_mW=[10.0, 5000.0]", ["touchdown.powers_mW[1]", "2000 mW"], "td-huge-power"),
        ("touchdown.powers_mW=[10.0, 500.0]", ["touchdown.powers_mW", "500", "max_power_mW"], "td-above-max-power"),
        ("touchdown.max_power_mW=20", ["touchdown.powers_mW", "max_power_mW = 20"], "td-max-power-below-powers"),
        ("touchdown.powers_mWW=[1.0]", ["touchdown.powers_mWW", "did you mean"], "td-key-typo"),
        ("touchdown.criterion='glide'", ["touchdown.criterion", "glide-height"], "td-criterion"),
        ("touchdown.tolerance_mW=0", ["touchdown.tolerance_mW", "> 0"], "td-tolerance"),
        ("touchdown.threshold_nm=nan", ["touchdown.threshold_nm", "finite"], "td-threshold-nan"),
        ("touchdown.search='yes'", ["touchdown.search", "true or false"], "td-search-type"),
        ("case.disk.rpm=0", ["disk.rpm", "> 0"], "td-case-field"),
        ("case.body.overrides={heater_recess_umm=2}", ["heater_recess_umm", "did you mean"], "td-body-typo"),
        ("touchdwn.powers_mW=[1.0]", ["touchdwn", "did you mean"], "td-table-typo"),
    ],
    ("export-protrusion", EXPORT): [
        ("export_protrusion.powers_mW=[]", ["export_protrusion.powers_mW", "empty"], "export-empty-powers"),
        ("export_protrusion.powers_mW=[nan]", ["export_protrusion.powers_mW", "finite"], "export-nan"),
    ],
    ("ambient-sweep", AMBIENT): [
        ("ambient_sweep.ambient_temperatures_C=[]",
         ["ambient_sweep.ambient_temperatures_C", "empty"], "ambient-empty"),
        ("ambient_sweep.powers_mW=[nan]", ["ambient_sweep.powers_mW", "finite"], "ambient-nan"),
        ("ambient_sweep.on_failure='stop'", ["ambient_sweep.on_failure", "record", "error"], "ambient-on-failure"),
    ],
    ("compare-heat-models", COMPARE): [
        ("compare_heat_models.powers_mW=[]", ["compare_heat_models.powers_mW", "empty"], "compare-empty"),
        ("compare_heat_models.on_failure='eror'", ["compare_heat_models.on_failure", "did you mean"],
         "compare-on-failure"),
    ],
    ("two-dof", TWO_DOF): [
        ("two_dof.step_ns=1e6", ["two_dof.step_ns", "1e+06 ns", "fastest"], "two-dof-1ms-step"),
        ("two_dof.duration_us=0", ["two_dof.duration_us", "> 0"], "two-dof-duration"),
        ("two_dof.mass_mgg=1.0", ["two_dof.mass_mgg", "did you mean"], "two-dof-typo"),
        ("two_dof.k_N_m=nan", ["two_dof.k_N_m", "finite"], "two-dof-nan"),
    ],
}
# tfc check on workflow files: the same rules, nothing computed: (file, FIELD=VALUE, substrings, id)
CHECK_SETS = [
    (TD, "touchdown.powers_mW=[]", ["touchdown.powers_mW", "empty"], "check-wf-empty"),
    (TD, "touchdown.powers_mW=[10.0, 450.0]", ["max_power_mW"], "check-wf-max-power"),
    (TD, "touchdown.criterio='x'", ["touchdown.criterio", "did you mean"], "check-wf-key-typo"),
    (TD, "case.body.overrides={heater_recess_umm=2}", ["heater_recess_umm", "did you mean"], "check-wf-body-typo"),
    (TD, "case.solver.grid_nx=4", ["solver.grid_nx", ">= 9"], "check-wf-grid"),
    (EXPORT, "export_protrusion.powers_mW=[nan]", ["export_protrusion.powers_mW", "finite"], "check-wf-export-nan"),
    (TWO_DOF, "two_dof.step_ns=1e6", ["two_dof.step_ns", "fastest"], "check-wf-two-dof-step"),
    (TD, "workflow='touchdwn'", ["workflow", "touchdwn", "touchdown"], "check-wf-kind-typo"),
]

CASES = (
    [pytest.param(["check", FEMTO, "--set", s], m, id=f"check:{s}") for s, m in CASE_SETS]
    + [pytest.param(["static", FEMTO, "--set", s, "--out", "OUT"], m, id=f"static:{s}") for s, m in CASE_SETS[::6]
       if not s.startswith("body.")]  # (tfc static does not build the FE body)
    + [pytest.param([*argv, "--out", "OUT"], m, id=i) for argv, m, i in COMMAND_LINES]
    + [pytest.param([c, f, "--set", s, "--out", "OUT"], m, id=i) for (c, f), sets in WORKFLOW_SETS.items()
       for s, m, i in sets]
    + [pytest.param(["check", f, "--set", s], m, id=i) for f, s, m, i in CHECK_SETS]
)


GOOD = 'slider = "builtin:femto-tfc"\n[disk]\nrpm = 7200.0\nradius_mm = 20.0\n[suspension]\npreload_gf = 2.5\n'
# (case file text, substrings of the message)
CASE_FILES = [
    pytest.param('slider = "builtin:femto-tfc"\n[disk]\nrpm = \n', ["case.toml", "invalid TOML", "line 3"], id="toml-syntax"),
    pytest.param(GOOD.replace("femto-tfc", "nope"), ["slider.builtin", "nope", "femto-tfc"], id="slider-builtin"),
    pytest.param(GOOD.replace('slider = "builtin:femto-tfc"', '[slider]\nrail_file = "missing.dat"'),
                 ["slider.rail_file", "missing.dat", "No such file"], id="missing-rail-file"),
    pytest.param('slider = "builtin:femto-tfc"\n', ["suspension.preload_gf", "is required", "disk.rpm"],
                 id="required-keys"),
    pytest.param(GOOD + "[solver]\ngrid_nx = nan\n", ["solver.grid_nx", "integer"], id="toml-nan-int"),
    pytest.param(GOOD + "[air]\np0_Pa = nan\n", ["air.p0_Pa", "finite"], id="toml-nan-float"),
    pytest.param(GOOD + "[coupling]\nwindow_x = [nan, 1.0]\n", ["coupling.window_x", "finite"], id="toml-nan-list"),
    pytest.param(GOOD + "disk = 3\n", ["disk"], id="section-not-a-table"),
    pytest.param(GOOD + "[body]\noverrides = { heater_recess_umm = 2.0 }\n",
                 ["body.overrides.heater_recess_umm", "did you mean"], id="file-body-typo"),
    pytest.param(GOOD + "[body]\noverrides = { heater_recess_um = 'deep' }\n",
                 ["body.overrides.heater_recess_um", "bad value"], id="file-body-value"),
]


@pytest.mark.parametrize("text, expect", CASE_FILES)
def test_bad_case_file(text, expect, tmp_path, capsys):
    f = tmp_path / "case.toml"
    f.write_text(text)
    runs = [["check", str(f)]]
    if "[body]" not in text:  # (tfc static does not build the FE body)
        runs.append(["static", str(f), "--out", str(tmp_path / "out")])
    for argv in runs:
        rc = main(argv)
        _assert_clean_failure(rc, capsys.readouterr().err, expect, tmp_path / "out")


CML = REPO.parent / "shared" / "reference" / "cml-femto-tfc"
CML_EDITS = [
    pytest.param("8.0000E-004    6.3000E-005", "0.0000E+000    6.3000E-005", ["suspension.preload_gf", "> 0 gf"],
                 id="run.dat-f0-0"),
    pytest.param("   1.0000E+004    \n", "   0.0000E+000    \n", ["disk.rpm", "> 0 rpm"], id="run.dat-rpm-0"),
]


@pytest.mark.skipif(not CML.is_dir(), reason="shared/reference CML files not available")
@pytest.mark.parametrize("old, new, expect", CML_EDITS)
def test_bad_cml_run_dat(old, new, expect, tmp_path, capsys):
    text = (CML / "run.dat").read_text(errors="replace")
    assert old in text
    run = tmp_path / "run.dat"
    run.write_text(text.replace(old, new, 1))
    rc = main(["static", "--rail", str(CML / "rail.dat"), "--run", str(run), "--out", str(tmp_path / "out")])
    _assert_clean_failure(rc, capsys.readouterr().err, expect, tmp_path / "out")


def _sweep_file(tmp_path: Path, axis: str, values: str, extra: str = "") -> str:
    f = tmp_path / "sweep.toml"
    f.write_text(f'[base]\nworkflow = "touchdown"\ncase = "builtin:femto-tfc"\n{extra}\n'
                 f'[[sweep.axes]]\nfield = "{axis}"\nvalues = {values}\n')
    return str(f)


SWEEPS = [
    pytest.param("touchdown.powers_mWW", "[[10.0], [20.0]]", "", ["touchdown.powers_mWW", "did you mean"],
                 id="sweep-protocol-key-typo"),
    pytest.param("touchdown.tolerance_mW", "[0.1, -1.0]", "", ["values[1]", "touchdown.tolerance_mW", "> 0"],
                 id="sweep-protocol-value"),
    pytest.param("touchdown.powers_mW", "[[10.0], []]", "", ["values[1]", "empty"], id="sweep-empty-powers"),
    pytest.param("case.disk.rpmm", "[5400, 7200]", "", ["disk.rpmm", "did you mean"], id="sweep-case-typo"),
    pytest.param("case.disk.rpm", "[5400, 0]", "", ["values[1]", "disk.rpm"], id="sweep-case-value"),
    pytest.param("touchdwn.powers_mW", "[[1.0]]", "", ["touchdwn", "did you mean"], id="sweep-root-typo"),
    pytest.param("case.disk.rpm", "[5400]", "[base.touchdown]\ncriterio = 'x'\n", ["touchdown.criterio", "did you mean"],
                 id="sweep-base-protocol-typo"),
]


def _assert_clean_failure(rc, err, expect, out_dir: Path | None):
    assert rc == 2, err
    assert "Traceback" not in err, err
    for s in expect:
        assert s in err, f"{s!r} not in:\n{err}"
    if out_dir is not None:
        assert not out_dir.exists() or not any(out_dir.iterdir()), sorted(out_dir.rglob("*"))


@pytest.mark.parametrize("argv, expect", CASES)
def test_bad_input_exits_2_with_a_clear_message(argv, expect, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)  # a stray default ./results would be visible here
    out = tmp_path / "out"
    argv = [str(out) if a == "OUT" else a for a in argv]
    t0 = time.perf_counter()
    rc = main(argv)
    wall = time.perf_counter() - t0
    err = capsys.readouterr().err
    _assert_clean_failure(rc, err, expect, out)
    assert not (tmp_path / "results").exists()
    assert wall < 5.0, f"validation took {wall:.2f} s"  # (< 0.5 s each on an idle machine)


@pytest.mark.parametrize("axis, values, extra, expect", SWEEPS)
def test_bad_sweep_is_reported_before_any_case_runs(axis, values, extra, expect, tmp_path, capsys):
    f = _sweep_file(tmp_path, axis, values, extra)
    for argv in (["check", f], ["sweep", f, "--serial", "--out", str(tmp_path / "out")]):
        rc = main(argv)
        _assert_clean_failure(rc, capsys.readouterr().err, expect, tmp_path / "out")


def test_check_dry_validates_workflow_and_sweep_files(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["check", TD]) == 0
    out = capsys.readouterr().out
    assert "workflow 'touchdown'" in out and "valid (nothing computed)" in out and "max_power_mW = 400.0" in out
    assert "body model 'femto-tfc'" in out
    f = _sweep_file(tmp_path, "touchdown.tolerance_mW", "[0.1, 0.2]")
    assert main(["check", f]) == 0
    assert "valid: 2 cases of the 'touchdown' workflow" in capsys.readouterr().out
    assert not (tmp_path / "results").exists()


def test_the_suite_has_at_least_100_cases():
    assert len(CASES) + len(SWEEPS) + len(CASE_FILES) + len(CML_EDITS) >= 100


# ---- the OS and resources ------------------------------------------------------------------

def test_out_naming_a_file(tmp_path, capsys):
    f = tmp_path / "a_file"
    f.write_text("x")
    rc = main(["static", FEMTO, "--grid", "17x17", "--out", str(f)])
    _assert_clean_failure(rc, capsys.readouterr().err, ["--out", "is a file"], None)
    rc = main(["static", FEMTO, "--grid", "17x17", "--out", str(f / "below")])
    _assert_clean_failure(rc, capsys.readouterr().err, ["--out", "cannot create"], None)


def test_out_on_a_read_only_file_system(tmp_path, capsys, monkeypatch):
    real_mkdir = Path.mkdir

    def read_only(self, *a, **k):
        if str(self).startswith(str(tmp_path / "ro")):
            raise OSError(errno.EROFS, "Read-only file system", str(self))
        return real_mkdir(self, *a, **k)
    monkeypatch.setattr(Path, "mkdir", read_only)
    rc = main(["static", FEMTO, "--grid", "17x17", "--out", str(tmp_path / "ro")])
    _assert_clean_failure(rc, capsys.readouterr().err, ["--out", "read-only file system"], None)


def test_convert_cml_onto_a_read_only_location(tmp_path, capsys, monkeypatch):
    ref = REPO.parent / "shared" / "reference" / "cml-femto-tfc"
    rails = sorted(ref.glob("*ail*.dat")) if ref.is_dir() else []
    runs = sorted(ref.glob("*un*.dat")) if ref.is_dir() else []
    runs = [r for r in runs if "tfc" not in r.name.lower()]
    if not rails or not runs:
        pytest.skip("shared/reference CML files not available")
    import tfc.io.atomic as atomic

    def refuse(*a, **k):
        raise OSError(errno.EROFS, "Read-only file system", str(tmp_path / "case.toml"))
    monkeypatch.setattr(atomic, "atomic_write", refuse)
    rc = main(["convert-cml", str(rails[0]), str(runs[0]), "-o", str(tmp_path / "case.toml")])
    err = capsys.readouterr().err
    _assert_clean_failure(rc, err, ["--output", "case.toml", "read-only file system"], None)
    assert not (tmp_path / "case.toml").exists()


def test_disk_full_fails_the_run_and_lists_no_absent_file(tmp_path, capsys, monkeypatch):
    import tfc.io.records as records

    real = records.atomic_write

    def full_for_summary(path, *a, **k):
        if Path(path).name == "summary.json":
            raise OSError(errno.ENOSPC, "No space left on device", str(path))
        return real(path, *a, **k)
    monkeypatch.setattr(records, "atomic_write", full_for_summary)
    out = tmp_path / "out"
    rc = main(["static", FEMTO, "--grid", "17x17", "--no-vtu", "--no-png", "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 1 and "disk full" in err and "summary.json" in err and "Traceback" not in err, err
    run_dir, = out.iterdir()
    manifest = json.loads((run_dir / "manifest.json").read_text())
    assert manifest["status"] == "failed" and "No space left" in manifest["error"]
    for name in manifest["files"]:
        assert (run_dir / name).is_file(), name
    assert "summary.json" not in manifest["files"]
    assert not list(run_dir.glob(".*tmp*"))  # no temporary left behind


def test_unexpected_error_is_one_line_and_traceback_only_with_v(capsys, monkeypatch, tmp_path):
    import tfc.commands.static as static

    def boom(args):
        raise RuntimeError("solver exploded")
    monkeypatch.setattr(static, "run", boom)
    rc = main(["static", FEMTO, "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert rc == 1 and "RuntimeError: solver exploded" in err and "Traceback" not in err and "-v" in err
    rc = main(["-v", "static", FEMTO, "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert rc == 1 and "Traceback" in err


def test_memory_estimate_checked_before_allocation(monkeypatch, capsys, tmp_path):
    monkeypatch.setenv("TFC_MEMORY_LIMIT_GB", "0.01")  # 10 MiB: a 129² grid needs ~65 MiB
    rc = main(["static", FEMTO, "--out", str(tmp_path / "out")])
    _assert_clean_failure(rc, capsys.readouterr().err, ["129x129", "GiB", "4 kB per node", "available"],
                          tmp_path / "out")
    rc = main(["check", TD])
    _assert_clean_failure(rc, capsys.readouterr().err, ["193x193", "GiB"], None)


def test_corrupt_mesh_cache_is_rebuilt_with_a_warning(tmp_path, caplog):
    from fem_models import get_body_model
    from fem_models.mesh import build_mesh

    body = get_body_model("femto-tfc").with_resolution(0.5)
    bm = build_mesh(body, cache_dir=tmp_path, write_vtu=False)
    npz = tmp_path / f"{body.key()}.npz"
    data = npz.read_bytes()
    npz.write_bytes(data[: len(data) // 3])  # truncated, as by a killed writer or a full disk
    with caplog.at_level(logging.WARNING, logger="fem_models.mesh"):
        again = build_mesh(body, cache_dir=tmp_path, write_vtu=False)
    assert "unreadable" in caplog.text and "rebuilding" in caplog.text
    assert np.array_equal(again.x, bm.x) and np.array_equal(again.z, bm.z)
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="fem_models.mesh"):  # the rebuilt entry is good again
        build_mesh(body, cache_dir=tmp_path, write_vtu=False)
    assert "unreadable" not in caplog.text


def test_grid_5x5_is_a_clear_minimum_grid_error():
    from tfc.airbearing.setup import MIN_GRID_NODES, parse_grid

    with pytest.raises(ValueError, match="at least 9x9"):
        parse_grid("5x5")
    assert parse_grid(f"{MIN_GRID_NODES}x{MIN_GRID_NODES}") == (MIN_GRID_NODES, MIN_GRID_NODES)
