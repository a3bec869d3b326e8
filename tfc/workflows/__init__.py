"""User-facing jobs (the Python API behind the CLI): every job tfc runs is a workflow.

A workflow is a document (a TOML file or a dict) with ``workflow = "<kind>"``, the case it runs on
(``case = "builtin:NAME"`` or a path), optional dotted ``[overrides]`` of case fields and a
``[<kind>]`` table of the job's own settings. :func:`run_workflow` validates it (as ``tfc check``
does) and runs the kind's runner from :data:`WORKFLOWS`, which writes one run record and returns
a :class:`WorkflowResult`::

    from tfc.workflows import run_workflow
    run_workflow({"workflow": "static", "case": "builtin:femto-tfc", "static": {"grid_nx": 33, "grid_ny": 33}})

The built-in kinds (:data:`tfc.workflows.builtin.BUILTIN_WORKFLOWS`) are declared on the first
look-up of :data:`WORKFLOWS`, so nothing needs importing first.

Adding a workflow
-----------------
1. Write ``tfc/workflows/<kind>.py`` with a runner
   ``run_<kind>_workflow(doc, *, base_dir, out_root) -> WorkflowResult`` that turns the case into
   physics objects with :mod:`tfc.assembly` (``static_problem``, ``coupled_loop``, ``fe_body``,
   ``dynamics_run``, ...), writes a :class:`tfc.io.records.RunRecord` of kind ``<kind>`` (opened with
   :func:`tfc.workflows.base.run_record`, which hands it the kind's citation) and returns the run directory and its headline (display units, unit in every key); register it at
   the end of the module: ``WORKFLOWS.add("<kind>", run_<kind>_workflow)`` (its summary and
   citation are declared once, in step 3).
2. Declare its ``[<kind>]`` table as a ``PROTOCOL`` :class:`tfc.config.schema.Section` and list
   the kind in :mod:`tfc.workflows.validate` (``_PROTOCOL_SECTIONS``; ``_CASE_KINDS`` /
   ``_BODY_KINDS`` when it runs on a case / solves the FE body), so ``tfc check`` validates it
   without computing anything.
3. Declare the kind in :data:`tfc.workflows.builtin.BUILTIN_WORKFLOWS` (``"module:runner"``, summary,
   citation), so it is listed without importing its module.
4. A command line, if any, is ``tfc/commands/<kind>.py``: it only parses arguments into the
   document and prints the result (:func:`tfc.commands._workflow.run_workflow_command` does both for
   ``tfc <kind> WF.toml [--set ...]``); nothing but the CLI imports ``tfc.commands``
   (``tests/foundation/test_layering.py``).
"""
from .base import WORKFLOWS, WorkflowResult, apply_overrides, load_workflow, run_workflow
from . import builtin  # noqa: F401,E402  (declares the built-in kinds; their modules load when run)

__all__ = ["WORKFLOWS", "WorkflowResult", "apply_overrides", "load_workflow", "run_workflow"]
