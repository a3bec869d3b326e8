"""Static roots versus disk rpm through folds: natural and pseudo-arclength continuation (spec §6.6, §12.3).

The generic engine (:class:`ContinuationProblem`, :func:`continuation`, scalar or n-dimensional) and its
use on the contact-aware attitude balance of :mod:`tfc.airbearing.contact_static`.
Stability of each root: :func:`~tfc.airbearing.contact_static.stability`.

Multiple roots (spec §6.6, §12.3): :func:`continuation_in_rpm` sweeps the disk speed downward with
warm-started natural-parameter continuation, detects folds (sign change of det of the 3×3 attitude
Jacobian, Newton failure or a jump of the attitude) and then traces the branch through the folds with
pseudo-arclength continuation; all roots crossing each requested rpm are polished and classified.
"""
from __future__ import annotations

import dataclasses
import logging
import math
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from ..errors import ConvergenceError, CrashError
from ..geometry.grid import ABSGrid
from ..progress import progress
from .conditions import Attitude, SuspensionLoad
from .contact_static import DEFAULT_SPACING_FLOOR, ContactAwareAirBearing, _as_interface, stability

log = logging.getLogger(__name__)

#: length scale (m) of the dimensionless continuation unknowns x = (h, θL, φW)/H_REF
H_REF = 1e-9


# ==================================================================================================
# generic continuation engine (scalar / n-dimensional), used by continuation_in_rpm


@dataclass
class ContinuationPoint:
    """One converged point of a branch.

    ``lam`` is the parameter (rpm for :func:`continuation_in_rpm`), ``x`` the dimensionless state
    (there: (h, θL, φW)/1 nm), ``det`` det ∂r/∂x, ``eigenvalues``/``stable`` per :func:`stability`,
    ``result`` the full result object when the problem provides one.
    """

    lam: float
    x: np.ndarray
    det: float
    eigenvalues: np.ndarray
    stable: bool
    method: str = "natural"
    result: Any = None

    def summary(self) -> dict[str, Any]:
        return {"lam": float(self.lam), "x": [float(v) for v in self.x], "det": float(self.det),
                "stable": bool(self.stable), "method": self.method,
                "eigenvalues_real": [float(v.real) for v in self.eigenvalues]}


@dataclass
class Fold:
    """A detected fold (turning point) between two consecutive points of a trace."""

    lam: float
    x: np.ndarray
    kind: str                 # "det-sign" | "turning-point" | "newton-failure" | "jump"
    index: int = -1

    def summary(self) -> dict[str, Any]:
        return {"lam": float(self.lam), "x": [float(v) for v in self.x], "kind": self.kind}


@dataclass
class ContinuationResult:
    """Branches, roots per parameter value and their stability.

    Attributes
    ----------
    branches : list of list of ContinuationPoint
        Pieces of the traced solution curve, split at folds (each piece has one stability type).
    roots_by_rpm : dict
        Parameter value → list of ContinuationPoint (all distinct roots found there).
    stability : dict
        Parameter value → list of bools (stable?) in the order of ``roots_by_rpm``.
    folds : list of Fold
    trace : list of ContinuationPoint
        All points in tracing order (natural sweep, then arclength).
    """

    branches: list
    roots_by_rpm: dict
    stability: dict
    folds: list = field(default_factory=list)
    trace: list = field(default_factory=list)

    def max_roots(self) -> int:
        return max((len(v) for v in self.roots_by_rpm.values()), default=0)

    def summary(self) -> dict[str, Any]:
        return {"roots_per_rpm": {f"{k:g}": len(v) for k, v in self.roots_by_rpm.items()},
                "stable_per_rpm": {f"{k:g}": [bool(s) for s in v] for k, v in self.stability.items()},
                "folds": [f.summary() for f in self.folds], "branches": len(self.branches),
                "points": len(self.trace)}


