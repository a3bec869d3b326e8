"""Every shipped ``workflows/*.toml`` validates (fast set) and runs to completion at coarse
settings (slow set), through the CLI as a user runs it, with ``--set`` overrides only."""
import importlib
import json
import re
from pathlib import Path

import pytest

from tfc.cli import main

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = sorted(p.name for p in (ROOT / "workflows").glob("*.toml"))

GRID = ["--set", "case.solver.grid_nx=49", "--set", "case.solver.grid_ny=49",
        "--set", "case.body.overrides.mesh_resolution=0.5"]
def dynamics(n: int) -> list[str]:
    return ["--set", f"dynamics.grid_nx={n}", "--set", f"dynamics.grid_ny={n}", "--set", "dynamics.duration_us=2.0",
            "--set", "dynamics.stats_start_us=0.5"]

#: command and coarse overrides of the shipped files this module runs
RUNS = {
    "ambient_sweep_femto.toml": ("ambient-sweep", GRID + ["--set", "ambient_sweep.ambient_temperatures_C=[0.0, 50.0]"]),
    # the 60 µm micro-trailing pad needs its shipped 65² grid (at 25² the pad crashes)
    "dynamics_partial_contact_mtp.toml": ("dynamics", dynamics(65)),
    "dynamics_thermal_protrusion.toml": ("dynamics", dynamics(25) + GRID),
    "export_protrusion_femto.toml": ("export-protrusion", GRID),
    "two_dof_ono_yamane.toml": ("two-dof", ["--set", "two_dof.duration_us=20.0", "--set", "two_dof.stats_start_us=5.0"]),
}
#: shipped files run to completion by a test elsewhere (module, test function)
ELSEWHERE = {
    "compare_heat_models_femto.toml": ("tests.workflows.test_tfc_workflows", "test_shipped_compare_file_gives_a_full_table"),
    "touchdown_femto.toml": ("tests.workflows.test_coupled_outputs", "touchdown_run"),
    "dynamics_thermal_protrusion_contact.toml": ("tests.dynamics_coupled.test_dynamics_workflow",
                                                 "test_thermal_protrusion_example_touches"),
    "dynamic_touchdown_femto.toml": ("tests.workflows.test_dynamic_touchdown",
                                     "test_shipped_workflow_runs_and_reports_both_touchdown_powers"),
    "heater_response_femto.toml": ("tests.workflows.test_heater_response", "test_shipped_heater_response_runs"),
}


def test_every_shipped_workflow_has_a_run_test():
    assert set(SHIPPED) == set(RUNS) | set(ELSEWHERE), "a shipped workflow file without a run test"
    for name, (module, func) in ELSEWHERE.items():
        assert hasattr(importlib.import_module(module), func), (name, module, func)


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_workflow_dry_validates(name, capsys):
    """``tfc check workflows/<name>`` resolves the file without running it."""
    assert main(["check", str(ROOT / "workflows" / name), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["workflow"]


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(RUNS))
def test_shipped_workflow_runs_coarse(name, tmp_path, capsys, headline_reference):
    command, sets = RUNS[name]
    assert main([command, str(ROOT / "workflows" / name), "--out", str(tmp_path), "--json", *sets]) == 0
    out = json.loads(capsys.readouterr().out)
    run = Path(out["run_dir"])
    assert (run / "manifest.json").is_file() and (run / "summary.json").is_file()
    headline_reference(name, out)


def test_every_shipped_workflow_and_the_quick_start_have_reference_numbers():
    """tests/headline_reference.json holds the coarse headline of the quick start and of every shipped
    workflow, each recorded by a test that exists (tests/headline_reference.py)."""
    import headline_reference as hr

    assert set(hr.SOURCES) == set(SHIPPED) | {"quick-start-python"}
    ref = json.loads(hr.REFERENCE.read_text())
    assert set(hr.SOURCES) <= set(ref), f"missing reference headlines: run `{hr.REGENERATE}`"
    for node in hr.SOURCES.values():
        path, _, func = node.partition("::")
        assert f"def {func.split('[')[0]}(" in (ROOT / path).read_text(), node


def test_a_drifted_headline_names_the_quantity_and_the_command():
    import headline_reference as hr

    ref = json.loads(hr.REFERENCE.read_text())["two_dof_ono_yamane.toml"]
    q, v = next(iter(ref.items()))
    hr.check("two_dof_ono_yamane.toml", ref)   # dotted paths are their own headline: the reference passes
    hr.check("two_dof_ono_yamane.toml", {**ref, q: v * (1 + 1e-7)})   # within the tolerance
    with pytest.raises(AssertionError, match=rf"(?s){re.escape(q)}: reference .*{re.escape(hr.REGENERATE)}"):
        hr.check("two_dof_ono_yamane.toml", {**ref, q: v * (1 + 1e-5) + 1e-6})
