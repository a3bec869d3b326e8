"""``tfc static``: flying attitude of a slider on the static air bearing (spec §6).

``tfc static CASE`` (a TOML path or ``builtin:NAME``) or ``tfc static --rail rail.dat --run
run.dat`` (CML inputs, on the grid that run.dat names unless ``--grid`` says otherwise).
Runs the ``static`` workflow (:mod:`tfc.workflows.static`, where its run record is described);
the options become its ``[static]`` table. With ``--json`` prints one JSON object (the summary
plus ``run_dir``). ``--roots LO:HI:N`` also reports every static root with the transducer spacing
h_TEC in [LO, HI] nm on N spacings (stable and unstable) in ``roots.csv``, ``spacing_scan.csv``
and the summary's ``roots``.
"""
from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import ConfigError, Problem
from ._common import add_json_argument, add_out_argument, add_set_argument, parse_overrides, print_json

NAME = "static"
HELP = "solve the static flying attitude on the air bearing (case file, builtin:NAME or CML rail/run)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("case", nargs="?", metavar="CASE", help="case TOML file or builtin:NAME")
    p.add_argument("--rail", metavar="rail.dat", help="CML rail.dat (with --run)")
    p.add_argument("--run", metavar="run.dat", help="CML run.dat (with --rail)")
    p.add_argument("--grid", metavar="NXxNY", help="grid nodes, e.g. 193x193")
    p.add_argument("--grid-kind", choices=("uniform", "graded", "adaptive"), help="grid construction")
    p.add_argument("--slip-model", metavar="NAME", help="slip model (see `tfc list`)")
    p.add_argument("--face-model", choices=("series", "average"),
                   help="rail edges inside cells: sub-cell series/parallel faces (default) or one mean gap")
    p.add_argument("--no-shear-moment", action="store_true",
                   help="leave out the moment of the ABS shear about the pivot on the back face from the "
                        "pitch/roll balance (included by default, as CML Air does)")
    p.add_argument("--no-vtu", action="store_true", help="skip abs.vtu")
    p.add_argument("--no-png", action="store_true", help="skip the PNG maps")
    p.add_argument("--roots", metavar="LO:HI:N",
                   help="also find every static root with h_TEC in [LO, HI] nm on N spacings (stable and unstable)")
    add_set_argument(p)
    add_out_argument(p)
    add_json_argument(p)


def workflow_doc(args: argparse.Namespace) -> dict:
    """The ``static`` workflow document of the command's arguments (each checked, the problems
    naming the option)."""
    from ..airbearing.flow_factors import SLIP_MODELS
    from ..airbearing.setup import parse_grid

    problems: list[Problem] = []
    if args.case and (args.rail or args.run):
        problems.append(Problem("CASE", "give either CASE or --rail/--run, not both"))
    if not args.case and not (args.rail and args.run):
        problems.append(Problem("CASE", "give CASE (file or builtin:NAME) or both --rail and --run"))
    if args.slip_model is not None:
        pr = SLIP_MODELS.check(args.slip_model, "--slip-model")
        if pr:
            problems.append(pr)
    table: dict = {}
    if args.grid:
        try:
            table["grid_nx"], table["grid_ny"] = parse_grid(args.grid)
        except ConfigError as exc:  # more than the machine's memory
            problems.extend(exc.problems)
        except ValueError as exc:
            problems.append(Problem("--grid", str(exc), args.grid))
    if getattr(args, "roots", None):
        try:
            table["roots_nm"], table["roots_points"] = _roots_argument(args.roots)
        except ConfigError as exc:
            problems.extend(exc.problems)
    if problems:
        raise ConfigError(problems)
    for key in ("grid_kind", "slip_model", "face_model"):
        if getattr(args, key, None):
            table[key] = getattr(args, key)
    if getattr(args, "no_shear_moment", False):
        table["shear_moment"] = False
    overrides = parse_overrides(getattr(args, "overrides", []) or [])
    if args.no_vtu:
        overrides["outputs.vtu"] = False
    if args.no_png:
        overrides["outputs.png"] = False
    doc = {"workflow": NAME, "static": table, "overrides": overrides}
    if args.case:
        doc["case"] = args.case
    else:
        from ..workflows.cases import cml_workflow_doc

        doc = cml_workflow_doc(doc, NAME, args.rail, args.run, None)
    return doc


def run(args: argparse.Namespace) -> int:
    from ..workflows import run_workflow

    result = run_workflow(workflow_doc(args), base_dir=Path.cwd(), out_root=args.out)
    summary = {**result.headline, "run_dir": str(result.run_dir)}
    if args.json:
        print_json(summary)
    else:
        air = summary["air"]
        print(f"static run: {result.run_dir}")
        print(f"  FH {summary['fh_nm']:.4f} nm, pitch {summary['pitch_urad']:.3f} µrad, "
              f"roll {summary['roll_urad']:.3f} µrad, min spacing {summary['min_spacing_nm']:.4f} nm at "
              f"({summary['min_spacing_x_mm']:.4f}, {summary['min_spacing_y_mm']:.4f}) mm")
        for name, v in zip(summary["poi_names"], summary["poi_fh_nm"]):
            print(f"  {name}: {v:.4f} nm")
        print(f"  air p0 {air['p0_Pa']:.6g} Pa, mean free path {air['mean_free_path_nm']:.4f} nm, "
              f"viscosity {air['viscosity_Pa_s']:.5g} Pa s")
        print(f"  grid {summary['grid']} {summary['grid_kind']}, {summary['iterations']} attitude "
              f"iterations, {summary['wall_s']:.2f} s")
        for k, r in enumerate(summary.get("roots", [])):
            print(f"  root {k}: h_TEC {r['fh_nm']:.4f} nm, pitch {r['pitch_urad']:.3f} µrad, min spacing "
                  f"{r['min_spacing_nm']:.4f} nm, {'stable' if r['stable'] else 'UNSTABLE'}")
    return 0


def _roots_argument(text: str) -> tuple[list[float], int]:
    try:
        lo, hi, n = text.split(":")
        lo, hi, n = float(lo), float(hi), int(n)
        if not (0 < lo < hi and n >= 2):
            raise ValueError
    except ValueError:
        raise ConfigError([Problem("--roots", "expected LO:HI:N with 0 < LO < HI (nm) and N >= 2 points",
                                   text)]) from None
    return [lo, hi], n