class ContinuationProblem:
    """Interface of a parameter-dependent root problem r(x, λ) = 0 for the continuation engine.

    Subclasses implement :meth:`evaluate` (residual, ∂r/∂x, optionally ∂r/∂λ) and may override
    :meth:`solve` (a robust fixed-λ solver, default plain Newton), :meth:`classify` and
    :meth:`result`.
    """

    tol: float = 1e-10
    max_newton: int = 40

    def evaluate(self, x: np.ndarray, lam: float, want_lam: bool = False):  # pragma: no cover
        raise TypeError("abstract")

    def classify(self, x: np.ndarray, lam: float, Jx: np.ndarray) -> tuple[bool, np.ndarray]:
        return stability(Jx)

    def solve(self, x0: np.ndarray, lam: float) -> np.ndarray:
        """Newton at fixed λ with backtracking; ConvergenceError on failure."""
        x = np.array(x0, dtype=float)
        hist = []
        r, J, _ = self.evaluate(x, lam)
        for _ in range(self.max_newton):
            nr = float(np.sum(np.abs(r)))
            hist.append(nr)
            if nr < self.tol:
                return x
            try:
                dx = np.linalg.solve(np.atleast_2d(J), -r)
            except np.linalg.LinAlgError as exc:
                raise ConvergenceError("continuation corrector", hist, "singular Jacobian") from exc
            a = 1.0
            for _ in range(20):
                try:
                    rn, Jn, _ = self.evaluate(x + a * dx, lam)
                except (ConvergenceError, CrashError):
                    a *= 0.5
                    continue
                if float(np.sum(np.abs(rn))) < nr:
                    break
                a *= 0.5
            else:
                raise ConvergenceError("continuation corrector", hist, "line search failed")
            x, r, J = x + a * dx, rn, Jn
        raise ConvergenceError("continuation corrector", hist, "too many iterations")

    def result(self, x: np.ndarray, lam: float) -> Any:
        return None

    def point(self, x: np.ndarray, lam: float, method: str) -> ContinuationPoint:
        _, J, _ = self.evaluate(x, lam)
        J = np.atleast_2d(J)
        st, ev = self.classify(x, lam, J)
        return ContinuationPoint(float(lam), np.array(x, float), float(np.linalg.det(J)), ev, st, method,
                                 self.result(x, lam))


def _arclength(problem: ContinuationProblem, x0: np.ndarray, lam0: float, lam_lo: float, lam_hi: float,
               direction: float, *, ds: float, ds_min: float, ds_max: float, max_steps: int,
               tol: float, lam_scale: float = 1.0) -> list[tuple[np.ndarray, float]]:
    """Pseudo-arclength continuation (Keller) of r(x, λ) = 0 from a root (x0, λ0).

    Tangent t from [r_x r_λ; t_prevᵀ] t = [0; 1] (normalized, initial sign so that dλ has the sign of
    ``direction``); predictor y + ds t; corrector Newton on [r; tᵀ(y − y_pred)] = 0; ds halves on
    failure, grows ×1.5 after fast convergence. Stops when λ leaves [lam_lo, lam_hi]. The curve
    is parametrized in (x, λ/lam_scale), so that both parts of the arclength have comparable size.
    """
    n = len(x0)
    ls = float(lam_scale)

    def ev(yy):
        r_, Jx_, Jl_ = problem.evaluate(yy[:n], yy[n] * ls, want_lam=True)
        return r_, Jx_, np.asarray(Jl_, float) * ls

    y = np.concatenate([np.asarray(x0, float), [float(lam0) / ls]])
    out = [(y[:n].copy(), float(y[n]) * ls)]
    r, Jx, Jl = ev(y)
    A = np.hstack([np.atleast_2d(Jx), np.asarray(Jl, float).reshape(n, 1)])
    t_prev = np.zeros(n + 1)
    t_prev[n] = direction
    for _ in range(max_steps):
        M = np.vstack([A, t_prev])
        rhs = np.zeros(n + 1)
        rhs[n] = 1.0
        try:
            t = np.linalg.solve(M, rhs)
        except np.linalg.LinAlgError:
            _, _, vt = np.linalg.svd(A)
            t = vt[-1]
        t /= np.linalg.norm(t)
        if float(t @ t_prev) < 0:
            t = -t
        accepted = False
        while ds >= ds_min:
            yp = y + ds * t
            yc = yp.copy()
            ok = False
            for k in range(12):
                try:
                    r, Jx, Jl = ev(yc)
                except (ConvergenceError, CrashError):
                    break
                g = np.concatenate([r, [t @ (yc - yp)]])
                if float(np.sum(np.abs(r))) < tol and abs(g[n]) < 1e-9 * max(1.0, ds):
                    ok = True
                    break
                Ab = np.vstack([np.hstack([np.atleast_2d(Jx), np.asarray(Jl, float).reshape(n, 1)]), t])
                try:
                    dy = np.linalg.solve(Ab, -g)
                except np.linalg.LinAlgError:
                    break
                yc = yc + dy
                if not np.all(np.isfinite(yc)):
                    break
            if ok:
                accepted = True
                break
            ds *= 0.5
        if not accepted:
            log.info("arclength continuation stopped: step below %.3g at lam=%.6g", ds_min, y[n] * ls)
            break
        y = yc
        A = np.hstack([np.atleast_2d(Jx), np.asarray(Jl, float).reshape(n, 1)])
        t_prev = t
        out.append((y[:n].copy(), float(y[n]) * ls))
        if k <= 3:
            ds = min(ds * 1.5, ds_max)
        if not (lam_lo <= y[n] * ls <= lam_hi):
            break
    return out


