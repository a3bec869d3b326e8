"""The front door (issue 14): the flat Python API, the docs' opening example, lazy start-up, the
failure policy of a touch-down sweep, citations in the run record and ``[outputs] csv = false``."""
from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
#: coarse settings: a 33x33 air bearing, a coarse FE body, no grid check, no figures
COARSE = {"solver.grid_nx": 33, "solver.grid_ny": 33, "coupling.grid_check": "off",
          "body.overrides": {"mesh_resolution": 0.4}, "outputs.vtu": False, "outputs.png": False}


def _python(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, cwd=REPO)


def test_run_workflow_needs_no_other_import():
    """A fresh interpreter: every built-in kind is known to run_workflow without importing
    tfc.workflows.builtin first, and the runners are not imported until a kind runs."""
    r = _python("import sys\nfrom tfc.workflows import run_workflow, WORKFLOWS\n"
                "print(sorted(WORKFLOWS.names()))\n"
                "print('tfc.workflows.touchdown' in sys.modules, 'tfc.coupling' in sys.modules)\n"
                "print(callable(WORKFLOWS.get('touchdown')), 'tfc.workflows.touchdown' in sys.modules)")
    assert r.returncode == 0, r.stderr
    kinds, before, after = r.stdout.strip().splitlines()
    assert {"touchdown", "static", "compare-heat-models", "export-protrusion", "dynamics", "two-dof"} <= set(eval(kinds))
    assert before == "False False" and after == "True True"


def test_every_declared_workflow_resolves_with_its_summary():
    from tfc.workflows.base import WORKFLOWS
    from tfc.workflows.builtin import BUILTIN_WORKFLOWS

    for kind, (ref, summary, citation) in BUILTIN_WORKFLOWS.items():
        assert callable(WORKFLOWS.get(kind)), kind
        e = WORKFLOWS.entry(kind)
        assert e.module is None and e.citation == citation, kind


def test_every_built_in_job_has_an_api_function():
    """One function of tfc.api per built-in workflow kind (``touchdown``, ``heater_response``, ...),
    re-exported by tfc (the dynamics job only as tfc.api.dynamics: tfc.dynamics is the package)."""
    import tfc
    import tfc.api as api
    from tfc.workflows.builtin import BUILTIN_WORKFLOWS

    for kind in BUILTIN_WORKFLOWS:
        name = kind.replace("-", "_")
        assert callable(getattr(api, name, None)) and name in api.__all__, kind
        if name != "dynamics":
            assert getattr(tfc, name) is getattr(api, name), kind


def test_static_api_result(tmp_path):
    import tfc

    r = tfc.static("builtin:femto-tfc", overrides=COARSE, out=tmp_path)
    s = r.summary()
    assert s["run_dir"] == str(r.run_dir) and np.isfinite(s["fh_nm"]) and "rows" not in s
    assert r.arrays["p_Pa"].shape == (33, 33)
    assert r.plot().axes
    # a Case from load_case runs from its source and overrides: the same numbers
    case = tfc.load_case("builtin:femto-tfc", COARSE)
    assert tfc.static(case, out=tmp_path).summary()["fh_nm"] == s["fh_nm"]


@pytest.mark.slow   # a whole touch-down search (about 18 s of CPU at these settings)
def test_index_opens_with_a_short_python_touchdown_that_runs(tmp_path, monkeypatch, headline_reference):
    """docs/index.md opens with a Python touch-down example of at most 6 lines; it runs here at
    coarse settings (the same code, tfc.touchdown given the coarse overrides and a run folder)."""
    import tfc
    import tfc.api

    text = (REPO / "docs" / "index.md").read_text(encoding="utf-8")
    m = re.search(r"```python\n(.*?)```", text, re.S)
    assert m and text.index("```python") < text.index("\n## "), "the first section opens with Python"
    code = m.group(1)
    assert len([ln for ln in code.splitlines() if ln.strip()]) <= 6 and "tfc.touchdown(" in code
    runs = []

    def coarse_touchdown(case, **kw):
        r = tfc.api.touchdown(case, overrides=COARSE, out=tmp_path, tolerance_mW=5.0, **kw)
        runs.append(r)
        return r

    monkeypatch.setattr(tfc, "touchdown", coarse_touchdown)
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "docs/index.md", "exec"), {})
    (r,) = runs
    assert r.summary()["termination"] == "crossing" and 0 < r.summary()["touchdown_power_mW"] <= 120   # 1 nm reached
    assert (tmp_path / "touchdown.png").is_file()
    P, fh = r.arrays["power_mW"], r.arrays["fh_transducer_nm"]
    sweep = np.isin(P, [0, 40, 80, 120])
    assert sweep.sum() == 4 and np.all(np.diff(fh[sweep][np.argsort(P[sweep])]) < 0)   # the heater lowers the FH
    headline_reference("quick-start-python", r.headline)


