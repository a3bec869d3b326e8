"""End-to-end runs of the TFC workflows through the CLI, on coarse settings."""
import json
from pathlib import Path

import numpy as np
import pytest

from tfc.cli import main

ROOT = Path(__file__).resolve().parents[2]
SHARED = ROOT.parent / "shared"
COARSE = ['--set', 'case.solver.grid_nx=49', '--set', 'case.solver.grid_ny=49',
          '--set', 'case.body.overrides.mesh_resolution=0.5']  # the heater film inside the 6 µm stack needs >= 0.5


def run_json(capsys, *argv):
    assert main(list(argv)) == 0
    return json.loads(capsys.readouterr().out)


def test_compare_heat_models(tmp_path, capsys, compare_workflow):
    wf = compare_workflow(powers_mW=[20.0], ambient_temperatures_C=[25.0, 50.0], baseline="chen", touchdown=False)
    out = run_json(capsys, "compare-heat-models", str(wf), "--out", str(tmp_path), "--json", *COARSE)
    rows = out["rows"]
    assert len(rows) == 4 and out["baseline"] == "chen"
    ok = [r for r in rows if r["status"] == "ok"]
    assert len(ok) == 4
    for r in ok:
        if r["model"] == "chen":
            assert r["fh_diff_nm"] == 0.0 and r["fh_rel_diff_percent"] == 0.0
        assert r["transducer_temperature_C"] > r["ambient_C"] and r["heater_temperature_C"] > r["transducer_temperature_C"]
        assert r["htc_transducer_W_m2K"] > 0 and r["heat_flux_transducer_W_m2"] != 0
    # Ju's σ_T = 1 cools the ABS more than Chen's 0.9 (spec §7.4): less protrusion, higher FH
    by = {(r["model"], r["ambient_C"]): r for r in ok}
    assert by[("ju", 25.0)]["peak_protrusion_nm"] < by[("chen", 25.0)]["peak_protrusion_nm"]
    assert by[("ju", 25.0)]["htc_transducer_W_m2K"] > by[("chen", 25.0)]["htc_transducer_W_m2K"]
    # a hotter drive expands the body: the transducer flies lower at the same power
    assert by[("chen", 50.0)]["fh_transducer_nm"] != by[("chen", 25.0)]["fh_transducer_nm"]
    run = Path(out["run_dir"])
    for name in ("comparison.csv", "touchdown.csv", "comparison.md", "comparison.png", "summary.json",
                 "manifest.json"):
        assert (run / name).is_file(), name
    assert "| model |" in (run / "comparison.md").read_text()


@pytest.mark.slow
def test_compare_heat_models_up_to_touchdown(tmp_path, capsys, compare_workflow):
    """Two models to touch-down (coarse): a touch-down power per model, the touch-down rows and
    their difference to the baseline."""
    models = ({"name": "chen", "model": "chen", "viscous_heating": False},
              {"name": "zhang-continuum", "model": "zhang", "conduction": "continuum", "viscous_heating": True})
    # threshold 1 nm, a glide-height-like threshold: the last nm to contact costs (coarse) 100s of mW
    wf = compare_workflow(models, powers_mW=[0.0, 30.0, 90.0], baseline="chen", tolerance_mW=1.0, threshold_nm=1.0)
    out = run_json(capsys, "compare-heat-models", str(wf), "--out", str(tmp_path), "--json", *COARSE)
    td = {r["model"]: r for r in out["touchdown"]}
    assert set(td) == {"chen", "zhang-continuum"}
    for r in td.values():
        # 1 mW tolerance (continuation down to 0.5 mW steps) at ~0.15 nm/mW: a flying power a
        # few tenths of a nm from contact; a 0.5 mW step may crash short of the crossing, which
        # the search then says (the 0.1 mW acceptance: tests/coupling/test_tfc_loop.py)
        assert r["termination"] in ("crossing", "crash-after-halving") and 0.95 < r["min_spacing_nm"] < 1.3, td
    assert td["chen"]["touchdown_diff_mW"] == 0.0
    # continuum conduction (no temperature jump) cools the ABS more: touch-down needs more power
    assert td["zhang-continuum"]["touchdown_power_mW"] > td["chen"]["touchdown_power_mW"]
    assert sum(r["status"] == "touchdown" for r in out["rows"]) == 2
    # 90 mW is past the 1 nm threshold: still a row per model with its status (the table goes on
    # past touch-down; a crashed power is a row with status "crash" and no FH)
    past = [r for r in out["rows"] if r["power_mW"] == 90.0]
    assert len(past) == 2 and all(r["status"] in ("ok", "crash") for r in past)
    assert all((r["fh_transducer_nm"] is None) == (r["status"] == "crash") for r in past)


