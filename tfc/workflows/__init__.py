"""User-facing jobs (the Python API behind the CLI)."""
from .base import WORKFLOWS, WorkflowResult, apply_overrides, load_workflow, run_workflow
from . import builtin  # noqa: F401,E402  (declares the built-in kinds; their modules load when run)

__all__ = ["WORKFLOWS", "WorkflowResult", "apply_overrides", "load_workflow", "run_workflow"]
