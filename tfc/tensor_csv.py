"""Fields on a tensor grid from a CSV file with ``x_mm, y_mm`` columns (one row per node).

Shared by the readers of ABS film-coefficient files (``tfc thermal --abs-htc-file``) and of
protrusion targets (``tfc fit-body``).
"""
from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from .errors import InputFileError

__all__ = ["read_tensor_csv"]


def read_tensor_csv(path: str | Path, required: Sequence[str], optional: Sequence[str] = ()
                    ) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray], tuple[str, ...]]:
    """Read ``x_mm, y_mm`` and value columns into node fields of the grid they span.

    Returns ``(x, y, fields, names)``: the sorted unique node coordinates in m, each required
    column and each optional column present as an ``(nx, ny)`` array in the file's units (NaN
    where no row gives the node), and every column name of the file. Raises
    :class:`InputFileError` for a malformed file, a missing column or points that do not form a
    tensor grid.
    """
    path = Path(path)
    try:
        raw = np.genfromtxt(path, delimiter=",", names=True, dtype=float, encoding="utf-8")
    except ValueError as exc:
        raise InputFileError(path, None, f"malformed CSV ({exc})") from None
    names = raw.dtype.names or ()
    for need in ("x_mm", "y_mm", *required):
        if need not in names:
            raise InputFileError(path, 1, f"missing column {need!r} (have {list(names)})")
    xs, ys = raw["x_mm"] * 1e-3, raw["y_mm"] * 1e-3
    x, y = np.unique(xs), np.unique(ys)
    if x.size * y.size != xs.size:
        raise InputFileError(path, None, f"points do not form a tensor grid ({x.size} x {y.size} "
                             f"unique coordinates, {xs.size} rows)")
    i, j = np.searchsorted(x, xs), np.searchsorted(y, ys)
    fields = {}
    for col in (*required, *(c for c in optional if c in names)):
        a = np.full((x.size, y.size), np.nan)
        a[i, j] = raw[col]
        fields[col] = a
    return x, y, fields, names
