"""Generate the configuration reference (docs/configuration.md) from the declarations.

``python -m tfc.config.docs > docs/configuration.md``; a test fails when the committed file
differs from what the declarations generate, so the reference cannot drift from the code. It
covers every table a user writes: the case sections (:data:`tfc.config.schema.SECTIONS`), the
protocol table of each workflow kind, ``[dynamics]`` and ``[two_dof]`` with their sub-tables,
and sweep files.
"""
from __future__ import annotations

from .schema import REQUIRED, SECTIONS, Field, Section, resolve_ref

#: (heading, "module:SECTION" of each table it lists): the tables outside the case
OTHER_TABLES: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("Workflow protocol tables", (
        "tfc.workflows.touchdown:PROTOCOL", "tfc.workflows.compare_heat_models:PROTOCOL",
        "tfc.workflows.export_protrusion:PROTOCOL", "tfc.workflows.ambient_sweep:PROTOCOL",
        "tfc.workflows.fit_body:PROTOCOL")),
    ("Dynamics (`workflow = \"dynamics\"`)", (
        "tfc.config.dynamics:DYNAMICS", "tfc.config.dynamics:SUSPENSION", "tfc.config.dynamics:BODY",
        "tfc.config.dynamics:DYNAMICS_INTERFACE", "tfc.config.dynamics:PROTRUSION")),
    ("Two-DOF model (`workflow = \"two-dof\"`; its disk table is also `[dynamics.disk]`)", (
        "tfc.config.two_dof:TWO_DOF", "tfc.config.two_dof:DISK")),
    ("Sweep files", ("tfc.sweep.spec:SWEEP_FILE", "tfc.sweep.spec:SWEEP_TABLE", "tfc.sweep.spec:SWEEP_AXIS",
                     "tfc.sweep.spec:SWEEP_ZIP")),
)


def _default(f: Field) -> str:
    if f.default is REQUIRED:
        return "**required**"
    if f.default is None:
        return "—"
    if isinstance(f.default, bool):
        return "`true`" if f.default else "`false`"
    if isinstance(f.default, str):
        return f'`"{f.default}"`'
    return f"`{f.default!r}`"


def _allowed(f: Field) -> str:
    if f.kind == "choice":
        ref = f" (registry `{f.choices}`)" if isinstance(f.choices, str) else ""
        return ", ".join(f"`{c}`" for c in f.choice_names()) + ref
    words = " or " + ", ".join(f"`{c}`" for c in f.choice_names()) if f.choices else ""
    return (f.bounds_text() or "") + words


def _table(sec: Section, si_prefix: str | None) -> list[str]:
    out = [f"### [{sec.name}]" if si_prefix is None else f"## [{sec.name}]", "", sec.doc, ""]
    if si_prefix is None:
        out += ["| key | type | default | allowed | description |", "|---|---|---|---|---|"]
    else:
        out += ["| key | type | default | allowed | SI attribute | description |", "|---|---|---|---|---|---|"]
    for f in sec.fields:
        if si_prefix is None:
            out.append(f"| `{f.key}` | {f.kind} | {_default(f)} | {_allowed(f)} | {f.doc} |")
        else:
            si = f"`{si_prefix}.{f.name}`" + (f" ({f.unit} → SI)" if f.unit else "")
            out.append(f"| `{f.key}` | {f.kind} | {_default(f)} | {_allowed(f)} | {si} | {f.doc} |")
    return out + [""]


def render() -> str:
    out = ["# Configuration reference", "",
           "Generated from the declarations (`tfc/config/schema.py`, each workflow's `PROTOCOL`, "
           "`tfc/config/dynamics.py`, `tfc/config/two_dof.py`, `tfc/sweep/spec.py`) by "
           "`python -m tfc.config.docs`; do not edit by hand.",
           "",
           "A case is a TOML file (or `builtin:NAME`, see `tfc list`). Every key carries its display unit",
           "as a suffix; values are converted once, at load, to SI attributes named without the suffix",
           "(`suspension.preload_gf` → `case.suspension.preload` in N). `tfc check CASE` prints the",
           "resolved configuration with its SI values, or every problem found; `tfc check WF.toml` and",
           "`tfc check SWEEP.toml` dry-validate a workflow or sweep file. Every table below is checked by",
           "the same rules (unknown keys with did-you-mean, types, bounds, choices) with the same messages.",
           ""]
    for sec in SECTIONS:
        out += _table(sec, sec.name)
    for heading, refs in OTHER_TABLES:
        out += [f"## {heading}", ""]
        for ref in refs:
            out += _table(resolve_ref(ref), None)
    return "\n".join(out)


if __name__ == "__main__":  # pragma: no cover
    print(render())
