"""``tfc ambient-sweep``: the drive's ambient changes, the body stays stress-free at T_ref."""
import json
from pathlib import Path

import pytest

from fem_models.heater import DEFAULT_TCR
from tfc.cli import main

COARSE = ['--set', 'case.solver.grid_nx=49', '--set', 'case.solver.grid_ny=49',
          '--set', 'case.body.overrides.mesh_resolution=0.4']


def run_json(capsys, *argv):
    assert main(list(argv)) == 0
    return json.loads(capsys.readouterr().out)


def write_wf(tmp_path, temps, powers, extra=""):
    wf = tmp_path / "amb.toml"
    wf.write_text(f'workflow = "ambient-sweep"\ncase = "builtin:femto-tfc"\n{extra}'
                  f'[ambient_sweep]\nambient_temperatures_C = {temps}\npowers_mW = {powers}\n')
    return wf


def test_ambient_sweep_parts_add_up(tmp_path, capsys):
    wf = write_wf(tmp_path, [25.0, 50.0], [20.0])
    out = run_json(capsys, "ambient-sweep", str(wf), "--out", str(tmp_path), "--json", *COARSE)
    rows = {(r["ambient_C"], r["power_mW"]): r for r in out["rows"]}
    assert set(rows) == {(25.0, 0.0), (25.0, 20.0), (50.0, 0.0), (50.0, 20.0)}
    assert all(r["status"] == "ok" for r in rows.values())
    ref = rows[(25.0, 0.0)]
    for (T, P), r in rows.items():
        for q in ("fh_transducer", "min_spacing", "transducer_protrusion"):
            parts = r[f"{q}_air_nm"] + r[f"{q}_ambient_expansion_nm"] + r[f"{q}_heater_nm"]
            # the parts add up to the change from the reference ambient with the heater off
            # (A(T_ref) and B(T_ref) are the same problem, solved twice to the coupling tolerance)
            assert parts == pytest.approx(r[f"{q}_nm"] - ref[f"{q}_nm"], abs=0.02), (T, P, q)
        if P == 0.0:
            assert r["fh_transducer_heater_nm"] == 0.0
            assert r["heater_mean_temperature_C"] == pytest.approx(T, abs=1e-6)  # body isothermal
            assert r["heater_resistance_change_percent"] == pytest.approx(100 * DEFAULT_TCR * (T - 25.0), abs=1e-6)
        if T == 25.0:
            assert r["fh_transducer_air_nm"] == 0.0
            assert abs(r["fh_transducer_ambient_expansion_nm"]) < 0.02
    # heater on: the transducer flies lower and the film is hot
    assert rows[(50.0, 20.0)]["fh_transducer_heater_nm"] < -1.0
    assert rows[(50.0, 20.0)]["heater_mean_temperature_C"] > 60.0
    run = Path(out["run_dir"])
    for name in ("ambient_sweep.csv", "ambient_sweep.png", "summary.json", "manifest.json",
                 "ambient_50C_20mW.npz"):
        assert (run / name).is_file(), name
    header = (run / "ambient_sweep.csv").read_text().splitlines()[0].split(",")
    assert "fh_transducer_ambient_expansion_nm" in header and "heater_resistance_change_percent" in header


def test_homogeneous_back_roller_body_has_no_ambient_expansion_part(tmp_path, capsys):
    """One material, back-roller supports: the ambient change is a stress-free uniform
    expansion (tests/fem/test_heater.py), so the air bearing sees no change from it."""
    extra = ('[overrides]\n"coupling.constraint" = "back-roller"\n'
             '"body.overrides.region_materials" = {overcoat = "altic", writer = "altic", shield = "altic", pole = "altic", coil = "altic", heater = "altic"}\n')
    wf = write_wf(tmp_path, [60.0], [0.0], extra)
    out = run_json(capsys, "ambient-sweep", str(wf), "--out", str(tmp_path), "--json", *COARSE,
                   "--set", "case.outputs.png=false", "--set", "case.outputs.vtu=false")
    (r,) = out["rows"]
    assert r["status"] == "ok"
    assert abs(r["fh_transducer_ambient_expansion_nm"]) < 1e-3
    assert abs(r["transducer_protrusion_ambient_expansion_nm"]) < 1e-3
    assert r["peak_protrusion_nm"] < 1e-3
    assert r["fh_transducer_air_nm"] != 0.0  # the air's properties do change with temperature


def test_ambient_sweep_bad_protocol(tmp_path, capsys):
    wf = write_wf(tmp_path, [25.0], [-5.0])
    assert main(["ambient-sweep", str(wf), "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "ambient_sweep.powers_mW" in err and "out of range" in err


def test_shipped_workflow_file_is_valid():
    from tfc.config.loader import validate_table
    from tfc.workflows import load_workflow
    from tfc.workflows.ambient_sweep import PROTOCOL
    from tfc.workflows.cases import workflow_case

    doc, base = load_workflow(Path(__file__).resolve().parents[2] / "workflows" / "ambient_sweep_femto.toml")
    _, proto = validate_table(PROTOCOL, doc["ambient_sweep"])
    assert min(proto.ambient_temperatures) == pytest.approx(273.15) and max(proto.powers) > 0
    assert workflow_case(doc, base).coupling.constraint == "back-roller"
