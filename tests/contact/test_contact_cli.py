"""``tfc contact-curves`` and the [interface] parameters (spec §12.1–§12.2 presets)."""
import argparse
import csv
import json
import math

import numpy as np
import pytest

from tfc.commands import contact_curves as cc
from tfc.contact.interface_parameters import PRESETS, InterfaceParameters
from tfc.errors import ConfigError

KEYS = ["sigma_nm", "R_um", "eta_per_um2", "sigma_s_nm", "y_s_nm", "psi", "glide_height_nm", "E_GPa"]


def run_cli(argv, capsys):
    p = argparse.ArgumentParser()
    cc.add_arguments(p)
    rc = cc.run(p.parse_args(argv))
    return rc, capsys.readouterr().out


def test_preset_matches_hand_combination():
    ip = InterfaceParameters.from_dict({})
    s = ip.surface
    assert s.sigma == pytest.approx(math.hypot(0.643e-9, 1.066e-9))
    assert s.R == pytest.approx((7.147e-6 ** -2 + 8.431e-6 ** -2) ** -0.5)
    assert ip.contact_model == "none" and ip.adhesion_model == "none"  # balance stays air-only by default
    assert set(PRESETS) >= {"dissertation-table-2.1", "dissertation-case-1", "dissertation-case-3"}


def test_interface_validation_lists_all_problems():
    with pytest.raises(ConfigError) as e:
        InterfaceParameters.from_dict({"contact_model": "kee", "hardness_GPa": -1, "sigma_nmm": 1.0,
                                       "surfaces": [{"sigma_nm": 1.0, "radius_um": -2, "density_per_um2": 5}]})
    paths = e.value.paths()
    assert "interface.contact_model" in paths and "interface.hardness_GPa" in paths
    assert "interface.sigma_nmm" in paths and "interface.surfaces[0].radius_um" in paths
    with pytest.raises(ConfigError):
        InterfaceParameters.from_dict({"adhesion_model": "ke-idmt", "hamaker_J": 1e-19})  # one of the three constants
    # direct equivalent surface + composite modulus
    ip = InterfaceParameters.from_dict({"sigma_nm": 1.2, "asperity_radius_um": 5.0, "asperity_density_per_um2": 7.0,
                                        "E_GPa": 85.0, "poisson": 0.2, "contact_model": "ceb",
                                        "ceb_area_upper": "6wc"})
    assert ip.surface.E == 85e9 and ip.make_contact().area_upper == "6wc"


def test_cli_builtin_json(tmp_path, capsys):
    rc, out = run_cli(["builtin:femto-tfc", "--json", "--out", str(tmp_path)], capsys)
    assert rc == 0
    d = json.loads(out)
    assert all(k in d for k in KEYS) and "run_dir" in d
    run = tmp_path / d["run_dir"].split("/")[-1]
    for f in ("contact_curves.csv", "adhesion_curves.csv", "net_adhesion.csv", "summary.json",
              "contact_curves.png", "adhesion_curves.png", "net_adhesion.png", "manifest.json",
              "adhesion_ranges.csv", "adhesion_ranges.png"):
        assert (run / f).exists(), f
    rows = list(csv.reader((run / "contact_curves.csv").read_text().splitlines()))
    assert rows[0][:5] == ["fh_nm", "d_nm", "outside_validity", "gw_pressure_MPa", "gw_area_fraction"]
    p = np.array([float(r[3]) for r in rows[1:]])
    assert np.all(np.diff(p) <= 0)
    # separations d = FH − y_s ≤ 0 are flagged (the default range starts at FH = 0.5 nm < y_s)
    fh, dd, flag = (np.array([float(r[i]) for r in rows[1:]]) for i in range(3))
    assert np.array_equal(flag == 1.0, dd <= 0) and flag.sum() == d["points_outside_validity"] > 0
    # flat and rough adhesion over 0.1–100 nm on one log grid
    rr = list(csv.reader((run / "adhesion_ranges.csv").read_text().splitlines()))
    assert rr[0][:3] == ["fh_nm", "intermolecular_stress_MPa", "idmt_stress_MPa"]
    assert float(rr[1][0]) == pytest.approx(0.1) and float(rr[-1][0]) == pytest.approx(100.0)


def test_cli_set_overrides_and_tabor_bound(tmp_path, capsys, caplog):
    """--set interface.KEY=VALUE; the Tabor warning follows the chosen model's bound (μ_T < 1 for IDMT)."""
    import logging
    with caplog.at_level(logging.WARNING):
        rc, out = run_cli(["builtin:femto-tfc", "--json", "--out", str(tmp_path),
                           "--set", 'interface.preset="dissertation-case-3"', "--set", 'interface.adhesion_model="ke-idmt"',
                           "--set", "interface.separation_min_nm=1.0"], capsys)
    d = json.loads(out)
    assert rc == 0 and d["sigma_nm"] == pytest.approx(math.hypot(0.643, 0.123))    # slider + disk 3
    assert d["points_outside_validity"] == 0 and "Tabor" not in caplog.text
    summ = json.loads((tmp_path / d["run_dir"].split("/")[-1] / "summary.json").read_text())
    assert 0.1 < summ["tabor_parameter"] < 1.0 and summ["tabor_threshold"] == 1.0
    assert summ["adhesion_range_nm"] == pytest.approx(1.614, abs=1e-3)
    caplog.clear()
    with caplog.at_level(logging.WARNING):
        run_cli(["builtin:femto-tfc", "--out", str(tmp_path), "--set", "interface.tabor_threshold=0.1"], capsys)
    assert "Tabor parameter" in caplog.text and "outside the asperity models' validity" in caplog.text
    with pytest.raises(ConfigError) as e:
        run_cli(["builtin:femto-tfc", "--out", str(tmp_path), "--set", "disk.rpm=5000"], capsys)
    assert "--set disk.rpm" in e.value.paths()


def test_cli_plain_toml(tmp_path, capsys):
    toml = tmp_path / "iface.toml"
    toml.write_text("""
[interface]
preset = "dissertation-case-3"
contact_model = "gw"
adhesion_model = "intermolecular"
surface_energy_J_m2 = 0.08
contact_distance_nm = 0.3
separation_points = 41
""")
    rc, out = run_cli([str(toml), "--json", "--out", str(tmp_path / "r")], capsys)
    d = json.loads(out)
    assert rc == 0 and d["psi"] < 0.58          # case 3: mainly elastic (spec §2.6)
    summ = json.loads((tmp_path / "r" / d["run_dir"].split("/")[-1] / "summary.json").read_text())
    assert summ["contact_model"] == "gw" and summ["adhesion_model"] == "intermolecular"
    assert summ["surface_energy_J_m2"] == pytest.approx(0.08)
    bad = tmp_path / "bad.toml"
    bad.write_text("[interface]\ncontact_model = 'kee'\n")
    with pytest.raises(ConfigError):
        run_cli([str(bad), "--out", str(tmp_path / "r")], capsys)
