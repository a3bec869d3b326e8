"""The shape every workflow subcommand shares: ``tfc KIND WF.toml [--set ...] [--out] [--json]``."""
from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import ConfigError, Problem
from ._common import add_json_argument, add_out_argument, parse_overrides, print_json


def add_workflow_arguments(p: argparse.ArgumentParser, cml: bool = False) -> None:
    p.add_argument("workflow", nargs="?" if cml else None, metavar="WF.toml", help="workflow file")
    if cml:
        g = p.add_argument_group("CML input files (instead of, or overriding the case of, WF.toml)")
        g.add_argument("--rail", metavar="RAIL", help="CML rail.dat")
        g.add_argument("--run", metavar="RUN", help="CML run.dat")
        g.add_argument("--tfcrun", metavar="TFCRUN", help="CML TFCrun.dat (heater power, mapping, cooling, ...)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="FIELD=VALUE",
                   help="override a workflow field, e.g. --set touchdown.powers_mW=[0,20,40] or "
                        "--set case.disk.rpm=5400")
    add_out_argument(p)
    add_json_argument(p)


def run_workflow_command(args: argparse.Namespace, kind: str, printer=None) -> int:
    """Load WF.toml (or CML files), apply ``--set``, run, print (``printer(result)`` or the
    headline's scalars; one JSON object with ``--json``)."""
    from ..workflows import apply_overrides, load_workflow, run_workflow

    rail = getattr(args, "rail", None)
    run = getattr(args, "run", None)
    if args.workflow:
        doc, base = load_workflow(args.workflow)
    else:
        doc, base = {"workflow": kind}, Path.cwd()
    doc = apply_overrides(doc, parse_overrides(args.overrides))
    if rail or run:
        if not (rail and run):
            raise ConfigError([Problem("--rail/--run", "give both a rail.dat and a run.dat")])
        from ..workflows.cases import cml_workflow_doc

        doc = cml_workflow_doc(doc, kind, rail, run, getattr(args, "tfcrun", None))
    elif not args.workflow:
        raise ConfigError([Problem("WF.toml", "give a workflow file, or --rail and --run for a CML case")])
    if doc.get("workflow") != kind:
        raise ConfigError([Problem("workflow", f"this file is a {doc.get('workflow')!r} workflow; "
                                   f"run it with `tfc {doc.get('workflow')}`", doc.get("workflow"))])
    result = run_workflow(doc, base_dir=base, out_root=args.out)
    if args.json:
        print_json(result.summary())
    elif printer is not None:
        printer(result)
    else:
        print(f"run record: {result.run_dir}")
        for k, v in result.headline.items():
            if not isinstance(v, (list, dict)):
                print(f"  {k} = {v}")
    return 0
