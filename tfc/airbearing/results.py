"""Result of a static air-bearing solve (spec §6.4 reporting conventions, §6.6)."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..geometry.grid import ABSGrid
from ..units import G_STANDARD
from .shear import shear_forces, shear_stress


@dataclass
class StaticResult:
    """Converged flying attitude, fields and integral quantities, SI.

    ``fh`` is the nominal flying height (spacing at the trailing-edge centre at zero recess),
    ``poi_fh`` the spacings at the slider's points of interest (in order), ``stiffness`` the
    3×3 matrix :math:`\\partial(F, M_p, M_r)/\\partial(h_{TEC}, \\theta, \\varphi)` (N/m, N/rad;
    N, N m/rad) with the moments about the load point in the pitch-up / roll-up senses.
    Shear forces are those of the air on the slider (+x: disk direction at zero skew).
    """

    grid: ABSGrid
    pressure: np.ndarray
    spacing: np.ndarray
    recess: np.ndarray
    fh: float
    pitch: float
    roll: float
    poi_names: list
    poi_fh: list
    min_spacing: float
    min_spacing_x: float
    min_spacing_y: float
    load: float
    force_positive: float
    force_negative: float
    centre_positive: tuple
    centre_negative: tuple
    shear_x: float
    shear_y: float
    stiffness: np.ndarray
    iterations: int
    newton_iterations: int
    residual: float
    history: list = field(default_factory=list)
    wall_s: float = 0.0
    slip_model: str = ""
    p0: float = 101325.0
    added_height: np.ndarray | None = None

    def summary(self) -> dict[str, Any]:
        """Display-unit summary; every key carries its unit."""
        k = self.stiffness
        names = (("F", "h", "N_m"), ("F", "pitch", "N_rad"), ("F", "roll", "N_rad"),
                 ("Mp", "h", "N"), ("Mp", "pitch", "Nm_rad"), ("Mp", "roll", "Nm_rad"),
                 ("Mr", "h", "N"), ("Mr", "pitch", "Nm_rad"), ("Mr", "roll", "Nm_rad"))
        out = {
            "fh_nm": self.fh * 1e9,
            "poi_fh_nm": [v * 1e9 for v in self.poi_fh],
            "poi_names": list(self.poi_names),
            "pitch_urad": self.pitch * 1e6,
            "roll_urad": self.roll * 1e6,
            "min_spacing_nm": self.min_spacing * 1e9,
            "min_spacing_x_mm": self.min_spacing_x * 1e3,
            "min_spacing_y_mm": self.min_spacing_y * 1e3,
            "load_gf": self.load / (G_STANDARD * 1e-3),
            "force_positive_gf": self.force_positive / (G_STANDARD * 1e-3),
            "force_negative_gf": self.force_negative / (G_STANDARD * 1e-3),
            "centre_positive_x_mm": self.centre_positive[0] * 1e3,
            "centre_positive_y_mm": self.centre_positive[1] * 1e3,
            "centre_negative_x_mm": self.centre_negative[0] * 1e3,
            "centre_negative_y_mm": self.centre_negative[1] * 1e3,
            "shear_x_mN": self.shear_x * 1e3,
            "shear_y_mN": self.shear_y * 1e3,
            "p_max_kPa": float(self.pressure.max()) / 1e3,
            "iterations": int(self.iterations),
            "newton_iterations": int(self.newton_iterations),
            "residual": float(self.residual),
            "grid": self.grid.describe(),
            "slip_model": self.slip_model,
            "wall_s": float(self.wall_s),
        }
        for (a, b, u), v in zip(names, k.ravel()):
            out[f"stiffness_{a}_{b}_{u}"] = float(v)
        return out


def _centre(w: np.ndarray, X: np.ndarray, Y: np.ndarray) -> tuple[float, float]:
    s = float(w.sum())
    if s == 0.0:
        return (0.0, 0.0)
    return float((w * X).sum() / s), float((w * Y).sum() / s)


def build_result(ab, sol, susp, K, hist, iterations, newton_total, wall, added_height) -> StaticResult:
    """Assemble a :class:`StaticResult` from a converged :class:`StaticAirBearing` state."""
    g = ab.grid
    att = sol.attitude
    p, h = sol.p, sol.h
    dp = (p - ab.cond.p0) * g.cv_area
    pos, neg = np.where(dp > 0, dp, 0.0), np.where(dp < 0, dp, 0.0)
    k = int(np.argmin(h))
    i, j = np.unravel_index(k, h.shape)
    pois = list(getattr(ab.slider, "points_of_interest", []) or [])
    poi_fh = []
    for poi in pois:
        hp = (att.plane(poi.x, poi.y, ab.L, ab.W)
              + float(np.asarray(ab.slider.surface_offset(np.array([poi.x]), np.array([poi.y]))).ravel()[0]))
        if added_height is not None:
            hp -= float(g.interpolate(added_height, poi.x, poi.y))
        poi_fh.append(float(hp))
    Ux, Uy = ab.cond.velocity(ab.X, ab.Y, ab.L, ab.W)
    tx, ty = shear_stress(g, p, h, Ux, Uy, mu=ab.cond.viscosity, p0=ab.cond.p0,
                          mean_free_path=ab.cond.mean_free_path, accommodation=ab.cond.accommodation)
    sx, sy = shear_forces(g, tx, ty)
    return StaticResult(
        grid=g, pressure=p, spacing=h, recess=ab.offset.copy(), fh=float(att.h_tec), pitch=float(att.pitch),
        roll=float(att.roll), poi_names=[getattr(q, "name", f"poi{n}") for n, q in enumerate(pois)],
        poi_fh=poi_fh, min_spacing=float(h[i, j]), min_spacing_x=float(g.x[i]), min_spacing_y=float(g.y[j]),
        load=float(dp.sum()), force_positive=float(pos.sum()), force_negative=float(neg.sum()),
        centre_positive=_centre(pos, ab.X, ab.Y), centre_negative=_centre(neg, ab.X, ab.Y),
        shear_x=float(sx), shear_y=float(sy), stiffness=np.asarray(K, float), iterations=int(iterations),
        newton_iterations=int(newton_total), residual=float(hist[-1]["residual"]) if hist else 0.0,
        history=hist, wall_s=float(wall), slip_model=ab.slip_model_name, p0=ab.cond.p0,
        added_height=None if added_height is None else np.asarray(added_height, float))
