"""Implicit Newmark-β time integration of ``M q̈ = f(q, q̇, t)`` (spec §9.1, Appendix B.7).

The slider equations of motion (spec §9.2, §9.3) are written as

.. math::  M\\,\\ddot q + f_{int}(q,\\dot q,t) = f_{ext}(t)
           \\quad\\Longleftrightarrow\\quad M\\,\\ddot q = f(q,\\dot q,t),
           \\qquad f = f_{ext} - f_{int},

where ``f`` is the *total generalized force* that a caller supplies (suspension, air bearing,
contact, adhesion, friction). The Newmark family advances :math:`(q_n, v_n, a_n)` by a step
:math:`h` with

.. math::
    q_{n+1} &= q_n + h v_n + h^2\\big[(\\tfrac12-\\beta)a_n + \\beta a_{n+1}\\big],\\\\
    v_{n+1} &= v_n + h\\big[(1-\\gamma)a_n + \\gamma a_{n+1}\\big],

and :math:`a_{n+1}` solves the implicit equilibrium :math:`R(q_{n+1}) = M a_{n+1} - f(q_{n+1},
v_{n+1}, t_{n+1}) = 0`. With :math:`q_{n+1}` as the unknown,

.. math::
    a_{n+1} = \\frac{q_{n+1}-q_n-h v_n}{\\beta h^2} - \\Big(\\frac{1}{2\\beta}-1\\Big)a_n,\\qquad
    \\frac{\\partial R}{\\partial q_{n+1}} = S = \\frac{M}{\\beta h^2} + \\frac{\\gamma}{\\beta h}C + K,

with :math:`K = -\\partial f/\\partial q`, :math:`C = -\\partial f/\\partial\\dot q`. The default
(spec §9.1 RECON) is the average-acceleration rule :math:`\\beta = 1/4, \\gamma = 1/2`:
second-order accurate, unconditionally stable and, for linear undamped systems, exactly
energy-conserving. :math:`\\gamma > 1/2` adds numerical damping (first order);
:math:`2\\beta \\ge \\gamma \\ge 1/2` is required for unconditional stability.

Per-step nonlinear solvers (``solver``):

* ``"newton"`` — full Newton with the tangent from ``tangent(q, v, t) -> (K, C)``, or, when no
  tangent is given, a forward-difference Jacobian of the residual (``n`` extra force evaluations
  per iteration).
* ``"quasi-newton"`` — for an expensive force callback (the air-bearing coupling of spec §9.1):
  the Newton matrix is formed *once per step* from ``tangent`` (an approximate stiffness/damping,
  e.g. the linearized air bearing) or, without it, from :math:`M/(\\beta h^2)` alone, and is then
  improved by Broyden's ("good") rank-one updates. One force evaluation per iteration.
* ``"fixed-point"`` — the same constant matrix without updates (a damped Picard iteration, the
  attitude fixed-point iteration of spec §9.1 RECON).

A step converges when the correction satisfies
:math:`e_k = \\max_i |\\Delta q_i| / (a_{tol,i} + r_{tol}\\max(|q_{n+1,i}|, |q_{n,i}|)) \\le 1`
(``stop="correction"``), or, with ``stop="contraction"``, when the error left *after* the
correction is within the tolerance by the observed contraction (Hairer & Wanner, *Solving ODEs II*,
§IV.8, the stopping rule of the simplified Newton iteration of implicit Runge–Kutta codes):

.. math:: \\frac{\\theta}{1-\\theta}\\,e_k \\le 1,\\qquad \\theta = \\max\\big(e_k/e_{k-1},
          \\theta_{recent}\\big) < 1,\\qquad e_k \\le e_{max},

with :math:`\\theta_{recent}` the largest contraction observed over the last
:data:`CONTRACTION_MEMORY` steps (so that one lucky ratio does not stop a poorly contracting
iteration) and ``e_max`` (``max_accepted_correction``) bounding the last correction, which the force
callback has not seen (a coupled film is then one correction behind the slider). A quasi-Newton
iteration with a good tangent contracts ~10²–10³× per iteration, so the iterate after the second
correction is already ~100× inside the tolerance and the confirming force evaluation is saved.
A step that does not converge in ``max_iter`` iterations (or produces non-finite values) is retried
as two half steps, recursively, at most ``max_halvings`` times; then
:class:`tfc.errors.ConvergenceError` is raised with the residual history of the last attempt.
"""
from __future__ import annotations

import collections
import logging
from dataclasses import dataclass
from typing import Callable, Optional, Sequence

