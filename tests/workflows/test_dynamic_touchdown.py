"""The dynamic touch-down workflow: detection rule, observables, bad input before any compute,
the smooth-disk limit (dynamics = statics) and the shipped coarse workflow end to end."""
import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

import tfc.workflows.builtin  # noqa: F401  (registers every workflow)
from tfc.errors import ConfigError, InputFileError
from tfc.workflows import apply_overrides, load_workflow, run_workflow
from tfc.workflows.dynamic_touchdown import (band_passed, detect_touchdown, plan, power_observables,
                                             rise_power)

ROOT = Path(__file__).resolve().parents[2]
WF = ROOT / "workflows" / "dynamic_touchdown_femto.toml"


# ---- the detection rule -----------------------------------------------------------------------

def test_rise_power_interpolates_the_threshold_crossing():
    # baseline max(1, 1) = 1, threshold 3 * 1 + 0 = 3: crossed between 20 mW (1) and 30 mW (5)
    out = rise_power([0, 10, 20, 30, 40], [1, 1, 1, 5, 9], baseline_powers=2, factor=3.0, floor=0.0)
    assert out["threshold"] == 3.0 and out["baseline"] == 1.0
    assert out["first_above_mW"] == 30
    assert out["power_mW"] == pytest.approx(25.0, abs=1e-12)
    # the floor adds to the threshold: 3 + 4 = 7 is crossed between 30 (5) and 40 (9) at 35
    assert rise_power([0, 10, 20, 30, 40], [1, 1, 1, 5, 9], baseline_powers=2, factor=3.0,
                      floor=4.0)["power_mW"] == pytest.approx(35.0, abs=1e-12)


def test_rise_power_without_a_rise_or_data():
    assert rise_power([0, 10, 20], [1, 1.1, 1.2], baseline_powers=2, factor=3.0, floor=0.1)["power_mW"] is None
    assert rise_power([0, 10], [1, 9], baseline_powers=2, factor=3.0, floor=0.0)["power_mW"] is None
    # a failed power (None) is skipped, not read as zero; unsorted input is sorted by power
    out = rise_power([30, 0, 10, 20], [5, 1, None, 1], baseline_powers=2, factor=3.0, floor=0.0)
    assert out["power_mW"] == pytest.approx(25.0)


def test_detect_touchdown_reports_the_chosen_detector():
    rows = [{"power_mW": P, "fh_transducer_3sigma_nm": m, "ae_band_energy_dB": ae, "contact_force_mean_mN": c}
            for P, m, ae, c in [(0, 0.1, -40, 0.0), (10, 0.1, -40, 0.0), (20, 0.1, -20, 0.0),
                                (30, 1.0, -10, 0.1), (40, 2.0, 0, 1.0)]]
    disp = {"baseline_powers": 2, "rise_factor": 3.0, "modulation_floor_nm": 0.05, "ae_floor_dB": 6.0,
            "contact_fraction": 1e-3, "detect_by": "contact"}
    preload = 0.0245                          # N: the contact floor is 1e-3 of it = 0.0245 mN
    det = detect_touchdown(rows, disp, preload)
    assert det["reported_by"] == "contact"
    assert det["dynamic_touchdown_power_mW"] == pytest.approx(20 + 10 * 0.0245 / 0.1)
    assert det["ae"]["power_mW"] < det["contact"]["power_mW"]        # -40 dB + 6 dB crossed before 20 mW
    first = detect_touchdown(rows, {**disp, "detect_by": "first"}, preload)
    assert first["reported_by"] == "ae"
    assert first["dynamic_touchdown_power_mW"] == det["ae"]["power_mW"]


