"""The modules of the built-in workflows; importing this module registers every one of them.

:mod:`tfc.workflows` imports it, so ``run_workflow``, ``tfc check``, ``tfc list`` and the sweeps
see every kind without importing anything first. A new workflow adds its module to
:data:`WORKFLOW_MODULES` (see :mod:`tfc.workflows`).
"""
from __future__ import annotations

import importlib

from .base import WORKFLOWS

WORKFLOW_MODULES = [
    "tfc.workflows.static",
    "tfc.workflows.thermal",
    "tfc.workflows.contact_curves",
    "tfc.workflows.touchdown",
    "tfc.workflows.compare_heat_models",
    "tfc.workflows.ambient_sweep",
    "tfc.workflows.export_protrusion",
    "tfc.workflows.fit_body",
    "tfc.workflows.two_dof",
    "tfc.workflows.dynamics",
]

for _m in WORKFLOW_MODULES:
    importlib.import_module(_m)

__all__ = ["WORKFLOWS", "WORKFLOW_MODULES"]
