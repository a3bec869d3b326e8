"""The ``dynamics`` workflow and command (tiny grid, a few µs): run record contents, summary keys
with units, NPZ protrusion input, and configuration errors with "did you mean"."""
from __future__ import annotations

import argparse
import json

import numpy as np
import pytest

from tfc import assembly
from tfc.commands import dynamics as cmd
from tfc.config.dynamics import parse_dynamics_table
from tfc.errors import ConfigError
from tfc.workflows import WORKFLOWS

SMALL = """
workflow = "dynamics"
case = "builtin:femto-mtp"
[dynamics]
grid_nx = 21
grid_ny = 21
duration_us = 3.0
step_ns = 100.0
stats_start_us = 0.5
{extra}
[dynamics.disk]
kind = "synthetic"
rms_nm = 0.2
length_mm = 1.0
dx_um = 0.25
f_min_kHz = 10.0
seed = 1
"""


def test_workflow_is_registered():
    assert "dynamics" in WORKFLOWS.names()


def test_command_writes_the_run_record(tmp_path, capsys):
    wf = tmp_path / "wf.toml"
    wf.write_text(SMALL.format(extra=""))
    p = argparse.ArgumentParser()
    cmd.add_arguments(p)
    rc = cmd.run(p.parse_args([str(wf), "--json", "--out", str(tmp_path / "res")]))
    assert rc == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    run = tmp_path / "res" / out["run_dir"].split("/")[-1]
    for f in ("history.csv", "history.npz", "history.png", "summary.json", "final_fields.npz",
              "manifest.json", "config.toml", "track.png", "track_spectrum.csv"):
        assert (run / f).exists(), f
    summary = json.loads((run / "summary.json").read_text())
    st = summary["statistics"]
    assert "fh_transducer_3sigma_nm" in st and "contact_force_max_mN" in st
    assert all(np.isfinite(v) for v in st.values())
    modes = summary["air_bearing_modes"]["modes"]       # the film eigen-analysis, lightly damped
    assert len(modes) == 3 and all(0 < m["damping_ratio"] < 0.5 and m["frequency_kHz"] > 10 for m in modes)
    assert "quasi_static_modes" in summary
    assert summary["track"]["rms_nm"] > 0
    spec = np.loadtxt(run / "track_spectrum.csv", delimiter=",", skiprows=1)
    assert spec.shape[1] == 2 and np.all(np.isfinite(spec)) and spec[-1, 0] > spec[1, 0] > 0
    header = (run / "history.csv").read_text().splitlines()[0]
    assert header.startswith("t_us,fh_transducer_nm") and "contact_force_mN" in header
    assert out["steps"] == 30


def test_protrusion_from_npz(tmp_path):
    """An exported protrusion (``tfc export-protrusion`` format) lowers the transducer FH."""
    from tfc.config import load_case

    case = load_case("builtin:femto-mtp")
    s = case.slider
    gx, gy = np.linspace(0, s.length, 41), np.linspace(0, s.width, 31)
    X, Y = np.meshgrid(gx, gy, indexing="ij")
    xt, yt = s.points_of_interest[0].x, s.points_of_interest[0].y
    prot = 1.5e-9 * np.exp(-((X - xt) ** 2 + (Y - yt) ** 2) / (2 * (30e-6) ** 2))
    np.savez(tmp_path / "prot.npz", grid_x_m=gx, grid_y_m=gy, protrusion_m=prot, protrusion_raw_m=prot,
             power_W=0.02, slider_length_m=s.length, slider_width_m=s.width)
    doc_base = SMALL.format(extra="")
    docs = {}
    for tag, extra in (("none", ""), ("npz", '[dynamics.protrusion]\nsource = "npz"\nnpz_file = "prot.npz"')):
        wf = tmp_path / f"{tag}.toml"
        wf.write_text(doc_base.replace("[dynamics.disk]", extra + "\n[dynamics.disk]"))
        from tfc.workflows import load_workflow

        doc, base = load_workflow(wf)
        _, setup, slider, res, extras = assembly.dynamics_run(doc, base)
        docs[tag] = slider._ref_info["fh_transducer"]
    assert docs["npz"] < docs["none"] - 0.3e-9


