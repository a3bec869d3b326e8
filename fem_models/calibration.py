"""Calibration of a slider body against a target protrusion map (issue 12; docs/fem.md §Calibration).

A target is a thermal protrusion map over the mapping window at one heater power — the ANSYS
result of the CML workflow, a measured profile, or a tfc result. The body's layout parameters
(any numeric key of :data:`fem_models.body.PARAMETERS`, e.g. ``heater_recess_um``) are adjusted by
:func:`scipy.optimize.least_squares` under a **frozen** ABS thermal load (the film coefficient,
sink temperature and surface source of the flying state at that power), so one evaluation is a
remesh + one conduction + one elastic solve.

The objective is the sum of squared acceptance-normalised errors

.. math::

    F(p) = \\sum_{i=1}^{N} \\Big(\\frac{u_i(p) - t_i}{\\varepsilon_{rms}\\,\\hat t\\,\\sqrt N}\\Big)^2
         + \\Big(\\frac{\\hat u - \\hat t}{\\varepsilon_{pk}\\,\\hat t}\\Big)^2
         + \\sum_{a=x,y}\\Big(\\frac{w_a(u) - w_a(t)}{\\varepsilon_{w}\\,w_a(t)}\\Big)^2
         + \\sum_{a=x,y}\\Big(\\frac{a_{c}(u) - a_{c}(t)}{\\varepsilon_{pos}}\\Big)^2,

where :math:`u_i, t_i` are the model and target protrusions (each minus its minimum over the
window, the CML convention, spec §7.9) at the target nodes, :math:`\\hat u, \\hat t` their peaks,
:math:`w_a` the half-maximum widths of the dome along the two centre lines through the peak
(:func:`dome_metrics`, both along the target's centre lines), :math:`a_c` the coordinates of
the centroid of the dome's cap above 95 % of its peak (:func:`cap_centroid`, a continuous
stand-in for the peak position) and :math:`\\varepsilon` the
acceptance tolerances (default RMS 5 % of the peak, peak 3 %, widths 10 %, position 3 µm).
The first sum is :math:`(\\mathrm{RMS}/\\hat t)^2/\\varepsilon_{rms}^2`.
The parameters are mapped to [0, 1] over their bounds, so one finite-difference step is the same
fraction of every range.
"""
from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from tfc.errors import ConfigError, InputFileError, Problem
from tfc.units import split_key

__all__ = ["ProtrusionTarget", "read_target", "dome_metrics", "compare_maps", "FreeParameter",
           "parse_free_parameters", "cap_centroid", "BodyFit", "FitResult", "DEFAULT_TOLERANCES"]

log = logging.getLogger(__name__)

#: Acceptance tolerances: RMS over the window / peak, |peak error| / peak, |width error| / width,
#: and the peak-position distance (m).
DEFAULT_TOLERANCES = {"rms": 0.05, "peak": 0.03, "width": 0.10, "position": 3e-6}


