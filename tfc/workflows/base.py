"""Workflow files and the workflow registry.

A workflow file is TOML with a top-level ``workflow = "<kind>"``, the case it runs on
(``case = "builtin:NAME"`` or a path relative to the workflow file), optional dotted
``[overrides]`` of case fields (``"disk.rpm" = 7200``) and a ``[<kind>]`` table with the
protocol settings (powers, models, ...). Every workflow kind registers a runner in
:data:`WORKFLOWS`; the CLI, the Python API and the sweep engine all call :func:`run_workflow`.
"""
from __future__ import annotations

import copy
import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

from ..toml_io import read_toml
from ..errors import ConfigError, Problem
from ..registry import Registry, did_you_mean
from ..threads import blas_limited

log = logging.getLogger(__name__)

#: every workflow kind: name -> runner ``(doc, *, base_dir, out_root) -> WorkflowResult`` (the
#: built-in kinds: :mod:`tfc.workflows.builtin`, imported by :mod:`tfc.workflows`)
WORKFLOWS = Registry("workflow")


@dataclass
class WorkflowResult:
    """What every workflow returns: its run directory and its headline results (display units)."""

    run_dir: Path
    headline: dict[str, Any] = field(default_factory=dict)

    def summary(self) -> dict[str, Any]:
        return {"run_dir": str(self.run_dir), **self.headline}


Runner = Callable[..., WorkflowResult]


def run_record(kind: str, config: Mapping[str, Any], out_root: str | Path | None = None,
               base_dir: str | Path | None = None):
    """A fresh :class:`tfc.io.records.RunRecord` of workflow ``kind``, carrying the kind's citation
    from :data:`WORKFLOWS` (``citations.txt``, the report): the record is told the registry data, it
    does not read the registry (``tests/foundation/test_layering.py``)."""
    from ..io.records import RunRecord

    citation = WORKFLOWS.entry(kind).citation if kind in WORKFLOWS else None
    return RunRecord.create(kind, config, out_root, base_dir=base_dir, citation=citation)


def load_workflow(path: str | Path) -> tuple[dict[str, Any], Path]:
    """Read a workflow TOML; returns ``(document, base_dir)`` (``base_dir`` resolves relative paths)."""
    path = Path(path)
    doc = read_toml(path)
    check_workflow_doc(doc, source=str(path))
    return doc, path.resolve().parent


def check_workflow_doc(doc: Mapping[str, Any], source: str | None = None) -> None:
    problems: list[Problem] = []
    kind = doc.get("workflow")
    if kind is None:
        problems.append(Problem("workflow", f"missing; allowed: {', '.join(WORKFLOWS.names()) or '(none)'}"))
    else:
        p = WORKFLOWS.check(kind, "workflow")
        if p:
            problems.append(p)
    allowed = {"workflow", "case", "overrides", "description", "name"}
    if isinstance(kind, str):
        allowed.add(kind.replace("-", "_"))
        allowed.add(kind)
    for key in doc:
        if key not in allowed:
            problems.append(Problem(key, f"unknown top-level key{did_you_mean(key, allowed)}; "
                                         f"allowed: {', '.join(sorted(allowed))}", key))
    if problems:
        raise ConfigError(problems, source)


def apply_overrides(doc: Mapping[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """Return a copy of a workflow document with dotted-path values replaced.

    ``"case.disk.rpm"`` (or ``"overrides.disk.rpm"``) sets a case field through the workflow's
    ``[overrides]`` table; ``"touchdown.powers_mW"`` sets a protocol field.
    """
    out = copy.deepcopy(dict(doc))
    for dotted, value in overrides.items():
        parts = dotted.split(".")
        if parts[0] in ("case", "overrides") and len(parts) > 1:
            out.setdefault("overrides", {})[".".join(parts[1:])] = value
            continue
        node = out
        for p in parts[:-1]:
            node = node.setdefault(p, {})
            if not isinstance(node, dict):
                raise ConfigError([Problem(dotted, f"cannot set a field below the non-table {p!r}", value)])
        node[parts[-1]] = value
    return out


@blas_limited
def run_workflow(doc: Mapping[str, Any], *, base_dir: str | Path = ".",
                 out_root: str | Path | None = None) -> WorkflowResult:
    """Run one workflow document and return its :class:`WorkflowResult`."""
    from .validate import validate_workflow

    check_workflow_doc(doc)
    runner = WORKFLOWS.get(doc["workflow"], "workflow")
    validate_workflow(doc, base_dir)  # every rule before any set-up or run record (as `tfc check`)
    result = runner(dict(doc), base_dir=Path(base_dir), out_root=out_root)
    log.info("%s done: %s (run record %s)", doc["workflow"], result_line(result.headline), result.run_dir)
    return result


def result_line(headline: Mapping[str, Any], limit: int = 6) -> str:
    """The reported scalars of a headline, as the final log line states them (``touchdown_power_mW
    = 44.92, ...``)."""
    items = [(k, v) for k, v in headline.items() if isinstance(v, (int, float, str)) and not isinstance(v, bool)]
    text = ", ".join(f"{k} = {v:.6g}" if isinstance(v, float) else f"{k} = {v}" for k, v in items[:limit])
    return text or "done"
