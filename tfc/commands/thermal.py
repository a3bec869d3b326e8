"""``tfc thermal``: FE slider body at a heater power (spec §7.8, §7.9, §13; docs/fem.md).

``tfc thermal CASE --power-mW P | --voltage-V V [--abs-htc-W-m2K H | --abs-htc-file F.npz|F.csv] [--json]``

``--voltage-V`` drives the heater by its lead voltage: the power is V²/R with the resistance at
the heater's own (Joule-weighted mean) temperature, R = R₀[1 + TCR (T̄ − T_ref)]
(:mod:`fem_models.heater`).

CASE is a TOML path or ``builtin:NAME``. The body model is ``case.body.model`` on the case's
slider outline and transducer, with ``case.body.overrides``; the ambient is ``case.air``, the
stress-free temperature ``case.body.reference_temperature_C`` and the disk (ABS sink) temperature
``case.disk.temperature_C`` (default: ambient).

ABS film coefficient: uniform ``--abs-htc-W-m2K``; or a field file: NPZ with ``x_m`` (nx,),
``y_m`` (ny,), ``htc_W_m2K`` (nx, ny) and optional ``sink_temperature_K`` and
``heat_flux_W_m2`` (surface source heating the slider), or CSV with columns ``x_mm, y_mm,
htc_W_m2K`` (+ optional ``sink_temperature_C``, ``heat_flux_W_m2``) on a tensor grid, any row
order. Default: the uniform CML coefficient k_air/(FH + 2bλ) with FH = 10 nm, b = 2.0169 and the
case's k_air and λ (spec §7.9).

Writes a run record (kind ``thermal``): ``summary.json``, ``body.vtu`` (temperature,
displacement, region and material id), ``abs_maps.png``, ``protrusion.png``, ``protrusion.npz`` and
``protrusion.csv`` on the output grid (the field file's grid or ``--grid``, default 201x201).
"""
from __future__ import annotations

import argparse
import logging
import time
from pathlib import Path

import numpy as np

from ..errors import ConfigError, InputFileError, Problem
from ._common import (add_case_argument, add_json_argument, add_out_argument, add_set_argument,
                      parse_overrides, print_json)

log = logging.getLogger(__name__)

NAME = "thermal"
HELP = "FE slider body: temperature and thermal protrusion at a heater power"

#: CML defaults used for the default uniform ABS coefficient (spec §7.9).
DEFAULT_FH = 10e-9
CML_B = 2.0169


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


# the largest heater power any command accepts (as the workflows' powers_mW maximum)
MAX_POWER_MW = 2000.0


def _parse_grid(text: str) -> tuple[int, int]:
    try:
        nx, ny = (int(v) for v in text.lower().split("x"))
        if nx < 3 or ny < 3:
            raise ValueError
    except ValueError:
        raise ConfigError([Problem("--grid", "expected NXxNY with at least 3 nodes each, e.g. 201x201",
                                   text)]) from None
    from ..resources import check_grid_memory

    check_grid_memory(nx, ny, "--grid")
    return nx, ny


def read_htc_file(path: str | Path, length: float, width: float):
    """Read an ABS field file → (ABSGrid, htc, sink_temperature or None, heat_flux or None)."""
    from tfc.geometry.grid import ABSGrid

    path = Path(path)
    if not path.is_file():
        raise InputFileError(path, None, "no such file")
    if path.suffix.lower() == ".npz":
        try:
            with np.load(path) as d:
                x, y, h = np.asarray(d["x_m"], float), np.asarray(d["y_m"], float), np.asarray(d["htc_W_m2K"], float)
                st = np.asarray(d["sink_temperature_K"], float) if "sink_temperature_K" in d else None
                q = np.asarray(d["heat_flux_W_m2"], float) if "heat_flux_W_m2" in d else None
        except KeyError as exc:
            raise InputFileError(path, None, f"missing array {exc} (need x_m, y_m, htc_W_m2K)") from None
        except (OSError, ValueError) as exc:
            raise InputFileError(path, None, f"not a readable NPZ file ({exc})") from None
    elif path.suffix.lower() == ".csv":
        from tfc.io.tensor_csv import read_tensor_csv

        x, y, f, _ = read_tensor_csv(path, ("htc_W_m2K",), ("sink_temperature_C", "heat_flux_W_m2"))
        h = f["htc_W_m2K"]
        st = f["sink_temperature_C"] + 273.15 if "sink_temperature_C" in f else None
        q = f.get("heat_flux_W_m2")
    else:
        raise InputFileError(path, None, "expected a .npz or .csv file")
    if h.shape != (x.size, y.size):
        raise InputFileError(path, None, f"htc_W_m2K has shape {h.shape}, expected {(x.size, y.size)}")
    for name, a in (("htc_W_m2K", h), ("sink_temperature", st), ("heat_flux_W_m2", q)):
        if a is not None and not np.all(np.isfinite(a)):
            raise InputFileError(path, None, f"{name} has missing or non-finite values")
    try:
        grid = ABSGrid(x, y)
    except ValueError as exc:
        raise InputFileError(path, None, str(exc)) from None
    if abs(grid.x[-1] - length) > 0.05 * length or abs(grid.y[-1] - width) > 0.05 * width:
        log.warning("ABS field grid %.4g x %.4g mm differs from the slider %.4g x %.4g mm; values "
                    "outside the grid take the edge values", grid.x[-1] * 1e3, grid.y[-1] * 1e3,
                    length * 1e3, width * 1e3)
    return grid, h, st, q


