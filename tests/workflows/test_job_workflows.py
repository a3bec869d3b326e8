"""The jobs that were commands only (static options, thermal, contact curves) run as workflows from
the Python API, are dry-validated like every workflow, and solve what the assembly module builds."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from tfc.errors import ConfigError
from tfc.workflows import run_workflow
from tfc.workflows.validate import validate_workflow

FEMTO = "builtin:femto-tfc"


def test_static_table_sets_the_solve(tmp_path):
    """``[static]`` grid and slip model reach the solver: the same attitude as the static problem of
    the case with those changes, solved directly."""
    from tfc.airbearing.setup import solve_static
    from tfc.assembly import static_problem
    from tfc.config import load_case

    doc = {"workflow": "static", "case": FEMTO,
           "static": {"grid_nx": 21, "grid_ny": 21, "grid_kind": "uniform", "slip_model": "fk"}}
    h = run_workflow(doc, out_root=tmp_path).headline
    pb = dataclasses.replace(static_problem(load_case(FEMTO)), nx=21, ny=21, grid_kind="uniform", slip_model="fk")
    _, res = solve_static(pb)
    assert h["grid"] == "21x21" and h["grid_kind"] == "uniform" and h["slip_model"] == "fk"
    assert h["fh_nm"] == pytest.approx(res.fh * 1e9, rel=1e-12)
    assert h["pitch_urad"] == pytest.approx(res.pitch * 1e6, rel=1e-12)


@pytest.mark.parametrize("doc, paths", [
    ({"workflow": "static", "case": FEMTO, "static": {"grid_nz": 33}}, ["static.grid_nz"]),
    ({"workflow": "static", "case": FEMTO, "static": {"grid_nx": 5, "slip_model": "fk-wb3"}},
     ["static.grid_nx", "static.slip_model"]),
    ({"workflow": "static", "case": FEMTO, "static": {"roots_nm": [16.0, 6.0]}}, ["static.roots_nm"]),
    ({"workflow": "thermal", "case": FEMTO, "thermal": {"power_mW": -1.0, "constraint": "back-fix"}},
     ["thermal.power_mW", "thermal.constraint"]),
    ({"workflow": "thermal", "case": FEMTO, "thermal": {"power_mW": 1.0, "voltage_V": 1.0}}, ["thermal.power_mW"]),
])
def test_dry_validation_names_every_bad_key(doc, paths):
    with pytest.raises(ConfigError) as exc:
        validate_workflow(doc)
    assert set(paths) <= set(exc.value.paths())
    if "grid_nz" in str(exc.value) or "back-fix" in str(exc.value):
        assert "did you mean" in str(exc.value)


@pytest.mark.parametrize("table, message", [
    ({}, "exactly one of power_mW and voltage_V"),
    ({"power_mW": 10.0, "voltage_V": 1.0}, "exactly one of power_mW and voltage_V"),
    ({"power_mW": 10.0, "abs_htc_W_m2K": 1e5, "abs_htc_file": "h.npz"}, "not both"),
    ({"power_mW": 10.0, "grid_nx": 100000, "grid_ny": 100000}, "GiB"),
])
def test_thermal_rules_before_any_record(tmp_path, table, message):
    with pytest.raises(ConfigError) as exc:
        run_workflow({"workflow": "thermal", "case": FEMTO, "thermal": table}, out_root=tmp_path)
    assert message in str(exc.value)
    assert not list(tmp_path.iterdir())   # nothing written


def test_contact_curves_workflow_takes_interface_overrides_only(tmp_path):
    doc = {"workflow": "contact-curves", "case": FEMTO, "overrides": {"interface.preset": "dissertation-case-3"}}
    r = run_workflow(doc, out_root=tmp_path)
    assert (r.run_dir / "contact_curves.csv").is_file() and r.headline["sigma_nm"] > 0
    with pytest.raises(ConfigError) as exc:
        run_workflow({**doc, "overrides": {"disk.rpm": 7200}}, out_root=tmp_path)
    assert "interface.KEY" in str(exc.value)


@pytest.mark.slow
def test_thermal_workflow_reads_a_film_coefficient_file_beside_the_workflow(tmp_path):
    """``abs_htc_file`` resolves against the workflow's directory; a uniform field gives the
    protrusion of the same uniform ``abs_htc_W_m2K``."""
    from tfc.geometry.grid import ABSGrid

    g = ABSGrid.uniform(0.85e-3, 0.70e-3, 21, 17)
    (tmp_path / "wf").mkdir()
    np.savez(tmp_path / "wf" / "h.npz", x_m=g.x, y_m=g.y, htc_W_m2K=np.full(g.shape, 1e5))
    base = {"workflow": "thermal", "case": FEMTO, "overrides": {"outputs.vtu": False, "outputs.png": False}}
    common = {"power_mW": 40.0, "mesh_resolution": 0.4, "grid_nx": 21, "grid_ny": 17}
    a = run_workflow({**base, "thermal": {**common, "abs_htc_file": "h.npz"}}, base_dir=tmp_path / "wf",
                     out_root=tmp_path / "out").headline
    b = run_workflow({**base, "thermal": {**common, "abs_htc_W_m2K": 1e5}}, out_root=tmp_path / "out").headline
    assert a["peak_protrusion_nm"] == pytest.approx(b["peak_protrusion_nm"], rel=1e-9)
    assert a["power_mW"] == 40.0 and a["heat_balance_error"] < 5e-3