# ---------------------------------------------------------------------------------------------
# Targets
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class ProtrusionTarget:
    """A protrusion map on a tensor grid (SI): ``x`` (nx,), ``y`` (ny,), ``protrusion`` (nx, ny) in m,
    positive toward the disk, minus its minimum over the grid (the CML user-geometry convention)."""

    x: np.ndarray
    y: np.ndarray
    protrusion: np.ndarray
    source: str = ""
    power: float | None = None

    def check(self, length: float, width: float) -> None:
        """Raise :class:`ConfigError` when the map cannot be a target for a ``length`` × ``width`` ABS."""
        p: list[Problem] = []
        src = self.source or "target"
        for name, a in (("x", self.x), ("y", self.y)):
            if a.ndim != 1 or a.size < 3:
                p.append(Problem(f"{src}.{name}", "need a 1-D coordinate array with at least 3 nodes", a.shape))
            elif not np.all(np.diff(a) > 0):
                p.append(Problem(f"{src}.{name}", "coordinates must be strictly increasing", None))
        if p:
            raise ConfigError(p)
        if self.protrusion.shape != (self.x.size, self.y.size):
            p.append(Problem(f"{src}.protrusion", f"shape must be (len(x), len(y)) = "
                             f"{(self.x.size, self.y.size)} (indexed [x, y])", self.protrusion.shape))
        elif not np.all(np.isfinite(self.protrusion)):
            n = int(np.count_nonzero(~np.isfinite(self.protrusion)))
            p.append(Problem(f"{src}.protrusion", f"{n} NaN or infinite values", n))
        elif not float(self.protrusion.max() - self.protrusion.min()) > 0:
            p.append(Problem(f"{src}.protrusion", "the map is flat (no dome to fit)", 0.0))
        tol = 1e-9
        if self.x[0] < -tol * length or self.x[-1] > length * (1 + 1e-6):
            p.append(Problem(f"{src}.x", f"window {self.x[0] * 1e3:.6g}..{self.x[-1] * 1e3:.6g} mm lies "
                             f"outside the slider length 0..{length * 1e3:.6g} mm",
                             (float(self.x[0]), float(self.x[-1]))))
        if self.y[0] < -tol * width or self.y[-1] > width * (1 + 1e-6):
            p.append(Problem(f"{src}.y", f"window {self.y[0] * 1e3:.6g}..{self.y[-1] * 1e3:.6g} mm lies "
                             f"outside the slider width 0..{width * 1e3:.6g} mm",
                             (float(self.y[0]), float(self.y[-1]))))
        if p:
            raise ConfigError(p)

    def window(self, length: float, width: float) -> tuple[float, float, float, float]:
        """The map's extent as mapping-window fractions (x/L from, to, y/W from, to)."""
        return (float(self.x[0] / length), float(min(self.x[-1] / length, 1.0)),
                float(self.y[0] / width), float(min(self.y[-1] / width, 1.0)))

    def subsampled(self, max_nodes: int) -> "ProtrusionTarget":
        """Every k-th node (end nodes kept) so that neither axis has more than ``max_nodes``."""
        def pick(n: int) -> np.ndarray:
            if n <= max_nodes:
                return np.arange(n)
            step = int(math.ceil((n - 1) / (max_nodes - 1)))
            idx = np.arange(0, n, step)
            return idx if idx[-1] == n - 1 else np.append(idx, n - 1)
        i, j = pick(self.x.size), pick(self.y.size)
        return ProtrusionTarget(self.x[i], self.y[j], self.protrusion[np.ix_(i, j)], self.source, self.power)


