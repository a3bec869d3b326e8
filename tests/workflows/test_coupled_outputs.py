"""Metrics, grid-convergence estimates, report figures and report.html of the coupled jobs
(coarse settings)."""
import csv
import json
from pathlib import Path

import numpy as np
import pytest

from fem_models.cholesky import BACKEND_ENV
from tfc.airbearing.kernels import KERNELS_ENV
from tfc.cli import main

COARSE = ['--set', 'case.solver.grid_nx=49', '--set', 'case.solver.grid_ny=49',
          '--set', 'case.body.overrides.mesh_resolution=0.4']


def run_json(capsys, *argv):
    assert main(list(argv)) == 0
    return json.loads(capsys.readouterr().out)


def read_csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def check_pngs(run: Path, expected: list[str]) -> None:
    """Every PNG of the run opens, has a sensible size and is not blank; the expected ones exist."""
    from matplotlib.image import imread

    pngs = sorted(p.relative_to(run).as_posix() for p in run.rglob("*.png"))
    assert set(expected) <= set(pngs), (expected, pngs)
    for name in pngs:
        img = imread(run / name)
        h, w = img.shape[:2]
        assert h >= 300 and w >= 400, (name, img.shape)
        rgb = img[..., :3]
        ink = np.mean(np.any(rgb < 0.9, axis=-1))   # fraction of non-white pixels
        assert 0.02 < ink < 0.98 and rgb.std() > 0.05, (name, ink, rgb.std())


def check_report(run: Path, chromium_images) -> None:
    """report.html embeds every PNG of the run; headless Chromium (where installed) loads each."""
    text = (run / "report.html").read_text()
    for p in run.rglob("*.png"):
        name = p.relative_to(run).as_posix()
        assert f'data-file="{name}"' in text, name
    assert "Summary" in text and "Settings" in text and "Citations" in text
    if chromium_images is not None:
        seen = chromium_images(run / "report.html")
        assert sorted(s["file"] for s in seen) == sorted(p.relative_to(run).as_posix() for p in run.rglob("*.png"))
        assert all(s["ok"] and s["w"] > 0 and s["h"] > 0 for s in seen), seen


@pytest.fixture(scope="module")
def touchdown_run(tmp_path_factory):
    import io
    from contextlib import redirect_stdout

    out_dir = tmp_path_factory.mktemp("td")
    buf = io.StringIO()
    # the headline reference is of the AMG path and the NumPy face fluxes (tests/conftest.py headline_reference)
    with redirect_stdout(buf), pytest.MonkeyPatch.context() as mp:
        mp.setenv(BACKEND_ENV, "none")
        mp.setenv(KERNELS_ENV, "numpy")
        assert main(["touchdown", str(Path(__file__).resolve().parents[2] / "workflows" / "touchdown_femto.toml"),
                     "--out", str(out_dir), "--json", *COARSE, "--set", "touchdown.powers_mW=[0.0, 20.0, 40.0, 60.0]",
                     "--set", "touchdown.tolerance_mW=2.0"]) == 0
    return json.loads(buf.getvalue())


def test_touchdown_table_carries_the_metrics(touchdown_run):
    run = Path(touchdown_run["run_dir"])
    rows = read_csv(run / "touchdown.csv")
    for col in ("peak_protrusion_x_mm", "protrusion_fwhm_x_um", "protrusion_fwhm_y_um", "min_spacing_x_mm",
                "spacing_transducer_nm", "spacing_trailing_pad_centre_nm", "transducer_temperature_rise_K",
                "heater_temperature_rise_K", "peak_efficiency_nm_per_mW", "transducer_efficiency_nm_per_mW",
                "backoff_ratio"):
        assert col in rows[0], col
    heated = [r for r in rows if float(r["power_mW"]) > 0]
    for r in heated:
        # the dome sits near the transducer and is tens of µm wide; the heater is hotter than the ABS
        assert abs(float(r["peak_protrusion_x_mm"]) - 0.835) < 0.03 and abs(float(r["peak_protrusion_y_mm"]) - 0.35) < 0.01
        # along x the built-in dome (transducer 15 µm from the trailing edge) is still above half its
        # peak at the trailing edge, so its x width is undefined (empty) rather than guessed
        assert r["protrusion_fwhm_x_um"] == "" or 5 < float(r["protrusion_fwhm_x_um"]) < 100
        assert 5 < float(r["protrusion_fwhm_y_um"]) < 150
        assert float(r["heater_temperature_rise_K"]) > float(r["transducer_temperature_rise_K"]) > 0
        assert 0.0 < float(r["backoff_ratio"]) < 1.0   # the air bearing pushes back part of the protrusion
    assert float(rows[0]["spacing_transducer_nm"]) == pytest.approx(float(rows[0]["fh_transducer_nm"]))
    eff = [float(r["transducer_efficiency_nm_per_mW"]) for r in rows]
    assert all(e > 0 for e in eff) and max(eff) - min(eff) > 0.01 * max(eff)   # a curve, not a constant
    s = json.loads((run / "summary.json").read_text())
    assert s["touchdown_metrics"]["spacing_transducer_nm"] == pytest.approx(s["touchdown_fh_transducer_nm"])