import numpy as np

from ..errors import ConfigError, ConvergenceError, Problem
from ..progress import progress
from ..registry import did_you_mean

log = logging.getLogger(__name__)

ForceFn = Callable[[np.ndarray, np.ndarray, float], np.ndarray]
TangentFn = Callable[[np.ndarray, np.ndarray, float], tuple]

SOLVERS = ("newton", "quasi-newton", "fixed-point")

#: convergence tests of a step's iteration (see the module docstring)
STOPS = ("correction", "contraction")

#: steps whose observed contractions bound the next ones' (``stop="contraction"``)
CONTRACTION_MEMORY = 8


@dataclass(frozen=True)
class NewmarkParameters:
    """Newmark-β parameters and per-step solver controls (spec §9.1, B.7).

    Attributes
    ----------
    beta, gamma : float
        Newmark parameters; default average acceleration (1/4, 1/2). Validated:
        ``0 < beta <= 0.5``, ``0.5 <= gamma <= 1``, ``2 beta >= gamma`` (unconditional stability).
    solver : {"newton", "quasi-newton", "fixed-point"}
        Per-step nonlinear solver (see module docstring).
    rtol : float
        Relative tolerance on the Newton correction.
    atol : float or sequence of float
        Absolute tolerance on the correction, per DOF (SI units of each DOF, e.g. m and rad).
    max_iter : int
        Iterations per step before the step is subdivided.
    max_halvings : int
        Maximum recursion depth of step halving (the smallest step is ``h / 2**max_halvings``).
    fd_rel_step : float
        Relative perturbation of the forward-difference Jacobian (scaled by ``atol``/``|q|``).
    stop : {"correction", "contraction"}
        Convergence test: the last correction within the tolerance, or the error it leaves,
        estimated from the observed contraction (module docstring).
    max_accepted_correction : float
        ``stop="contraction"``: largest scaled correction :math:`e_k` that may end a step.
    """

    beta: float = 0.25
    gamma: float = 0.5
    solver: str = "newton"
    rtol: float = 1e-10
    atol: float | Sequence[float] = 1e-18
    max_iter: int = 30
    max_halvings: int = 8
    fd_rel_step: float = 1e-7
    stop: str = "correction"
    max_accepted_correction: float = 10.0

    def __post_init__(self) -> None:
        problems = []
        b, g = self.beta, self.gamma
        if not (np.isfinite(b) and 0.0 < b <= 0.5):
            problems.append(Problem("newmark.beta", "must satisfy 0 < beta <= 0.5", b))
        if not (np.isfinite(g) and 0.5 <= g <= 1.0):
            problems.append(Problem("newmark.gamma", "must satisfy 0.5 <= gamma <= 1", g))
        if not problems and 2.0 * b < g - 1e-14:
            problems.append(Problem("newmark.beta",
                                    f"2*beta >= gamma is required for unconditional stability "
                                    f"(beta={b}, gamma={g})", b))
        if self.solver not in SOLVERS:
            problems.append(Problem("newmark.solver", f"unknown solver {self.solver!r}"
                                    f"{did_you_mean(self.solver, SOLVERS)}; allowed: "
                                    f"{', '.join(SOLVERS)}", self.solver))
        if not (self.rtol > 0.0):
            problems.append(Problem("newmark.rtol", "must be > 0", self.rtol))
        if np.any(np.asarray(self.atol, dtype=float) < 0.0):
            problems.append(Problem("newmark.atol", "must be >= 0", self.atol))
        if int(self.max_iter) < 1:
            problems.append(Problem("newmark.max_iter", "must be >= 1", self.max_iter))
        if int(self.max_halvings) < 0:
            problems.append(Problem("newmark.max_halvings", "must be >= 0", self.max_halvings))
        if not (self.fd_rel_step > 0.0):
            problems.append(Problem("newmark.fd_rel_step", "must be > 0", self.fd_rel_step))
        if self.stop not in STOPS:
            problems.append(Problem("newmark.stop", f"unknown convergence test {self.stop!r}"
                                    f"{did_you_mean(self.stop, STOPS)}; allowed: {', '.join(STOPS)}", self.stop))
        if not (self.max_accepted_correction >= 1.0):
            problems.append(Problem("newmark.max_accepted_correction", "must be >= 1",
                                    self.max_accepted_correction))
        if problems:
            raise ConfigError(problems)


