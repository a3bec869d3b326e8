"""The heater-response workflow: protocol checks, and the shipped femto workflow at coarse settings."""
import json
from pathlib import Path

import numpy as np
import pytest

from tfc.cli import main
from tfc.errors import ConfigError
from tfc.workflows.heater_response import parse_protocol, store_times

ROOT = Path(__file__).resolve().parents[2]
WF = ROOT / "workflows" / "heater_response_femto.toml"


def test_protocol_checks_name_the_field():
    disp, pr = parse_protocol({})
    assert disp["mode"] == "step-up" and pr.power == pytest.approx(0.04) and pr.t_end == pytest.approx(0.1)
    with pytest.raises(ConfigError, match="sine_amplitude_mW"):
        parse_protocol({"mode": "sine-sweep", "power_mW": 10.0, "sine_amplitude_mW": 20.0})
    with pytest.raises(ConfigError, match="base_power_mW"):
        parse_protocol({"power_mW": 10.0, "base_power_mW": 20.0})
    with pytest.raises(ConfigError, match="mode"):
        parse_protocol({"mode": "ramp"})
    with pytest.raises(ConfigError, match="pulse_width_ms"):
        parse_protocol({"mode": "pulse-train", "pulse_period_ms": 1.0, "pulse_width_ms": 2.0})
    st = store_times(1e-6, 1e-2, 3)
    assert st[0] == pytest.approx(1e-6) and st[-1] == pytest.approx(1e-2) and len(st) == 13


def test_check_validates_the_shipped_workflow(capsys):
    assert main(["check", str(WF)]) == 0


@pytest.mark.slow
def test_shipped_heater_response_runs(tmp_path, capsys, headline_reference):
    argv = ["heater-response", str(WF), "--out", str(tmp_path), "--json",
            "--set", "case.solver.grid_nx=33", "--set", "case.solver.grid_ny=33",
            "--set", "heater_response.t_end_ms=10", "--set", "heater_response.store_per_decade=1"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert 0 < out["t63_ms"] < out["t90_ms"] < out["t99_ms"] < 10
    assert out["final_protrusion_nm"] > 0 and out["max_step_balance_error"] < 1e-6
    assert out["bandwidth_3db_kHz"] > 0 and out["dc_gain_nm_per_mW"] == pytest.approx(
        out["final_protrusion_nm"] / 40.0, rel=1e-9)
    headline_reference("heater_response_femto.toml", out)
    run = Path(out["run_dir"])
    for name in ("history.csv", "stored_times.csv", "frequency_response.csv", "response.png",
                 "frequency_response.png", "summary.json", "vtu/body.pvd"):
        assert (run / name).is_file(), name
    pvd = (run / "vtu" / "body.pvd").read_text()
    n_vtu = len(list((run / "vtu").glob("body_*.vtu")))
    assert pvd.count("<DataSet") == n_vtu >= 5
    stored = json.loads((run / "summary.json").read_text())["stored"]
    fh = [r["fh_transducer_nm"] for r in stored]
    assert fh[-1] < fh[0]   # the protrusion lowers the transducer
    from tfc.dynamics.protrusion_series import ProtrusionSeries

    series = ProtrusionSeries.from_npz(run / "protrusion_series.npz")
    assert series.time.size == len(stored) and np.all(series.at(0.0) == 0.0) and series.at(1.0).max() > 0
    hist = np.genfromtxt(run / "history.csv", delimiter=",", names=True)
    assert hist["power_mW"][0] == 0.0 and hist["power_mW"][-1] == 40.0
    # the series drives `tfc dynamics` (issue 16 item 4): the heater step while flying in one run
    wf = tmp_path / "fly.toml"
    wf.write_text(f'''workflow = "dynamics"
case = "builtin:femto-tfc"
[dynamics]
grid_nx = 21
grid_ny = 21
duration_us = 40.0
step_ns = 500.0
stats_start_us = 30.0
[dynamics.interface]
enabled = false
[dynamics.protrusion]
source = "series"
npz_file = "{run / 'protrusion_series.npz'}"
time_offset_us = 5.0
''')
    assert main(["dynamics", str(wf), "--out", str(tmp_path / "fly"), "--json"]) == 0
    fly = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    h = np.load(Path(fly["run_dir"]) / "history.npz")
    t, fh, pt = h["t_s"], h["fh_transducer_m"], h["protrusion_transducer_m"]
    assert np.all(pt[t <= 5e-6] == pt[0]) and pt[-1] > pt[0] + 0.01e-9   # the step starts at 5 µs
    assert np.ptp(fh[t <= 5e-6]) < 0.01e-9 and fh[-1] < fh[0]           # and lowers the transducer
