"""Writers of static air-bearing fields: CSV/NPZ tables and a VTU of the ABS (meshio).

Columns and point-data names carry units. The VTU is the ABS as structured quads in the
z = 0 plane (x, y in **mm**; the file says so with the point data ``x_mm``, ``y_mm`` equal to the
coordinates), with point data ``p_Pa``, ``h_nm``, ``recess_nm`` (and ``added_height_nm`` when a
protrusion was applied).
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

FIELD_HEADER = ["x_mm", "y_mm", "p_Pa", "h_nm", "recess_nm"]


def field_arrays(result: Any) -> dict[str, np.ndarray]:
    """Node fields of a :class:`~tfc.airbearing.StaticResult` (SI) for NPZ."""
    g = result.grid
    out = {"x_m": np.asarray(g.x), "y_m": np.asarray(g.y), "p_Pa": result.pressure,
           "h_m": result.spacing, "recess_m": result.recess}
    if getattr(result, "added_height", None) is not None:
        out["added_height_m"] = result.added_height
    return out


def field_rows(result: Any) -> tuple[list[str], np.ndarray]:
    """(header, rows) of the node fields in display units, one row per node (i major)."""
    X, Y = result.grid.mesh()
    rows = np.column_stack([X.ravel() * 1e3, Y.ravel() * 1e3, result.pressure.ravel(),
                            result.spacing.ravel() * 1e9, result.recess.ravel() * 1e9])
    return list(FIELD_HEADER), rows


def abs_mesh(result: Any):
    """The ABS as a ``meshio.Mesh`` of quads with point data p, h, recess."""
    import meshio

    g = result.grid
    nx, ny = g.nx, g.ny
    X, Y = g.mesh()
    pts = np.column_stack([X.ravel() * 1e3, Y.ravel() * 1e3, np.zeros(X.size)])
    k = np.arange(nx * ny).reshape(nx, ny)
    quads = np.column_stack([k[:-1, :-1].ravel(), k[1:, :-1].ravel(), k[1:, 1:].ravel(), k[:-1, 1:].ravel()])
    data = {"p_Pa": result.pressure.ravel(), "h_nm": result.spacing.ravel() * 1e9,
            "recess_nm": result.recess.ravel() * 1e9}
    if getattr(result, "added_height", None) is not None:
        data["added_height_nm"] = result.added_height.ravel() * 1e9
    # the point coordinates are in mm (not SI); the file says so with the coordinates as point
    # data named with their unit (meshio's VTU writer drops field data)
    data["x_mm"], data["y_mm"] = pts[:, 0].copy(), pts[:, 1].copy()
    return meshio.Mesh(pts, [("quad", quads)], point_data=data)


def write_vtu(result: Any, path: str | Path) -> None:
    import meshio

    meshio.write(str(path), abs_mesh(result), file_format="vtu")


def write_npz(result: Any, path: str | Path) -> None:
    np.savez_compressed(path, **field_arrays(result))


def write_csv(result: Any, path: str | Path) -> None:
    header, rows = field_rows(result)
    np.savetxt(path, rows, delimiter=",", header=",".join(header), comments="", fmt="%.10g")


def write_record(rec: Any, result: Any, *, vtu: bool = True, png: bool = True, csv: bool = True) -> None:
    """Write all static outputs into a :class:`tfc.io.records.RunRecord` (``csv``: ``fields.csv``,
    the case's ``[outputs] csv``; the fields are in ``fields.npz`` either way)."""
    rec.write_json("summary.json", result.summary())
    if csv:
        header, rows = field_rows(result)
        rec.write_csv("fields.csv", header, rows)
    rec.write_npz("fields.npz", **field_arrays(result))
    hist = result.history
    if hist:
        keys = list(hist[0].keys())
        rec.write_csv("history.csv", keys, [[h.get(k) for k in keys] for h in hist])
    if vtu:
        with rec.atomic_path("abs.vtu") as tmp:
            import meshio

            meshio.write(str(tmp), abs_mesh(result), file_format="vtu")
    if png:
        from .plot_abs import pressure_figure, spacing_figure

        rec.save_figure("pressure.png", pressure_figure(result))
        rec.save_figure("spacing.png", spacing_figure(result))