def test_a_baseline_in_contact_is_reported():
    from tfc.workflows.dynamic_touchdown import baseline_warnings

    disp = {"baseline_powers": 2}
    flying = [{"power_mW": P, "contact_time_fraction": c} for P, c in ((0, 0.0), (20, 0.0), (60, 0.5))]
    assert baseline_warnings(flying, disp) == []
    touched = [{"power_mW": P, "contact_time_fraction": c} for P, c in ((0, 0.0), (65, 0.8), (75, 0.7))]
    (w,) = baseline_warnings(touched, disp)
    assert "[65]" in w and "baseline_powers" in w
    assert "no power is left" in baseline_warnings(flying[:2], disp)[0]


def test_backoff_is_where_the_dynamic_fh_stops_following_the_static_slope():
    from tfc.workflows.dynamic_touchdown import backoff_power

    # static slopes -0.1 everywhere; dynamic -0.1, -0.1, -0.08, -0.02 (ratio 0.2 from 50 mW on)
    static = {0: 10.0, 20: 8.0, 40: 6.0, 50: 5.0, 60: 4.0}
    dyn = {0: 10.0, 20: 8.0, 40: 6.0, 50: 5.2, 60: 5.0}
    rows = [{"power_mW": P, "static_fh_transducer_nm": static[P], "fh_transducer_mean_nm": dyn[P]} for P in static]
    out = backoff_power(rows, 0.5)
    assert out["power_mW"] == 50
    assert out["slope_ratio"] == pytest.approx(0.2) and out["static_slope_nm_per_mW"] == pytest.approx(-0.1)
    assert backoff_power(rows[:4], 0.5)["power_mW"] is None         # 0.8 of the static fall: not yet
    assert backoff_power(rows, 0.1)["power_mW"] is None


# ---- observables ------------------------------------------------------------------------------

def test_band_pass_keeps_the_band_only():
    fs, n = 10e6, 4000
    t = np.arange(n) / fs
    low = np.sin(2 * np.pi * 50e3 * t)        # whole periods in the record: exact FFT bins
    high = 0.3 * np.sin(2 * np.pi * 300e3 * t)
    out = band_passed(low + high + 2.0, fs, (100e3, 600e3))
    assert np.max(np.abs(out - high)) < 1e-10


def _history(n=2001, dt=1e-7):
    t = np.arange(n) * dt
    f = 250e3
    fh = 5e-9 + 0.2e-9 * np.sin(2 * np.pi * f * t)
    fc = np.where(np.arange(n) % 4 == 0, 2e-4, 0.0)           # in contact a quarter of the time
    return t, {"t": t, "fh_transducer": fh, "min_spacing": fh - 1e-9, "pitch": np.full(n, 1e-4),
               "roll": np.zeros(n), "contact_force": fc, "friction_x": 0.3 * fc, "friction_y": 0.4 * fc,
               "adhesion_force": np.full(n, 5e-5), "disk_height_transducer": np.zeros(n)}


def test_power_observables_of_a_manufactured_history():
    t, h = _history()
    settle = 0.4e-4
    row, sp = power_observables(h, {"air_bearing_modes": {"modes": [
        {"frequency_kHz": 200.0, "damping_ratio": 0.01}, {"frequency_kHz": 600.0, "damping_ratio": -0.002}]}},
        settle=settle, disk_speed=20.0, band=(100e3, 900e3), static={"fh_transducer_nm": 5.0})
    sel = t >= settle
    assert row["fh_transducer_mean_nm"] == pytest.approx(np.mean(h["fh_transducer"][sel]) * 1e9, rel=1e-12)
    assert row["fh_transducer_3sigma_nm"] == pytest.approx(3 * 0.2 / math.sqrt(2), rel=2e-3)
    assert row["fh_drift_nm"] == pytest.approx(0.2, rel=1e-3)
    assert row["contact_time_fraction"] == pytest.approx(0.25, abs=2e-3)
    # |F_f| = 0.5 F_c; frictional heat q = |F_f| U
    assert row["friction_force_peak_mN"] == pytest.approx(0.1, rel=1e-12)
    assert row["friction_heat_mean_mW"] == pytest.approx(row["friction_force_mean_mN"] * 20.0, rel=1e-12)
    assert row["adhesion_force_mean_mN"] == pytest.approx(0.05)
    # AE: the velocity amplitude of the 250 kHz motion, 2π f A, is in the band: rms = 2π f A / √2
    v_rms = 2 * np.pi * 250e3 * 0.2e-9 / math.sqrt(2)
    assert row["ae_rms_velocity_mm_s"] == pytest.approx(v_rms * 1e3, rel=2e-2)
    assert row["unstable_modes"] == 1 and row["min_damping_ratio"] == -0.002
    assert sp["f_Hz"].size == sp["velocity_psd_dB_re_mm2_s2_Hz"].size
    # with the run's own frictional heat history (Σ μ p_c |U| A) that one is reported
    row2, _ = power_observables({**h, "friction_heat": 7.0 * h["contact_force"]}, {}, settle=settle,
                                disk_speed=20.0, band=None, static={"fh_transducer_nm": 5.0})
    assert row2["friction_heat_peak_mW"] == pytest.approx(7.0 * 0.2, rel=1e-12)
    assert row2["ae_band_energy_dB"] is None and row2["min_damping_ratio"] is None


