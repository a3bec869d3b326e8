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
        series (the heater step then happens that long after the dynamics run starts)."""
        try:
            with np.load(path) as d:
                t, gx, gy, f = (np.asarray(d[k], float) for k in ("time_s", "grid_x_m", "grid_y_m", "protrusion_m"))
        except (OSError, KeyError, ValueError) as exc:
            raise InputFileError(str(path), None, f"cannot read the protrusion series (time_s, grid_x_m, "
                                 f"grid_y_m, protrusion_m of tfc heater-response): {exc}") from None
        if grid is not None and (gx.size != grid.nx or gy.size != grid.ny or not np.allclose(gx, grid.x)
                                 or not np.allclose(gy, grid.y)):
            from scipy.interpolate import RegularGridInterpolator

            X, Y = grid.mesh()
            pts = np.column_stack([np.clip(X.ravel(), gx[0], gx[-1]), np.clip(Y.ravel(), gy[0], gy[-1])])
            f = np.stack([RegularGridInterpolator((gx, gy), fk)(pts).reshape(grid.shape) for fk in f])
        return cls(t + float(time_offset), f)