def test_config_errors_are_collected_with_suggestions():
    with pytest.raises(ConfigError) as e:
        parse_dynamics_table({"duraton_us": 10, "step_ns": 2000.0, "dof": 4,
                              "interface": {"adhesion_model": "intermolecula"},
                              "disk": {"kind": "synthetic", "rms_nm": -1}})
    text = str(e.value)
    assert "did you mean 'duration_us'" in text
    assert "dynamics.step_ns: 2000 ns is out of range; allowed: > 0 ns and <= 1000 ns" in text
    assert "dynamics.dof" in text
    assert "did you mean 'intermolecular'" in text
    assert "dynamics.disk.rms_nm" in text


def test_malformed_protrusion_npz_is_an_input_file_error(tmp_path):
    from tfc.errors import InputFileError
    from tfc.geometry.grid import ABSGrid

    np.savez(tmp_path / "bad.npz", grid_x_m=np.linspace(0, 1e-3, 5), protrusion_m=np.zeros((5, 4)))
    with pytest.raises(InputFileError, match="missing arrays"):
        assembly.load_protrusion_npz(tmp_path / "bad.npz", ABSGrid.uniform(1e-3, 1e-3, 9, 9))


def test_interface_from_the_case_acts_on_static_reference_and_dynamics(tmp_path):
    """``[dynamics.interface] source = "case"``: the case's [interface] in both (tiny grid, no power)."""
    from tfc.airbearing.contact_static import ContactAwareAirBearing
    from tfc.assembly import dynamics_run as build_run

    doc = {"workflow": "dynamics", "case": "builtin:femto-tfc",
           "overrides": {"interface.preset": "dissertation-case-3", "interface.contact_model": "gw",
                         "interface.adhesion_model": "intermolecular", "interface.surface_energy_J_m2": 0.008,
                         "interface.contact_distance_nm": 0.4, "interface.friction_coefficient": 0.25},
           "dynamics": {"grid_nx": 21, "grid_ny": 21, "duration_us": 1.0, "step_ns": 100.0,
                        "stats_start_us": 0.5, "interface": {"source": "case"}, "disk": {"kind": "flat"}}}
    case, setup, slider, res, _ = build_run(doc)
    assert isinstance(slider.ab, ContactAwareAirBearing)
    assert res.interface_model == "gw+intermolecular" and res.adhesion_force > 0
    im = slider.interface_model
    assert im.asperity_model == "gw" and im.mu_f == 0.25 and im.adhesion.dgamma == pytest.approx(0.008)
    assert im.surface.glide_height == pytest.approx(case.interface.surface.glide_height)
    with pytest.raises(ConfigError) as e:
        parse_dynamics_table({"interface": {"source": "case", "dgamma_J_m2": 0.01}})
    assert "dynamics.interface.dgamma_J_m2" in e.value.paths()
    assert "did you mean 'surface_energy_J_m2'?" in str(e.value)
    with pytest.raises(ConfigError) as e:
        parse_dynamics_table({"interface": {"source": "cas"}})
    assert "dynamics.interface.source" in e.value.paths()


def test_dynamics_interface_defaults_to_the_case_and_overrides_it_with_its_keys():
    """No [dynamics.interface]: the case's interface; a key of it (same name) overrides it for the dynamics."""
    from tfc.config import load_case
    from tfc.config.dynamics import build_interface

    case = load_case("builtin:femto-tfc", {"interface.contact_model": "gw", "interface.adhesion_model":
                                           "intermolecular", "interface.friction_coefficient": 0.25})
    im = build_interface(parse_dynamics_table({}).interface, case.interface)
    assert im.asperity_model == "gw" and im.mu_f == 0.25
    assert im.surface.glide_height == pytest.approx(case.interface.surface.glide_height)
    spec = parse_dynamics_table({"interface": {"friction_coefficient": 0.1, "surface_energy_J_m2": 0.02,
                                               "elastic": False}}).interface
    im2 = build_interface(spec, case.interface)
    assert im2.mu_f == 0.1 and im2.adhesion.dgamma == pytest.approx(0.02) and not im2.elastic
    assert im2.adhesion.eps == pytest.approx(im.adhesion.eps)   # the case's ε (two of A, Δγ, ε)


