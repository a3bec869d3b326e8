"""Body calibration (issue 12): target readers, dome metrics, the fit and its input checks."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from fem_models import AbsLoad, SliderBody, body_for_slider, get_body_model
from fem_models.calibration import (BodyFit, ProtrusionTarget, compare_maps, dome_metrics,
                                    parse_free_parameters, read_target)
from tfc.errors import ConfigError, InputFileError
from tfc.geometry.grid import ABSGrid

L, W, T = 0.85e-3, 0.70e-3, 0.23e-3
#: a coarse femto body (≈4k dofs) for the fits
COARSE = {"mesh_resolution": 0.25, "heater_thickness_um": 1.0, "mesh_max_aspect": 5000}
WINDOW = (0.9, 1.0, 0.4, 0.6)
SHARED = Path(__file__).resolve().parents[3] / "shared"


def make_body(values):
    return body_for_slider(L, W, T, **{**COARSE, **values})


def synthetic_target(values, power=0.05, htc=1e5, n=41) -> ProtrusionTarget:
    """A target made by tfc itself with known parameters."""
    body = SliderBody(make_body(values), window=WINDOW, cache=False)
    sol = body.solve(power, AbsLoad(htc=htc))
    g = ABSGrid(np.linspace(WINDOW[0] * L, WINDOW[1] * L, n), np.linspace(WINDOW[2] * W, WINDOW[3] * W, n))
    return ProtrusionTarget(g.x, g.y, body.protrusion_on(g, sol).relative, "synthetic", power)


# ------------------------------------------------------------------------------------------------
def test_dome_metrics_of_a_gaussian_match_the_closed_form():
    # p = A exp(-(x-x0)^2/(2 sx^2) - (y-y0)^2/(2 sy^2)): FWHM = 2 sqrt(2 ln 2) s; peak off the nodes
    x, y = np.linspace(0, 100e-6, 401), np.linspace(0, 120e-6, 481)
    x0, y0, sx, sy = 41.13e-6, 57.71e-6, 9e-6, 14e-6
    X, Y = np.meshgrid(x, y, indexing="ij")
    p = 7e-9 * np.exp(-(X - x0) ** 2 / (2 * sx ** 2) - (Y - y0) ** 2 / (2 * sy ** 2))
    m = dome_metrics(x, y, p)
    k = 2 * math.sqrt(2 * math.log(2))
    assert m["fwhm_x_um"] == pytest.approx(k * sx * 1e6, rel=2e-4)
    assert m["fwhm_y_um"] == pytest.approx(k * sy * 1e6, rel=2e-4)
    # the parabola vertex places the peak well inside a cell (0.25 µm spacing)
    assert abs(m["peak_x_mm"] * 1e3 - x0 * 1e6) < 0.01 and abs(m["peak_y_mm"] * 1e3 - y0 * 1e6) < 0.01
    assert m["peak_nm"] == pytest.approx(7.0, rel=1e-3)
    # a dome cut by the edge: the width counts up to the edge
    cut = dome_metrics(x[:200], y, p[:200])
    assert cut["fwhm_x_um"] == pytest.approx(x[199] * 1e6 - (x0 - 0.5 * k * sx) * 1e6, rel=1e-3)
    c = compare_maps(x, y, 1.1 * p, p)
    assert c["peak_error"] == pytest.approx(0.1) and abs(c["fwhm_x_error"]) < 1e-12
    assert c["rms_over_peak"] == pytest.approx(0.1 * np.sqrt(np.mean((p / p.max()) ** 2)), rel=1e-9)


def test_read_target_npz_csv_and_cml_usergeom(tmp_path):
    x, y = np.linspace(0.6, 1.0, 5) * L, np.linspace(0.25, 0.75, 4) * W
    p = np.arange(20.0).reshape(5, 4) + 3.0  # nm, minimum 3 → shifted to 0
    np.savez(tmp_path / "a.npz", x_mm=x * 1e3, y_mm=y * 1e3, protrusion_nm=p, power_mW=np.float64(70))
    t = read_target(tmp_path / "a.npz")
    assert t.power == pytest.approx(0.07) and t.protrusion.min() == 0
    np.testing.assert_allclose(t.protrusion * 1e9, p - 3.0)
    X, Y = np.meshgrid(x, y, indexing="ij")
    rows = np.column_stack([X.ravel() * 1e3, Y.ravel() * 1e3, p.ravel()])[::-1]  # any row order
    np.savetxt(tmp_path / "a.csv", rows, delimiter=",", header="x_mm,y_mm,protrusion_nm", comments="")
    c = read_target(tmp_path / "a.csv")
    np.testing.assert_allclose(c.protrusion, t.protrusion, atol=1e-18)
    np.testing.assert_allclose(c.x, t.x)
    text = f"{x[0] * 1e3} {x[-1] * 1e3} {y[0] * 1e3} {y[-1] * 1e3}\n5 4\n" + "\n".join(
        " ".join(f"{v:.6f}" for v in row) for row in p) + "\n"
    (tmp_path / "Usergeom01.dat").write_text(text)
    u = read_target(tmp_path / "Usergeom01.dat")
    np.testing.assert_allclose(u.protrusion, t.protrusion, atol=1e-15)
    np.testing.assert_allclose(u.y, t.y, rtol=1e-12)
    (tmp_path / "bad.dat").write_text(text.replace("5 4", "5 5"))
    with pytest.raises(InputFileError, match="expected 5 x 5 = 25 heights"):
        read_target(tmp_path / "bad.dat")


def test_bad_targets_and_parameters_are_rejected_before_any_solve(monkeypatch):
    def no_solve(*a, **k):
        raise AssertionError("a body was solved")
    monkeypatch.setattr(SliderBody, "__init__", no_solve)
    x, y = np.linspace(0.8e-3, L, 11), np.linspace(0.3e-3, 0.4e-3, 9)
    good = np.ones((11, 9)) * 1e-9
    good[5, 4] = 3e-9
    free = parse_free_parameters({"heater_recess_um": [1, 6]})

    def fit(target, free=free):
        return BodyFit(make_body, target, 0.05, None, free)

    with pytest.raises(ConfigError, match=r"shape must be \(len\(x\), len\(y\)\) = \(11, 9\)"):
        fit(ProtrusionTarget(x, y, good.T))
    nan = good.copy()
    nan[2, 3] = np.nan
    with pytest.raises(ConfigError, match="1 NaN or infinite values"):
        fit(ProtrusionTarget(x, y, nan))
    with pytest.raises(ConfigError, match="outside the slider length"):
        fit(ProtrusionTarget(x + 0.1e-3, y, good))
    with pytest.raises(ConfigError, match="outside the slider width"):
        fit(ProtrusionTarget(x, y + 0.5e-3, good))
    with pytest.raises(ConfigError, match="flat"):
        fit(ProtrusionTarget(x, y, np.zeros_like(good)))
    with pytest.raises(ConfigError, match="unknown body parameter.*heater_recess_um"):
        parse_free_parameters({"heater_recess_mm": [1, 6]})
    with pytest.raises(ConfigError, match=r"did you mean 'heater_recess_um'"):
        parse_free_parameters({"heater_recess": [1, 6]})
    with pytest.raises(ConfigError, match="unknown body parameter"):
        parse_free_parameters({"mesh_resolution": [0.5, 1]})
    with pytest.raises(ConfigError, match="finite lower < upper"):
        parse_free_parameters({"heater_recess_um": [6, 1]})
    with pytest.raises(ConfigError, match="start 9 outside"):
        parse_free_parameters({"heater_recess_um": [1, 6, 9]})
    # a bound that makes the body invalid: heater reaching beyond the 230 µm thickness
    with pytest.raises(ConfigError, match=r"invalid at the corner heater_recess_um = 300.*taller than the body"):
        fit(ProtrusionTarget(x, y, good), parse_free_parameters({"heater_recess_um": [1, 300]}))
    # an overcoat too thin for heater + writer block at the lower bound
    with pytest.raises(ConfigError, match="overcoat_thickness_um = 5.*do not fit in the overcoat"):
        fit(ProtrusionTarget(x, y, good), parse_free_parameters({"overcoat_thickness_um": [5, 40]}))


def test_fit_recovers_a_known_heater_recess_from_a_synthetic_target():
    truth = {"heater_recess_um": 4.0}
    target = synthetic_target(truth)
    free = parse_free_parameters({"heater_recess_um": [1.0, 8.0, 2.0]})
    fit = BodyFit(make_body, target, 0.05, AbsLoad(htc=1e5), free, max_evaluations=30, diff_step=0.02)
    res = fit.run()
    assert res.parameters["heater_recess_um"] == pytest.approx(4.0, abs=0.15)
    assert res.start_metrics["rms_over_peak"] > 10 * res.metrics["rms_over_peak"]
    assert res.metrics["rms_over_peak"] < 0.01 and all(res.accepted.values())
    assert res.evaluations <= 30 and len(res.history) == res.evaluations


@pytest.mark.slow
def test_fit_recovers_two_known_parameters():
    truth = {"heater_recess_um": 5.0, "heater_width_um": 35.0}
    target = synthetic_target(truth)
    free = parse_free_parameters({"heater_recess_um": [1.0, 9.0, 3.0], "heater_width_um": [10.0, 60.0, 22.0]})
    res = BodyFit(make_body, target, 0.05, AbsLoad(htc=1e5), free, max_evaluations=45, diff_step=0.02).run()
    assert res.parameters["heater_recess_um"] == pytest.approx(5.0, abs=0.3)
    assert res.parameters["heater_width_um"] == pytest.approx(35.0, abs=2.0)
    assert res.metrics["rms_over_peak"] < 0.01


def test_heater_x_offset_places_the_heater_and_is_checked():
    b = body_for_slider(L, W, T, (L - 15e-6, 0.35e-3), heater_x_offset_um=-4.0, heater_thickness_um=1.0)
    h = b.heater_box
    assert 0.5 * (h.lo[0] + h.hi[0]) == pytest.approx(L - 19e-6, abs=1e-12)
    with pytest.raises(ConfigError, match="heater_x_offset"):
        body_for_slider(L, W, T, (L - 15e-6, 0.35e-3), heater_x_offset_um=15.0)


def test_femto_cml_preset_loads_its_calibration_data():
    from fem_models.body import calibrated_body_data

    data = calibrated_body_data("femto-cml")
    body = get_body_model("femto-cml", (0.828e-3, 0.35e-3))
    assert body.length == pytest.approx(0.8435e-3) and body.name == "femto-cml"
    for key in data["body"]["defaults"]:
        assert key in body.parameters
    # overridable like every body; another outline keeps the calibrated layout
    b2 = get_body_model("femto-cml", None, {"heater_recess_um": 7.5}, outline=(0.85e-3, 0.7e-3, 0.23e-3))
    assert b2.heater_box.lo[2] == pytest.approx(7.5e-6)
    fit = data["fit"]
    assert fit["power_mW"] == 70 and set(fit["metrics"]) >= {"peak_error", "rms_over_peak"}


# ------------------------------------------------------------------------------------------------
def _cli_case(tmp_path, recess_um=None):
    """A workflow on the built-in femto-tfc case with the coarse body, and its target made by tfc."""
    from tfc.config import load_case
    from tfc.workflows.fit_body import body_options, case_body_factory

    overrides = {"body.overrides": dict(COARSE)}
    case = load_case("builtin:femto-tfc", overrides)
    make, _, _ = case_body_factory(case)
    body = SliderBody(make({"heater_recess_um": recess_um} if recess_um else {}), window=WINDOW, cache=False,
                      **body_options(case))
    # 30 mW: the coupled verification's first step from the unheated flight must not touch down
    # (the built-in femto body with its metal structures protrudes ~0.36 nm/mW in flight at 20 mW)
    sol = body.solve(0.03, AbsLoad(htc=1e5))
    g = ABSGrid(np.linspace(WINDOW[0] * L, WINDOW[1] * L, 31), np.linspace(WINDOW[2] * W, WINDOW[3] * W, 31))
    p = body.protrusion_on(g, sol).relative
    np.savez(tmp_path / "target.npz", x_mm=g.x * 1e3, y_mm=g.y * 1e3, protrusion_nm=p * 1e9,
             power_mW=np.float64(30.0))
    wf = tmp_path / "fit.toml"
    wf.write_text('workflow = "fit-body"\ncase = "builtin:femto-tfc"\n[overrides]\n'
                  '"body.overrides" = {mesh_resolution = 0.25, heater_thickness_um = 1.0, mesh_max_aspect = 5000}\n'
                  '[fit_body]\ntarget = "target.npz"\nabs_load = "uniform"\nabs_htc_W_m2K = 1e5\n'
                  'mesh_resolution = 0.25\nmax_evaluations = 16\n')
    return wf


def test_cli_fit_body_writes_a_ready_case_table(tmp_path, capsys):
    from tfc.cli import main
    from tfc.toml_io import read_toml

    wf = _cli_case(tmp_path, recess_um=4.5)
    assert main(["fit-body", str(wf), "--free", "heater_recess_um=1:8:3", "--out", str(tmp_path / "runs"),
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["parameters"]["heater_recess_um"] == pytest.approx(4.5, abs=0.2)
    assert out["rms_over_peak"] < 0.01 and out["accepted"]["rms"]
    run = Path(out["run_dir"])
    for name in ("fitted_body.toml", "fit.json", "fit_history.csv", "fit_maps.npz", "fit_maps.png",
                 "fit_profiles.png", "summary.json", "manifest.json", "config.toml"):
        assert (run / name).is_file(), name
    body = read_toml(run / "fitted_body.toml")["body"]
    assert body["model"] == "femto-tfc" and body["overrides"]["heater_recess_um"] == pytest.approx(4.5, abs=0.2)
    assert body["overrides"]["mesh_resolution"] == 0.25  # the case's own overrides are kept
    with np.load(run / "fit_maps.npz") as d:
        np.testing.assert_allclose(d["residual_m"], d["model_m"] - d["target_m"])


def test_cli_fit_body_bad_inputs_exit_2_before_any_run(tmp_path, capsys):
    from tfc.cli import main

    wf = _cli_case(tmp_path)
    runs = tmp_path / "runs"
    base = ["fit-body", str(wf), "--out", str(runs)]
    assert main(base + ["--free", "heater_depth_um=1:8"]) == 2
    assert "unknown body parameter" in capsys.readouterr().err
    assert main(base + ["--free", "heater_recess_um=1:400"]) == 2
    assert "invalid at the corner heater_recess_um = 400" in capsys.readouterr().err
    assert main(base + ["--free", "heater_recess_um=1"]) == 2
    assert "KEY=LOWER:UPPER" in capsys.readouterr().err
    with np.load(tmp_path / "target.npz") as d:
        p = d["protrusion_nm"].copy()
        p[3, 3] = np.nan
        np.savez(tmp_path / "nan.npz", x_mm=d["x_mm"], y_mm=d["y_mm"], protrusion_nm=p)
        np.savez(tmp_path / "shape.npz", x_mm=d["x_mm"], y_mm=d["y_mm"][:-1], protrusion_nm=d["protrusion_nm"])
        np.savez(tmp_path / "outside.npz", x_mm=d["x_mm"] + 0.2, y_mm=d["y_mm"], protrusion_nm=d["protrusion_nm"])
    free = ["--free", "heater_recess_um=1:8", "--power-mW", "40"]
    for name, msg in (("nan.npz", "NaN"), ("shape.npz", "shape must be"), ("outside.npz", "outside the slider")):
        assert main(base + free + ["--target", str(tmp_path / name)]) == 2
        assert msg in capsys.readouterr().err
    assert main(base + free + ["--target", str(tmp_path / "missing.npz")]) == 2
    assert "no such target file" in capsys.readouterr().err
    assert not runs.exists()  # nothing ran, no record was started


def test_femto_cml_puts_the_transducer_on_the_dome():
    # the calibrated layout peaks at the transducer (first point of interest of the CML slider),
    # also under a uniform ABS coefficient instead of the coupled one it was fitted under
    xt, yt = 0.828e-3, 0.35e-3
    body = get_body_model("femto-cml", (xt, yt), {"h_back_W_m2K": 2000.0, "mesh_resolution": 0.5})
    s = SliderBody(body, window=(0.6, 1.0, 0.25, 0.75), cache=False).solve(0.07, AbsLoad(htc=5e5)).summary()
    # (the peak is the maximum FE node; the node planes near the transducer are ~2 µm apart here)
    assert abs(s["peak_protrusion_x_mm"] * 1e-3 - xt) <= 3e-6
    assert abs(s["peak_protrusion_y_mm"] * 1e-3 - yt) <= 3e-6
    # 70 mW at this coefficient: the order of the ANSYS dome (11.6 nm)
    assert 8.0 < s["peak_protrusion_nm"] < 16.0


@pytest.mark.slow
def test_cli_fit_body_verify_runs_one_coupled_equilibrium(tmp_path, capsys):
    from tfc.cli import main

    wf = _cli_case(tmp_path, recess_um=4.5)
    assert main(["fit-body", str(wf), "--free", "heater_recess_um=1:8:4.5", "--verify", "--out", str(tmp_path / "r"),
                 "--set", "fit_body.max_evaluations=4", "--set", "case.solver.grid_nx=33",
                 "--set", "case.solver.grid_ny=33", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    run = Path(out["run_dir"])
    fit = json.loads((run / "fit.json").read_text())
    # the coupled flight differs from the uniform coefficient of the fit: a different, finite dome
    assert np.isfinite(fit["verify"]["rms_over_peak"]) and fit["verify"]["model_peak_nm"] > 0
    assert fit["verify_flying"]["fh_transducer_nm"] < fit["verify_flying"]["fh_transducer_0mW_nm"]
    assert (run / "verify_maps.png").is_file() and (run / "verify_profiles.png").is_file()


def test_two_level_fit_steps_on_the_fine_mesh_with_the_coarse_jacobian():
    # the coarse mesh (resolution 0.15) leaves a mesh offset the fine level (0.25, the target's)
    # removes in a few single-solve steps with the coarse fit's Jacobian
    from tfc.workflows.fit_body import _two_level

    target = synthetic_target({"heater_recess_um": 4.0})
    free = parse_free_parameters({"heater_recess_um": [1.0, 8.0, 2.0]})

    def coarse_body(values):
        return make_body({**values, "mesh_resolution": 0.15})

    coarse = BodyFit(coarse_body, target, 0.05, AbsLoad(htc=1e5), free, max_evaluations=20, diff_step=0.02)
    fine = BodyFit(make_body, target, 0.05, None, free, max_evaluations=5, diff_step=0.02,
                   jacobian=np.zeros((1, 1)))
    fine.abs_load = AbsLoad(htc=1e5)
    res = _two_level(coarse, fine)
    assert res.parameters["heater_recess_um"] == pytest.approx(4.0, abs=0.1)
    assert res.metrics["rms_over_peak"] < 0.005
    stages = [h["stage"] for h in res.history]
    n_fine = stages.count("fine")
    assert 2 <= n_fine <= 5 and stages[:len(stages) - n_fine] == ["coarse"] * (len(stages) - n_fine)
    assert res.evaluations == len(res.history) and res.start["heater_recess_um"] == 2.0
    # the coarse level alone misses the fine target by more than the two-level fit
    assert abs(coarse.history[-1]["peak_error"]) > abs(res.metrics["peak_error"])
