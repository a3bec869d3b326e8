"""``tfc export-cml CASE -o DIR``: a case (built-ins included) → CML ``rail.dat`` + ``run.dat``.

The inverse of ``tfc convert-cml``: writes the slider geometry and the static operating point
in the stock CML Air formats so the design can be flown there (see
:mod:`tfc.io.cml_writer` for what CML cannot express and how it is written; each such
setting is printed as a note).
"""
from __future__ import annotations

import argparse
import logging

from ..errors import ConfigError, Problem
from ._common import add_case_argument, add_json_argument, add_set_argument, parse_overrides, print_json

NAME = "export-cml"
HELP = "write a case (or builtin:NAME) as CML rail.dat + run.dat, to fly it in CML Air"

log = logging.getLogger(__name__)


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_case_argument(p)
    p.add_argument("-o", "--output", metavar="DIR", required=True, help="folder to write rail.dat and run.dat into")
    p.add_argument("--force", action="store_true", help="overwrite rail.dat/run.dat already in DIR")
    add_set_argument(p)
    add_json_argument(p)


def run(args: argparse.Namespace) -> int:
    from ..config import load_case
    from ..io.cml_writer import export_cml

    case = load_case(args.case, overrides=parse_overrides(args.overrides or []))
    try:
        res = export_cml(case, args.output, force=args.force)
    except FileExistsError as exc:
        raise ConfigError([Problem("--output", f"{exc}", str(args.output))]) from None
    if args.json:
        print_json({"case": case.name, **res.as_dict()})
    else:
        print(f"wrote {res.rail_dat} and {res.run_dat} (case {case.name!r})")
        for n in res.notes:  # also logged as warnings, for library users
            print(f"  note: {n}")
    return 0
