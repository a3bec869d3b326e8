"""Protrusion export: converged protrusion profiles at given heater powers (spec §8.1, §8.4).

Each power gets its own folder ``P_<P>mW/`` (CML Air reads *every* consecutive
``UsergeomNN.dat`` of a folder and adds them — NN numbers regions, not powers — so two powers in
one folder would fly on their sum):

* ``Usergeom01.dat``: CML user-defined geometry over the mapping window: first line
  ``x_lower x_upper y_lower y_upper`` in mm, second line ``nx ny``, then ``nx`` rows of ``ny``
  heights in nm (positive toward the disk, i.e. the displacement minus its minimum over the
  window — the profile the CML TFC workflow hands to the air bearing, spec §7.9);
* ``protrusion.csv`` (``x_mm, y_mm, protrusion_nm`` on the air-bearing grid), ``protrusion.npz``
  (the dynamics input format, :func:`tfc.workflows.outputs.point_arrays`, SI), and
  ``protrusion_abs.vtu`` (coordinates in mm, repeated as point data ``x_mm``, ``y_mm``) and the ABS maps.

``README.txt`` in the run record says how CML reads the folders. The powers are reached by power
continuation (:class:`~tfc.coupling.continuation.PowerPath`), so a power far from the unheated
state converges from a cold start; a power with no flying equilibrium is listed in the summary,
and the other powers are still exported.
"""
from __future__ import annotations

import io
import logging
from pathlib import Path

import numpy as np

from ..config.loader import validate_table
from ..config.schema import ON_FAILURE, Field as F, Section
from ..coupling.continuation import PowerPath, PowerUnreachableError
from ..assembly import coupled_loop
from ..progress import progress
from .base import WORKFLOWS, WorkflowResult
from .cases import workflow_case
from .outputs import write_point_fields

log = logging.getLogger(__name__)

PROTOCOL = Section("export_protrusion", "Protrusion export protocol.", (
    F("powers_mW", "floats", [20.0, 40.0], "Heater powers to export.", min=0.0, max=2000.0),
    ON_FAILURE,
))


def usergeom_text(point, window, nx: int, ny: int) -> str:
    """CML user-defined geometry over the mapping window (see module docstring)."""
    g = point.static.grid
    L, W = g.length, g.width
    xs = np.linspace(window[0] * L, window[1] * L, nx)
    ys = np.linspace(window[2] * W, window[3] * W, ny)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    raw = g.interpolate(point.protrusion_raw, X, Y)
    z = (raw - raw.min()) * 1e9
    buf = io.StringIO()
    buf.write(f"{xs[0] * 1e3:.9g} {xs[-1] * 1e3:.9g} {ys[0] * 1e3:.9g} {ys[-1] * 1e3:.9g}\n{nx} {ny}\n")
    np.savetxt(buf, z, fmt="%.6f")
    return buf.getvalue()


def run_export_workflow(doc: dict, *, base_dir: Path = Path("."), out_root=None) -> WorkflowResult:
    from .base import run_record

    case = workflow_case(doc, Path(base_dir))
    disp, proto = validate_table(PROTOCOL, doc.get("export_protrusion", {}))
    config = {"workflow": "export-protrusion", "case": case.resolved(), "export_protrusion": disp}
    c = case.coupling
    window = (c.window_x[0], c.window_x[1], c.window_y[0], c.window_y[1])
    rows, failed = [], []
    with run_record("export-protrusion", config, out_root, base_dir=case.base_dir) as rec:
        with rec.stage("setup"):
            model = coupled_loop(case)
        path = PowerPath(model)
        points = []
        with progress("protrusion export", total=len(proto.powers), logger=log) as bar:
            for P in sorted(proto.powers):
                with rec.stage("solve"):
                    try:
                        pt = path.solve(P)
                    except PowerUnreachableError as exc:
                        if proto.on_failure == "error":   # (the powers written so far stay in the record)
                            raise
                        log.warning("P = %.4g mW: not exported: %s", P * 1e3, exc)
                        failed.append({"power_mW": P * 1e3, "reason": exc.reason, "message": str(exc)})
                        bar.step(f"{P * 1e3:g} mW: no flying equilibrium")
                        continue
                points.append(pt)
                folder = power_folder(P)
                with rec.stage("write"):
                    X, Y = pt.static.grid.mesh()
                    if case.outputs.csv:
                        rec.write_csv(f"{folder}/protrusion.csv", ["x_mm", "y_mm", "protrusion_nm"],
                                      np.column_stack([X.ravel() * 1e3, Y.ravel() * 1e3,
                                                       pt.protrusion.ravel() * 1e9]))
                    write_point_fields(rec, pt, f"{folder}/protrusion", vtu=case.outputs.vtu, png=case.outputs.png,
                                       model=model)
                    rec.write_text(f"{folder}/Usergeom01.dat", usergeom_text(pt, window, c.mapping_nx, c.mapping_ny))
                row = pt.row()
                row["folder"] = folder
                row["npz"] = f"{folder}/protrusion.npz"
                rows.append(row)
                bar.step(f"{P * 1e3:g} mW: peak {row['peak_protrusion_nm']:.3f} nm")
        with rec.stage("write"):
            from .coupled_outputs import export_metrics

            rows, grid = export_metrics(rec, model, points, rows, case.outputs.png)
        rec.write_text("README.txt", readme_text(rows))
        rec.write_json("summary.json", {"rows": rows, **grid, "failed": failed, "window_fractions": list(window),
                                        "coupled_solves": path.solves,
                                        "settings": {"export_protrusion": disp, **model.grid_info()}})
    return WorkflowResult(rec.path, {"rows": rows, **{k: v for k, v in grid.items() if k != "grid_check"},
                                     "failed": failed, "settings": disp})


def power_folder(power: float) -> str:
    """Folder of one exported power: ``P_<power>mW`` (``P_12.5mW``)."""
    return f"P_{power * 1e3:g}mW"


def readme_text(rows: list[dict]) -> str:
    """How the exported folders are read (written as ``README.txt`` of the run record)."""
    lines = [
        "Protrusion export: one folder per heater power.",
        "",
        "CML Air reads every consecutive UsergeomNN.dat (01, 02, ...) in its run folder and ADDS",
        "them (NN numbers geometry regions). Copy the Usergeom01.dat of ONE power folder into the",
        "CML run folder (remove any other UsergeomNN.dat there); never copy two powers together.",
        "",
        "Usergeom01.dat: line 1 'x_lower x_upper y_lower y_upper' (mm), line 2 'nx ny', then nx rows",
        "of ny heights (nm, positive toward the disk) over the coupling mapping window.",
        "protrusion.npz: SI fields on the air-bearing grid (input of `tfc dynamics`);",
        "protrusion.csv: x_mm, y_mm, protrusion_nm; protrusion_abs.vtu: point coordinates in mm",
        "(repeated as the point data x_mm, y_mm), every field with its unit in its name.",
        "",
        "folders:",
    ]
    lines += [f"  {r['folder']}/  P = {r['power_mW']:g} mW, peak protrusion {r['peak_protrusion_nm']:.3f} nm"
              for r in rows]
    return "\n".join(lines) + "\n"


# summary and citation: tfc.workflows.builtin.BUILTIN_WORKFLOWS (listed without importing this module)
WORKFLOWS.add("export-protrusion", run_export_workflow)