# ---- bad input: a clear error before anything is computed -------------------------------------

def _doc(**protocol):
    doc, base = load_workflow(WF)
    return apply_overrides(doc, {f"dynamic_touchdown.{k}": v for k, v in protocol.items()}), base


@pytest.mark.parametrize("protocol, path, words", [
    ({"powers_mW": []}, "dynamic_touchdown.powers_mW", "empty"),
    ({"powers_mW": [10.0, -5.0]}, "dynamic_touchdown.powers_mW[1]", ">= 0"),
    ({"sim_time_ms": 0.001, "settle_time_ms": 0.01}, "dynamic_touchdown.sim_time_ms", "settling"),
    ({"dynamics.duration_us": 50.0}, "dynamic_touchdown.dynamics.duration_us", "set by the workflow"),
    ({"dynamics.interface.enabled": False}, "dynamic_touchdown.dynamics.interface.enabled", "contact"),
    ({"dynamics.grid_nx": 4}, "dynamic_touchdown.dynamics.grid_nx", "allowed: >= 9 and <= 1025"),
    ({"sim_time_us": 1.0}, "dynamic_touchdown.sim_time_us", "sim_time_ms"),
])
def test_bad_input_errors_before_any_run(tmp_path, protocol, path, words):
    doc, base = _doc(**protocol)
    with pytest.raises(ConfigError) as e:
        run_workflow(doc, base_dir=base, out_root=tmp_path / "runs")
    hits = [p for p in e.value.problems if p.path == path]
    assert hits, [p.path for p in e.value.problems]
    assert words in hits[0].message
    assert not (tmp_path / "runs").exists() or not any((tmp_path / "runs").iterdir())


def test_every_protocol_problem_is_reported_at_once():
    doc, base = _doc(powers_mW=[], sim_time_ms=0.001, settle_time_ms=0.002)
    with pytest.raises(ConfigError) as e:
        plan(doc, base)
    assert {p.path for p in e.value.problems} == {"dynamic_touchdown.powers_mW", "dynamic_touchdown.sim_time_ms"}


def test_a_case_without_contact_model_is_refused(tmp_path):
    doc, base = _doc()
    doc = apply_overrides(doc, {"case.interface.contact_model": "none"})
    with pytest.raises(ConfigError) as e:
        plan(doc, base)
    assert any(p.path == "interface.contact_model" for p in e.value.problems)


@pytest.mark.parametrize("text", ["x_mm,height_nm\n0.0,0.1\n0.001,nan\n0.002,0.3\n",
                                  "x_mm,height_furlong\n0.0,0.1\n0.001,0.2\n0.002,0.3\n",
                                  "x_mm,height_nm,extra\n0.0,0.1,1\n0.001,0.2,1\n"])
