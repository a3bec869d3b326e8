"""``tfc thermal``: FE slider body at a heater power (spec §7.8, §7.9, §13; docs/fem.md).

``tfc thermal CASE --power-mW P | --voltage-V V [--abs-htc-W-m2K H | --abs-htc-file F.npz|F.csv] [--json]``

CASE is a TOML path or ``builtin:NAME``. Runs the ``thermal`` workflow (:mod:`tfc.workflows.thermal`,
where the drive, the ABS film coefficient, its field-file format and the run record are
described); the options become its ``[thermal]`` table, and its problems are reported under the
option's name.
"""
from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import ConfigError, Problem
from ._common import (add_case_argument, add_json_argument, add_out_argument, add_set_argument,
                      parse_overrides, print_json)

NAME = "thermal"
HELP = "FE slider body: temperature and thermal protrusion at a heater power"

#: ``[thermal]`` keys → the options that set them
OPTIONS = {"power_mW": "--power-mW", "voltage_V": "--voltage-V", "abs_htc_W_m2K": "--abs-htc-W-m2K",
           "abs_htc_file": "--abs-htc-file", "constraint": "--constraint", "grid_nx": "--grid",
           "grid_ny": "--grid", "grid_nx/grid_ny": "--grid", "mesh_resolution": "--mesh-resolution"}


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_case_argument(p)
    drive = p.add_mutually_exclusive_group(required=True)
    drive.add_argument("--power-mW", type=float, help="heater power (mW)")
    drive.add_argument("--voltage-V", type=float, help="heater lead voltage (V): power V²/R with R at the "
                       "heater's temperature (body.heater_resistance_ohm or resistivity, TCR)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--abs-htc-W-m2K", type=float, default=None, help="uniform ABS film coefficient")
    g.add_argument("--abs-htc-file", metavar="F.npz|F.csv", default=None,
                   help="ABS film coefficient field (and optional sink temperature / heat flux)")
    p.add_argument("--constraint", choices=("back-fixed", "back-roller", "back-clamped", "free"),
                   default="back-fixed",
                   help="structural constraint (spec §7.9; default back-fixed)")
    p.add_argument("--grid", metavar="NXxNY", default="201x201", help="output ABS grid (default 201x201)")
    p.add_argument("--mesh-resolution", type=float, default=None, help="mesh refinement factor")
    p.add_argument("--no-vtu", action="store_true", help="skip body.vtu")
    p.add_argument("--no-png", action="store_true", help="skip the PNG maps")
    add_set_argument(p)
    add_out_argument(p)
    add_json_argument(p)


def _parse_grid(text: str) -> tuple[int, int]:
    try:
        nx, ny = (int(v) for v in text.lower().split("x"))
        if nx < 3 or ny < 3:
            raise ValueError
    except ValueError:
        raise ConfigError([Problem("--grid", "expected NXxNY with at least 3 nodes each, e.g. 201x201",
                                   text)]) from None
    return nx, ny


def workflow_doc(args: argparse.Namespace) -> dict:
    """The ``thermal`` workflow document of the command's arguments."""
    nx, ny = _parse_grid(args.grid)
    table = {"grid_nx": nx, "grid_ny": ny, "constraint": args.constraint}
    for key in ("power_mW", "voltage_V", "abs_htc_W_m2K", "abs_htc_file", "mesh_resolution"):
        if getattr(args, key) is not None:
            table[key] = getattr(args, key)
    overrides = parse_overrides(getattr(args, "overrides", []) or [])
    if args.no_vtu:
        overrides["outputs.vtu"] = False
    if args.no_png:
        overrides["outputs.png"] = False
    return {"workflow": NAME, "case": args.case, "overrides": overrides, "thermal": table}


def run(args: argparse.Namespace) -> int:
    from ..workflows import run_workflow

    try:
        result = run_workflow(workflow_doc(args), base_dir=Path.cwd(), out_root=args.out)
    except ConfigError as exc:  # name the option, not the [thermal] key it sets
        raise ConfigError([Problem(OPTIONS.get(p.path.removeprefix("thermal."), p.path), p.message, p.value)
                           for p in exc.problems], exc.source) from None
    summary = {**result.headline, "run_dir": str(result.run_dir)}
    summary.pop("solve_s")
    if args.json:
        print_json(summary)
    else:
        print(f"thermal run: {result.run_dir}")
        print(f"  {summary['body_model']}, {summary['power_mW']:.6g} mW: peak protrusion "
              f"{summary['peak_protrusion_nm']:.3f} nm, peak temperature rise {summary['peak_temperature_rise_K']:.2f} K, "
              f"heat balance error {summary['heat_balance_error']:.2e}, {summary['dofs']} elastic dofs, "
              f"{result.headline['solve_s']:.1f} s")
        if "heater_mean_temperature_C" in summary:
            print(f"  heater ({summary['heater_source']} source): mean {summary['heater_mean_temperature_C']:.2f} C, "
                  f"peak {summary['heater_peak_temperature_C']:.2f} C, R {summary['heater_resistance_ohm']:.4g} ohm, "
                  f"dR/R {summary['heater_resistance_change_percent']:.4f} % (TCR {summary['heater_tcr_per_K']:.3g} 1/K), "
                  f"{summary['heater_voltage_V']:.4g} V")
    return 0
