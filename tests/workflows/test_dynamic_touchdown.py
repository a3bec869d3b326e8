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
            "ae_rule": "level", "contact_fraction": 1e-3, "detect_by": "contact"}
    preload = 0.0245                          # N: the contact floor is 1e-3 of it = 0.0245 mN
    det = detect_touchdown(rows, disp, preload)
    assert det["reported_by"] == "contact"
    assert det["dynamic_touchdown_power_mW"] == pytest.approx(20 + 10 * 0.0245 / 0.1)
    assert det["ae"]["power_mW"] < det["contact"]["power_mW"]        # -40 dB + 6 dB crossed before 20 mW
    first = detect_touchdown(rows, {**disp, "detect_by": "first"}, preload)
    assert first["reported_by"] == "ae"
    assert first["dynamic_touchdown_power_mW"] == det["ae"]["power_mW"]


def test_the_ae_trend_rule_fires_at_the_knee_not_on_the_flying_rise():
    """The flying AE grows with the power (the film stiffens over the rough track): a rule on the
    baseline level fires on that rise, the trend rule only where the energy leaves the flying
    trend (manufactured: −20 + 0.2 P dB while flying, +5 dB off the trend from 40 mW on)."""
    P = [0, 10, 20, 30, 40, 50]
    y = [-20 + 0.2 * p + (5.0 if p >= 40 else 0.0) for p in P]
    trend = rise_power(P, y, baseline_powers=2, factor=1.0, floor=3.0, trend=True)
    assert trend["trend_per_mW"] == pytest.approx(0.2, abs=1e-12)
    # excess over trend + 3 dB: −3 dB at 30, +2 dB at 40 → zero at 30 + 10 · 3/5 = 36 mW
    assert trend["power_mW"] == pytest.approx(36.0, abs=1e-9) and trend["first_above_mW"] == 40
    assert trend["threshold"] == pytest.approx(-20 + 0.2 * 36 + 3.0, abs=1e-9)
    level = rise_power(P, y, baseline_powers=2, factor=1.0, floor=3.0)
    assert level["power_mW"] == pytest.approx(25.0, abs=1e-9)      # −18 + 3 = −15 dB, crossed by the flying rise
    # one baseline power: the trend is flat, the rule is the level rule
    assert rise_power(P, y, baseline_powers=1, factor=1.0, floor=3.0, trend=True)["power_mW"] == \
        pytest.approx(rise_power(P, y, baseline_powers=1, factor=1.0, floor=3.0)["power_mW"])
    assert rise_power(P[:4], y[:4], baseline_powers=2, factor=1.0, floor=3.0, trend=True)["power_mW"] is None


def test_the_flying_trend_is_fitted_to_the_powers_without_contact():
    # flying (no contact) up to 30 mW on −20 + 0.2 P dB; contact from 40 mW on, +8 dB off the trend
    P = [0, 10, 20, 30, 40, 50]
    rows = [{"power_mW": p, "ae_band_energy_dB": -20 + 0.2 * p + (8.0 if p >= 40 else 0.0),
             "contact_time_fraction": 0.3 if p >= 40 else 0.0, "contact_force_mean_mN": 0.0,
             "fh_transducer_3sigma_nm": 0.6} for p in P]
    disp = {"baseline_powers": 2, "rise_factor": 3.0, "modulation_floor_nm": 0.05, "ae_floor_dB": 3.0,
            "ae_rule": "flying-trend", "ae_noise_floor_mm_s": 1e-3, "contact_fraction": 1e-3, "detect_by": "ae"}
    det = detect_touchdown(rows, disp, 0.0245)
    # excess over trend + 3 dB: −3 dB at 30, +5 dB at 40 → zero at 30 + 10 · 3/8 mW
    assert det["ae"]["power_mW"] == pytest.approx(33.75, abs=1e-9)
    assert det["dynamic_touchdown_power_mW"] == det["ae"]["power_mW"]
    # a flying rise that steepens before contact (+4 dB at 30 mW, still no contact) is flying, not contact:
    # the flying trend follows it and only the contact power's excess counts
    bent = [{**r, "ae_band_energy_dB": r["ae_band_energy_dB"] + (4.0 if r["power_mW"] == 30 else 0.0)} for r in rows]
    assert detect_touchdown(bent, {**disp, "ae_rule": "trend"}, 0.0245)["ae"]["power_mW"] < 30.0
    assert detect_touchdown(bent, disp, 0.0245)["ae"]["power_mW"] > 30.0
    # every power flying: nothing in contact, nothing can fire
    calm = [{**r, "contact_time_fraction": 0.0} for r in rows]
    assert detect_touchdown(calm, disp, 0.0245)["ae"]["power_mW"] is None