def read_target(path: str | Path) -> ProtrusionTarget:
    """Read a target protrusion map.

    Formats
    -------
    ``.npz``
        ``x_mm``, ``y_mm``, ``protrusion_nm`` [x, y] (the ANSYS reference map), or ``x_m``,
        ``y_m`` and ``relative_protrusion_m`` / ``protrusion_m`` (a ``tfc thermal`` record);
        optional ``power_mW``.
    ``.csv``
        Columns ``x_mm, y_mm, protrusion_nm`` (or ``relative_protrusion_nm``) on a tensor grid,
        any row order (``tfc thermal``'s ``protrusion.csv``).
    CML user geometry (``Usergeom01.dat``, any other suffix)
        ``x_lower x_upper y_lower y_upper`` (mm), ``nx ny``, then ``nx`` rows of ``ny`` heights
        (nm) — the file the CML TFC workflow hands to the air bearing.

    The map is shifted so that its minimum is zero (the CML convention).
    """
    path = Path(path)
    if not path.is_file():
        raise InputFileError(path, None, "no such target file")
    suf = path.suffix.lower()
    power = None
    if suf == ".npz":
        try:
            with np.load(path) as d:
                if "x_mm" in d:
                    x, y = np.asarray(d["x_mm"], float) * 1e-3, np.asarray(d["y_mm"], float) * 1e-3
                    p = np.asarray(d["protrusion_nm"], float) * 1e-9
                else:
                    x, y = np.asarray(d["x_m"], float), np.asarray(d["y_m"], float)
                    p = np.asarray(d["relative_protrusion_m"] if "relative_protrusion_m" in d
                                   else d["protrusion_m"], float)
                if "power_mW" in d:
                    power = float(d["power_mW"]) * 1e-3
        except KeyError as exc:
            raise InputFileError(path, None, f"missing array {exc}: need x_mm, y_mm, protrusion_nm "
                                 "(or x_m, y_m, protrusion_m)") from None
        except (OSError, ValueError) as exc:
            raise InputFileError(path, None, f"not a readable NPZ file ({exc})") from None
    elif suf == ".csv":
        from tfc.tensor_csv import read_tensor_csv

        x, y, f, names = read_tensor_csv(path, (), ("protrusion_nm", "relative_protrusion_nm"))
        col = "protrusion_nm" if "protrusion_nm" in names else "relative_protrusion_nm"
        if col not in f:
            raise InputFileError(path, 1, f"missing column {col!r} (have {list(names)})")
        p = f[col] * 1e-9
    else:
        x, y, p = _read_usergeom(path)
    if p.shape != (x.size, y.size):
        raise ConfigError([Problem(f"{path.name}.protrusion", f"shape must be (len(x), len(y)) = "
                                   f"{(x.size, y.size)}", p.shape)])
    if np.all(np.isfinite(p)):
        p = p - p.min()
    return ProtrusionTarget(x, y, p, path.name, power)