def _get(section, name, default=None):
    try:
        v = getattr(section, name)
    except AttributeError:
        return default
    return default if v is None else v


def run(args: argparse.Namespace) -> int:
    from fem_models import AbsLoad, SliderBody, get_body_model, to_meshio
    from fem_models.heater import HeaterSpec
    from tfc.config import load_case
    from tfc.geometry.grid import ABSGrid
    from tfc.io.records import RunRecord

    problems = []
    if args.power_mW is not None and not (np.isfinite(args.power_mW) and 0 <= args.power_mW <= MAX_POWER_MW):
        problems.append(Problem("--power-mW", f"heater power {args.power_mW:g} mW is out of range; allowed: "
                                f">= 0 mW and <= {MAX_POWER_MW:g} mW (a write heater takes < 200 mW)",
                                args.power_mW))
    if args.voltage_V is not None and not (np.isfinite(args.voltage_V) and args.voltage_V >= 0):
        problems.append(Problem("--voltage-V", "heater voltage must be finite and >= 0", args.voltage_V))
    if args.abs_htc_W_m2K is not None and not (np.isfinite(args.abs_htc_W_m2K) and args.abs_htc_W_m2K >= 0):
        problems.append(Problem("--abs-htc-W-m2K", "film coefficient must be finite and >= 0", args.abs_htc_W_m2K))
    if args.mesh_resolution is not None and not args.mesh_resolution > 0:
        problems.append(Problem("--mesh-resolution", "must be > 0", args.mesh_resolution))
    nx, ny = _parse_grid(args.grid)
    if problems:
        raise ConfigError(problems)

    case = load_case(args.case, overrides=parse_overrides(getattr(args, "overrides", []) or []))
    sl = case.slider
    ambient = float(case.air.temperature)
    t_ref = float(_get(case.body, "reference_temperature", 298.15))
    disk_t = float(_get(case.disk, "temperature", ambient))
    overrides = dict(_get(case.body, "overrides", {}) or {})
    if args.mesh_resolution is not None:
        overrides["mesh_resolution"] = args.mesh_resolution
    tr = sl.transducer
    model = get_body_model(str(_get(case.body, "model", "auto")), (tr.x, tr.y), overrides,
                           outline=(sl.length, sl.width, sl.thickness), slider_name=getattr(sl, "name", None))
    from fem_models.mesh import check_mesh_memory

    check_mesh_memory(model)  # before the run record and any allocation
    if args.abs_htc_file:
        grid, h, st, q = read_htc_file(args.abs_htc_file, sl.length, sl.width)
        load = AbsLoad(htc=h, sink_temperature=st if st is not None else disk_t, heat_flux=q, grid=grid)
        htc_desc = {"abs_htc_file": str(args.abs_htc_file)}
    else:
        if args.abs_htc_W_m2K is not None:
            h = float(args.abs_htc_W_m2K)
            htc_desc = {"abs_htc_W_m2K": h}
        else:
            from tfc.config.physics import air_properties

            air = air_properties(case)  # the case's air as the solvers use it (not the custom-only keys)
            k_air, lam = air.conductivity, air.mean_free_path
            h = k_air / (DEFAULT_FH + 2 * CML_B * lam)
            htc_desc = {"abs_htc_W_m2K": h, "abs_htc_rule": "k_air/(10 nm + 2 b λ), b = 2.0169 (spec §7.9)",
                        "air_conductivity_W_mK": k_air, "air_mean_free_path_nm": lam * 1e9}
        grid = ABSGrid.uniform(sl.length, sl.width, nx, ny)
        load = AbsLoad(htc=h, sink_temperature=disk_t)
    config = dict(case.resolved())
    config["thermal"] = {"power_mW": args.power_mW, "voltage_V": args.voltage_V, "constraint": args.constraint,
                         "output_grid": grid.describe(), **htc_desc, "body_model": model.describe()}
    # (the heater's electric settings are in case.body: heater_source, heater_resistance_ohm, ...)
    want_vtu = not args.no_vtu and bool(_get(case.outputs, "vtu", True))
    want_png = not args.no_png and bool(_get(case.outputs, "png", True))
    with RunRecord.create("thermal", config=config, out_root=args.out, base_dir=case.base_dir) as rec:
        with rec.stage("setup"):
            body = SliderBody(model, ambient_temperature=ambient, reference_temperature=t_ref,
                              constraint=args.constraint, heater=HeaterSpec.from_section(case.body))
        t_solve = time.perf_counter()
        with rec.stage("solve"):
            power = body.power_for_voltage(args.voltage_V, load) if args.voltage_V is not None \
                else args.power_mW * 1e-3
            sol = body.solve(power, load)
        t_solve = time.perf_counter() - t_solve
        with rec.stage("write"):
            prot = body.protrusion_on(grid, sol)
            temp = body.temperature_on(grid, sol)
            flux = body.heat_flux_on(grid, sol, load)
            summary = sol.summary()
            summary.update({"grid": grid.describe(), "grid_peak_protrusion_nm": prot.summary()["peak_protrusion_nm"],
                            "body_model": model.name, "mesh_key": body.bm.key,
                            "heater_electric_stage": None if body.electrics is None else body.electrics.describe(),
                            "setup_s": float(sum(body.timings.values()))})
            summary.update({f"timing_{k}": v for k, v in sol.timings.items()})
            rec.write_json("summary.json", summary)
            X, Y = grid.mesh()
            rec.write_npz("protrusion.npz", x_m=grid.x, y_m=grid.y, protrusion_m=prot.raw,
                          relative_protrusion_m=prot.relative, temperature_K=temp, heat_flux_W_m2=flux)
            rows = np.column_stack([X.ravel() * 1e3, Y.ravel() * 1e3, prot.raw.ravel() * 1e9,
                                    prot.relative.ravel() * 1e9, temp.ravel() - 273.15, flux.ravel()])
            if _get(case.outputs, "csv", True):
                rec.write_csv("protrusion.csv", ["x_mm", "y_mm", "protrusion_nm", "relative_protrusion_nm",
                                                 "temperature_C", "heat_flux_W_m2"], rows)
            if want_vtu:
                import meshio
                with rec.atomic_path("body.vtu") as tmp:
                    meshio.write(tmp, to_meshio(sol), file_format="vtu")
            if want_png:
                from ..io.plot_body import abs_map_figure, abs_maps_figure
                rec.save_figure("abs_maps.png", abs_maps_figure(
                    grid, temp - ambient, flux, prot.relative * 1e9, window=prot.window,
                    title=f"{model.name}, {power * 1e3:.4g} mW, {args.constraint}"))
                rec.save_figure("protrusion.png", abs_map_figure(
                    grid, prot.relative * 1e9, "protrusion (nm)",
                    f"protrusion − window min, peak {prot.relative.max() * 1e9:.3f} nm", "viridis",
                    window=prot.window))
    summary["run_dir"] = str(rec.path)
    if args.json:
        print_json(summary)
    else:
        print(f"thermal run: {rec.path}")
        print(f"  {model.name}, {power * 1e3:.6g} mW: peak protrusion {summary['peak_protrusion_nm']:.3f} nm, "
              f"peak temperature rise {summary['peak_temperature_rise_K']:.2f} K, heat balance error "
              f"{summary['heat_balance_error']:.2e}, {summary['dofs']} elastic dofs, {t_solve:.1f} s")
        if "heater_mean_temperature_C" in summary:
            print(f"  heater ({summary['heater_source']} source): mean {summary['heater_mean_temperature_C']:.2f} C, "
                  f"peak {summary['heater_peak_temperature_C']:.2f} C, R {summary['heater_resistance_ohm']:.4g} ohm, "
                  f"dR/R {summary['heater_resistance_change_percent']:.4f} % (TCR {summary['heater_tcr_per_K']:.3g} 1/K), "
                  f"{summary['heater_voltage_V']:.4g} V")
    return 0
