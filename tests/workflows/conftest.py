"""Shared helpers of the workflow tests."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

#: Chen's and Ju's models without viscous heating: the two-model comparison most tests run
CHEN_JU = ({"name": "chen", "model": "chen", "viscous_heating": False},
           {"name": "ju", "model": "ju", "viscous_heating": False})


def _toml(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    return repr(v)


def compare_toml(path: Path, models=CHEN_JU, case: str = "builtin:femto-tfc", **protocol: Any) -> Path:
    """Write a compare-heat-models workflow file: ``protocol`` keys go into ``[compare_heat_models]``,
    each model table into ``[[compare_heat_models.models]]``."""
    lines = ['workflow = "compare-heat-models"', f'case = "{case}"', "[compare_heat_models]"]
    lines += [f"{k} = {_toml(v)}" for k, v in protocol.items()]
    for m in models:
        lines.append("[[compare_heat_models.models]]")
        lines += [f"{k} = {_toml(v)}" for k, v in m.items()]
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture
def compare_workflow(tmp_path):
    """``compare_workflow(models=CHEN_JU, **protocol)``: the path of a compare-heat-models workflow file."""
    return lambda models=CHEN_JU, **protocol: compare_toml(tmp_path / "cmp.toml", models, **protocol)
