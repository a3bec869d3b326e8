"""`tfc two-dof WF.toml` (contracts: CLI command module, run record) and the [two_dof] table."""
import argparse
import json
from pathlib import Path

import numpy as np
import pytest

from tfc.commands import two_dof as cmd
from tfc.config.two_dof import build_disk, parse_two_dof_table
from tfc.dynamics.two_dof import OnoYamaneParameters, TrackExcitation
from tfc.dynamics.tracks import synthetic_track, track_height_at
from tfc.errors import ConfigError

REPO = Path(__file__).resolve().parents[2]


def _parser():
    p = argparse.ArgumentParser()
    cmd.add_arguments(p)
    return p


def _small_workflow(tmp_path, disk: str = "") -> Path:
    wf = tmp_path / "wf.toml"
    wf.write_text(f'''workflow = "two-dof"
[two_dof]
duration_us = 60.0
step_ns = 10.0
output_every = 2
stats_start_us = 30.0
check_step_ns = 5.0
initial_fh_nm = 40.0
{disk}
''')
    return wf


def test_cli_json_and_run_record(tmp_path, capsys):
    wf = _small_workflow(tmp_path, '[two_dof.disk]\nkind = "synthetic"\nspeed_m_s = 7.0\nrms_nm = 0.3\n'
                                   'length_mm = 1.0\ndx_um = 0.5\nburnish = "running-line"\n')
    args = _parser().parse_args([str(wf), "--json", "--out", str(tmp_path / "res")])
    assert cmd.run(args) == 0
    out = json.loads(capsys.readouterr().out.strip())
    run_dir = Path(out["run_dir"])
    for name in ("summary.json", "history.csv", "history.npz", "history.png", "spectra.png",
                 "spectra.csv", "manifest.json", "track.png", "track_spectrum.csv"):
        assert (run_dir / name).is_file(), name
    man = json.loads((run_dir / "manifest.json").read_text())
    assert man["status"] == "ok" and man["kind"] == "two-dof"
    summ = json.loads((run_dir / "summary.json").read_text())
    assert summ["track"]["rms_nm"] < summ["track_raw"]["rms_nm"] == pytest.approx(0.3)
    assert "fh_pad_3sigma_nm" in out and out["check_step_ns"] == 5.0
    # contact events (the f_c0 jump at d_s, branch switches) are resolved to one step, so the
    # check reports an O(h) difference here; it must be finite and reported
    assert np.isfinite(out["check_max_dfh_nm"]) and out["check_max_dfh_nm"] >= 0.0
    hist = np.load(run_dir / "history.npz")
    assert hist["t_s"].size == 60e-6 / 20e-9 + 1 and np.all(np.isfinite(hist["energy_J"]))
    header = (run_dir / "history.csv").read_text().splitlines()[0]
    assert header.startswith("t_us,z_g_nm,pitch_urad,fh_pad_nm")


def test_example_workflow_validates_with_table_6_2():
    from tfc.workflows.base import load_workflow
    doc, base = load_workflow(REPO / "workflows" / "two_dof_ono_yamane.toml")
    setup = parse_two_dof_table(doc["two_dof"], base)
    got, ref = setup.params.summary(), OnoYamaneParameters.table_6_2().summary()
    assert got.keys() == ref.keys()
    for k in ref:
        assert got[k] == (pytest.approx(ref[k], rel=1e-12) if isinstance(ref[k], float) else ref[k]), k
    assert setup.initial_fh == pytest.approx(250e-9) and setup.disk["kind"] == "waviness"


def test_config_errors_are_collected_with_suggestions():
    with pytest.raises(ConfigError) as ei:
        parse_two_dof_table({"mass_mgg": 1.0, "k_N_m": "soft", "step_ns": 3.0, "duration_us": 10.0,
                             "disk": {"kind": "wavy"}, "energy_mode": "literl"})
    paths = ei.value.paths()
    msg = str(ei.value)
    assert "two_dof.mass_mgg" in paths and "did you mean 'mass_mg'" in msg
    assert "two_dof.k_N_m" in paths and "two_dof.step_ns" in paths
    assert "two_dof.disk.kind" in paths and "did you mean 'waviness'" in msg
    assert "two_dof.energy_mode" in paths


