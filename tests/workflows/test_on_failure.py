"""``on_failure`` of the workflows over sequences (compare-heat-models, ambient-sweep; touch-down and
the sweeps: tests/workflows/test_front_door.py, tests/sweep/test_sweep_run.py): ``record`` marks the
failed rows and states the termination in the summary, ``error`` stops the run at the first failure
with its error and keeps the rows that converged. A failure is forced cheaply: two coupling
iterations converge at 0 mW without viscous heating (no protrusion to follow), not at 20 mW.
The run's headline (``Result.headline``) holds the rows."""
from __future__ import annotations

import json

import pytest

from tfc.api import read_columns, run_workflow
from tfc.errors import TfcError

#: coarse settings: a 33x33 air bearing, a coarse FE body, no grid check, no figures
COARSE = {"solver.grid_nx": 33, "solver.grid_ny": 33, "coupling.grid_check": "off", "coupling.max_iterations": 2,
          "body.overrides": {"mesh_resolution": 0.4}, "outputs.vtu": False, "outputs.png": False}


def _status(run) -> str:
    return json.loads((run / "manifest.json").read_text())["status"]


def test_compare_heat_models_on_failure(tmp_path):
    doc = {"workflow": "compare-heat-models", "case": "builtin:femto-tfc", "overrides": dict(COARSE),
           "compare_heat_models": {"powers_mW": [0.0, 20.0], "tolerance_mW": 10.0, "touchdown": False,
                                   "models": [{"name": "chen", "model": "chen", "viscous_heating": False}]}}
    r = run_workflow(doc, out=tmp_path / "record")
    s = r.headline
    assert [(row["power_mW"], row["status"]) for row in s["rows"]] == [(0.0, "ok"), (20.0, "failed: no convergence")]
    assert s["termination"].startswith('1 failure(s), recorded (on_failure = "record"); first: chen 25 C: '
                                       "no convergence at 20 mW")
    assert [(f["model"], f["power_mW"]) for f in s["failed"]] == [("chen", 20.0)]
    assert _status(r.run_dir) == "ok"

    with pytest.raises(TfcError, match="no convergence"):
        run_workflow(doc, overrides={"compare_heat_models.on_failure": "error"}, out=tmp_path / "error")
    (run,) = (tmp_path / "error").iterdir()
    assert _status(run) == "failed" and (run / "error.txt").is_file()
    assert list(read_columns(run / "comparison.csv")["power_mW"]) == [0.0]


def test_compare_heat_models_touchdown_search_records_the_failure(tmp_path):
    """With the touch-down search: the failed power is marked, the search is skipped and says why."""
    doc = {"workflow": "compare-heat-models", "case": "builtin:femto-tfc", "overrides": dict(COARSE),
           "compare_heat_models": {"powers_mW": [0.0, 20.0], "tolerance_mW": 10.0, "models": [{"name": "chen", "model": "chen", "viscous_heating": False}]}}
    s = run_workflow(doc, out=tmp_path).headline
    assert [row["status"] for row in s["rows"]] == ["ok", "failed: no convergence"]
    (td,) = s["touchdown"]
    assert td["touchdown_power_mW"] is None and td["termination"].startswith("no-convergence at 20 mW")
    assert s["termination"].startswith("1 failure(s), recorded")


def test_compare_heat_models_keeps_the_rows_of_a_search_without_touchdown(tmp_path):
    """A model whose touch-down search finds no crossing below ``max_power_mW`` (the re-laid
    built-ins' 0-nm crossing lies above 400 mW on coarse grids, issue #12 item 5) keeps the rows of
    the protocol powers that converged; its touch-down row says why there is no power."""
    over = {**COARSE, "coupling.max_iterations": 30}
    doc = {"workflow": "compare-heat-models", "case": "builtin:femto-tfc", "overrides": over,
           "compare_heat_models": {"powers_mW": [0.0, 20.0], "tolerance_mW": 5.0, "max_power_mW": 30.0,
                                   "models": [{"name": "ju", "model": "ju", "viscous_heating": False}]}}
    s = run_workflow(doc, out=tmp_path).headline
    assert [(row["power_mW"], row["status"]) for row in s["rows"] if row["status"] != "touchdown"] == \
        [(0.0, "ok"), (20.0, "ok")]
    (td,) = s["touchdown"]
    assert td["touchdown_power_mW"] is None and td["termination"].startswith("failed: ")
    assert "maximum power 30 mW" in td["termination"]


def test_ambient_sweep_on_failure(tmp_path):
    doc = {"workflow": "ambient-sweep", "case": "builtin:femto-tfc", "overrides": dict(COARSE),
           "ambient_sweep": {"ambient_temperatures_C": [25.0], "powers_mW": [20.0, 40.0]}}
    r = run_workflow(doc, out=tmp_path / "record")
    s = r.headline
    assert [(row["power_mW"], row["status"]) for row in s["rows"]] == [
        (0.0, "ok"), (20.0, "failed: no convergence"), (40.0, "skipped (a lower power failed)")]
    assert s["termination"].startswith('1 point(s) failed, recorded (on_failure = "record"); first: no convergence '
                                       "at 25 C, 20 mW")
    assert _status(r.run_dir) == "ok"

    with pytest.raises(TfcError, match="no convergence"):
        run_workflow(doc, overrides={"ambient_sweep.on_failure": "error"}, out=tmp_path / "error")
    (run,) = (tmp_path / "error").iterdir()
    assert _status(run) == "failed" and (run / "error.txt").is_file()
    t = read_columns(run / "ambient_sweep.csv")
    assert list(t["power_mW"]) == [0.0, 20.0, 40.0] and list(t["status"]) == [
        "ok", "failed: no convergence", "skipped (a lower power failed)"]


@pytest.mark.parametrize("kind, table", [("compare-heat-models", "compare_heat_models"),
                                         ("ambient-sweep", "ambient_sweep")])
def test_on_failure_is_a_declared_option(kind, table):
    from tfc.errors import ConfigError
    from tfc.workflows.validate import validate_workflow

    with pytest.raises(ConfigError, match=rf"{table}.on_failure.*did you mean 'record'"):
        validate_workflow({"workflow": kind, "case": "builtin:femto-tfc", table: {"on_failure": "recrod"}})