def test_touchdown_headline_is_unchanged(touchdown_run, headline_reference):
    """The quick start (workflows/touchdown_femto.toml) at these coarse settings gives the same numbers."""
    headline_reference("touchdown_femto.toml", touchdown_run)


def test_touchdown_grid_check_is_printed_and_recorded(touchdown_run):
    run = Path(touchdown_run["run_dir"])
    err = touchdown_run["grid_error_fh_transducer_nm"]
    assert err is not None and err > 0
    s = json.loads((run / "summary.json").read_text())
    g = s["grid_check"]
    assert g["air_bearing"]["discretization"] == "25x25" and g["air_bearing"]["ratio"] == 2.0
    # the estimate is the Richardson formula on the recorded values: the quick start's three
    # levels (grid_check_levels = 3: 49² → 35² → 25², the order observed, capped at p = 1)
    from tfc.coupling.resolution import observed_richardson

    ab = g["air_bearing"]
    fine, coarse = g["fine"]["fh_transducer_nm"], ab["coarse"]["fh_transducer_nm"]
    assert ab["middle_discretization"] == "35x35" and ab["step"] == pytest.approx(2 ** 0.5)
    expected = observed_richardson(fine, ab["middle"]["fh_transducer_nm"], coarse, ab["step"], 1.0)[0]
    assert ab["error"]["fh_transducer_nm"] == pytest.approx(expected)
    assert s["touchdown_power_grid_error_mW"] > 0
    rows = read_csv(run / "grid_check.csv")
    assert len(rows) == 1 and float(rows[0]["error_fh_transducer_nm"]) == pytest.approx(err)


def test_touchdown_figures_and_report(touchdown_run, chromium_images):
    run = Path(touchdown_run["run_dir"])
    check_pngs(run, ["touchdown.png", "efficiency.png", "touchdown_abs_maps.png", "touchdown_trailing_pad.png",
                     "touchdown_centreline.png"])
    check_report(run, chromium_images)


def test_export_metrics_grid_check_and_report(tmp_path, capsys, chromium_images):
    wf = tmp_path / "exp.toml"
    wf.write_text('workflow = "export-protrusion"\ncase = "builtin:femto-tfc"\n'
                  '[export_protrusion]\npowers_mW = [10.0, 20.0, 30.0]\n')
    out = run_json(capsys, "export-protrusion", str(wf), "--out", str(tmp_path), "--json", *COARSE,
                   "--set", "case.coupling.mapping_nx=11", "--set", "case.coupling.mapping_ny=11",
                   "--set", "case.outputs.vtu=false", "--set", "case.coupling.grid_check=air-bearing")
    run = Path(out["run_dir"])
    rows = read_csv(run / "summary.csv")
    assert [float(r["power_mW"]) for r in rows] == [10.0, 20.0, 30.0]
    assert all(float(r["grid_error_fh_nm"]) > 0 for r in rows) and out["grid_error_fh_transducer_nm_max"] > 0
    assert len(read_csv(run / "grid_check.csv")) == 3
    check_pngs(run, ["efficiency.png", "P_30mW/protrusion_trailing_pad.png", "P_30mW/protrusion_centreline.png"])
    check_report(run, chromium_images)


