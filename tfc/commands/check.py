"""``tfc check CASE|WF.toml|SWEEP.toml``: validate a case and print its resolved configuration
(or every error); a workflow or sweep file is dry-validated (its case, body model, protocol table
and swept values resolved and checked, nothing computed).

The resolved configuration ends with its ``[derived.air]`` table: the air properties the solvers
use (λ, μ, p0, k, γ, Pr, R_g, ρ, ...) and, in ``[derived.air.origin]``, where each comes from
(standard air at T, the case file, a ``--set`` override, the ISA atmosphere at the altitude).
"""
from __future__ import annotations

import argparse

from ..config import load_case
from ._common import add_case_argument, add_json_argument, add_set_argument, parse_overrides, print_json

NAME = "check"
HELP = ("validate a case (or dry-validate a workflow or sweep file); print the resolved configuration "
        "with SI values, or all errors (exit 2)")


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_case_argument(p)
    add_set_argument(p)
    add_json_argument(p)


def _file_kind(source: str) -> tuple[str, dict | None]:
    """``("case" | "workflow" | "sweep", document)`` of a CHECK argument (a workflow file has a
    top-level ``workflow = ...``, a sweep file a ``[sweep]`` table or a ``base``)."""
    from pathlib import Path

    from ..toml_io import read_toml

    if source.startswith("builtin:") or not Path(source).is_file():
        return "case", None
    doc = read_toml(source)
    if "workflow" in doc:
        return "workflow", doc
    if "sweep" in doc or "base" in doc:
        return "sweep", doc
    return "case", doc


def _check_workflow(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ..workflows import apply_overrides, load_workflow
    from ..workflows.builtin import WORKFLOWS  # noqa: F401  (registers every kind)
    from ..workflows.validate import validate_workflow

    doc, base = load_workflow(args.case)
    doc = apply_overrides(doc, parse_overrides(args.overrides))
    info = validate_workflow(doc, base)
    info["source"] = str(Path(args.case))
    if args.json:
        print_json(info)
        return 0
    print(f"# workflow {info['workflow']!r} from {args.case} — valid (nothing computed)")
    if info.get("case"):
        print(f"#   case {info['case']!r} (config hash {info['config_hash'][:12]})"
              + (f", body model {info['body_model']!r}" if info.get("body_model") else ""))
    import tomli_w

    from ..io.records import _tomlable

    if info.get("protocol"):
        print(tomli_w.dumps(_tomlable({str(info["workflow"]).replace("-", "_"): info["protocol"]})))
    return 0


def _check_sweep(args: argparse.Namespace) -> int:
    from ..sweep.spec import load_sweep
    from ..workflows.validate import validate_workflow

    if args.overrides:
        from ..errors import ConfigError, Problem

        raise ConfigError([Problem("--set", "applies to a case or workflow file, not to a sweep file")])
    spec = load_sweep(args.case)
    cases = spec.cases()
    info = validate_workflow(spec.base, spec.base_dir)
    if args.json:
        print_json({"sweep": spec.name, "source": args.case, "cases": len(cases), "base": info})
        return 0
    print(f"# sweep {spec.name!r} from {args.case} — valid: {len(cases)} cases of the {info['workflow']!r} "
          f"workflow (nothing computed)")
    for d in spec.dimensions:
        for a in d.axes:
            print(f"#   {a.field}: {len(a.values)} values {a.values[:6]}{' ...' if len(a.values) > 6 else ''}")
    return 0


def run(args: argparse.Namespace) -> int:
    import tomli_w

    from ..io.records import _tomlable
    from ..assembly import body_model

    kind, _ = _file_kind(args.case)
    if kind == "workflow":
        return _check_workflow(args)
    if kind == "sweep":
        return _check_sweep(args)
    case = load_case(args.case, parse_overrides(args.overrides))
    body_model(case)  # [body] model and overrides (typos with did-you-mean), as the coupled runs build it
    # custom-only air keys that standard air leaves out are shown as the values used (in derived.air)
    rows = [r for r in case.si_table() if not (r[0].startswith("air.") and r[1] is None)]
    si = {name: value for name, value, _ in rows}
    if args.json:
        print_json({"case": case.name, "source": case.source, "config_hash": case.hash(),
                    "resolved": case.resolved(), "si": si, "air_used": case.derived.get("air")})
        return 0
    print(f"# case {case.name!r} from {case.source} — valid (config hash {case.hash()[:12]})")
    print("# resolved configuration (display units; [derived.air] is the air the solvers use):")
    print(tomli_w.dumps(_tomlable(case.resolved())))
    print("# SI values:")
    width = max(len(n) for n, _, _ in rows)
    for name, value, unit in rows:
        shown = "(default)" if value is None else (f"{value:.6g}" if isinstance(value, float) else repr(value))
        print(f"#   {name:<{width}} = {shown} {unit}".rstrip())
    air = case.derived.get("air", {})
    origin = air.get("origin", {})
    for key, unit in (("p0_Pa", "Pa"), ("mean_free_path_nm", "nm"), ("viscosity_Pa_s", "Pa s")):
        if key in air:
            print(f"#   {'air used: ' + key.rsplit('_', 1)[0] if unit != 'Pa s' else 'air used: viscosity':<{width}} = "
                  f"{air[key]:.6g} {unit}  ({origin.get(key, '')})")
    s = case.slider
    print(f"#   {'slider':<{width}} = {s.length:.6g} x {s.width:.6g} x {s.thickness:.6g} m, "
          f"{len(s.rails)} rails, {len(s.points_of_interest)} points of interest")
    return 0
