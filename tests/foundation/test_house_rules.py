"""House rules: ruff's pyflakes and docstring rules hold, class names are unique, every job is a
workflow whose command only parses arguments and prints."""
from __future__ import annotations

import ast
import importlib
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SOURCES = [p for top in ("tfc", "fem_models") for p in sorted((ROOT / top).rglob("*.py"))]

#: the jobs tfc runs; each is a workflow kind with a command of the same name
JOBS = ("static", "thermal", "contact-curves", "touchdown", "compare-heat-models", "export-protrusion",
        "ambient-sweep", "fit-body", "two-dof", "dynamics")


def test_ruff_finds_nothing():
    """pyflakes (F) and the NumPy docstring rules of ``[tool.ruff]`` on tfc/ and fem_models/ (as .ci/run)."""
    pytest.importorskip("ruff")
    out = subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", "tfc", "fem_models"], cwd=ROOT,
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


def test_class_names_are_unique():
    where = defaultdict(list)
    for path in SOURCES:
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ClassDef):
                where[node.name].append(f"{path.relative_to(ROOT)}:{node.lineno}")
    twice = {name: places for name, places in where.items() if len(places) > 1}
    assert not twice, twice
    assert len(where) > 100   # (the walk saw the code base)


def test_every_job_is_registered_on_first_look_up():
    """In a fresh process, with nothing imported but :mod:`tfc.workflows`."""
    code = "from tfc.workflows import WORKFLOWS; print(' '.join(WORKFLOWS.names()))"
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert set(JOBS) <= set(out.stdout.split()), out.stdout


@pytest.mark.parametrize("job", JOBS)
def test_the_command_of_a_job_only_parses_and_prints(job):
    """A job's command builds a workflow document and runs it through :func:`tfc.workflows.run_workflow`:
    it writes no run record and builds no physics object of its own."""
    from tfc.cli import COMMANDS

    module = next(m for m in COMMANDS if importlib.import_module(m).NAME == job)
    path = ROOT / (module.replace(".", "/") + ".py")
    imported = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            imported.add(("." * node.level) + (node.module or ""))
    allowed = {"__future__", "argparse", "pathlib", "..errors", "._common", "._workflow", "..workflows",
               "..workflows.cases", "..airbearing.flow_factors", "..airbearing.setup"}  # (choices, grid syntax)
    assert imported <= allowed, imported - allowed
    source = path.read_text(encoding="utf-8")
    assert "RunRecord" not in source and "run_workflow" in source