def test_export_protrusion_files(tmp_path, capsys):
    wf = tmp_path / "exp.toml"
    wf.write_text('workflow = "export-protrusion"\ncase = "builtin:femto-tfc"\n'
                  '[export_protrusion]\npowers_mW = [12.5, 25.0]\n')
    out = run_json(capsys, "export-protrusion", str(wf), "--out", str(tmp_path), "--json", *COARSE,
                   "--set", "case.coupling.mapping_nx=21", "--set", "case.coupling.mapping_ny=11")
    run = Path(out["run_dir"])
    # one folder per power, each with its own Usergeom01.dat (CML adds every UsergeomNN.dat of
    # a folder, so two powers must never share one)
    assert [r["folder"] for r in out["rows"]] == ["P_12.5mW", "P_25mW"] and not out["failed"]
    assert not list(run.glob("Usergeom*.dat"))
    folder = run / "P_25mW"
    z = np.load(folder / "protrusion.npz")
    assert z["protrusion_m"].shape == (z["grid_x_m"].size, z["grid_y_m"].size)
    assert float(z["power_W"]) == pytest.approx(0.025) and z["protrusion_m"].max() > 1e-9
    header = (folder / "protrusion.csv").read_text().splitlines()[0]
    assert header == "x_mm,y_mm,protrusion_nm"
    ug = (folder / "Usergeom01.dat").read_text().splitlines()
    xl, xu, yl, yu = map(float, ug[0].split())
    assert (xl, xu) == pytest.approx((0.75 * 0.85, 0.85)) and (yl, yu) == pytest.approx((0.33 * 0.7, 0.67 * 0.7))
    assert ug[1].split() == ["21", "11"] and len(ug) == 2 + 21
    vals = np.array([list(map(float, line.split())) for line in ug[2:]])
    assert vals.shape == (21, 11) and vals.min() == pytest.approx(0.0, abs=1e-9)
    assert list((run / "P_12.5mW").glob("Usergeom*.dat")) == [run / "P_12.5mW" / "Usergeom01.dat"]
    import meshio

    vtu = meshio.read(folder / "protrusion_abs.vtu")
    assert vtu.points[:, 0].max() == pytest.approx(0.85)        # mm, as the point data names say
    np.testing.assert_array_equal(vtu.point_data["x_mm"], vtu.points[:, 0])
    readme = (run / "README.txt").read_text()
    assert "ADDS" in readme and "P_25mW/" in readme
    for p in [folder / "Usergeom01.dat", run / "README.txt", run / "summary.json"]:
        assert p.stat().st_mode & 0o044, p                      # group/other readable


@pytest.mark.skipif(not (SHARED / "reference" / "cml-femto-tfc").is_dir(), reason="../shared/reference absent")
def test_touchdown_from_cml_files_maps_tfcrun(tmp_path, capsys):
    ref = SHARED / "reference" / "cml-femto-tfc"
    out = run_json(capsys, "touchdown", "--rail", str(ref / "rail.dat"), "--run", str(ref / "run.dat"),
                   "--tfcrun", str(ref / "TFCrun.dat"), "--out", str(tmp_path), "--json", *COARSE,
                   "--set", "touchdown.search=false", "--set", "touchdown.powers_mW=[0.0]")
    s = out["settings"]
    # TFCrun.dat: 5 mW heater power joins the sweep; mapping window, cooling and convergence land
    assert s["touchdown"]["powers_mW"] == [0.0, 5.0]
    assert s["coupling"]["window_x"] == [0.75, 1.0] and s["coupling"]["window_y"] == [0.33, 0.67]
    assert s["coupling"]["constraint"] == "back-fixed" and s["coupling"]["fh_tolerance_nm"] == 0.01
    assert [r["power_mW"] for r in out["rows"]] == [0.0, 5.0]
    assert out["rows"][1]["fh_transducer_nm"] < out["rows"][0]["fh_transducer_nm"]
    # every row says where the minimum spacing is and how far the transducer flies above it
    for r in out["rows"]:
        assert 0.0 <= r["min_spacing_x_mm"] <= 1.25 and 0.0 <= r["min_spacing_y_mm"] <= 1.0
        assert r["transducer_minus_min_spacing_nm"] == pytest.approx(r["fh_transducer_nm"] - r["min_spacing_nm"])
        assert r["transducer_minus_min_spacing_nm"] >= -0.05
    header = (Path(out["run_dir"]) / "touchdown.csv").read_text().splitlines()[0].split(",")
    assert {"min_spacing_x_mm", "min_spacing_y_mm", "transducer_minus_min_spacing_nm"} <= set(header)
    # without a search there is no touch-down point: its location keys are there, empty
    summary = json.loads((Path(out["run_dir"]) / "summary.json").read_text())
    assert summary["touchdown_min_spacing_x_mm"] is None and "touchdown_transducer_minus_min_spacing_nm" in summary


@pytest.mark.slow
def test_shipped_compare_file_gives_a_full_table(tmp_path, capsys, headline_reference):
    """workflows/compare_heat_models_femto.toml at coarse settings and one ambient temperature:
    every model reaches its touch-down, no row is lost (the full file: see the report)."""
    out = run_json(capsys, "compare-heat-models", str(ROOT / "workflows" / "compare_heat_models_femto.toml"),
                   "--out", str(tmp_path), "--json", *COARSE, "--set", "compare_heat_models.ambient_temperatures_C=[25]",
                   "--set", "compare_heat_models.tolerance_mW=1.0", "--set", "compare_heat_models.threshold_nm=1.0")
    names = [m["name"] for m in out["settings"]["models"]]
    assert len(out["rows"]) >= len(names) * 4 and all(r["status"] in ("ok", "touchdown") for r in out["rows"])
    td = {r["model"]: r for r in out["touchdown"]}
    assert set(td) == set(names)
    # at a 1 mW tolerance the continuation stops 0.5 mW short of the branch end: the flying
    # power reported is within a few tenths of a nm of contact, the search may then say the
    # branch ended by a crash after halving, never reports the crash itself
    for r in td.values():
        assert 20.0 < r["touchdown_power_mW"] < 300.0 and 0.95 < r["min_spacing_nm"] < 1.5, td
        assert r["termination"] in ("crossing", "crash-after-halving"), td
    headline_reference("compare_heat_models_femto.toml", out)