def test_a_bad_track_file_is_refused_before_any_run(tmp_path, text):
    (tmp_path / "track.csv").write_text(text)
    doc, _ = _doc()
    doc = apply_overrides(doc, {"dynamic_touchdown.dynamics.disk": {"kind": "track", "track_csv": "track.csv"}})
    with pytest.raises((ConfigError, InputFileError)):
        run_workflow(doc, base_dir=tmp_path, out_root=tmp_path / "runs")
    assert not (tmp_path / "runs").exists() or not any((tmp_path / "runs").iterdir())


# ---- end to end ---------------------------------------------------------------------------------

def _smooth_doc(engine, powers):
    doc, base = _doc(powers_mW=powers, sim_time_ms=0.01, settle_time_ms=0.002, engine=engine, jobs=1,
                     static_search=False)
    return apply_overrides(doc, {"dynamic_touchdown.dynamics.grid_nx": 17, "dynamic_touchdown.dynamics.grid_ny": 17,
                                 "dynamic_touchdown.dynamics.disk": {"kind": "flat"}}), base


@pytest.fixture(scope="module")
def smooth_serial(tmp_path_factory):
    doc, base = _smooth_doc("serial", [0.0, 30.0])
    return run_workflow(doc, base_dir=base, out_root=tmp_path_factory.mktemp("smooth"))


@pytest.mark.slow
def test_smooth_disk_far_from_contact_stays_at_the_static_equilibrium(smooth_serial):
    """Flat disk, powers far from contact: every run stays at its coupled equilibrium (transducer
    spacing drift < 1e-3 nm over the run), so the dynamic curve is the static one and nothing
    rises (no dynamic touch-down)."""
    res = smooth_serial
    rows = res.headline["rows"]
    assert [r["status"] for r in rows] == ["ok", "ok"]
    for r in rows:
        assert r["fh_drift_nm"] < 1e-3
        assert abs(r["fh_transducer_mean_nm"] - r["static_fh_transducer_nm"]) < 1e-3
        assert abs(r["min_spacing_mean_nm"] - r["static_min_spacing_nm"]) < 1e-3
        assert r["contact_force_mean_mN"] == 0.0 and r["contact_time_fraction"] == 0.0
    assert rows[1]["fh_transducer_mean_nm"] < rows[0]["fh_transducer_mean_nm"] - 1.0   # the heater acts
    assert res.headline["dynamic_touchdown_power_mW"] is None
    summary = json.loads((res.run_dir / "summary.json").read_text())
    assert summary["max_fh_drift_nm"] < 1e-3
    # the energy audit closes; on a flat disk without contact nothing but the film (pressure and
    # shear) and the dampers does work, and the slider at rest exchanges (almost) no energy
    for e in summary["energy_balance"].values():
        assert e["relative_residual"] < 1e-3
        assert e["work_contact_pJ"] == 0.0 and abs(e["work_tangential_pJ"]) < 1e-3


@pytest.mark.slow
def test_the_dask_engine_gives_the_serial_numbers(smooth_serial, tmp_path):
    pytest.importorskip("distributed")
    doc, base = _smooth_doc("dask", [30.0])
    res = run_workflow(doc, base_dir=base, out_root=tmp_path)
    (row,) = res.headline["rows"]
    ref = smooth_serial.headline["rows"][1]
    for key in ("fh_transducer_mean_nm", "fh_drift_nm", "min_spacing_mean_nm", "pitch_mean_urad"):
        assert row[key] == ref[key], key