@pytest.mark.parametrize("old, new", [("E_slider_GPa", "slider_E_GPa"), ("nu_slider", "slider_poisson"),
                                      ("dgamma_J_m2", "surface_energy_J_m2"), ("asperity_model", "contact_model")])
def test_old_interface_key_names_get_the_new_ones(old, new):
    for source in ("case", "table"):
        with pytest.raises(ConfigError) as e:
            parse_dynamics_table({"interface": {"source": source, old: 1.0}})
        (p,) = e.value.problems
        assert p.path == f"dynamics.interface.{old}" and f"did you mean '{new}'?" in p.message


@pytest.mark.parametrize("key", ["slider_poisson", "disk_poisson"])
def test_dynamics_interface_poisson_ratio_is_bounded_as_in_the_case(key):
    """Poisson ratios 0.7 and 0.9 were accepted; now the case's [interface] bounds and message apply."""
    from tfc.config import load_case

    for source in ("case", "table"):
        with pytest.raises(ConfigError) as e:
            parse_dynamics_table({"interface": {"source": source, key: 0.7}})
        (p,) = e.value.problems
        with pytest.raises(ConfigError) as c:
            load_case("builtin:femto-tfc", {f"interface.{key}": 0.7})
        (q,) = [x for x in c.value.problems if x.path == f"interface.{key}"]
        assert p.path == f"dynamics.interface.{key}" and p.message == q.message
        assert "0.7 is out of range; allowed: > -1 and <= 0.5" in p.message


def test_table_interface_keeps_its_numbers():
    """``source = "table"`` with the new key names builds the same interface as before (defaults)."""
    from tfc.config.dynamics import build_interface

    spec = parse_dynamics_table({"interface": {"source": "table"}}).interface
    # (the factors as the table parser always applied them: display value × factor)
    assert (spec["E_slider"], spec["nu_slider"], spec["E_disk"], spec["nu_disk"]) == (450 * 1e9, 0.21, 100 * 1e9, 0.2)
    assert (spec["dgamma"], spec["eps"], spec["mu_f"], spec["hardness"]) == (0.008, 0.4 * 1e-9, 0.3, 2.5 * 1e9)
    assert spec["surfaces"] == ((0.643 * 1e-9, 7.147 * 1e-6, 8.849 * 1e12), (0.123 * 1e-9, 14.204 * 1e-6, 18.163 * 1e12))
    im = build_interface(spec)
    assert im.asperity_model == "gw" and im.adhesion.dgamma == 0.008


@pytest.mark.slow
def test_thermal_protrusion_example_touches(tmp_path, headline_reference):
    """The shipped partial-contact TFC example at coarse settings (FE mesh 0.4, 25², 4 µs): the
    protrusion brings the slider into intermittent contact (mean contact force > 0, minimum
    spacing below the glide height)."""
    from pathlib import Path

    from tfc.workflows.dynamics import run_dynamics_workflow
    from tfc.workflows import load_workflow

    doc, base = load_workflow(Path(__file__).resolve().parents[2] / "workflows"
                              / "dynamics_thermal_protrusion_contact.toml")
    doc["overrides"]["body.overrides"] = {"mesh_resolution": 0.4}
    doc["dynamics"].update(grid_nx=25, grid_ny=25, duration_us=4.0, stats_start_us=1.0)
    h = run_dynamics_workflow(doc, base_dir=base, out_root=tmp_path).headline
    assert h["contact_force_mean_mN"] > 0.0
    assert h["min_spacing_min_nm"] < h["glide_height_nm"]
    assert h["min_spacing_min_nm"] > 0.0
    headline_reference("dynamics_thermal_protrusion_contact.toml", h)