@dataclass
class StepInfo:
    """Diagnostics of one accepted (possibly subdivided) step."""

    iterations: int = 0
    force_evaluations: int = 0
    halvings: int = 0          # deepest subdivision level used in this step
    substeps: int = 1


@dataclass
class NewmarkResult:
    """Time history of a Newmark run: ``t`` (nt,), ``q``, ``v``, ``a`` (nt, ndof) in SI."""

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    iterations: np.ndarray        # per output step
    halvings: np.ndarray          # per output step
    force_evaluations: int
    parameters: NewmarkParameters

    def summary(self) -> dict:
        return {
            "steps": int(self.t.size - 1),
            "duration_s": float(self.t[-1] - self.t[0]),
            "mean_iterations_per_step": float(np.mean(self.iterations)) if self.iterations.size else 0.0,
            "max_iterations_per_step": int(np.max(self.iterations)) if self.iterations.size else 0,
            "subdivided_steps": int(np.count_nonzero(self.halvings)),
            "max_halvings": int(np.max(self.halvings)) if self.halvings.size else 0,
            "force_evaluations": int(self.force_evaluations),
            "beta": self.parameters.beta,
            "gamma": self.parameters.gamma,
            "solver": self.parameters.solver,
        }


class _StepFailed(Exception):
    def __init__(self, history: list, reason: str):
        super().__init__(reason)
        self.history, self.reason = history, reason