def test_compare_rows_flag_differences_below_the_grid_error(tmp_path, capsys, chromium_images, compare_workflow):
    wf = compare_workflow(powers_mW=[20.0], ambient_temperatures_C=[25.0])
    out = run_json(capsys, "compare-heat-models", str(wf), "--out", str(tmp_path), "--json", *COARSE,
                   "--set", "case.coupling.grid_check=air-bearing", "--set", "case.outputs.vtu=false")
    by = {r["model"]: r for r in out["rows"] if r["status"] == "ok"}   # the 20 mW rows
    assert by["chen"]["fh_diff_resolved"] is None and by["chen"]["grid_error_fh_nm"] > 0
    ju = by["ju"]
    assert ju["fh_diff_grid_error_nm"] is not None and ju["fh_diff_grid_error_nm"] >= 0
    assert ju["fh_diff_resolved"] == (abs(ju["fh_diff_nm"]) > ju["fh_diff_grid_error_nm"])
    # the error of the difference is far smaller than that of FH itself: most of it cancels
    assert ju["fh_diff_grid_error_nm"] < 0.5 * ju["grid_error_fh_nm"]
    assert out["fh_diffs_unresolved"] == (0 if ju["fh_diff_resolved"] else 1)
    run = Path(out["run_dir"])
    assert "spacing_transducer_nm" in read_csv(run / "comparison.csv")[0]
    check_pngs(run, ["comparison.png"])
    # the maps of each model's last point (its touch-down)
    for name in ("ju", "chen"):
        assert list(run.glob(f"{name}_25C_*mW_trailing_pad.png")) and list(run.glob(f"{name}_25C_*mW_centreline.png"))
    check_report(run, chromium_images)


def test_touchdown_grid_check_falls_back_below_a_crashing_companion():
    from types import SimpleNamespace as NS

    from tfc.coupling.metrics import derivative_curve
    from tfc.workflows.coupled_outputs import touchdown_grid_check

    def pt(P, ms):
        return NS(power=P, static=NS(min_spacing=ms))

    pts = [pt(0.0, 10e-9), pt(0.02, 5e-9), pt(0.03, 3e-9), pt(0.04, 1e-9), pt(0.044, 0.1e-9), pt(0.0445, 0.02e-9)]
    tried, meanwhile = [], []

    class Check:   # the coarse companion crashes within 10 % of touch-down
        def estimate(self, p, meanwhile=None):
            tried.append(p.power)
            if meanwhile is not None:
                meanwhile()
            ok = p.power < 0.041
            comp = {"discretization": "9x9", "error": {"fh_transducer_nm": 0.2}} if ok else \
                {"discretization": "9x9", "failed": "crash"}
            return {"power_mW": p.power * 1e3, "error_fh_transducer_nm": 0.2 if ok else None,
                    "error_min_spacing_nm": 0.3 if ok else None, "air_bearing": comp}

    outcome = NS(points=pts, threshold=0.0, touchdown_point=pts[-1])
    rows = [{"power_mW": p.power * 1e3, "min_spacing_nm": p.static.min_spacing * 1e9} for p in pts]
    est = touchdown_grid_check(Check(), outcome, rows, meanwhile=lambda: meanwhile.append(1))
    assert tried == [0.0445, 0.04]        # 44.0 mW is within 10 % of the failed 44.5 mW: skipped
    assert meanwhile == [1]               # the caller's other work ran once, with the first estimate
    # min-spacing error 0.3 nm over |d(min spacing)/dP| at 40 mW
    slope = derivative_curve([r["power_mW"] for r in rows], [r["min_spacing_nm"] for r in rows])[3]
    assert slope < 0 and est["touchdown_power_error_mW"] == pytest.approx(0.3 / abs(slope), rel=1e-12)


def test_models_that_coincide_are_not_counted_as_unresolved_differences():
    """Ju and Zhou equal Chen at 0 mW (no heat, no viscous source) on every grid: a zero
    difference with a zero error is nothing to resolve; a real one is judged against its error."""
    from tfc.workflows.coupled_outputs import grid_columns, grid_summary

    def est(fine, coarse):
        return {"power_mW": 0.0, "order": 1.0, "error_fh_transducer_nm": abs(fine - coarse),
                "fine": {"fh_transducer_nm": fine},
                "air_bearing": {"discretization": "49x49", "ratio": 2.0, "coarse": {"fh_transducer_nm": coarse}}}

    base = est(10.47, 10.83)
    same = grid_columns(est(10.47, 10.83), base, 0.0, False)
    assert same["fh_diff_grid_error_nm"] == 0.0 and same["fh_diff_resolved"] is None
    real = grid_columns(est(10.60, 10.95), base, 0.13, False)   # Δ 0.13 nm, its error 0.01 nm
    assert real["fh_diff_resolved"] is True
    tiny = grid_columns(est(10.475, 10.85), base, 0.005, False)  # Δ 0.005 nm, its error 0.015 nm
    assert tiny["fh_diff_resolved"] is False
    rows = [{**same, "fh_diff_nm": 0.0}, {**real, "fh_diff_nm": 0.13}, {**tiny, "fh_diff_nm": 0.005}]
    assert grid_summary(rows)["fh_diffs_unresolved"] == 1