def _read_usergeom(path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    try:
        lines = path.read_text(encoding="latin-1").split("\n")
    except OSError as exc:
        raise InputFileError(path, None, f"cannot read ({exc})") from None
    try:
        x0, x1, y0, y1 = (float(v) for v in lines[0].split()[:4])
        nx, ny = (int(float(v)) for v in lines[1].split()[:2])
    except (ValueError, IndexError):
        raise InputFileError(path, 1, "expected a CML user geometry: 'x_lower x_upper y_lower y_upper' "
                             "(mm), then 'nx ny', then nx rows of ny heights (nm)") from None
    vals = np.array(" ".join(lines[2:]).split(), dtype=object)
    try:
        z = vals.astype(float)
    except ValueError:
        raise InputFileError(path, 3, "the height rows hold a non-number") from None
    if nx < 3 or ny < 3 or z.size != nx * ny:
        raise InputFileError(path, 2, f"expected {nx} x {ny} = {nx * ny} heights (nx, ny >= 3), "
                             f"found {z.size}")
    return (np.linspace(x0, x1, nx) * 1e-3, np.linspace(y0, y1, ny) * 1e-3,
            z.reshape(nx, ny) * 1e-9)


# ---------------------------------------------------------------------------------------------
# Metrics
# ---------------------------------------------------------------------------------------------
def _half_width(s: np.ndarray, v: np.ndarray, k: int) -> float:
    """Length of the connected interval around index ``k`` where ``v >= v[k]/2`` (linear crossings;
    an interval reaching the end of the profile stops there)."""
    half = 0.5 * v[k]
    lo = k
    while lo > 0 and v[lo - 1] >= half:
        lo -= 1
    hi = k
    while hi < v.size - 1 and v[hi + 1] >= half:
        hi += 1
    a = s[lo] if lo == 0 else s[lo - 1] + (half - v[lo - 1]) / (v[lo] - v[lo - 1]) * (s[lo] - s[lo - 1])
    b = s[hi] if hi == v.size - 1 else s[hi] + (v[hi] - half) / (v[hi] - v[hi + 1]) * (s[hi + 1] - s[hi])
    return float(b - a)


def _vertex(s: np.ndarray, v: np.ndarray, k: int) -> float:
    """Position of the maximum of the parabola through the nodes k−1, k, k+1 (``s[k]`` at an end)."""
    if k == 0 or k == v.size - 1:
        return float(s[k])
    (a, b, c), (sa, sb, sc) = v[k - 1:k + 2], s[k - 1:k + 2]
    den = (sa - sb) * (sa - sc) * (sb - sc)
    A = (sc * (b - a) + sb * (a - c) + sa * (c - b)) / den
    B = (sc ** 2 * (a - b) + sb ** 2 * (c - a) + sa ** 2 * (b - c)) / den
    return float(np.clip(-B / (2 * A), sa, sc)) if A < 0 else float(s[k])


def cap_centroid(x: np.ndarray, y: np.ndarray, p: np.ndarray, frac: float = 0.95) -> tuple[float, float]:
    """Centroid (m) of the dome's cap above ``frac`` of the peak, weights ``(p − frac·max p)⁺``.

    Unlike the position of the maximum node it changes continuously with the map (a flat-topped
    or piecewise-linear dome moves its maximum node in jumps), so the fit's objective uses it.
    """
    w = np.maximum(p - frac * p.max(), 0.0)
    tot = w.sum()
    return float(x @ w.sum(axis=1) / tot), float(y @ w.sum(axis=0) / tot)


def dome_metrics(x: np.ndarray, y: np.ndarray, p: np.ndarray,
                 lines: tuple[int, int] | None = None) -> dict[str, float]:
    """Peak, its position and the half-maximum widths along x and y (display units).

    ``p`` [x, y] is a protrusion minus its window minimum. The peak position is refined between
    the nodes by the vertex of the parabola through the maximum node and its two neighbours along
    each axis (so that it changes continuously with the body's parameters). The widths are those
    of the connected part of the centre-line profiles ``p[:, j]`` and ``p[i, :]`` above half their
    maximum, with linear crossings (a dome cut by the trailing edge counts up to the edge); the
    centre lines go through ``lines = (i, j)``, default the peak node.
    """
    i, j = np.unravel_index(int(np.argmax(p)), p.shape)
    li, lj = (i, j) if lines is None else lines
    px, py = p[:, lj], p[li, :]
    return {"peak_nm": float(p[i, j] * 1e9), "peak_x_mm": _vertex(x, p[:, j], i) * 1e3,
            "peak_y_mm": _vertex(y, p[i, :], j) * 1e3,
            "fwhm_x_um": _half_width(x, px, int(np.argmax(px))) * 1e6,
            "fwhm_y_um": _half_width(y, py, int(np.argmax(py))) * 1e6}


def compare_maps(x: np.ndarray, y: np.ndarray, model: np.ndarray, target: np.ndarray) -> dict[str, float]:
    """Fit metrics of ``model`` against ``target`` (both [x, y] on the same nodes, minus their minima).

    Returns the target and model :func:`dome_metrics` (``target_*``, ``model_*``; both widths
    along the target's centre lines, so that they compare the same cuts) and
    ``peak_error`` (relative), ``peak_shift_um`` (distance of the peaks), ``fwhm_x_error``,
    ``fwhm_y_error`` (relative), ``rms_nm`` and ``rms_over_peak`` (RMS difference over the map
    divided by the target peak).
    """
    lines = np.unravel_index(int(np.argmax(target)), target.shape)
    mt, mm = dome_metrics(x, y, target), dome_metrics(x, y, model, lines=lines)
    rms = float(np.sqrt(np.mean((model - target) ** 2)))
    out = {f"target_{k}": v for k, v in mt.items()}
    out.update({f"model_{k}": v for k, v in mm.items()})
    out.update({
        "peak_error": mm["peak_nm"] / mt["peak_nm"] - 1.0,
        "peak_shift_um": 1e3 * math.hypot(mm["peak_x_mm"] - mt["peak_x_mm"], mm["peak_y_mm"] - mt["peak_y_mm"]),
        "fwhm_x_error": mm["fwhm_x_um"] / mt["fwhm_x_um"] - 1.0,
        "fwhm_y_error": mm["fwhm_y_um"] / mt["fwhm_y_um"] - 1.0,
        "rms_nm": rms * 1e9,
        "rms_over_peak": rms * 1e9 / mt["peak_nm"],
    })
    return out


def acceptance(metrics: Mapping[str, float], tol: Mapping[str, float] = DEFAULT_TOLERANCES) -> dict[str, bool]:
    """Which acceptance criteria ``metrics`` (from :func:`compare_maps`) meet."""
    return {"peak": abs(metrics["peak_error"]) <= tol["peak"],
            "position": metrics["peak_shift_um"] <= tol["position"] * 1e6,
            "fwhm_x": abs(metrics["fwhm_x_error"]) <= tol["width"],
            "fwhm_y": abs(metrics["fwhm_y_error"]) <= tol["width"],
            "rms": metrics["rms_over_peak"] <= tol["rms"]}


# ---------------------------------------------------------------------------------------------
# Free parameters
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class FreeParameter:
    """A body parameter the fit may change: ``key`` as written in a case (``heater_recess_um``),
    ``lower``/``upper`` bounds and ``start`` in that key's display unit."""

    key: str
    lower: float
    upper: float
    start: float

    def to_unit(self, v: float) -> float:
        return (v - self.lower) / (self.upper - self.lower)

    def from_unit(self, s: float) -> float:
        return self.lower + float(np.clip(s, 0.0, 1.0)) * (self.upper - self.lower)


def parse_free_parameters(free: Mapping[str, Any], start: Mapping[str, Any] | None = None,
                          path: str = "fit_body.free") -> list[FreeParameter]:
    """``{"heater_recess_um": [1, 10], ...}`` → :class:`FreeParameter` list (checked).

    Keys are numeric body parameters (:data:`fem_models.body.PARAMETERS`, the mesh controls
    excepted) with their display-unit suffix; values are ``[lower, upper]`` or ``[lower, upper, start]`` (default start: the
    ``start`` mapping's value when it lies inside the bounds, else the middle).
    """
    from .body import PARAMETERS

    numeric = {f"{k}_{u}" if u else k: k for k, (u, d, _) in PARAMETERS.items()
               if k not in ("materials", "region_materials", "detailed") and not k.startswith("mesh_")
               and (u is not None or isinstance(d, float))}
    problems: list[Problem] = []
    out: list[FreeParameter] = []
    if not isinstance(free, Mapping) or not free:
        raise ConfigError([Problem(path, "give at least one parameter with its bounds, e.g. "
                                   "{heater_recess_um = [1, 10]}", free)])
    for key, val in free.items():
        if key not in numeric:
            from tfc.registry import did_you_mean
            base, _ = split_key(key)
            hint = did_you_mean(key, list(numeric))
            if base in PARAMETERS and PARAMETERS[base][0] is not None and not hint:
                hint = f" (did you mean {base}_{PARAMETERS[base][0]}?)"
            problems.append(Problem(f"{path}.{key}", "unknown body parameter" + hint + "; free parameters: "
                                    + ", ".join(sorted(numeric)), key))
            continue
        try:
            vals = [float(v) for v in val]
        except (TypeError, ValueError):
            vals = []
        if len(vals) not in (2, 3) or not all(math.isfinite(v) for v in vals) or not vals[0] < vals[1]:
            problems.append(Problem(f"{path}.{key}", "bounds must be [lower, upper] (or [lower, upper, start]) "
                                    "with finite lower < upper", val))
            continue
        lo, hi = vals[0], vals[1]
        if len(vals) == 3:
            s = vals[2]
            if not lo <= s <= hi:
                problems.append(Problem(f"{path}.{key}", f"start {s:g} outside the bounds [{lo:g}, {hi:g}]", val))
                continue
        else:
            s0 = (start or {}).get(key)
            s = float(s0) if isinstance(s0, (int, float)) and lo <= float(s0) <= hi else 0.5 * (lo + hi)
        out.append(FreeParameter(key, lo, hi, s))
    if problems:
        raise ConfigError(problems)
    return out


# ---------------------------------------------------------------------------------------------
# The fit
# ---------------------------------------------------------------------------------------------
@dataclass
class FitResult:
    """Outcome of :meth:`BodyFit.run` (display units in ``parameters`` and ``metrics``)."""

    parameters: dict[str, float]
    start: dict[str, float]
    metrics: dict[str, float]
    start_metrics: dict[str, float]
    accepted: dict[str, bool]
    evaluations: int
    wall_s: float
    message: str
    history: list[dict] = field(default_factory=list)
    model_map: np.ndarray | None = None        # on the full target grid, m
    start_map: np.ndarray | None = None
    summary: dict = field(default_factory=dict)  # SliderBody solution summary at the fit
    #: Jacobian of the residual vector in the unit box at the optimizer's last point (for a
    #: finer stage started here, :class:`BodyFit` ``jacobian``)
    jacobian: np.ndarray | None = None

    def overrides(self) -> dict[str, float]:
        """The fitted values as body overrides (display-unit keys; 4 significant digits)."""
        return dict(self.parameters)

    def to_dict(self) -> dict[str, Any]:
        return {"parameters": self.parameters, "overrides": self.overrides(), "start": self.start,
                "metrics": self.metrics, "start_metrics": self.start_metrics, "accepted": self.accepted,
                "evaluations": self.evaluations, "wall_s": self.wall_s, "message": self.message}


class BodyFit:
    """Least-squares fit of body parameters to a target protrusion under a frozen ABS load.

    Parameters
    ----------
    make_body : callable
        ``make_body(overrides) -> BodyModel``; ``overrides`` maps the free keys (display units)
        to trial values and is merged by the callable into the case's own body overrides.
    target : ProtrusionTarget
    power : float
        Heater power, W.
    abs_load : AbsLoad
        Frozen ABS thermal load at that power.
    free : list of FreeParameter
    body_options : mapping
        Keyword arguments of :class:`~fem_models.solver.SliderBody` (ambient and reference
        temperature, constraint); the mapping window is the target's extent.
    tolerances : mapping, optional
        Acceptance tolerances (:data:`DEFAULT_TOLERANCES`); they also weight the objective.
    max_evaluations : int
        Body solves allowed (the optimizer's Jacobian evaluations included).
    fit_nodes : int
        The objective uses at most this many target nodes per axis (the reported metrics use
        the full target).
    diff_step : float
        Finite-difference step as a fraction of each parameter's range (large enough to see
        through the small jumps that remeshing makes).
    jacobian : ndarray, optional
        A fixed Jacobian of the residual vector in the unit box (``FitResult.jacobian`` of a fit of
        the same parameters on a coarser mesh). The optimizer then takes its steps with it and
        each iteration costs one body solve instead of ``n + 1`` (a two-level fit: the coarse mesh
        gives the sensitivities, the fine mesh the residuals, whose mesh offset the coarse fit
        leaves; the steps still decrease the fine objective, the trust region sees to that).

    Raises
    ------
    ConfigError
        From :meth:`check` (called by the constructor): the target does not fit the slider or a
        corner of the parameter box makes the body invalid — before any solve.
    """

    def __init__(self, make_body: Callable[[dict], Any], target: ProtrusionTarget, power: float, abs_load,
                 free: list[FreeParameter], *, body_options: Mapping[str, Any] | None = None,
                 tolerances: Mapping[str, float] | None = None, max_evaluations: int = 60,
                 fit_nodes: int = 101, diff_step: float = 0.03, jacobian: np.ndarray | None = None) -> None:
        self.make_body = make_body
        self.target = target
        self.power = float(power)
        self.abs_load = abs_load
        self.free = list(free)
        self.body_options = dict(body_options or {})
        self.tolerances = {**DEFAULT_TOLERANCES, **(tolerances or {})}
        self.max_evaluations = int(max_evaluations)
        self.diff_step = float(diff_step)
        self.jacobian = None if jacobian is None else np.asarray(jacobian, float)
        self.history: list[dict] = []
        self._penalty: np.ndarray | None = None
        self._cache: dict[tuple, tuple[np.ndarray, dict, dict]] = {}
        self._solved: tuple[tuple, Any, Any] | None = None  # last (values, SliderBody, solution)
        self.check()
        self.fit_target = target.subsampled(fit_nodes)
        self._target_cap = cap_centroid(self.fit_target.x, self.fit_target.y, self.fit_target.protrusion)

    # ------------------------------------------------------------------------------------
    def check(self) -> None:
        """Validate the target against the slider and the body at every corner of the box."""
        p: list[Problem] = []
        if not (math.isfinite(self.power) and self.power > 0):
            p.append(Problem("fit_body.power_mW", "the heater power must be finite and > 0", self.power * 1e3))
        need = 3 if self.jacobian is not None else 2 * len(self.free) + 2
        if self.max_evaluations < need:
            p.append(Problem("fit_body.max_evaluations", f"need at least {need} for "
                             f"{len(self.free)} parameters", self.max_evaluations))
        if p:
            raise ConfigError(p)
        body = self.make_body(self._values(None))
        self.target.check(body.length, body.width)
        from .mesh import build_mesh

        n = len(self.free)
        # all corners for a few parameters, else both extremes and every single flip of them
        corners = [np.array([(c >> k) & 1 for k in range(n)], float) for c in range(2 ** n)] if n <= 3 else \
            [np.zeros(n), np.ones(n)] + [np.eye(n)[k] for k in range(n)] + [1 - np.eye(n)[k] for k in range(n)]
        for c in corners:
            vals = self._values(c)
            try:
                build_mesh(self.make_body(vals), cache=False)
            except ConfigError as exc:
                where = ", ".join(f"{k} = {v:g}" for k, v in vals.items())
                raise ConfigError([Problem("fit_body.free", f"the body is invalid at the corner {where} "
                                           f"of the bounds: {pr.path}: {pr.message}", pr.value)
                                   for pr in exc.problems]) from None

    @property
    def start_values(self) -> dict[str, float]:
        """The start point (display units)."""
        return self._values(None)

    def _values(self, s: np.ndarray | None) -> dict[str, float]:
        if s is None:
            return {f.key: f.start for f in self.free}
        return {f.key: f.from_unit(v) for f, v in zip(self.free, s)}

    def evaluate(self, values: Mapping[str, float], target: ProtrusionTarget | None = None
                 ) -> tuple[np.ndarray, dict, dict]:
        """Relative protrusion (m) of the body with ``values`` on the target's nodes, the metrics
        of :func:`compare_maps` and the solution summary."""
        from tfc.geometry.grid import ABSGrid

        from .solver import SliderBody

        tgt = target or self.fit_target
        vkey = tuple(round(float(values[f.key]), 10) for f in self.free)
        key = (id(tgt),) + vkey
        if key in self._cache:
            return self._cache[key]
        t0 = time.perf_counter()
        # the same body on the other target (fit subset / full map) reuses its solution
        if self._solved is not None and self._solved[0] == vkey:
            _, sb, sol = self._solved
        else:
            body = self.make_body(dict(values))
            sb = SliderBody(body, window=tgt.window(body.length, body.width), cache=False, **self.body_options)
            sol = sb.solve(self.power, self.abs_load)
            self._solved = (vkey, sb, sol)
        window = tgt.window(sb.body.length, sb.body.width)
        prot = sb.protrusion_on(ABSGrid(tgt.x, tgt.y), sol, window=window).relative
        metrics = compare_maps(tgt.x, tgt.y, prot, tgt.protrusion)
        summary = sol.summary()
        self.history.append({**{k: float(v) for k, v in values.items()},
                             **{k: metrics[k] for k in ("peak_error", "peak_shift_um", "fwhm_x_error",
                                                        "fwhm_y_error", "rms_over_peak")},
                             "dofs": summary["dofs"], "wall_s": time.perf_counter() - t0})
        log.info("fit evaluation %d: %s -> peak %+.2f %%, shift %.1f µm, widths %+.1f/%+.1f %%, RMS %.2f %%",
                 len(self.history), ", ".join(f"{k}={v:.4g}" for k, v in values.items()),
                 100 * metrics["peak_error"], metrics["peak_shift_um"], 100 * metrics["fwhm_x_error"],
                 100 * metrics["fwhm_y_error"], 100 * metrics["rms_over_peak"])
        self._cache[key] = (prot, metrics, summary)
        return prot, metrics, summary

    def residuals(self, s: np.ndarray) -> np.ndarray:
        """Acceptance-normalised residual vector (module docstring) at unit-box point ``s``."""
        tol = self.tolerances
        tgt = self.fit_target
        try:
            prot, m, _ = self.evaluate(self._values(s))
        except ConfigError as exc:
            # an interior point the corner check could not foresee (e.g. a sliver element between
            # two nearly coincident box faces): reject the step with a large residual
            if self._penalty is None:
                raise
            log.warning("fit evaluation at %s rejected: %s", self._values(s), exc)
            self.history.append({**self._values(s), "rejected": str(exc.problems[0].message)[:200]})
            return self._penalty
        peak = float(tgt.protrusion.max())
        r_map = (prot - tgt.protrusion).ravel() / (peak * tol["rms"] * math.sqrt(prot.size))
        cm, ct = cap_centroid(tgt.x, tgt.y, prot), self._target_cap
        r_dome = np.array([m["peak_error"] / tol["peak"], m["fwhm_x_error"] / tol["width"],
                           m["fwhm_y_error"] / tol["width"],
                           (cm[0] - ct[0]) / tol["position"], (cm[1] - ct[1]) / tol["position"]])
        r = np.concatenate([r_map, r_dome])
        if self._penalty is None:  # the first (start) point sets the rejection residual
            self._penalty = 10.0 * np.maximum(np.abs(r), 1.0 / math.sqrt(r.size))
        return r

    def run(self) -> FitResult:
        """Fit (scipy.optimize.least_squares, trust-region reflective within the bounds)."""
        from scipy.optimize import least_squares

        t0 = time.perf_counter()
        s0 = np.array([f.to_unit(f.start) for f in self.free])
        start_vals = self._values(s0)
        _, start_metrics, _ = self.evaluate(start_vals, self.target)
        n = len(self.free)
        # each iteration costs one evaluation plus n for the forward-difference Jacobian (which
        # max_nfev does not count), or one with a fixed Jacobian; one more solves the end point
        if self.jacobian is None:
            max_nfev, jac = max(1, (self.max_evaluations - 2) // (n + 1)), "2-point"
        else:
            max_nfev, jac = max(1, self.max_evaluations - 2), (lambda s: self.jacobian)
        res = least_squares(self.residuals, s0, bounds=(np.zeros(n), np.ones(n)), method="trf", jac=jac,
                            diff_step=self.diff_step, x_scale=1.0, max_nfev=max_nfev,
                            xtol=1e-3, ftol=1e-4, gtol=1e-6)
        # report (and evaluate) the values as they are written into a case: 4 significant digits
        best = {f.key: min(max(float(f"{v:.4g}"), f.lower), f.upper)
                for f, v in zip(self.free, self._values(res.x).values())}
        prot, metrics, summary = self.evaluate(best, self.target)
        start_map, _, _ = self.evaluate(start_vals, self.target)
        return FitResult(parameters=best, start=start_vals, metrics=metrics, start_metrics=start_metrics,
                         accepted=acceptance(metrics, self.tolerances),
                         evaluations=len(self.history), wall_s=time.perf_counter() - t0,
                         message=str(res.message), history=list(self.history), model_map=prot,
                         start_map=start_map, summary=summary, jacobian=np.array(res.jac))