class NewmarkIntegrator:
    """Newmark-β integrator of ``M q̈ = force(q, q̇, t)``.

    Parameters
    ----------
    mass : (n, n) array_like
        Constant, symmetric positive-definite mass matrix (kg, kg m², ...).
    force : callable ``force(q, v, t) -> (n,)``
        Total generalized force :math:`f = f_{ext}(t) - f_{int}(q, \\dot q, t)`.
    tangent : callable ``tangent(q, v, t) -> (K, C)``, optional
        Stiffness :math:`K = -\\partial f/\\partial q` and damping :math:`C = -\\partial
        f/\\partial \\dot q` (``(n, n)`` each, or ``None`` for a zero block). Exact for
        ``"newton"``; an approximation is enough for ``"quasi-newton"``/``"fixed-point"``.
    params : NewmarkParameters
    """

    def __init__(self, mass, force: ForceFn, tangent: Optional[TangentFn] = None,
                 params: NewmarkParameters | None = None):
        m = np.atleast_2d(np.asarray(mass, dtype=float))
        if m.ndim != 2 or m.shape[0] != m.shape[1]:
            raise ConfigError(Problem("newmark.mass", f"must be a square matrix, got shape {m.shape}"))
        if not np.all(np.isfinite(m)) or not np.allclose(m, m.T, rtol=1e-12, atol=0.0):
            raise ConfigError(Problem("newmark.mass", "must be finite and symmetric"))
        try:
            np.linalg.cholesky(m)
        except np.linalg.LinAlgError:
            raise ConfigError(Problem("newmark.mass", "must be positive definite")) from None
        self.M = m
        self.n = m.shape[0]
        self.force = force
        self.tangent = tangent
        self.params = params or NewmarkParameters()
        atol = np.broadcast_to(np.asarray(self.params.atol, dtype=float), (self.n,))
        self._atol = atol.copy()
        self.force_evaluations = 0
        # contractions e_k/e_{k-1} observed in recent steps (stop="contraction")
        self._contractions: collections.deque = collections.deque(maxlen=CONTRACTION_MEMORY)

    # ---- helpers ------------------------------------------------------------------------
    def _f(self, q: np.ndarray, v: np.ndarray, t: float) -> np.ndarray:
        self.force_evaluations += 1
        f = np.asarray(self.force(q, v, t), dtype=float).reshape(self.n)
        return f

    def _newton_matrix(self, q, v, t, h) -> np.ndarray:
        b, g = self.params.beta, self.params.gamma
        s = self.M / (b * h * h)
        if self.tangent is not None:
            k, c = self.tangent(q, v, t)
            if k is not None:
                s = s + np.asarray(k, dtype=float).reshape(self.n, self.n)
            if c is not None:
                s = s + (g / (b * h)) * np.asarray(c, dtype=float).reshape(self.n, self.n)
        return s

    def initial_acceleration(self, q0, v0, t0: float) -> np.ndarray:
        """:math:`a_0 = M^{-1} f(q_0, v_0, t_0)` (equilibrium at the initial instant)."""
        q0 = np.asarray(q0, dtype=float).reshape(self.n)
        v0 = np.asarray(v0, dtype=float).reshape(self.n)
        return np.linalg.solve(self.M, self._f(q0, v0, t0))

    # ---- one step -----------------------------------------------------------------------
    def _attempt(self, t, q, v, a, h):
        p = self.params
        b, g = p.beta, p.gamma
        t1 = t + h
        q_pred = q + h * v + (0.5 - b) * h * h * a      # q_{n+1} with a_{n+1} = 0 contribution
        v_pred = v + (1.0 - g) * h * a

        def kin(q1):
            a1 = (q1 - q_pred) / (b * h * h)
            return a1, v_pred + g * h * a1

        # start from the constant-acceleration predictor (a_{n+1} = a_n)
        q1 = q_pred + b * h * h * a
        a1, v1 = kin(q1)
        history: list = []
        jac = None
        r = self.M @ a1 - self._f(q1, v1, t1)
        evals = 1
        if p.solver != "newton" or self.tangent is not None:
            # after the first evaluation: a tangent that depends on the evaluated state (the
            # contact cells at the new time) is then that of the new time, not of the last step
            jac = self._newton_matrix(q1, v1, t1, h)
        for it in range(1, p.max_iter + 1):
            if not np.all(np.isfinite(r)):
                raise _StepFailed(history, "non-finite residual")
            if p.solver == "newton":
                if self.tangent is not None:
                    if it > 1:
                        jac = self._newton_matrix(q1, v1, t1, h)
                else:
                    jac = self._fd_jacobian(q1, r, kin, t1)
                    evals += self.n
            try:
                dq = -np.linalg.solve(jac, r)
            except np.linalg.LinAlgError:
                raise _StepFailed(history, "singular Newton matrix") from None
            q1 = q1 + dq
            a1, v1 = kin(q1)
            scale = self._atol + p.rtol * np.maximum(np.abs(q1), np.abs(q))
            err = float(np.max(np.abs(dq) / np.where(scale > 0.0, scale, np.inf))) \
                if np.any(scale > 0.0) else float(np.max(np.abs(dq)))
            history.append(err)
            if not np.isfinite(err):
                raise _StepFailed(history, "non-finite correction")
            done = err <= 1.0
            if p.stop == "contraction":
                done = self._contracted(history) or done
            if done:
                return q1, v1, a1, it, evals
            r_new = self.M @ a1 - self._f(q1, v1, t1)
            evals += 1
            if p.solver == "quasi-newton":
                dr = r_new - r
                denom = float(dq @ dq)
                if denom > 0.0:
                    jac = jac + np.outer(dr - jac @ dq, dq) / denom
            r = r_new
        raise _StepFailed(history, f"no convergence in {p.max_iter} iterations")

    def _contracted(self, history: list) -> bool:
        """``stop="contraction"``: the error after the last correction, :math:`\\theta/(1-\\theta)\\,e_k`,
        within the tolerance (module docstring); records the observed contraction."""
        if len(history) < 2 or not history[-2] > 0.0:
            return False
        e = history[-1]
        ratio = e / history[-2]
        theta = max([ratio, *self._contractions])
        self._contractions.append(ratio)
        return e <= self.params.max_accepted_correction and theta < 1.0 and theta / (1.0 - theta) * e <= 1.0

    def _fd_jacobian(self, q1, r, kin, t1) -> np.ndarray:
        """Forward-difference Jacobian :math:`\\partial R/\\partial q_{n+1}` (n force evaluations)."""
        jac = np.empty((self.n, self.n))
        for j in range(self.n):
            dj = self.params.fd_rel_step * max(abs(q1[j]), self._atol[j] * 1e3, 1e-300)
            qp = q1.copy()
            qp[j] += dj
            ap, vp = kin(qp)
            jac[:, j] = ((self.M @ ap - self._f(qp, vp, t1)) - r) / dj
        return jac

    def on_accept(self) -> None:
        """Called after every accepted (sub)step; a coupled model commits its state here."""

    def on_reject(self) -> None:
        """Called after every failed (sub)step attempt, before the step is halved."""

    def step(self, t: float, q, v, a, h: float, _depth: int = 0):
        """Advance ``(q, v, a)`` from ``t`` to ``t + h`` (subdividing on failure).

        Returns
        -------
        q, v, a : ndarray
            State at ``t + h``.
        info : StepInfo
        """
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        a = np.asarray(a, dtype=float)
        try:
            q1, v1, a1, its, evals = self._attempt(t, q, v, a, h)
            self.on_accept()
            return q1, v1, a1, StepInfo(its, evals, _depth, 1)
        except _StepFailed as fail:
            self.on_reject()
            if _depth >= self.params.max_halvings:
                raise ConvergenceError(
                    f"Newmark step at t={t:.6e} s", fail.history,
                    f"{fail.reason}; step {h:.3e} s after {_depth} halvings "
                    f"(max_halvings={self.params.max_halvings})") from None
            log.debug("Newmark step t=%.6e h=%.3e failed (%s); halving", t, h, fail.reason)
            hh = 0.5 * h
            qm, vm, am, i1 = self.step(t, q, v, a, hh, _depth + 1)
            q2, v2, a2, i2 = self.step(t + hh, qm, vm, am, hh, _depth + 1)
            return q2, v2, a2, StepInfo(i1.iterations + i2.iterations,
                                        i1.force_evaluations + i2.force_evaluations,
                                        max(i1.halvings, i2.halvings),
                                        i1.substeps + i2.substeps)

    # ---- many steps ---------------------------------------------------------------------
    def integrate(self, q0, v0, t0: float, t_end: float, h: float,
                  callback: Optional[Callable[[float, np.ndarray, np.ndarray, np.ndarray], None]] = None
                  ) -> NewmarkResult:
        """Integrate from ``t0`` to ``t_end`` with the fixed output step ``h``.

        The number of steps is ``round((t_end - t0) / h)`` (it must divide the interval to
        within 1e-9 relative). ``callback(t, q, v, a)`` is called after every accepted step.
        """
        span = t_end - t0
        if not (h > 0.0 and np.isfinite(h)):
            raise ConfigError(Problem("newmark.step_s", "must be > 0", h))
        if not span > 0.0:
            raise ConfigError(Problem("newmark.duration_s", "must be > 0", span))
        nsteps = int(round(span / h))
        if nsteps < 1 or abs(nsteps * h - span) > 1e-9 * span:
            raise ConfigError(Problem("newmark.step_s",
                                      f"step {h!r} s does not divide the interval {span!r} s", h))
        h = span / nsteps
        q = np.asarray(q0, dtype=float).reshape(self.n).copy()
        v = np.asarray(v0, dtype=float).reshape(self.n).copy()
        evals0 = self.force_evaluations
        a = self.initial_acceleration(q, v, t0)
        T = t0 + h * np.arange(nsteps + 1)
        Q = np.empty((nsteps + 1, self.n))
        V = np.empty_like(Q)
        A = np.empty_like(Q)
        Q[0], V[0], A[0] = q, v, a
        its = np.zeros(nsteps, dtype=int)
        halv = np.zeros(nsteps, dtype=int)
        every = max(1, nsteps // 10)
        with progress("newmark", total=nsteps, logger=log) as prog:
            for k in range(nsteps):
                q, v, a, info = self.step(T[k], q, v, a, h)
                Q[k + 1], V[k + 1], A[k + 1] = q, v, a
                its[k], halv[k] = info.iterations, info.halvings
                if callback is not None:
                    callback(T[k + 1], q, v, a)
                if (k + 1) % every == 0:
                    prog.step(f"t={T[k + 1]:.4e} s", n=every)
        return NewmarkResult(T, Q, V, A, its, halv, self.force_evaluations - evals0, self.params)


def newmark_linear(mass, damping, stiffness, q0, v0, t0: float, t_end: float, h: float,
                   f_ext: Optional[Callable[[float], np.ndarray]] = None,
                   params: NewmarkParameters | None = None) -> NewmarkResult:
    """Newmark integration of the linear system :math:`M\\ddot q + C\\dot q + Kq = f_{ext}(t)`.

    Uses the exact tangent, so each step converges in one Newton correction (plus the
    confirming iteration).
    """
    M = np.atleast_2d(np.asarray(mass, dtype=float))
    C = np.atleast_2d(np.asarray(damping, dtype=float))
    K = np.atleast_2d(np.asarray(stiffness, dtype=float))
    n = M.shape[0]

    def force(q, v, t):
        f = -(K @ q) - (C @ v)
        if f_ext is not None:
            f = f + np.asarray(f_ext(t), dtype=float).reshape(n)
        return f

    pr = params or NewmarkParameters()
    if pr.solver != "newton":
        pr = NewmarkParameters(**{**pr.__dict__, "solver": "newton"})
    integ = NewmarkIntegrator(M, force, lambda q, v, t: (K, C), pr)
    return integ.integrate(q0, v0, t0, t_end, h)
