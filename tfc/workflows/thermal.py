"""The ``thermal`` workflow: the FE slider body at a heater power (spec §7.8, §7.9, §13; docs/fem.md).

``[thermal]`` gives the heater drive, ``power_mW`` or ``voltage_V`` (the lead voltage: the power is
V²/R with the resistance at the heater's own (Joule-weighted mean) temperature,
R = R₀[1 + TCR (T̄ − T_ref)], :mod:`fem_models.heater`), the ABS film coefficient, the structural
constraint, the output grid and the mesh resolution.

The body model is ``case.body.model`` on the case's slider outline and transducer, with
``case.body.overrides``; the ambient is ``case.air``, the stress-free temperature
``case.body.reference_temperature_C`` and the disk (ABS sink) temperature ``case.disk.temperature_C``
(default: ambient).

ABS film coefficient: uniform ``abs_htc_W_m2K``; or a field file ``abs_htc_file``: NPZ with ``x_m``
(nx,), ``y_m`` (ny,), ``htc_W_m2K`` (nx, ny) and optional ``sink_temperature_K`` and
``heat_flux_W_m2`` (surface source heating the slider), or CSV with columns ``x_mm, y_mm,
htc_W_m2K`` (+ optional ``sink_temperature_C``, ``heat_flux_W_m2``) on a tensor grid, any row
order. Default: the uniform CML coefficient k_air/(FH + 2bλ) with FH = 10 nm, b = 2.0169 and the
case's k_air and λ (spec §7.9).

The run record (kind ``thermal``) holds ``summary.json``, ``body.vtu`` (temperature,
displacement, region and material id), ``abs_maps.png``, ``protrusion.png``, ``protrusion.npz`` and
``protrusion.csv`` on the output grid (the field file's grid, else ``grid_nx`` x ``grid_ny``).
``tfc thermal`` runs it.
"""
from __future__ import annotations

import logging
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ..config.loader import validate_table
from ..config.schema import Field as F, Section
from ..errors import ConfigError, InputFileError, Problem
from .base import WORKFLOWS, WorkflowResult
from .cases import workflow_case

log = logging.getLogger(__name__)

#: CML defaults used for the default uniform ABS coefficient (spec §7.9).
DEFAULT_FH = 10e-9
CML_B = 2.0169
# the largest heater power any job accepts (as the workflows' powers_mW maximum)
MAX_POWER_MW = 2000.0

PROTOCOL = Section("thermal", "FE slider body at a heater power (spec §7.8, §7.9).", (
    F("power_mW", "float", None, "Heater power (give this or voltage_V).", min=0.0, max=MAX_POWER_MW,
      nullable=True),
    F("voltage_V", "float", None, "Heater lead voltage: power V²/R with R at the heater's temperature "
      "(body.heater_resistance_ohm or resistivity, TCR).", min=0.0, nullable=True),
    F("abs_htc_W_m2K", "float", None, "Uniform ABS film coefficient (default: k_air/(10 nm + 2bλ)).", min=0.0,
      nullable=True),
    F("abs_htc_file", "str", None, "ABS film coefficient field, .npz or .csv (and optional sink temperature "
      "and heat flux); relative to the workflow file.", nullable=True),
    F("constraint", "choice", "back-fixed", "Structural constraint (spec §7.9).",
      choices=("back-fixed", "back-roller", "back-clamped", "free")),
    F("grid_nx", "int", 201, "Output ABS grid nodes along x (without abs_htc_file).", min=3),
    F("grid_ny", "int", 201, "Output ABS grid nodes along y (without abs_htc_file).", min=3),
    F("mesh_resolution", "float", None, "Mesh refinement factor of the body (default: the body's own).",
      min=0.0, min_exclusive=True, nullable=True),
))


def thermal_protocol(doc: Mapping[str, Any]) -> dict[str, Any]:
    """The checked ``[thermal]`` table of a document (display values); raises :class:`ConfigError`."""
    disp, _ = validate_table(PROTOCOL, doc.get("thermal", {}) or {})
    check_protocol(disp)
    return disp


def check_protocol(disp: Mapping[str, Any]) -> None:
    """The rules between the keys of a validated ``[thermal]`` table (one drive, one film
    coefficient, an output grid that fits in memory)."""
    from ..resources import check_grid_memory

    problems = []
    if (disp["power_mW"] is None) == (disp["voltage_V"] is None):
        problems.append(Problem("thermal.power_mW", "give exactly one of power_mW and voltage_V",
                                [disp["power_mW"], disp["voltage_V"]]))
    if disp["abs_htc_W_m2K"] is not None and disp["abs_htc_file"] is not None:
        problems.append(Problem("thermal.abs_htc_W_m2K", "give abs_htc_W_m2K or abs_htc_file, not both"))
    if problems:
        raise ConfigError(problems)
    check_grid_memory(disp["grid_nx"], disp["grid_ny"], "thermal.grid_nx/grid_ny")