def test_the_ae_noise_floor_keeps_a_silent_slider_silent():
    from tfc.workflows.dynamic_touchdown import ae_levels

    # a slider at rest: round-off velocities 1e-9 ... 1e-6 mm/s (−180 ... −120 dB) read as the floor
    rows = [{"power_mW": P, "ae_band_energy_dB": v} for P, v in ((0, -180.0), (15, -150.0), (30, -120.0))]
    disp = {"baseline_powers": 1, "ae_floor_dB": 3.0, "ae_rule": "trend", "ae_noise_floor_mm_s": 1e-3}
    assert ae_levels(rows, disp) == [-60.0, -60.0, -60.0]
    P = [r["power_mW"] for r in rows]
    assert rise_power(P, ae_levels(rows, disp), baseline_powers=1, factor=1.0, floor=3.0, trend=True)["power_mW"] is None
    # without the floor the 30 dB "rise" of round-off would fire
    loud = rise_power(P, [r["ae_band_energy_dB"] for r in rows], baseline_powers=1, factor=1.0, floor=3.0)
    assert loud["power_mW"] is not None
    assert ae_levels([{"ae_band_energy_dB": None}], disp) == [None]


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
    doc, base = _smooth_doc("serial", [0.0, 15.0, 30.0])
    return run_workflow(doc, base_dir=base, out_root=tmp_path_factory.mktemp("smooth"))


@pytest.mark.slow
def test_smooth_disk_far_from_contact_stays_at_the_static_equilibrium(smooth_serial):
    """Flat disk, powers far from contact: every run stays at its coupled equilibrium (transducer
    spacing drift < 1e-3 nm over the run), so the dynamic curve is the static one and nothing
    rises (no dynamic touch-down)."""
    res = smooth_serial
    rows = res.headline["rows"]
    assert [r["status"] for r in rows] == ["ok", "ok", "ok"]
    for r in rows:
        assert r["fh_drift_nm"] < 1e-3
        assert abs(r["fh_transducer_mean_nm"] - r["static_fh_transducer_nm"]) < 1e-3
        assert abs(r["min_spacing_mean_nm"] - r["static_min_spacing_nm"]) < 1e-3
        assert r["contact_force_mean_mN"] == 0.0 and r["contact_time_fraction"] == 0.0
    assert rows[2]["fh_transducer_mean_nm"] < rows[0]["fh_transducer_mean_nm"] - 1.0   # the heater acts
    assert res.headline["dynamic_touchdown_power_mW"] is None
    summary = json.loads((res.run_dir / "summary.json").read_text())
    assert summary["max_fh_drift_nm"] < 1e-3
    # the AE detector does not fire on the smooth disk far from contact, whatever the baseline: the
    # slider at rest moves by round-off only, below the AE noise floor
    from tfc.workflows.dynamic_touchdown import detect_touchdown

    assert summary["detectors"]["ae"]["power_mW"] is None
    assert all(r["ae_rms_velocity_mm_s"] < summary["rule"]["ae_noise_floor_mm_s"] for r in rows)
    one = detect_touchdown(rows, {**summary["rule"], "baseline_powers": 1}, 0.0245)
    assert one["ae"]["power_mW"] is None and one["contact"]["power_mW"] is None
    # nothing to compare against: no contact on the flat disk up to the sweep's last power
    assert summary["static_references"]["flat_disk_onset_mW"] is None
    assert summary["static_references"]["track"] is None
    # the energy audit closes; on a flat disk without contact nothing but the film (pressure and
    # shear) and the dampers does work, and the slider at rest exchanges (almost) no energy
    for e in summary["energy_balance"].values():
        assert e["relative_residual"] < 1e-3
        assert e["work_contact_pJ"] == 0.0 and abs(e["work_tangential_pJ"]) < 1e-3