@pytest.mark.slow
def test_shipped_workflow_runs_and_reports_both_touchdown_powers(tmp_path, capsys, headline_reference):
    from tfc.cli import main

    assert main(["dynamic-touchdown", str(WF), "--out", str(tmp_path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    run = Path(out["run_dir"])
    for name in ("observables.csv", "observables.png", "waterfall.png", "spectra.npz", "summary.json"):
        assert (run / name).is_file(), name
    rows = list(csv.DictReader((run / "observables.csv").open()))
    powers = [float(r["power_mW"]) for r in rows]
    assert powers == sorted(json.loads(json.dumps(load_workflow(WF)[0]["dynamic_touchdown"]["powers_mW"])))
    assert all(r["status"] == "ok" for r in rows)
    ps, pd = out["static_touchdown_power_mW"], out["dynamic_touchdown_power_mW"]
    assert ps is not None and pd is not None and powers[0] < pd <= powers[-1]
    # contact grows with the heater power past touch-down, and the flying powers have none
    fc = [float(r["contact_force_mean_mN"]) for r in rows]
    assert fc[0] == 0.0 and fc[-1] > fc[-2] > 0.0
    summary = json.loads((run / "summary.json").read_text())
    assert summary["detectors"]["contact"]["power_mW"] == pd
    assert len(summary["power_runs"]) == len(rows)
    headline_reference("dynamic_touchdown_femto.toml", out)


def test_the_docs_page_lists_every_protocol_key_as_the_schema_says():
    from tfc.config.docs import _allowed, _default
    from tfc.workflows.dynamic_touchdown import PROTOCOL

    page = (ROOT / "docs" / "dynamic_touchdown.md").read_text()
    for f in PROTOCOL.fields:
        row = f"| `{f.key}` | {f.kind} | {_default(f)} | {_allowed(f)} | {f.doc} |"
        assert row in page, f"docs/dynamic_touchdown.md is stale for {f.key}: regenerate its settings table"


def test_refined_powers_bracket_the_static_touchdown_power():
    from tfc.config.loader import validate_table
    from tfc.workflows.dynamic_touchdown import PROTOCOL, refined_powers

    _, proto = validate_table(PROTOCOL, {"refine_powers": 5, "refine_span_mW": 2.0})
    assert refined_powers(0.05, proto) == pytest.approx([0.048, 0.049, 0.050, 0.051, 0.052], abs=1e-12)
    assert refined_powers(None, proto) == []                      # no static touch-down: nothing to refine
    assert min(refined_powers(0.001, proto)) == 0.0                # never below 0 W
    _, none = validate_table(PROTOCOL, {})
    assert refined_powers(0.05, none) == []


@pytest.mark.slow
def test_an_abs_surface_source_adds_protrusion_linearly():
    """Item 4's entry point: an extra ABS surface source (frictional heat) in the coupled
    equilibrium. None reproduces the plain equilibrium exactly; a source at the transducer raises
    the protrusion there, in proportion to its power (linear thermoelasticity; the flying
    coupling changes the HDI film coefficients only slightly)."""
    from tfc.config import load_case
    from tfc.assembly import coupled_loop

    m = coupled_loop(load_case("builtin:femto-tfc", {"solver.grid_nx": 33, "solver.grid_ny": 33,
                                                   "body.overrides": {"mesh_resolution": 0.4}}))
    base = m.equilibrium(0.02)
    same = m.equilibrium(0.02, warm=base, extra_source=np.zeros(m.grid.shape))
    # (the source path solves the body's split fields: the same equilibrium far inside the coupling tolerance)
    assert abs(same.transducer_fh - base.transducer_fh) < 1e-12
    X, Y = m.grid.mesh()
    tr = m.case.slider.transducer
    patch = (np.abs(X - tr.x) < 15e-6) & (np.abs(Y - tr.y) < 15e-6)
    area = float(np.sum(m.grid.cv_area[patch]))
    rise = []
    for watts in (2e-3, 4e-3):
        q = np.where(patch, watts / area, 0.0)
        pt = m.equilibrium(0.02, warm=base, extra_source=q)
        rise.append(float(pt.protrusion.max() - base.protrusion.max()))
        assert pt.transducer_fh < base.transducer_fh
    assert rise[0] > 0.0
    assert rise[1] / rise[0] == pytest.approx(2.0, rel=0.1)