def read_htc_file(path: str | Path, length: float, width: float):
    """Read an ABS field file → (ABSGrid, htc, sink_temperature or None, heat_flux or None)."""
    from ..geometry.grid import ABSGrid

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
        from ..tensor_csv import read_tensor_csv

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


def run_thermal_workflow(doc: Mapping[str, Any], *, base_dir: str | Path = ".",
                         out_root: str | Path | None = None) -> WorkflowResult:
    """Run a ``workflow = "thermal"`` document and write its run record."""
    import time

    from fem_models import AbsLoad, SliderBody, to_meshio
    from fem_models.heater import HeaterSpec
    from fem_models.mesh import check_mesh_memory

    from ..assembly import body_model
    from ..geometry.grid import ABSGrid
    from .base import run_record

    proto = thermal_protocol(doc)
    case = workflow_case(doc, Path(base_dir))
    sl = case.slider
    ambient = float(case.air.temperature)
    t_ref = float(_get(case.body, "reference_temperature", 298.15))
    disk_t = float(_get(case.disk, "temperature", ambient))
    extra = {} if proto["mesh_resolution"] is None else {"mesh_resolution": proto["mesh_resolution"]}
    model = body_model(case, extra)
    check_mesh_memory(model)  # before the run record and any allocation
    if proto["abs_htc_file"]:
        htc_path = Path(proto["abs_htc_file"])
        htc_path = htc_path if htc_path.is_absolute() else Path(base_dir) / htc_path
        grid, h, st, q = read_htc_file(htc_path, sl.length, sl.width)
        load = AbsLoad(htc=h, sink_temperature=st if st is not None else disk_t, heat_flux=q, grid=grid)
        htc_desc = {"abs_htc_file": str(proto["abs_htc_file"])}
    else:
        if proto["abs_htc_W_m2K"] is not None:
            h = float(proto["abs_htc_W_m2K"])
            htc_desc = {"abs_htc_W_m2K": h}
        else:
            from ..assembly import air_properties

            air = air_properties(case)  # the case's air as the solvers use it (not the custom-only keys)
            k_air, lam = air.conductivity, air.mean_free_path
            h = k_air / (DEFAULT_FH + 2 * CML_B * lam)
            htc_desc = {"abs_htc_W_m2K": h, "abs_htc_rule": "k_air/(10 nm + 2 b λ), b = 2.0169 (spec §7.9)",
                        "air_conductivity_W_mK": k_air, "air_mean_free_path_nm": lam * 1e9}
        grid = ABSGrid.uniform(sl.length, sl.width, proto["grid_nx"], proto["grid_ny"])
        load = AbsLoad(htc=h, sink_temperature=disk_t)
    constraint = proto["constraint"]
    config = dict(case.resolved())
    config["workflow"] = "thermal"
    config["thermal"] = {"power_mW": proto["power_mW"], "voltage_V": proto["voltage_V"], "constraint": constraint,
                         "output_grid": grid.describe(), **htc_desc, "body_model": model.describe()}
    # (the heater's electric settings are in case.body: heater_source, heater_resistance_ohm, ...)
    want_vtu = bool(_get(case.outputs, "vtu", True))
    want_png = bool(_get(case.outputs, "png", True))
    with run_record("thermal", config=config, out_root=out_root, base_dir=case.base_dir) as rec:
        with rec.stage("setup"):
            body = SliderBody(model, ambient_temperature=ambient, reference_temperature=t_ref,
                              constraint=constraint, heater=HeaterSpec.from_section(case.body))
        t_solve = time.perf_counter()
        with rec.stage("solve"):
            power = body.power_for_voltage(proto["voltage_V"], load) if proto["voltage_V"] is not None \
                else proto["power_mW"] * 1e-3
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
            if case.outputs.csv:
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
                    title=f"{model.name}, {power * 1e3:.4g} mW, {constraint}"))
                rec.save_figure("protrusion.png", abs_map_figure(
                    grid, prot.relative * 1e9, "protrusion (nm)",
                    f"protrusion − window min, peak {prot.relative.max() * 1e9:.3f} nm", "viridis",
                    window=prot.window))
    summary.update({"power_mW": power * 1e3, "solve_s": t_solve})
    return WorkflowResult(rec.path, summary)


# summary and citation: tfc.workflows.builtin.BUILTIN_WORKFLOWS (listed without importing this module)
WORKFLOWS.add("thermal", run_thermal_workflow)