@pytest.mark.slow
def test_on_a_smooth_disk_the_dynamic_onset_is_the_static_onset_of_the_same_interface(tmp_path):
    """Flat disk, powers across contact, the shipped body (the 0.1 µm read gap: one narrow NiFe ridge
    at the transducer carries the contact): the static balance and the dynamics have one contact
    law (the asperity law below the glide height) and the same moments (the friction's about the
    pivot included), so each run stays at its equilibrium, its mean contact force is the static
    one, and the dynamic touch-down (contact detector) equals the static flat-disk onset of that
    law (both interpolated between the same sweep powers) and the static touch-down of the case."""
    # 110 mW flies clear, 130 mW is in contact (the re-laid body of issue #12 item 5, heater in the
    # sourced 0.5-1.0 K/mW: the onset near 121 mW at 17², 48 mW on the earlier body; 38 / 51 mW then)
    doc, base = _doc(powers_mW=[0.0, 110.0, 130.0], sim_time_ms=0.004, settle_time_ms=0.001, engine="serial",
                     static_search=False, baseline_powers=1)
    doc = apply_overrides(doc, {"dynamic_touchdown.dynamics.grid_nx": 17, "dynamic_touchdown.dynamics.grid_ny": 17,
                                "dynamic_touchdown.dynamics.disk": {"kind": "flat"}})
    # the dynamics flies the converged protrusion, whose air-bearing equilibrium lies within the
    # coupling tolerance of the coupled one; in heavy contact the force is steep in the spacing, so the
    # loop is converged well below the force comparison's tolerance
    doc["overrides"]["coupling.fh_tolerance_nm"] = 1e-4
    res = run_workflow(doc, base_dir=base, out_root=tmp_path)
    refs = res.headline["static_references"]
    rows = res.headline["rows"]
    # before the friction moment entered the static balance the run rose by 0.01 nm from its start
    # and its mean force fell 3-4 % below the static one (docs/dynamic_touchdown.md §4.1)
    assert rows[-1]["fh_drift_nm"] < 1e-3
    assert rows[-1]["contact_force_mean_mN"] == pytest.approx(rows[-1]["static_flat_contact_force_mN"], rel=1e-3)
    # one law: the static solver's contact force is the dynamics' law on the same spacing
    for r in rows:
        assert r["static_contact_force_mN"] == pytest.approx(r["static_flat_contact_force_mN"], rel=1e-12, abs=0.0)
    assert rows[0]["static_flat_contact_force_mN"] == 0.0
    assert rows[1]["static_flat_contact_force_mN"] < refs["threshold_mN"] < rows[2]["static_flat_contact_force_mN"]
    pd, pf = res.headline["dynamic_touchdown_power_mW"], refs["flat_disk_onset_mW"]
    assert 110.0 < pf < 130.0 and refs["flat_disk"]["termination"] == "sweep"
    assert pd == pytest.approx(pf, abs=0.05)
    assert refs["track"] is None and refs["relation"]["below_flat_onset"] is True