def test_track_excitation_uses_the_tracks_mapping():
    base = synthetic_track(0.5e-9, 1e-3, 0.5e-6, seed=4, speed=7.0)
    tr = type(base)(base.xi + 0.123e-3, base.z, speed=7.0)      # a track not starting at 0
    ex = TrackExcitation(tr, 7.0, xi0=0.3e-3)
    x = [0.25e-3, -0.525e-3, -0.55e-3]
    for t in (0.0, 3.3e-5):
        w, _ = ex.height_rate(x, t)
        ref = track_height_at(tr, -np.asarray(x), t, 7.0, xi0=0.3e-3)
        assert np.allclose(w, ref, rtol=1e-9, atol=1e-20)
    # rate = ∂w/∂t
    t, dt = 1.234e-5, 1e-10
    wp, _ = ex.height_rate(x, t + dt)
    wm, _ = ex.height_rate(x, t - dt)
    _, r = ex.height_rate(x, t)
    assert np.allclose((np.array(wp) - np.array(wm)) / (2 * dt), r, rtol=1e-6, atol=1e-9)
    assert isinstance(build_disk({"kind": "flat"}).height_rate([0.0], 0.0), tuple)


def test_through_tfc_cli_main_exit_codes(tmp_path, monkeypatch, capsys):
    """Registered in tfc.cli.COMMANDS, the command follows the CLI contract: exit 0 with one
    JSON object, exit 2 with every problem listed for a bad table."""
    import tfc.cli as cli
    assert "tfc.commands.two_dof" in cli.COMMANDS
    wf = tmp_path / "ok.toml"
    wf.write_text('workflow = "two-dof"\n[two_dof]\nduration_us = 20.0\nstats_start_us = 10.0\n'
                  'initial_fh_nm = 20.0\n')
    assert cli.main(["-q", "two-dof", str(wf), "--json", "--out", str(tmp_path / "r")]) == 0
    obj = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert Path(obj["run_dir"]).is_dir()
    bad = tmp_path / "bad.toml"
    bad.write_text('workflow = "two-dof"\n[two_dof]\nstep_nss = 5.0\nd_e_nm = 1.0\n')
    assert cli.main(["-q", "two-dof", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "did you mean 'step_ns'" in err and "d_e_nm" in err


def test_cli_reports_equilibria_and_pad_penetration(tmp_path, capsys, caplog):
    """The run names the equilibrium it ended in and the others; a pad inside the disk is warned."""
    import logging
    wf = tmp_path / "wf.toml"
    wf.write_text('''workflow = "two-dof"
[two_dof]
duration_us = 200.0
step_ns = 10.0
output_every = 10
stats_start_us = 150.0
initial_fh_nm = -3.0
f_m_mN = 50.0
air_cutoff = "touch-down"
initial_pitch_urad = 90.0
''')
    with caplog.at_level(logging.WARNING):
        assert cmd.run(_parser().parse_args([str(wf), "--json", "--out", str(tmp_path / "r")])) == 0
    out = json.loads(capsys.readouterr().out.strip())
    assert out["equilibria"] == 3 and len(out["equilibria_list"]) == 3
    fin = out["final_equilibrium"]
    # started in contact with d1 = d_s, the run settles with the pad 4.42 nm inside the disk
    assert fin["stable"] and fin["branch"] == "contact" and fin["fh_pad_nm"] == pytest.approx(-4.421, abs=1e-3)
    others = [e for k, e in enumerate(out["equilibria_list"]) if k != out["final_equilibrium_index"]]
    assert sorted(round(e["fh_pad_nm"], 3) for e in others) == [1.624, 7.0]
    summ = json.loads((Path(out["run_dir"]) / "summary.json").read_text())
    assert summ["equilibria"]["final_index"] == out["final_equilibrium_index"]
    assert (Path(out["run_dir"]) / "equilibria.csv").is_file()
    assert "penetrates the disk" in caplog.text and out["pad_penetration_nm"] > 4.42
    assert summ["equilibria"]["scan"]["fh_range_nm"] == pytest.approx([-13.0, 67.0])
    # the scan ranges are display units in the table, SI in the setup
    setup = parse_two_dof_table({"f_m_mN": 50.0, "equilibrium_fh_range_nm": [0.0, 10.0]})
    assert setup.equilibrium_fh_range == pytest.approx((0.0, 10e-9))
    with pytest.raises(ConfigError) as e:
        parse_two_dof_table({"equilibrium_fh_range_nm": [5.0, 2.0], "equilibrium_pitch_range_urad": 3.0})
    assert {"two_dof.equilibrium_fh_range_nm", "two_dof.equilibrium_pitch_range_urad"} <= set(e.value.paths())
    # the 3 nm slider with the cut-off at d_s validates (the pad has no air spring)
    setup = parse_two_dof_table({"fh0_nm": 3.0, "air_cutoff": "touch-down"})
    assert setup.params.d1 == pytest.approx(setup.params.fh0)
