"""Workflow plugins: the modules that register workflow kinds, imported by name or by file.

A sweep names them in ``[sweep] imports``; they are imported in the sweep's process and again in
every engine worker (:func:`tfc.workflows.worker.init_worker`) before its first case.
"""
from __future__ import annotations

import hashlib
import importlib
import importlib.util
import logging
import sys
from pathlib import Path
from typing import Sequence

log = logging.getLogger(__name__)


def load_builtin_workflows() -> None:
    """Import ``tfc.workflows.builtin`` (it registers every built-in workflow kind).

    A failure there is logged, not raised, so that sweeps of plugin workflows still run; a
    sweep of a built-in kind that failed to register then reports it as an unknown workflow.
    """
    try:
        importlib.import_module("tfc.workflows.builtin")
    except Exception as exc:  # noqa: BLE001 - any error in another module's import
        log.warning("built-in workflows could not be loaded: %s: %s", type(exc).__name__, exc)



def resolve_import(item: str, sdir: Path) -> str:
    """A ``.py`` file path (relative to the sweep file) becomes absolute; a module name stays."""
    if item.endswith(".py") or "/" in item or "\\" in item:
        return str((sdir / item).resolve())
    return item


def import_plugins(specs: Sequence[str]) -> None:
    """Import plugin modules (names or absolute ``.py`` paths); each is imported once per process.

    Plugins typically register workflows in :data:`tfc.workflows.base.WORKFLOWS`, so this runs
    in the sweep's process and again in every worker before its first case.
    """
    for spec in specs:
        if spec.endswith(".py") or "/" in spec or "\\" in spec:
            path = Path(spec)
            modname = "tfc_sweep_plugin_" + hashlib.sha1(str(path).encode()).hexdigest()[:12]
            if modname in sys.modules:
                continue
            if not path.is_file():
                raise FileNotFoundError(spec)
            mspec = importlib.util.spec_from_file_location(modname, path)
            if mspec is None or mspec.loader is None:
                raise ImportError(f"cannot load {spec}")
            mod = importlib.util.module_from_spec(mspec)
            sys.modules[modname] = mod
            try:
                mspec.loader.exec_module(mod)
            except BaseException:
                del sys.modules[modname]
                raise
        else:
            importlib.import_module(spec)


__all__ = ["import_plugins", "load_builtin_workflows", "resolve_import"]
