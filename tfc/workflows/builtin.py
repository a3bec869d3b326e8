"""Import every module that registers a workflow runner, so WORKFLOWS is complete."""
from __future__ import annotations

import importlib

from .base import WORKFLOWS

WORKFLOW_MODULES = [
    "tfc.workflows.static",
    "tfc.workflows.touchdown",
    "tfc.workflows.compare_heat_models",
    "tfc.workflows.ambient_sweep",
    "tfc.workflows.export_protrusion",
    "tfc.workflows.fit_body",
    "tfc.commands.two_dof",
    "tfc.commands.dynamics",
    "tfc.workflows.dynamic_touchdown",
]

for _m in WORKFLOW_MODULES:
    importlib.import_module(_m)

__all__ = ["WORKFLOWS"]