def continuation(problem: ContinuationProblem, lams: Sequence[float], x0: np.ndarray, *,
                 arclength: str = "auto", jump: float = 0.25, ds: float | None = None,
                 max_steps: int = 400, tol: float | None = None, lam_scale: float | None = None,
                 ds_max: float | None = None, lam_start: float | None = None,
                 overshoot: float = 1.0) -> ContinuationResult:
    """Natural-parameter continuation in λ (descending order of ``lams``) with warm starts and fold
    detection, then pseudo-arclength through the folds; all roots at each λ of ``lams``.

    Parameters
    ----------
    problem : ContinuationProblem
    lams : sequence of float
        Parameter values (swept from the largest to the smallest, spec §12.3).
    x0 : ndarray
        Initial guess at the largest λ.
    arclength : {"auto", "always", "never"}
        "auto": trace with pseudo-arclength when the natural sweep detects a fold.
    jump : float
        Relative jump of ‖x‖ between neighbours (beyond the secant prediction) flagged as a fold.
    ds, ds_max : float
        Initial and largest arclength step in the scaled variables (x, λ/lam_scale).
    lam_scale : float
        Scale of λ in the arclength (default: the problem's ``lam_scale`` attribute or 1).
    lam_start : float, optional
        A larger λ where ``x0`` is a good guess: the sweep (and the arclength trace) starts there;
        its root is in ``trace`` but not in ``roots_by_rpm``.
    overshoot : float
        The arclength trace may leave the swept range upward by this fraction of the range (a
        branch that turns back at a fold can come back down); it stops below the range.

    Raises
    ------
    ConvergenceError
        When no root is found at any λ of the natural sweep.
    """
    tol = problem.tol if tol is None else tol
    lv = np.array(sorted({float(v) for v in lams}, reverse=True))
    if lv.size == 0:
        raise ValueError("need at least one parameter value")
    trace: list[ContinuationPoint] = []
    folds: list[Fold] = []
    roots: dict[float, list[ContinuationPoint]] = {float(v): [] for v in lv}
    x = np.asarray(x0, float)
    prev: list[ContinuationPoint] = []
    fold_found = False
    sweep = list(lv)
    if lam_start is not None and float(lam_start) > lv[0]:
        sweep.insert(0, float(lam_start))
    for k, lam in enumerate(sweep):
        guess = x
        if len(prev) >= 2:   # secant predictor
            p1, p2 = prev[-2], prev[-1]
            guess = p2.x + (p2.x - p1.x) * (lam - p2.lam) / (p2.lam - p1.lam)
        try:
            xs = problem.solve(guess, lam)
        except (ConvergenceError, CrashError) as exc:
            log.info("natural continuation: no root near the prediction at lam=%g (%s)", lam, exc)
            if prev:
                folds.append(Fold(prev[-1].lam, prev[-1].x, "newton-failure", len(trace) - 1))
            fold_found = True
            try:
                xs = problem.solve(x, lam)
            except (ConvergenceError, CrashError):
                continue
        pt = problem.point(xs, lam, "natural")
        if prev:
            q = prev[-1]
            scale_x = max(np.linalg.norm(q.x), 1e-300)
            jumped = np.linalg.norm(pt.x - guess) > jump * scale_x
            if np.sign(pt.det) != np.sign(q.det) or jumped:
                folds.append(Fold(0.5 * (pt.lam + q.lam), 0.5 * (pt.x + q.x),
                                  "jump" if jumped else "det-sign", len(trace)))
                fold_found = True
        trace.append(pt)
        if float(lam) in roots:
            roots[float(lam)].append(pt)
        prev.append(pt)
        x = xs
    if not trace:
        raise ConvergenceError("natural continuation", [], f"no root found at any of the parameter values "
                               f"{sweep[:3]}... from the initial guess {np.asarray(x0).tolist()}")
    arc: list[ContinuationPoint] = []
    if trace and (arclength == "always" or (arclength == "auto" and fold_found)):
        start = trace[0]
        span = float(lv[0] - lv[-1]) if lv.size > 1 else max(abs(lv[0]), 1.0)
        ls = float(lam_scale if lam_scale is not None else getattr(problem, "lam_scale", 1.0))
        d0 = ds if ds is not None else span / ls / max(8, 2 * lv.size)
        lo = float(lv[-1]) - 1e-9 * span
        hi = max(float(lv[0]), start.lam)
        hi += overshoot * (hi - lo)               # let the curve turn back above the range
        ys = _arclength(problem, start.x, start.lam, lo, hi, -1.0, ds=d0, ds_min=d0 * 1e-4,
                        ds_max=ds_max if ds_max is not None else 4 * d0, max_steps=max_steps, tol=tol,
                        lam_scale=ls)
        arc = [problem.point(xx, ll, "arclength") for xx, ll in ys[1:]]
        seq = [start] + arc
        for i in range(1, len(seq)):
            a, b = seq[i - 1], seq[i]
            turn = i >= 2 and (seq[i - 1].lam - seq[i - 2].lam) * (b.lam - a.lam) < 0
            if np.sign(a.det) != np.sign(b.det) or turn:
                w = abs(a.det) / (abs(a.det) + abs(b.det)) if (a.det or b.det) else 0.5
                folds.append(Fold(a.lam + w * (b.lam - a.lam), a.x + w * (b.x - a.x),
                                  "turning-point" if turn else "det-sign", len(trace) + i - 1))
        # crossings of the traced curve with each requested λ → polished roots
        for lam in lv:
            for i in range(1, len(seq)):
                a, b = seq[i - 1], seq[i]
                if (a.lam - lam) * (b.lam - lam) > 0 or a.lam == b.lam:
                    continue
                w = (lam - a.lam) / (b.lam - a.lam)
                guess = a.x + w * (b.x - a.x)
                if b.lam == lam:
                    guess = b.x
                try:
                    xs = problem.solve(guess, float(lam))
                except (ConvergenceError, CrashError):
                    continue
                if all(np.linalg.norm(xs - rp.x) > 1e-6 * max(1.0, np.linalg.norm(xs)) for rp in roots[float(lam)]):
                    roots[float(lam)].append(problem.point(xs, float(lam), "arclength"))
    # branches: split the arclength trace (or the natural trace) at stability changes
    seq = ([trace[0]] + arc) if arc else trace
    branches: list[list[ContinuationPoint]] = []
    for p in seq:
        if branches and branches[-1][-1].stable == p.stable and not _is_jump(branches[-1][-1], p, jump):
            branches[-1].append(p)
        else:
            branches.append([p])
    for v in roots:
        roots[v].sort(key=lambda p: float(p.x[0]))
    stab = {v: [p.stable for p in roots[v]] for v in roots}
    return ContinuationResult(branches, roots, stab, folds, trace + arc)