@pytest.mark.slow
def test_the_dask_engine_gives_the_serial_numbers(smooth_serial, tmp_path):
    pytest.importorskip("distributed")
    # the same powers as the serial run: each power's coupled equilibrium starts from the nearest
    # converged ones, so another power list converges to another point within the coupling tolerance
    doc, base = _smooth_doc("dask", [0.0, 15.0, 30.0])
    res = run_workflow(doc, base_dir=base, out_root=tmp_path)
    for row, ref in zip(res.headline["rows"], smooth_serial.headline["rows"], strict=True):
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
    # what the dynamic touch-down is compared against (docs/dynamic_touchdown.md §4.1): the static
    # onsets of the dynamics' interface law; over the rough track the gap fluctuates, so the convex
    # contact law brings contact before the flat-disk statics does (a rigid slider over the track
    # already touches earlier), and the dynamic touch-down is not later than the flat-disk onset
    refs = summary["static_references"]
    assert refs["dynamic_touchdown_power_mW"] == pd
    # one contact law for the static balance and the dynamics: the static contact-onset search and the
    # flat-disk onset of the dynamics' law bracket the same end of the contact-free flying branch. On
    # the re-laid body (issue #12 item 5) that end is a crash at 126.8 mW: the attitude solve loses
    # the contact-free equilibrium 0.01 nm above the glide height, where the asperity law's cut-off
    # makes the load jump (docs/dynamic_touchdown.md §4.1), before the force crosses the onset
    # threshold (130 mW, reached from 100 mW, flies in contact): each search then reports its last
    # flying power before the jump, on its own power path, so the two agree to the search's
    # tolerance, not to the digit as when the force crossed its threshold on the branch (earlier body)
    tol = summary["static_references"]["relation"]["tolerance_mW"]
    assert summary["static_touchdown_estimate_mW"] == pytest.approx(refs["flat_disk_onset_mW"], abs=tol)
    assert refs["flat_disk"]["bracket_mW"][0] - tol <= ps <= refs["flat_disk_onset_mW"] + tol
    assert refs["track_onset_mW"] < refs["flat_disk_onset_mW"]
    assert refs["relation"]["below_flat_onset"] is True
    assert all("static_track_contact_force_mN" in r for r in rows)
    assert len(summary["power_runs"]) == len(rows)
    headline_reference("dynamic_touchdown_femto.toml", out)


def test_the_docs_page_lists_every_protocol_key_as_the_schema_says():
    from tfc.config.docs import _allowed, _default
    from tfc.workflows.dynamic_touchdown import PROTOCOL

    page = (ROOT / "docs" / "dynamic_touchdown.md").read_text()
    for f in PROTOCOL.fields:
        row = f"| `{f.key}` | {f.kind} | {_default(f)} | {_allowed(f)} | {f.doc} |"
        assert row in page, f"docs/dynamic_touchdown.md is stale for {f.key}: regenerate its settings table"


def _equilibria(min_spacing_nm: dict[float, float | None]) -> dict:
    from types import SimpleNamespace

    return {P: SimpleNamespace(static=SimpleNamespace(min_spacing=None if h is None else h * 1e-9))
            for P, h in min_spacing_nm.items()}


def test_the_runs_go_to_the_engine_closest_to_the_disk_first():
    from tfc.workflows.dynamic_touchdown import longest_first

    # in contact (smallest spacing: the slowest runs) first; equal spacings: the higher power first
    h = {0.0: 8e-9, 0.04: 5e-9, 0.08: 1e-9, 0.12: 0.2e-9, 0.16: 0.2e-9, 0.02: 6.5e-9}
    assert longest_first(h) == [0.16, 0.12, 0.08, 0.04, 0.02, 0.0]
    assert longest_first({0.0: None, 0.01: 3e-9, 0.02: None}) == [0.01, 0.02, 0.0]
    assert longest_first({}) == []


