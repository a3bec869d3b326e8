"""A time-varying thermal protrusion as the ABS shape input of the coupled dynamics (issue 16).

The heater-response workflow (:mod:`tfc.workflows.heater_response`) writes the protrusion on the
air-bearing grid at its store times (``protrusion_series.npz``); :class:`ProtrusionSeries`
interpolates it linearly in time, held at the first and last fields outside the stored span, and
:class:`~tfc.dynamics.coupled.CoupledSlider` subtracts it from the spacing at every time step, so
a heater step while flying is one run (the squeeze term sees the protrusion's growth).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ConfigError, InputFileError, Problem

__all__ = ["ProtrusionSeries"]


@dataclass(frozen=True, eq=False)
class ProtrusionSeries:
    """Protrusion fields (m, toward the disk) at increasing times (s): ``fields[k]`` at ``time[k]``."""

    time: np.ndarray
    fields: np.ndarray

    def __post_init__(self) -> None:
        t = np.asarray(self.time, float)
        f = np.asarray(self.fields, float)
        p = []
        if t.ndim != 1 or t.size < 1 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            p.append(Problem("dynamics.protrusion.time", "must be finite, strictly increasing times (s)", t.shape))
        if f.ndim != 3 or f.shape[0] != t.size or not np.all(np.isfinite(f)):
            p.append(Problem("dynamics.protrusion.fields", "must be finite (ntimes, nx, ny)", f.shape))
        if p:
            raise ConfigError(p)
        object.__setattr__(self, "time", t)
        object.__setattr__(self, "fields", f)

    @property
    def shape(self) -> tuple[int, int]:
        return self.fields.shape[1:]

    def at(self, t: float) -> np.ndarray:
        """The field at time ``t`` (linear in time between stored fields)."""
        tt = self.time
        if t <= tt[0]:
            return self.fields[0]
        if t >= tt[-1]:
            return self.fields[-1]
        k = int(np.searchsorted(tt, t)) - 1
        w = (t - tt[k]) / (tt[k + 1] - tt[k])
        return (1 - w) * self.fields[k] + w * self.fields[k + 1]

    @classmethod
    def from_npz(cls, path: str | Path, grid=None, time_offset: float = 0.0) -> "ProtrusionSeries":
        """Read ``time_s``, ``grid_x_m``, ``grid_y_m``, ``protrusion_m`` (ntimes, nx, ny); with a
        ``grid`` (ABSGrid) the fields are interpolated onto it. ``time_offset`` (s) shifts the
        series (the heater step then happens that long after the dynamics run starts).

        A file that is not such a series raises :class:`~tfc.errors.InputFileError` naming the
        file and what is wrong (missing arrays, shapes, NaN, times not increasing).
        """
        t, gx, gy, f = _read_series(path)
        if grid is not None and (gx.size != grid.nx or gy.size != grid.ny or not np.allclose(gx, grid.x)
                                 or not np.allclose(gy, grid.y)):
            from scipy.interpolate import RegularGridInterpolator

            X, Y = grid.mesh()
            pts = np.column_stack([np.clip(X.ravel(), gx[0], gx[-1]), np.clip(Y.ravel(), gy[0], gy[-1])])
            f = np.stack([RegularGridInterpolator((gx, gy), fk)(pts).reshape(grid.shape) for fk in f])
        return cls(t + float(time_offset), f)


_ARRAYS = ("time_s", "grid_x_m", "grid_y_m", "protrusion_m")


def _read_series(path: str | Path) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The four arrays of a protrusion series NPZ, checked (InputFileError on a bad file)."""
    def bad(msg: str) -> InputFileError:
        return InputFileError(str(path), None, msg)

    try:
        with np.load(path) as d:
            missing = [k for k in _ARRAYS if k not in d.files]
            if missing:
                hint = (" (this is one protrusion, tfc export-protrusion: use [dynamics.protrusion] "
                        "source = 'npz')" if missing == ["time_s"] else "")
                raise bad(f"missing arrays {missing}; a protrusion series has {list(_ARRAYS)} "
                          f"(protrusion_series.npz of tfc heater-response){hint}")
            t, gx, gy, f = (np.asarray(d[k], float) for k in _ARRAYS)
    except (OSError, ValueError, EOFError) as exc:
        if isinstance(exc, InputFileError):
            raise
        raise bad(f"cannot read the protrusion series NPZ: {exc}") from None
    for name, a in (("time_s", t), ("grid_x_m", gx), ("grid_y_m", gy)):
        if a.ndim != 1 or a.size < (1 if name == "time_s" else 2) or not np.all(np.isfinite(a)) \
                or np.any(np.diff(a) <= 0):
            raise bad(f"{name} must be a finite, strictly increasing 1-D array, got shape {a.shape}")
    if f.shape != (t.size, gx.size, gy.size):
        raise bad(f"protrusion_m must have the shape (len(time_s), len(grid_x_m), len(grid_y_m)) = "
                  f"{(t.size, gx.size, gy.size)}, got {f.shape}")
    nbad = int(np.count_nonzero(~np.isfinite(f)))
    if nbad:
        k = int(np.argmax(~np.all(np.isfinite(f.reshape(t.size, -1)), axis=1)))
        raise bad(f"protrusion_m has {nbad} non-finite values (first at time_s = {t[k]:g} s)")
    return t, gx, gy, f