def _is_jump(a: ContinuationPoint, b: ContinuationPoint, jump: float) -> bool:
    return bool(np.linalg.norm(b.x - a.x) > 2.0 * jump * max(np.linalg.norm(a.x), 1e-300) and b.method == "natural")


class ScalarProblem(ContinuationProblem):
    """A scalar root problem g(x, λ) = 0 (the 1-D analogue of the attitude balance).

    ``g(x, lam) -> (value, dg/dx, dg/dlam)``; stable roots have dg/dx < 0 (restoring).
    """

    def __init__(self, g: Callable[[float, float], tuple[float, float, float]], tol: float = 1e-12):
        self.g, self.tol = g, float(tol)

    def evaluate(self, x, lam, want_lam=False):
        v, dx, dl = self.g(float(np.asarray(x).ravel()[0]), float(lam))
        return np.array([v]), np.array([[dx]]), np.array([dl])


# ==================================================================================================
# continuation in disk rpm


class _RpmProblem(ContinuationProblem):
    """The attitude balance as r(x, rpm) with x = (h_TEC, θL, φW)/H_REF and r = G/(F0, F0L, F0W)."""

    lam_scale = 100.0     # rpm per unit of arclength (x is in nm)

    def __init__(self, slider, grid, conditions, slip_model, interface, suspension, added_height,
                 tol, max_iterations, solver_options):
        self.slider, self.grid, self.cond0, self.slip = slider, grid, conditions, slip_model
        self.interface, self.susp, self.added = interface, SuspensionLoad.from_obj(suspension), added_height
        self.tol, self.max_iterations, self.opts = float(tol), int(max_iterations), dict(solver_options)
        self._solvers: dict[float, ContactAwareAirBearing] = {}
        self._p = None
        ab = self.solver(conditions.omega * 30.0 / math.pi)
        self.L, self.W = ab.L, ab.W
        self.xs = np.array([H_REF, H_REF / self.L, H_REF / self.W])     # q = xs * x
        F0 = self.susp.preload
        self.rs = np.array([F0, F0 * self.L, F0 * self.W])

    def solver(self, rpm: float) -> ContactAwareAirBearing:
        key = round(float(rpm), 9)
        ab = self._solvers.get(key)
        if ab is None:
            if len(self._solvers) > 8:
                self._solvers.clear()
            cond = dataclasses.replace(self.cond0, omega=float(rpm) * math.pi / 30.0)
            ab = ContactAwareAirBearing(self.slider, self.grid, cond, self.slip, interface=self.interface,
                                        **self.opts)
            self._solvers[key] = ab
        return ab

    def evaluate(self, x, lam, want_lam=False):
        q = self.xs * np.asarray(x, float)
        b = self.solver(lam).balance(Attitude(*q), self.susp, self.added, self._p, tol=1e-2 * self.tol)
        self._p = b["sol"].p
        r = b["residual"]
        Jx = b["J"] / self.rs[:, None] * self.xs[None, :]
        Jl = None
        if want_lam:
            dl = 1e-5 * max(abs(lam), 1.0)
            b2 = self.solver(lam + dl).balance(Attitude(*q), self.susp, self.added, self._p,
                                               tol=1e-2 * self.tol, jacobian=False)
            Jl = (b2["residual"] - r) / dl
        return r, Jx, Jl

    def solve(self, x0, lam):
        q0 = self.xs * np.asarray(x0, float)
        res = self.solver(lam).solve_attitude(self.susp, Attitude(*q0), self.added, self._p, tol=self.tol,
                                              max_iterations=self.max_iterations)
        self._p = res.pressure
        self._last = res
        return np.array([res.fh, res.pitch, res.roll]) / self.xs

    def classify(self, x, lam, Jx):
        # Jx = R⁻¹ J X with R = F0 diag(1, L, W), X = H_REF diag(1, 1/L, 1/W) = (H_REF/F0) D J D
        ev = np.linalg.eigvals(Jx)
        return bool(np.all(ev.real < 0.0)), ev

    def result(self, x, lam):
        q = self.xs * np.asarray(x, float)
        last = getattr(self, "_last", None)
        if (last is not None and math.isclose(last.rpm, lam, rel_tol=1e-12)
                and np.allclose([last.fh, last.pitch, last.roll], q, rtol=1e-12)):
            return last
        return self.solver(lam).solve_attitude(self.susp, Attitude(*q), self.added, self._p, tol=self.tol,
                                               max_iterations=self.max_iterations)


