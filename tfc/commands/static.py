"""``tfc static``: flying attitude of a slider on the static air bearing (spec §6).

``tfc static CASE`` (a TOML path or ``builtin:NAME``) or ``tfc static --rail rail.dat --run
run.dat`` (CML inputs, on the grid that run.dat names unless ``--grid`` says otherwise).
Writes a run record (kind ``static``): ``summary.json``, ``fields.csv``, ``fields.npz``,
``history.csv``, ``abs.vtu``, ``pressure.png``, ``spacing.png``. With ``--json`` prints one JSON
object (the summary plus ``run_dir``). ``--roots LO:HI:N`` also reports every static root with the
transducer spacing h_TEC in [LO, HI] nm (continuation in spacing on N points,
:func:`tfc.airbearing.interface_static.equilibria_in_spacing`; stable and unstable, with the case's
interface in the balance) in ``roots.csv``, ``spacing_scan.csv`` and the summary's ``roots``.
"""
from __future__ import annotations

import argparse
import dataclasses
import logging

from ..errors import ConfigError, Problem
from ._common import add_json_argument, add_out_argument, add_set_argument, parse_overrides, print_json

log = logging.getLogger(__name__)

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
    p.add_argument("--shear-moment", action="store_true",
                   help="include the moment of the ABS shear about the pivot on the back face in the "
                        "pitch/roll balance (as CML Air does)")
    p.add_argument("--no-vtu", action="store_true", help="skip abs.vtu")
    p.add_argument("--no-png", action="store_true", help="skip the PNG maps")
    p.add_argument("--roots", metavar="LO:HI:N",
                   help="also find every static root with h_TEC in [LO, HI] nm on N spacings (stable and unstable)")
    add_set_argument(p)
    add_out_argument(p)
    add_json_argument(p)


def _problem(args: argparse.Namespace):
    from ..airbearing.flow_factors import SLIP_MODELS
    from ..airbearing.setup import parse_grid, static_problem_from_case, static_problem_from_cml

    problems: list[Problem] = []
    if args.case and (args.rail or args.run):
        problems.append(Problem("CASE", "give either CASE or --rail/--run, not both"))
    if not args.case and not (args.rail and args.run):
        problems.append(Problem("CASE", "give CASE (file or builtin:NAME) or both --rail and --run"))
    if args.slip_model is not None:
        pr = SLIP_MODELS.check(args.slip_model, "--slip-model")
        if pr:
            problems.append(pr)
    grid = None
    if args.grid:
        try:
            grid = parse_grid(args.grid)
        except ConfigError as exc:  # more than the machine's memory
            problems.extend(exc.problems)
        except ValueError as exc:
            problems.append(Problem("--grid", str(exc), args.grid))
    if problems:
        raise ConfigError(problems)
    if args.case:
        from ..config import load_case

        case = load_case(args.case, overrides=parse_overrides(getattr(args, "overrides", []) or []))
        pb = static_problem_from_case(case)
        config = case.resolved()
        try:
            outs = case.outputs.as_dict()
        except AttributeError:
            outs = {}
        args.no_vtu = args.no_vtu or not outs.get("vtu", True)
        args.no_png = args.no_png or not outs.get("png", True)
        args.no_csv = not outs.get("csv", True)
    else:
        from ..airbearing.setup import cml_case

        case = cml_case(args.rail, args.run)
        pb = static_problem_from_cml(args.rail, args.run, case)
        config = {"rail_file": str(args.rail), "run_file": str(args.run), "case": case.resolved()}
    changes = {}
    if grid:
        changes.update(nx=grid[0], ny=grid[1])
    if args.slip_model:
        changes["slip_model"] = args.slip_model
    if args.grid_kind:
        changes["grid_kind"] = args.grid_kind
    if getattr(args, "face_model", None):
        changes["face_model"] = args.face_model
    if getattr(args, "shear_moment", False):
        changes["shear_moment"] = True
    pb = dataclasses.replace(pb, **changes)
    from ..resources import check_grid_memory

    check_grid_memory(pb.nx, pb.ny, "--grid" if grid else "solver.grid_nx/grid_ny")  # before the record
    config = dict(config)
    config["static"] = pb.describe()
    # file references of a case resolve in its directory; --rail/--run in the working directory
    base_dir = case.base_dir if args.case else None
    return pb, config, base_dir