def test_touchdown_records_a_failed_power_and_goes_on(tmp_path):
    """One power whose coupled loop does not converge (2 iterations allowed) no longer throws
    the sweep away: the converged power is tabulated, the failed ones marked, the summary says
    why the run ended; ``on_failure = "error"`` stops with the error after writing the rows."""
    from tfc.api import read_columns, run_workflow
    from tfc.errors import TfcError

    doc = {"workflow": "touchdown", "case": "builtin:femto-tfc", "overrides": dict(COARSE)}
    sets = {"case.coupling.max_iterations": 2, "touchdown.powers_mW": [0, 20, 40]}
    r = run_workflow(doc, overrides=sets, out=tmp_path / "record")
    table = r.arrays
    assert list(table["power_mW"]) == [0.0, 20.0, 40.0]
    assert list(table["status"]) == ["converged", "failed: no convergence", "failed: no convergence"]
    assert np.isfinite(table["fh_transducer_nm"][0]) and np.isnan(table["fh_transducer_nm"][1:]).all()
    s = r.summary()
    assert s["termination"].startswith("no-convergence at 20 mW") and s["touchdown_power_mW"] is None
    assert [f["power_mW"] for f in s["failed_powers"]] == [20.0, 40.0]
    assert json.loads((r.run_dir / "manifest.json").read_text())["status"] == "ok"

    with pytest.raises(TfcError, match="no convergence"):
        run_workflow(doc, overrides={**sets, "touchdown.on_failure": "error"}, out=tmp_path / "error")
    (run,) = (tmp_path / "error").iterdir()
    assert json.loads((run / "manifest.json").read_text())["status"] == "failed"
    assert list(read_columns(run / "touchdown.csv")["power_mW"]) == [0.0]


def test_on_failure_is_validated():
    from tfc.errors import ConfigError
    from tfc.workflows.validate import validate_workflow

    with pytest.raises(ConfigError, match=r"touchdown.on_failure.*did you mean 'record'"):
        validate_workflow({"workflow": "touchdown", "case": "builtin:femto-tfc",
                           "touchdown": {"on_failure": "recrod"}})


def test_record_has_citations_and_honours_csv_false(tmp_path):
    from tfc.cli import main

    assert main(["-q", "static", "builtin:femto-tfc", "--grid", "33x33", "--no-png", "--no-vtu",
                 "--set", "outputs.csv=false", "--out", str(tmp_path)]) == 0
    (run,) = tmp_path.iterdir()
    assert not (run / "fields.csv").exists() and (run / "fields.npz").is_file()
    cites = (run / "citations.txt").read_text()
    assert cites.startswith("static: spec §6.6")
    assert "slip model fk-wb2: " in cites and "Fukui & Kaneko" in cites


@pytest.mark.parametrize("args, absent", [
    (["--version"], ["numpy", "tfc.commands.check"]),
    (["check", "builtin:femto-tfc"], ["scipy.interpolate", "scipy.sparse.linalg", "scipy.special", "skfem",
                                      "tfc.dynamics", "threadpoolctl", "tfc.commands.static"]),
    (["list"], ["scipy.interpolate", "scipy.sparse.linalg", "skfem", "tfc.coupling", "tfc.workflows.touchdown",
                "tfc.dynamics", "matplotlib"]),
])
def test_start_up_imports_only_what_the_command_needs(args, absent):
    """Start-up cost lives in benchmarks/startup.py; this asserts its cause: the modules a command
    does not need are not imported (so ``--version`` and ``check`` stay within 0.3 s CPU)."""
    code = ("import sys, contextlib, io\nfrom tfc.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    try:\n        main(%r)\n    except SystemExit:\n        pass\n"
            "print(sorted(m for m in %r if m in sys.modules))" % (args, absent))
    r = _python(code)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip().splitlines()[-1] == "[]"


#: What a workflow's dry run must not import: the solvers, the FE mesh machinery and plotting
#: (reading a PROTOCOL and validating a [body]'s parameters needs none of them).
_WORKFLOW_CHECK_ABSENT = ["scipy.sparse", "scipy.interpolate", "scipy.special", "skfem", "matplotlib",
                          "tfc.coupling.loop", "tfc.airbearing.steady", "tfc.dynamics.film_modes",
                          "threadpoolctl"]


@pytest.mark.parametrize("path", sorted(p.relative_to(REPO).as_posix() for p in (REPO / "workflows").glob("*.toml")))
def test_workflow_check_imports_no_solver(path):
    """``tfc check WF.toml`` of every shipped workflow validates its case, body and protocol
    without importing what only a run needs (benchmarks/startup.py: at most 0.3 s CPU)."""
    code = ("import sys, contextlib, io\nfrom tfc.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    rc = main(['check', %r])\n"
            "print(rc, sorted(m for m in %r if m in sys.modules))" % (path, _WORKFLOW_CHECK_ABSENT))
    r = _python(code)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip().splitlines()[-1] == "0 []"


def test_tfc_reexports_are_lazy():
    r = _python("import sys, tfc\nprint('tfc.api' in sys.modules)\nf = tfc.touchdown\n"
                "print('tfc.api' in sys.modules, f.__module__, 'touchdown' in dir(tfc))")
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["False", "True", "tfc.api", "True"]
