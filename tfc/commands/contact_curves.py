"""``tfc contact-curves CASE``: asperity contact, adhesion and net-adhesion curves of an interface.

Runs the ``contact-curves`` workflow (:mod:`tfc.workflows.contact_curves`, where the curves and
the run record are described); ``--set interface.KEY=VALUE`` overrides keys of the case's
``[interface]`` table; ``--json`` prints one JSON object.
"""
from __future__ import annotations

import argparse
from pathlib import Path

from ._common import add_case_argument, add_json_argument, add_out_argument, add_set_argument, parse_overrides, \
    print_json

NAME = "contact-curves"
HELP = "asperity contact, adhesion and net-adhesion curves of the case's interface"


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_case_argument(p)
    add_out_argument(p)
    add_json_argument(p)
    add_set_argument(p)


def run(args: argparse.Namespace) -> int:
    from ..workflows import run_workflow

    doc = {"workflow": NAME, "case": args.case, "overrides": parse_overrides(getattr(args, "overrides", []) or [])}
    result = run_workflow(doc, base_dir=Path.cwd(), out_root=args.out)
    out = {**result.headline, "run_dir": str(result.run_dir)}
    if args.json:
        print_json(out)
    else:
        print(f"contact curves written to {result.run_dir}")
        for k, v in out.items():
            if k != "run_dir":
                print(f"  {k:16s} {v:.6g}")
    return 0
