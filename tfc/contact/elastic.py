"""Elastic (–perfectly plastic) contact by influence coefficients (spec §4.2–§4.6).

The discrete contact problem (spec §4.2 eqs. 12–14, §4.4) is the bound-constrained quadratic program

.. math::

    \\min_{0\\le p_i\\le H} f(p) = \\tfrac12 p^TCp + h^Tp,\\qquad \\nabla f = Cp + h = g,

where :math:`h` is the undeformed gap (negative = overlap, rigid approach included), :math:`g` the
deformed gap, and the KKT conditions are the complementarity (14): :math:`g_i = 0` where
:math:`0<p_i<H`, :math:`g_i\\ge0` where :math:`p_i=0`, :math:`g_i\\le0` where :math:`p_i=H`.
Convergence is measured by the projected gradient,
:math:`\\|P(g)\\|_2 \\le \\mathrm{tol}\\,\\|Cp\\|_2` (spec §4.3 stopping rule with the
contact-set gap :math:`-h = Cp` as the scale, so that far-field gaps, e.g. the "infinite" gap around
a punch, do not loosen the test).

Solvers

* ``method="cg"`` — active-set conjugate gradients in the single-loop form of Polonsky & Keer
  (Wear 231 (1999) 206), spec §4.3: CG on the current contact set, negative pressures projected to 0,
  overlapping free nodes re-admitted (CG restarted), nodes at the hardness bound held fixed (RECON).
  Load control (given total load) adjusts the rigid approach every iteration as in Polonsky–Keer.
* ``method="gpcg"`` — Moré & Toraldo (SIAM J. Optim. 1 (1991) 93), spec §4.4: projected-gradient
  phase with Armijo back-tracking (μ1 = 0.01; stop when the active set repeats or the decrease falls
  below η2 = 0.25 of the best one), then CG on the free face (stop when the decrease falls below
  η1 = 0.1 of the best CG decrease) followed by a projected search along the CG step; back to the
  CG phase while the binding set equals the active set. Load control: secant iteration on the rigid
  approach around warm-started solves.

Precision: the convergence measure above is a *gap* residual; with it GPCG reached 9e-16 at 1024²
(Hertz, 11 iterations, measured), so the gap can be converged to round-off. The *pressure* is less
accurate: its error is the residual amplified by the condition number of C, which grows like the
grid size n = √N (≈ 10³ at 1024²), on top of the FFT round-off (≈ 1e-16·√log N per entry) and the
far-field cancellation of Love's sum (about log₁₀(r²/ab) digits, see :mod:`tfc.contact.influence`).
A relative pressure accuracy much better than ~1e-12 is therefore out of reach at 1024², and any
pressure-change criterion must be looser than that. (The often quoted "~1e-10 at 1024²" was not
confirmed with this measure; the discretisation error, ≈ 1e-6 in the Hertz force at 1024², is far
larger anyway.) The solvers raise :class:`ConvergenceError` when the residual stagnates.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np

from tfc.errors import ConfigError, ConvergenceError, Problem

from .influence import DenseOperator, FFTOperator, influence_matrix, symmetrized, tensor_cells
from ..threads import blas_limited

log = logging.getLogger(__name__)

MU1 = 0.01
ETA1 = 1e-4
ETA2 = 0.25


@dataclass
class ElasticContactResult:
    """Solution of the discrete contact problem (spec §4.2 outputs).

    Attributes
    ----------
    pressure : ndarray
        Contact pressure per cell (Pa), shape of the input gap.
    load : float
        Total load :math:`P = \\sum_i p_is_i` (N).
    area : float
        Real contact area :math:`\\sum_{p_i>0}s_i` (m²).
    gap : ndarray
        Deformed gap :math:`g = h + Cp` (m), ≥ 0 up to the tolerance (0 in contact).
    displacement : ndarray
        Combined surface displacement :math:`Cp` (m).
    moments : tuple of float
        :math:`(\\sum_i p_is_ix_i, \\sum_i p_is_iy_i)` (N·m) about the coordinate origin.
    iterations : int
        Outer iterations of the solver.
    matvecs : int
        Products with C (FFTs pairs), the cost measure.
    history : list of float
        Relative projected-gradient norm per iteration.
    approach : float
        Rigid approach added to the input gap (load control; 0 under displacement control), m.
    plastic_cells : int
        Cells at the hardness bound.
    """

    pressure: np.ndarray
    load: float
    area: float
    gap: np.ndarray
    displacement: np.ndarray
    moments: tuple[float, float]
    iterations: int
    matvecs: int
    history: list = field(default_factory=list)
    method: str = "gpcg"
    approach: float = 0.0
    plastic_cells: int = 0

    @property
    def contact_radius(self) -> float:
        """Equivalent radius :math:`\\sqrt{A/\\pi}` (m)."""
        return math.sqrt(self.area / math.pi)

    def summary(self) -> dict:
        return {"load_mN": self.load * 1e3, "area_um2": self.area * 1e12,
                "max_pressure_GPa": float(np.max(self.pressure, initial=0.0)) * 1e-9,
                "moment_x_uNm": self.moments[0] * 1e6, "moment_y_uNm": self.moments[1] * 1e6,
                "approach_nm": self.approach * 1e9, "iterations": self.iterations,
                "matvecs": self.matvecs, "plastic_cells": self.plastic_cells,
                "residual": self.history[-1] if self.history else 0.0, "method": self.method}


def _proj_grad(p, g, H):
    """Projected gradient: g on free nodes, min(g,0) at p=0, max(g,0) at p=H."""
    pg = np.where(p <= 0.0, np.minimum(g, 0.0), g)
    if H is not None:
        pg = np.where(p >= H, np.maximum(g, 0.0), pg)
    return pg


def _dot(a, b) -> float:
    """Inner product without BLAS (einsum's own loop: immune to BLAS thread over-subscription)."""
    return float(np.einsum("i,i->", np.ravel(a), np.ravel(b)))


def _norm(a) -> float:
    a = np.ravel(a)
    return math.sqrt(float(np.einsum("i,i->", a, a)))


def _stagnation(history, tol, what="GPCG", window=40):
    if len(history) > 2 * window and min(history[-window:]) >= 0.999 * min(history[:-window]):
        raise ConvergenceError(what, history, f"stagnated at {min(history):.3g} above tol={tol:g} "
                                              f"(double-precision round-off limit?)")


def _clip(p, H):
    np.maximum(p, 0.0, out=p)
    if H is not None:
        np.minimum(p, H, out=p)
    return p


# --------------------------------------------------------------------------------------------------
# active-set CG (Polonsky–Keer)


def solve_cg(op, h: np.ndarray, H: float | None = None, *, load: float | None = None,
             weights=None, p0=None, tol: float = 1e-8, max_iter: int = 10000):
    """Active-set CG (Polonsky & Keer 1999; spec §4.3). Returns ``(p, u, approach, it, matvecs, history)``.

    Under load control (``load`` given, total ``sum(weights * p) = load``) the deformed gap's mean over
    the contact set is removed each iteration (the rigid approach) and the pressure is rescaled to
    the load, as in Polonsky–Keer's algorithm.
    """
    w = 1.0 if weights is None else weights
    shape = h.shape
    p = np.zeros(shape) if p0 is None else _clip(np.array(p0, dtype=float), H)
    lc = load is not None
    if lc:
        if p0 is None or not np.any(p > 0):
            # start: uniform pressure on the overlap (or the lowest points)
            mask = h <= np.quantile(h, 0.01) if not np.any(h < 0) else h < 0
            p = np.where(mask, 1.0, 0.0)
        p *= load / np.sum(w * p)
        scale = _norm(h - h.mean())
    else:
        scale = _norm(h)
        if p0 is None:
            p = np.where(h < 0, 0.0, 0.0)
    scale = scale if scale > 0 else 1.0
    u = op(p)
    mv = 1
    t = np.zeros(shape)
    G_old = 1.0
    delta = 0.0
    history: list[float] = []
    approach = 0.0
    for it in range(1, max_iter + 1):
        g = u + h
        if p0 is None and it == 1 and not lc:
            # initial contact set: geometric overlap (spec §4.3 step 1)
            Ic = h < 0
        else:
            Ic = p > 0
            if H is not None:
                Ic &= p < H
        if lc:
            if not np.any(Ic):
                Ic = p > 0
            gbar = float(np.mean(g[Ic]))
            g = g - gbar
            approach = gbar
        pg = _proj_grad(p, g, H)
        if not lc and p0 is None and it == 1:
            pg = np.where(Ic, g, pg)
        res = _norm(pg) / max(_norm(u), scale * 1e-300, 1e-300) \
            if it > 1 else _norm(pg) / scale
        history.append(res)
        if res <= tol and it > 1:
            return p, u, approach if lc else 0.0, it - 1, mv, history
        _stagnation(history, tol, "active-set CG", window=200)
        G = float(np.sum(g[Ic] ** 2))
        if G == 0.0:
            if res <= tol:
                return p, u, approach if lc else 0.0, it - 1, mv, history
        t = np.where(Ic, g + (delta * G / G_old) * t, 0.0)
        G_old = G if G > 0 else 1.0
        r_raw = op(t)
        mv += 1
        r = r_raw - float(np.mean(r_raw[Ic])) if lc else r_raw
        rt = float(np.sum(r[Ic] * t[Ic]))
        if rt <= 0.0:
            raise ConvergenceError("active-set CG", history, "non-positive curvature t^T C t")
        tau = float(np.sum(g[Ic] * t[Ic])) / rt
        p_new = p - tau * t
        p_new[~Ic] = p[~Ic]
        neg = p_new < 0.0
        p_new[neg] = 0.0
        # overlap at zero-pressure nodes: re-admit and restart CG (Polonsky–Keer step 6)
        ol = (p_new <= 0.0) & (g < 0.0) & ~Ic
        if H is not None:
            # nodes at the hardness bound whose gap opens are released
            rel = (p >= H) & (g > 0.0)
            p_new[rel] = np.maximum(H - tau * g[rel], 0.0)
            ol |= rel
        if np.any(ol):
            delta = 0.0
            m0 = ol & (p_new <= 0)
            p_new[m0] = -tau * g[m0]
        else:
            delta = 1.0
        if H is not None:
            np.minimum(p_new, H, out=p_new)
        rescale = 1.0
        if lc:
            tot = float(np.sum(w * p_new))
            if tot <= 0:
                raise ConvergenceError("active-set CG", history, "pressure vanished under load control")
            rescale = load / tot
            p_new *= rescale
        if np.any(neg) or np.any(ol) or (H is not None and np.any(p_new >= H)):
            p = p_new
            u = op(p)
            mv += 1
        else:
            # p_new = s·(p − τ t) exactly (no projection this step), so by linearity
            # u_new = s·(u − τ C t): one product per iteration, also under load control
            p = p_new
            u = rescale * (u - tau * r_raw)
    raise ConvergenceError("active-set CG", history, f"max_iter={max_iter} reached (tol={tol:g})")


# --------------------------------------------------------------------------------------------------
# GPCG (Moré–Toraldo)


def solve_gpcg(op, h: np.ndarray, H: float | None = None, *, p0=None, tol: float = 1e-8,
               max_iter: int = 10000, max_gp: int = 50, scale: float | None = None):
    """GPCG (Moré & Toraldo 1991; spec §4.4). Returns ``(p, u, it, matvecs, history)``.

    Displacement control: minimises :math:`\\tfrac12p^TCp + h^Tp` on :math:`[0,H]^n`.
    """
    shape = h.shape
    if p0 is None:
        p = np.zeros(shape)
    else:
        p = _clip(np.array(p0, dtype=float), H)
    scale = _norm(h) if scale is None else scale
    scale = scale if scale > 0 else 1.0
    Hb = math.inf if H is None else H
    lam = getattr(op, "max_eigenvalue", None) or 1.0
    u = op(p)
    mv = 1
    g = u + h
    f = 0.5 * _dot(p, u) + _dot(h, p)
    history: list[float] = []
    alpha = 1.0 / lam
    if p0 is None:
        # start from the geometric overlap set (spec §4.4): one Cauchy step on the overlap
        d = np.where(h < 0, -h, 0.0)
        Cd = op(d)
        mv += 1
        dCd = _dot(d, Cd)
        if dCd > 0:
            a = _dot(d, d) / dCd          # exact line minimum along d from p = 0
            p = _clip(a * d, H)
            u = op(p)
            mv += 1
            g = u + h
            f = 0.5 * _dot(p, u) + _dot(h, p)

    def active(p):
        a = p <= 0.0
        if H is not None:
            a |= p >= Hb
        return a

    def binding(p, g):
        b = (p <= 0.0) & (g > 0.0)
        if H is not None:
            b |= (p >= Hb) & (g < 0.0)
        return b

    it = 0
    while it < max_iter:
        pg = _proj_grad(p, g, H)
        res = _norm(pg) / max(_norm(u), 1e-300)
        history.append(res)
        if res <= tol:
            return p, u, it, mv, history
        _stagnation(history, tol)
        it += 1
        # ---- gradient-projection phase
        A_old = active(p)
        best = 0.0
        for _ in range(max_gp):
            s_dir = -pg
            a = alpha
            for _bt in range(60):
                pn = _clip(p + a * s_dir, H)
                un = op(pn)
                mv += 1
                st = pn - p
                gs = _dot(g, st)
                # decrease from differences: f(p+s) - f(p) = g·s + ½ s·(C s), no cancellation vs f
                df = gs + 0.5 * _dot(st, un - u)
                fn = f + df
                if df <= MU1 * gs:
                    break
                a *= 0.5
            else:
                raise ConvergenceError("GPCG", history, "projected search failed")
            dec = f - fn
            s_vec = st
            gn = un + h
            y = gn - g
            sy = _dot(s_vec, y)
            alpha = _dot(s_vec, s_vec) / sy if sy > 0 else 1.0 / lam
            p, u, g, f = pn, un, gn, fn
            pg = _proj_grad(p, g, H)
            A_new = active(p)
            if np.array_equal(A_new, A_old) or dec <= ETA2 * best:
                break
            best = max(best, dec)
            A_old = A_new
        # ---- CG phase(s) on the free face
        while True:
            free = ~active(p)
            if not np.any(free):
                break
            r = np.where(free, -g, 0.0)
            rr = _dot(r, r)
            if rr == 0.0:
                break
            d = r.copy()
            wv = np.zeros(shape)
            Cw = np.zeros(shape)
            best_cg = 0.0
            target = (tol * _norm(u) * 0.1) ** 2
            for _cg in range(max(10, int(free.sum()))):
                Cd_full = op(d)
                mv += 1
                Cd = np.where(free, Cd_full, 0.0)
                dCd = _dot(d, Cd)
                if dCd <= 0:
                    break
                a = rr / dCd
                wv += a * d
                Cw += a * Cd_full
                r -= a * Cd
                dec_cg = 0.5 * a * rr
                rr_new = _dot(r, r)
                if dec_cg <= ETA1 * best_cg or rr_new <= target:
                    break
                best_cg = max(best_cg, dec_cg)
                d = r + (rr_new / rr) * d
                rr = rr_new
            # projected search along the CG step
            b = 1.0
            for _bt in range(60):
                pn = p + b * wv
                inside = bool(np.all(pn >= 0.0)) and (H is None or bool(np.all(pn <= Hb)))
                if inside:
                    un = u + b * Cw
                else:
                    _clip(pn, H)
                    un = op(pn)
                    mv += 1
                st = pn - p
                gs = _dot(g, st)
                df = gs + 0.5 * _dot(st, un - u)
                fn = f + df
                if df <= MU1 * gs:
                    break
                b *= 0.5
            else:
                break
            p, u, f = pn, un, fn
            g = u + h
            pg = _proj_grad(p, g, H)
            res = _norm(pg) / max(_norm(u), 1e-300)
            if res <= tol:
                break
            if not np.array_equal(binding(p, g), active(p)):
                break
            history.append(res)
            it += 1
            if it >= max_iter:
                break
            _stagnation(history, tol)
    raise ConvergenceError("GPCG", history, f"max_iter={max_iter} reached (tol={tol:g})")


def _solve_load_gpcg(op, h, H, load, w, tol, max_iter):
    """Load control for GPCG: secant iteration on the rigid approach δ, gap h − δ, warm starts."""
    def run(delta, p0):
        p, u, it, mv, hist = solve_gpcg(op, h - delta, H, p0=p0, tol=tol, max_iter=max_iter,
                                        scale=_norm(h - h.mean()) or 1.0)
        return p, u, float(np.sum(w * p)), it, mv, hist
    # first approach: the overlap of the input gap, or a small fraction of the topography range
    hmin = float(np.min(h))
    dA = -hmin if hmin < 0 else hmin + 1e-3 * (float(np.ptp(h)) or 1e-9)
    hist_all: list[float] = []
    its = mvs = 0
    pA, uA, WA, it, mv, hh = run(dA, None)
    its += it; mvs += mv; hist_all += hh
    dB = dA * (load / WA) ** (2.0 / 3.0) if WA > 0 else 2.0 * dA + float(np.ptp(h)) * 0.01
    pB, uB, WB, it, mv, hh = run(dB, pA)
    its += it; mvs += mv; hist_all += hh
    for _ in range(60):
        if abs(WB - load) <= max(tol, 1e-12) * 10 * load:
            return pB, uB, dB, its, mvs, hist_all
        if WB == WA:
            break
        dC = dB + (load - WB) * (dB - dA) / (WB - WA)
        if dC <= 0:
            dC = 0.5 * dB
        dA, WA, pA = dB, WB, pB
        dB = dC
        pB, uB, WB, it, mv, hh = run(dB, pA)
        its += it; mvs += mv; hist_all += hh
    raise ConvergenceError("GPCG load control", hist_all, f"load {WB:g} N vs target {load:g} N")


# --------------------------------------------------------------------------------------------------
# public API


def _finish(p, u, h_eff, weights, xs, ys, it, mv, hist, method, approach, H) -> ElasticContactResult:
    w = weights if np.ndim(weights) else np.full(p.shape, float(weights))
    F = p * w
    load = float(np.sum(F))
    area = float(np.sum(np.where(p > 0, w, 0.0)))
    gap = u + h_eff
    mom = (float(np.sum(F * xs)), float(np.sum(F * ys)))
    npl = int(np.count_nonzero(p >= H)) if H is not None else 0
    return ElasticContactResult(p, load, area, gap, u, mom, it, mv, hist, method, approach, npl)


#: Solver choices; ``"auto"`` is the one measured fastest (:func:`_resolve_method`).
METHODS = ("auto", "cg", "gpcg")


def _resolve_method(method: str) -> str:
    """``"auto"`` → active-set CG.

    Measured (FFT products to tol = 1e-8, non-periodic, rough self-affine surface at 5 % contact
    and a Hertz punch, 256² and 512²): under load control CG needs 89/252 products against GPCG's
    646/925 on the rough surface (GPCG's secant loop on the approach repeats whole solves) and
    23/31 against 59/103 on Hertz; under displacement control CG needs 94/136 against 101/163
    (rough) and 15/23 against 10/25 (Hertz), with less work per product. GPCG stays available.
    """
    return "cg" if method == "auto" else method


def _check(method, H, tol, max_iter, load):
    problems = []
    if method not in METHODS:
        problems.append(Problem("contact.method", "allowed: " + ", ".join(map(repr, METHODS)), method))
    if H is not None and not (H > 0):
        problems.append(Problem("contact.hardness", "must be > 0 (Pa) or None", H))
    if not (tol > 0):
        problems.append(Problem("contact.tol", "must be > 0", tol))
    if not (max_iter >= 1):
        problems.append(Problem("contact.max_iter", "must be >= 1", max_iter))
    if load is not None and not (load > 0):
        problems.append(Problem("contact.load", "must be > 0 (N)", load))
    if problems:
        raise ConfigError(problems)


@blas_limited
def elastic_contact(gap, dx: float, dy: float, E_star: float, H: float | None = None,
                    method: str = "auto", periodic: bool = False, tol: float = 1e-8,
                    max_iter: int = 10000, load: float | None = None, p0=None, x=None, y=None,
                    operator: FFTOperator | None = None) -> ElasticContactResult:
    """Contact of a rigid profile and an elastic half-space on a uniform grid (spec §4.2–§4.5).

    Parameters
    ----------
    gap : ndarray, shape (M, N)
        Undeformed gap per cell (m), negative = geometric overlap (spec §4.2).
    dx, dy : float
        Cell sizes (m).
    E_star : float
        Composite modulus :math:`1/E^*=\\sum(1-\\nu^2)/E` (Pa), used as :math:`C=c/(\\pi E^*)`.
    H : float, optional
        Hardness bound :math:`p \\le H` (Pa).
    method : {"auto", "cg", "gpcg"}
        Active-set CG (spec §4.3) or GPCG (spec §4.4); ``"auto"`` (default) is the faster one as
        measured (:func:`_resolve_method`: CG).
    periodic : bool
        Periodic half-space (requires ``load``: the mean mode is undetermined otherwise).
    tol : float
        Relative projected-gradient tolerance (≳1e-10 in double precision at 1024²).
    max_iter : int
        Iteration cap; :class:`ConvergenceError` beyond.
    load : float, optional
        Total load (N) for load control; the rigid approach is then part of the solution and is
        returned as ``approach`` (gap used: ``gap - approach``).
    p0 : ndarray, optional
        Initial pressure (warm start).
    x, y : ndarray, optional
        Cell-centre coordinates along each axis for the moments (default ``i*dx``, ``j*dy``).
    operator : FFTOperator, optional
        Reuse a prebuilt operator (cached kernel FFT) of the same grid.
    """
    h = np.asarray(gap, dtype=float)
    _check(method, H, tol, max_iter, load)
    method = _resolve_method(method)
    if h.ndim != 2 or not np.all(np.isfinite(h)):
        raise ConfigError([Problem("contact.gap", "must be a finite 2-D array", getattr(h, "shape", None))])
    if periodic and load is None:
        raise ConfigError([Problem("contact.load", "periodic contact needs load control (total load)", None)])
    op = operator or FFTOperator(h.shape, dx, dy, E_star, periodic=periodic)
    s = dx * dy
    xs = (np.arange(h.shape[0]) * dx if x is None else np.asarray(x, float))[:, None] * np.ones(h.shape)
    ys = (np.arange(h.shape[1]) * dy if y is None else np.asarray(y, float))[None, :] * np.ones(h.shape)
    if periodic and method == "gpcg":
        # the periodic compliance is singular in the mean mode, so the box-constrained energy is
        # unbounded; load control by Polonsky–Keer's CG determines the mean (rigid approach) exactly
        log.info("periodic contact: load control uses the active-set CG (Polonsky–Keer)")
        method = "cg"
    if load is not None:
        if method == "cg":
            p, u, appr, it, mv, hist = solve_cg(op, h, H, load=load / s, weights=1.0, p0=p0, tol=tol,
                                               max_iter=max_iter)
        else:
            p, u, appr, it, mv, hist = _solve_load_gpcg(op, h, H, load / s, 1.0, tol, max_iter)
        h_eff = h - appr
    else:
        appr = 0.0
        h_eff = h
        if method == "cg":
            p, u, _, it, mv, hist = solve_cg(op, h, H, p0=p0, tol=tol, max_iter=max_iter)
        else:
            p, u, it, mv, hist = solve_gpcg(op, h, H, p0=p0, tol=tol, max_iter=max_iter)
    log.debug("elastic contact (%s): %d iterations, %d matvecs, residual %.3e", method, it, mv,
              hist[-1] if hist else 0.0)
    return _finish(p, u, h_eff, s, xs, ys, it, mv, hist, method, appr, H)


@blas_limited
def elastic_contact_nonuniform(gap, x_nodes, y_nodes, E_star: float, H: float | None = None,
                               method: str = "auto", tol: float = 1e-8,
                               max_iter: int = 10000) -> ElasticContactResult:
    """Contact on a non-uniform tensor grid with the symmetrised matrix (spec §4.6).

    Each node owns its control volume (half cells on the outline, ``ABSGrid`` convention). The dense
    :math:`C` is built from Love's formula, symmetrised to :math:`C'=(SC+(SC)^T)/2`, :math:`h'=Sh`
    (S = diag of cell areas) and minimised on :math:`[0,H]` by GPCG or active-set CG. Dense cost
    :math:`O(n^2)` memory: intended for contact patches of up to a few thousand cells.

    Parameters
    ----------
    gap : ndarray, shape (nx, ny)
        Undeformed gap at the nodes (m).
    x_nodes, y_nodes : ndarray
        Node coordinates (m), strictly increasing.
    """
    h = np.asarray(gap, dtype=float)
    _check(method, H, tol, max_iter, None)
    method = _resolve_method(method)
    x_nodes = np.asarray(x_nodes, float)
    y_nodes = np.asarray(y_nodes, float)
    if h.shape != (x_nodes.size, y_nodes.size):
        raise ConfigError([Problem("contact.gap", "shape must be (len(x), len(y))", h.shape)])
    if np.any(np.diff(x_nodes) <= 0) or np.any(np.diff(y_nodes) <= 0):
        raise ConfigError([Problem("contact.grid", "node coordinates must increase strictly", None)])
    xn, yn, xc, yc, hx, hy, area = tensor_cells(x_nodes, y_nodes)
    C = influence_matrix(xc, yc, hx, hy, E_star, xn, yn)
    Cs, hs = symmetrized(C, area, h.ravel())
    hs = hs.reshape(h.shape)
    opf = DenseOperator(Cs, h.shape)
    if method == "cg":
        p, _, _, it, mv, hist = solve_cg(opf, hs, H, tol=tol, max_iter=max_iter)
    else:
        p, _, it, mv, hist = solve_gpcg(opf, hs, H, tol=tol, max_iter=max_iter)
    u = (C @ p.ravel()).reshape(h.shape)
    return _finish(p, u, h, area.reshape(h.shape), xn.reshape(h.shape), yn.reshape(h.shape), it, mv,
                   hist, method, 0.0, H)
