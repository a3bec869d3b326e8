"""Dry validation of a workflow document: everything resolved and checked, nothing computed.

``tfc check WF.toml`` and the sweep pre-check call these, and every workflow's own set-up meets the
same rules, so bad input is reported before any run record or solver exists: the case (with its
overrides), the body model and its overrides (:func:`fem_models.get_body_model`, no mesh), the
air-bearing grid against the available memory, and the protocol table (unknown keys with
did-you-mean, bounds, NaN, empty lists, powers above ``max_power_mW``).
"""
from __future__ import annotations

import importlib
from pathlib import Path
from typing import Any, Callable, Mapping

from ..config.loader import validate_table
from ..errors import ConfigError, Problem

# workflow kind -> (module with a PROTOCOL section, protocol table keys it validates itself)
_PROTOCOL_SECTIONS: dict[str, tuple[str, tuple[str, ...]]] = {
    "touchdown": ("tfc.workflows.touchdown", ()),
    "export-protrusion": ("tfc.workflows.export_protrusion", ()),
    "heater-response": ("tfc.workflows.heater_response", ()),
    "ambient-sweep": ("tfc.workflows.ambient_sweep", ()),
    "compare-heat-models": ("tfc.workflows.compare_heat_models", ("models",)),
    "static": ("tfc.workflows.static", ()),
    "thermal": ("tfc.workflows.thermal", ()),
}
# built-in kinds that run on a case (plugin workflows validate their own documents)
_CASE_KINDS = {"static", "thermal", "touchdown", "export-protrusion", "ambient-sweep", "compare-heat-models", "dynamics",
               "heater-response", "dynamic-touchdown"}
# kinds that solve the FE body (their case's [body] is built)
_BODY_KINDS = {"thermal", "touchdown", "export-protrusion", "ambient-sweep", "compare-heat-models", "heater-response",
               "dynamic-touchdown"}


def validate_protocol(doc: Mapping[str, Any], base_dir: str | Path = ".") -> dict[str, Any]:
    """Validate the protocol table of ``doc`` (``[touchdown]``, ``[two_dof]``...); returns its
    resolved display values (``{}`` for kinds without one). Raises :class:`ConfigError`."""
    kind = doc.get("workflow")
    table_name = str(kind).replace("-", "_")
    table = doc.get(table_name, {})
    if kind in _PROTOCOL_SECTIONS:
        modname, own = _PROTOCOL_SECTIONS[kind]
        mod = importlib.import_module(modname)
        if not isinstance(table, Mapping):
            raise ConfigError([Problem(table_name, "must be a table", table)])
        disp, _ = (mod.parse_protocol(table) if hasattr(mod, "parse_protocol") else
                   validate_table(mod.PROTOCOL, {k: v for k, v in table.items() if k not in own}))
        if hasattr(mod, "check_protocol"):  # rules between the table's keys
            mod.check_protocol(disp)
        if kind == "compare-heat-models":
            mod.parse_models(table.get("models"))
        return disp
    if kind == "dynamic-touchdown":   # the protocol with its nested [dynamics] table, track and interface
        from .dynamic_touchdown import validate_protocol_table

        return validate_protocol_table(doc, base_dir)
    if kind == "two-dof":
        from ..config.two_dof import parse_two_dof_table

        return parse_two_dof_table(table, Path(base_dir)).resolved
    return {}


def validate_workflow(doc: Mapping[str, Any], base_dir: str | Path = ".") -> dict[str, Any]:
    """Resolve and check a whole workflow document without computing anything.

    Returns ``{"workflow", "case", "config_hash", "protocol", "body_model"}`` (display values);
    raises :class:`ConfigError` with every problem found.
    """
    from .base import check_workflow_doc

    check_workflow_doc(doc)
    kind = doc["workflow"]
    base_dir = Path(base_dir)
    problems: list[Problem] = []
    out: dict[str, Any] = {"workflow": kind}
    case = None
    if kind in _CASE_KINDS:
        case = _collect(problems, lambda: _case(doc, base_dir))
    if case is not None:
        out["case"], out["config_hash"] = case.name, case.hash()
        from ..resources import check_grid_memory

        _collect(problems, lambda: check_grid_memory(case.solver.grid_nx, case.solver.grid_ny))
        if kind in _BODY_KINDS:
            from ..assembly import body_model

            body = _collect(problems, lambda: body_model(case))
            if body is not None:
                from fem_models.mesh import check_mesh_memory

                out["body_model"] = body.name
                _collect(problems, lambda: check_mesh_memory(body))
    if kind == "dynamics":
        if case is not None:
            from ..assembly import operating_conditions
            from ..config.dynamics import parse_dynamics_table

            setup = _collect(problems, lambda: parse_dynamics_table(
                doc.get("dynamics", {}), base_dir, disk_speed=operating_conditions(case).speed))
            out["protocol"] = getattr(setup, "resolved", None)
    else:
        out["protocol"] = _collect(problems, lambda: validate_protocol(doc, base_dir))
    if problems:
        raise ConfigError(problems)
    return out


def _case(doc: Mapping[str, Any], base_dir: Path):
    from .cases import workflow_case

    if doc.get("workflow") == "dynamics":  # the dynamics runner loads its case by path or builtin only
        src = doc.get("case")
        if not isinstance(src, str) or not src:
            raise ConfigError([Problem("case", "a case (builtin:NAME or a path) is required", src)])
    return workflow_case(doc, base_dir)


def _collect(problems: list[Problem], fn: Callable[[], Any]) -> Any:
    try:
        return fn()
    except ConfigError as exc:
        problems.extend(exc.problems)
        return None
