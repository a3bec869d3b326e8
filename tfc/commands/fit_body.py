"""``tfc fit-body``: fit body parameters to a target protrusion map (issue 12; docs/fem.md, Calibration).

``tfc fit-body [WF.toml] [--rail R --run R --tfcrun T] --target MAP --power-mW P
--free KEY=LO:HI[:START] ... [--verify] [--set ...] [--out DIR] [--json]``

The case is the workflow file's ``case`` or the CML files (converted in memory, as
``tfc touchdown --rail ...`` does); command-line values fill the ``[fit_body]`` table of
:mod:`tfc.workflows.fit_body` (they override the file's). Writes a ``fit-body`` run record with
``fitted_body.toml`` ready to paste into a case.
"""
from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import ConfigError, Problem
from ._common import parse_overrides, print_json
from ._workflow import add_workflow_arguments

NAME = "fit-body"
HELP = "fit body parameters (heater, overcoat, writer block, ...) to a target protrusion map"


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_workflow_arguments(p, cml=True)   # WF.toml, --rail/--run/--tfcrun, --set, --out, --json
    p.add_argument("--target", metavar="MAP", help="target protrusion: NPZ, CSV or CML UsergeomNN.dat")
    p.add_argument("--power-mW", type=float, default=None, help="heater power of the target")
    p.add_argument("--free", action="append", default=[], metavar="KEY=LO:HI[:START]",
                   help="a body parameter to fit with its bounds, e.g. heater_recess_um=1:10 (repeatable)")
    p.add_argument("--verify", action="store_true", help="one full coupled run with the fitted body")


def parse_free(items: list[str]) -> dict[str, list[float]]:
    """``["heater_recess_um=1:10"]`` → ``{"heater_recess_um": [1.0, 10.0]}``."""
    out: dict[str, list[float]] = {}
    problems = []
    for item in items:
        key, sep, text = item.partition("=")
        try:
            vals = [float(v) for v in text.split(":")]
            if not sep or not key.strip() or len(vals) not in (2, 3):
                raise ValueError
        except ValueError:
            problems.append(Problem("--free", f"expected KEY=LOWER:UPPER[:START], got {item!r}", item))
            continue
        out[key.strip()] = vals
    if problems:
        raise ConfigError(problems)
    return out


def run(args: argparse.Namespace) -> int:
    from ..workflows import apply_overrides, load_workflow, run_workflow

    if args.workflow:
        doc, base = load_workflow(args.workflow)
    else:
        doc, base = {"workflow": NAME}, Path.cwd()
    if doc.get("workflow") != NAME:
        raise ConfigError([Problem("workflow", f"this file is a {doc.get('workflow')!r} workflow; "
                                   f"run it with `tfc {doc.get('workflow')}`", doc.get("workflow"))])
    table = dict(doc.get("fit_body", {}))
    if args.target:
        table["target"] = str(Path(args.target).resolve())
    if args.power_mW is not None:
        table["power_mW"] = args.power_mW
    if args.free:
        table["free"] = parse_free(args.free)
    if args.verify:
        table["verify"] = True
    doc["fit_body"] = table
    doc = apply_overrides(doc, parse_overrides(args.overrides))
    if args.rail or args.run:
        if not (args.rail and args.run):
            raise ConfigError([Problem("--rail/--run", "give both a rail.dat and a run.dat")])
        from ..workflows.cases import cml_case_doc

        doc["case"] = cml_case_doc(args.rail, args.run, args.tfcrun)
    elif not args.workflow:
        raise ConfigError([Problem("WF.toml", "give a workflow file, or --rail and --run for a CML case")])
    result = run_workflow(doc, base_dir=base, out_root=args.out)
    if args.json:
        print_json(result.summary())
    else:
        h = result.headline
        print(f"fit-body run: {result.run_dir}")
        print(f"  {h['body_model']}: {h['evaluations']} body solves, {h['fit_wall_s']:.1f} s")
        print("  fitted: " + ", ".join(f"{k} = {v:g}" for k, v in h["parameters"].items()))
        print(f"  peak {100 * h['peak_error']:+.2f} %, peak shift {h['peak_shift_um']:.2f} µm, half-max widths "
              f"x {100 * h['fwhm_x_error']:+.1f} %, y {100 * h['fwhm_y_error']:+.1f} %, RMS "
              f"{100 * h['rms_over_peak']:.2f} % of the peak")
        print("  accepted: " + ", ".join(f"{k} {'yes' if v else 'NO'}" for k, v in h["accepted"].items()))
    return 0
