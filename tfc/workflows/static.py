"""Static flying attitude as a workflow (``workflow = "static"``), so sweeps and the Python API
can run it like any other job (spec §6.6)."""
from __future__ import annotations

from pathlib import Path

from .base import WORKFLOWS, WorkflowResult
from .cases import workflow_case


def run_static_workflow(doc: dict, *, base_dir: Path = Path("."), out_root=None) -> WorkflowResult:
    from ..airbearing.setup import solve_static, static_problem_from_case
    from ..io.abs_fields import write_record
    from ..io.records import RunRecord

    case = workflow_case(doc, Path(base_dir))
    pb = static_problem_from_case(case)
    config = {"workflow": "static", "case": case.resolved(), "static": pb.describe()}
    with RunRecord.create("static", config, out_root, base_dir=case.base_dir) as rec:
        with rec.stage("solve"):
            _, result = solve_static(pb)
        with rec.stage("write"):
            write_record(rec, result, vtu=case.outputs.vtu, png=case.outputs.png, csv=case.outputs.csv)
    return WorkflowResult(rec.path, result.summary())


WORKFLOWS.add("static", run_static_workflow, summary="static flying attitude of a case",
              citation="spec §6.6")