def run(args: argparse.Namespace) -> int:
    from ..airbearing.setup import solve_static
    from ..io.abs_fields import write_record
    from ..io.records import RunRecord

    pb, config, base_dir = _problem(args)
    scan_h = _roots_argument(args.roots) if getattr(args, "roots", None) else None
    with RunRecord.create("static", config=config, out_root=args.out, base_dir=base_dir) as rec:
        with rec.stage("solve"):
            ab, result = solve_static(pb)
        with rec.stage("write"):
            write_record(rec, result, vtu=not args.no_vtu, png=not args.no_png,
                         csv=not getattr(args, "no_csv", False))
        scan = None
        if scan_h is not None:
            with rec.stage("roots"):
                scan = _scan_roots(rec, pb, ab, result, scan_h)
    summary = result.summary()
    c = pb.conditions  # the air the solve used (= the record's [derived.air])
    summary["air"] = {"p0_Pa": c.p0, "mean_free_path_nm": c.mean_free_path * 1e9, "viscosity_Pa_s": c.viscosity}
    if scan is not None:
        summary["roots"] = scan.summary()["roots"]
    summary["run_dir"] = str(rec.path)
    if args.json:
        print_json(summary)
    else:
        print(f"static run: {rec.path}")
        print(f"  FH {summary['fh_nm']:.4f} nm, pitch {summary['pitch_urad']:.3f} µrad, "
              f"roll {summary['roll_urad']:.3f} µrad, min spacing {summary['min_spacing_nm']:.4f} nm at "
              f"({summary['min_spacing_x_mm']:.4f}, {summary['min_spacing_y_mm']:.4f}) mm")
        for name, v in zip(summary["poi_names"], summary["poi_fh_nm"]):
            print(f"  {name}: {v:.4f} nm")
        print(f"  air p0 {c.p0:.6g} Pa, mean free path {c.mean_free_path * 1e9:.4f} nm, viscosity {c.viscosity:.5g} Pa s")
        print(f"  grid {summary['grid']} {pb.grid_kind}, {summary['iterations']} attitude iterations, "
              f"{summary['wall_s']:.2f} s")
        for k, r in enumerate(summary.get("roots", [])):
            print(f"  root {k}: h_TEC {r['fh_nm']:.4f} nm, pitch {r['pitch_urad']:.3f} µrad, min spacing "
                  f"{r['min_spacing_nm']:.4f} nm, {'stable' if r['stable'] else 'UNSTABLE'}")
    return 0


def _roots_argument(text: str):
    import numpy as np

    try:
        lo, hi, n = text.split(":")
        lo, hi, n = float(lo), float(hi), int(n)
        if not (0 < lo < hi and n >= 2):
            raise ValueError
    except ValueError:
        raise ConfigError([Problem("--roots", "expected LO:HI:N with 0 < LO < HI (nm) and N >= 2 points",
                                   text)]) from None
    return np.linspace(lo, hi, n) * 1e-9


def _scan_roots(rec, pb, ab, result, h_values):
    """Every static root in the h_TEC range (continuation in spacing) into the run record."""
    import numpy as np

    from ..airbearing import Attitude
    from ..airbearing.interface_static import ContactAwareAirBearing, equilibria_in_spacing

    solver = ab if isinstance(ab, ContactAwareAirBearing) else ContactAwareAirBearing.from_solver(
        ab, interface=pb.interface)
    scan = equilibria_in_spacing(solver, pb.suspension, h_values,
                                 initial=Attitude(float(np.max(h_values)), result.pitch, result.roll),
                                 tol=min(pb.tolerance, 1e-7))
    rec.write_csv("spacing_scan.csv", ["h_tec_nm", "force_residual_mN", "pitch_urad", "roll_urad"],
                  np.column_stack([scan.h * 1e9, scan.force_residual * 1e3, scan.pitch * 1e6, scan.roll * 1e6]))
    rows = scan.summary()["roots"]
    cols = ["fh_nm", "pitch_urad", "roll_urad", "min_spacing_nm", "stable", "contact_force_mN",
            "adhesion_force_mN"]
    rec.write_csv("roots.csv", cols, [[float(r[c]) for c in cols] for r in rows])
    log.info("%d static root(s) with h_TEC in [%.4g, %.4g] nm: %s", len(rows), scan.h.min() * 1e9,
             scan.h.max() * 1e9, "; ".join(f"{r['fh_nm']:.4g} nm ({'stable' if r['stable'] else 'unstable'})"
                                          for r in rows) or "none")
    return scan