def continuation_in_rpm(problem: Any, rpms: Sequence[float], interface: Any = None, *,
                        grid: ABSGrid | None = None, nx: int | None = None, ny: int | None = None,
                        initial: Attitude | None = None, added_height: np.ndarray | None = None,
                        arclength: str = "auto", tol: float | None = None, max_iterations: int | None = None,
                        spacing_floor: float = DEFAULT_SPACING_FLOOR, max_steps: int = 300,
                        ds: float = 0.5, ds_max: float = 2.0, start_rpm: float | None = None) -> ContinuationResult:
    """Static roots versus disk rpm with contact and adhesion (spec §6.6, §12.3).

    Sweeps ``rpms`` downward (natural-parameter continuation, each solve warm-started from the
    secant prediction of the last two roots and the last pressure), detects folds (det of the 3×3
    attitude Jacobian changes sign, Newton failure, or a jump of the attitude) and, with
    ``arclength="auto"`` after a fold (or ``"always"``), traces the solution curve from the top rpm
    by pseudo-arclength continuation in (h, θ, φ, rpm), which passes the folds; every crossing of
    the curve with a requested rpm is polished by the attitude Newton and classified
    (:func:`stability`). ``roots_by_rpm[rpm]`` lists the distinct roots (``.result`` is a
    :class:`ContactStaticResult`, ``.x`` = (h_TEC, θL, φW)/1 nm) sorted by h_TEC.

    Parameters
    ----------
    problem : StaticProblem
        The static problem (of a case: :func:`tfc.assembly.static_problem`).
    rpms : sequence of float
        Disk speeds (rpm).
    interface : InterfaceParameters, dict, "none" or None
        The interface in the balance (None: none).
    grid, nx, ny
        The ABS grid (default: the problem's graded grid, ``nx``/``ny`` overriding its size).
    ds, ds_max : float
        Initial / largest pseudo-arclength step in the scaled variables ((h, θL, φW) in nm,
        rpm/100).
    start_rpm : float, optional
        Where the sweep starts from the problem's initial attitude (default: the problem's own
        rpm when above ``max(rpms)``, else ``max(rpms)``); the start root is not reported.
    """
    from .setup import make_grid

    pb = problem
    ip = _as_interface(interface)
    if grid is None:
        kind = pb.grid_kind if pb.grid_kind in ("uniform", "graded") else "graded"
        grid = make_grid(pb.slider, int(nx or pb.nx), int(ny or pb.ny), kind)
    opts = {"spacing_floor": spacing_floor}
    for k in ("face_model", "n_sub", "shear_moment"):
        if hasattr(pb, k):
            opts[k] = getattr(pb, k)
    lv = sorted({float(r) for r in rpms}, reverse=True)
    if not lv or min(lv) <= 0:
        raise ValueError(f"rpms must be positive, got {list(rpms)!r}")
    rpm_case = pb.conditions.omega * 30.0 / math.pi
    if start_rpm is None:
        start_rpm = rpm_case if rpm_case > lv[0] else lv[0]
    cond = dataclasses.replace(pb.conditions, omega=max(lv[0], float(start_rpm)) * math.pi / 30.0)
    prob = _RpmProblem(pb.slider, grid, cond, pb.slip_model, ip, pb.suspension, added_height,
                       tol if tol is not None else min(pb.tolerance, 1e-7),
                       max_iterations or max(pb.max_iterations, 80), opts)
    a0 = initial or pb.initial
    x0 = np.array(a0.as_tuple()) / prob.xs
    with progress("rpm continuation", total=None, logger=log) as p:
        out = continuation(prob, lv, x0, arclength=arclength, max_steps=max_steps, ds=ds, ds_max=ds_max,
                           lam_start=float(start_rpm))
        p.step(f"{len(out.trace)} points, {len(out.folds)} fold(s), up to {out.max_roots()} root(s)")
    return out


__all__ = ["ContinuationResult", "ContinuationPoint", "ContinuationProblem", "Fold", "ScalarProblem",
           "continuation", "continuation_in_rpm"]