def test_the_dynamic_runs_are_submitted_longest_first_and_keyed_by_power(tmp_path, monkeypatch):
    from types import SimpleNamespace

    import tfc.workflows.dynamic_touchdown as dt
    import tfc.workflows.engines as engines
    import tfc.workflows.outputs as outputs

    submitted = []

    class Recorder:
        def run(self, tasks, on_result):
            submitted.extend(t["case_id"] for t in tasks)
            for t in reversed(tasks):                     # any completion order
                on_result({"case_id": t["case_id"], "status": "ok", "run_dir": t["case_id"]})

    monkeypatch.setattr(engines, "make_engine", lambda *a, **k: Recorder())
    monkeypatch.setattr(outputs, "point_arrays", lambda pt: {"h": np.zeros(1)})
    rec = SimpleNamespace(path=tmp_path, write_npz=lambda name, **a: tmp_path / name)
    plan_ = SimpleNamespace(dynamics={}, case_src="builtin:femto-tfc", overrides={}, base_dir=tmp_path,
                            display={"engine": "process", "jobs": 2, "scheduler": ""})
    pts = _equilibria({0.0: 8.0, 0.05: 2.0, 0.1: 0.3})
    out = dt._dynamic_runs(rec, plan_, pts, "")
    assert submitted == ["100mW", "50mW", "0mW"]
    assert {P: o["case_id"] for P, o in out.items()} == {0.0: "0mW", 0.05: "50mW", 0.1: "100mW"}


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


def test_the_track_reference_is_the_window_mean_of_the_contact_law():
    """A rigid slider over the track: the mean over the window samples of the law at FH − z_d(t);
    for a convex law and a zero-mean track it exceeds the flat-disk force (Jensen), and the
    relation flags say where a dynamic power lies between the two onsets."""
    from types import SimpleNamespace

    from tfc.workflows.track_onset import OnsetReference, bounds_relation, window_times

    lam = 0.5e-9                                   # a convex law F = Σ exp(−FH/λ) (N)
    solver = SimpleNamespace(evaluate=lambda fh: SimpleNamespace(contact_force=float(np.exp(-fh / lam).sum())))
    fh = np.full((3, 2), 2e-9)
    z = {0.0: 0.3e-9, 1.0: -0.3e-9}
    ref = OnsetReference(solver, lambda t: np.full((3, 2), z[t]), np.array([0.0, 1.0]))
    want = 6 * 0.5 * (np.exp(-(2e-9 - 0.3e-9) / lam) + np.exp(-(2e-9 + 0.3e-9) / lam))
    assert ref.track_force(fh) == pytest.approx(want, rel=1e-12)
    assert ref.track_force(fh) > ref.flat_force(fh) == pytest.approx(6 * np.exp(-4.0), rel=1e-12)
    assert ref.samples == 2 and OnsetReference(solver).track_force(fh) is None
    # the window: one sample per step, at most MAX_WINDOW_SAMPLES
    assert window_times(5e-6, 25e-6, 1e-7).size == 201 and window_times(0.0, 1e-3, 1e-7).size == 400
    rel = bounds_relation(44.5, 44.3, 45.7, tol_mW=0.5)
    assert rel["above_track_onset"] is True and rel["below_flat_onset"] is True
    assert bounds_relation(43.0, 44.3, 42.0)["above_track_onset"] is False
    assert bounds_relation(43.0, None, 42.0) == {"above_track_onset": None, "below_flat_onset": False,
                                                 "tolerance_mW": 0.0}


def test_the_plan_puts_the_friction_moment_into_the_static_balance():
    """The dynamics applies friction in contact: with the case's interface the static equilibria carry
    its moment about the pivot too (interface.friction_moment), unless the document says otherwise."""
    from tfc.assembly import static_problem

    doc, base = _doc()
    p = plan(doc, base)
    assert p.overrides["interface.friction_moment"] is True
    assert static_problem(p.case).interface.friction_moment is True
    doc["overrides"]["interface.friction_moment"] = False
    p = plan(doc, base)
    assert p.overrides["interface.friction_moment"] is False
    assert static_problem(p.case).interface.friction_moment is False
    # the dynamics' own interface table: the static balance keeps spec §6.6's (no friction)
    doc, base = _doc(**{"dynamics.interface": {"source": "table"}})
    assert "interface.friction_moment" not in plan(doc, base).overrides
