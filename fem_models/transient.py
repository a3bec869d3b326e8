"""Transient heat conduction in the slider body: heater steps, pulses and sinusoids (issue 16).

The semi-discrete Galerkin Q1 system of :mod:`fem_models.conduction` with its capacity term,

.. math::

    C\\,\\dot\\theta + K\\,\\theta = f_0 + P(t)\\,s,\\qquad
    C = \\int \\rho c_p\\,\\phi_a\\phi_b\\,dV,\\quad
    K = K_{vol} + \\textstyle\\sum_f h_f M_f + M_{abs}[h_{abs}],

for the temperature rise :math:`\\theta = T - T_a`, with :math:`\\rho c_p` per material
(:mod:`fem_models.materials`), the ABS Robin term and its load :math:`f_0 = f_{robin} + f_{src}`
from an :class:`~fem_models.AbsLoad` (the coupled equilibrium's, frozen, or replaced at the store
times for ``coupling = "quasi-static"``), and the unit-power heater vector :math:`s`.

Time stepping (variable step :math:`\\Delta t_n`, ratio :math:`\\omega = \\Delta t_n/\\Delta t_{n-1}`):

* backward Euler (order 1, L-stable): :math:`(C/\\Delta t + K)\\theta^{n+1} = C\\theta^n/\\Delta t + f^{n+1}`;
* BDF2 (order 2, L-stable; variable-step coefficients
  :math:`a = \\frac{1+2\\omega}{1+\\omega},\\ b = 1+\\omega,\\ c = \\frac{\\omega^2}{1+\\omega}`):
  :math:`(aC/\\Delta t + K)\\theta^{n+1} = C(b\\theta^n - c\\theta^{n-1})/\\Delta t + f^{n+1}`,
  started (and restarted at every power jump) by one backward-Euler step;
* Crank–Nicolson (order 2, A-stable):
  :math:`(C/\\Delta t + K/2)\\theta^{n+1} = C\\theta^n/\\Delta t + (r^n + f^{n+1})/2` with the rate
  :math:`r^n = f^n - K\\theta^n` (taken at :math:`t_n^+` after a power jump or an operator change).

Adaptive steps over decades of time: the local error is estimated from the difference between
the step's solution and the polynomial extrapolation of the previous ones (Milne's device:
:math:`\\|\\theta^{n+1}-\\theta^{n+1}_{pred}\\|_\\infty\\,c/(1+c)` with :math:`c` the scheme's error
constant relative to the predictor's: 1 for BE, 2/9 for BDF2, 1/12 for CN), relative to the
largest temperature rise; the step is rejected above ``tolerance`` and the next one is
:math:`\\Delta t\\,\\min(g, \\max(0.2, 0.9\\,(tol/err)^{1/(p+1)}))`. The stepper lands on every
power jump and every store time.

Linear solves: preconditioned CG on :math:`\\alpha C + \\gamma K` for the step's increment,
started from the predictor's (the extrapolation of the previous states), to a relative residual
``solver_tol``. The preconditioner is built once per bin of :math:`\\alpha/\\gamma` (factor 2
wide) and reused by every step whose coefficient falls in it (the operators of one bin are
spectrally equivalent within 2): for small bodies the sparse LU of the bin's operator; for large
ones a V-cycle whose coarse levels are the Ruge–Stüben hierarchy of the bin's vertex-quadrature
surrogate :math:`K_s + r\\,\\mathrm{diag}(C)` (as :class:`fem_models.elasticity.AMGSolver`; sparse
LU on the coarsest level) and whose fine level smooths with the step's operator itself
(:class:`_SurrogateVCycle`), which removes the surrogate's mismatch with the consistent capacity
and the Galerkin conduction matrix.

Energy audit (at every step). Testing the step equation with :math:`v\\equiv1` removes the
conduction term (:math:`\\mathbf 1^TK_{vol} = 0`), so each step satisfies
:math:`\\Delta E_{stored} = \\Delta E_{in} - \\Delta E_{out}` with
:math:`E_{stored} = \\mathbf 1^T C(\\theta - \\theta^0)` and the heater, surface-source and
boundary energies integrated by the scheme's own quadrature (BE: right rectangle; CN: trapezoid;
BDF2: :math:`\\Delta E^{n+1} = (\\Delta t\\,\\dot E^{n+1} + c\\,\\Delta E^n)/a`, exact for a
constant power). The boundary heat is :math:`\\int h(T - T_\\infty)\\,dA` with the assembly
quadrature (:meth:`fem_models.conduction.ConductionOperators.boundary_losses`), computed apart
from :math:`K`; the audit's error is the linear-solver residual.

Thermoelastic response (quasi-static, spec §7.8 model): the elastic solve of
:class:`fem_models.SliderBody` on :math:`\\theta(t)` at each store time, and at every step the
protrusion at given ABS points by adjoint functionals :math:`g = -C_{el}^T A^{-1} e_z` (one elastic
solve per point, then a dot product per step). Inertia is left out: the slowest elastic
eigenperiod of the slider (:math:`\\sim 2L\\sqrt{\\rho/E}\\approx 0.2\\ \\mu s`) is two to three decades
below the thermal time constants (docs/heater_response.md).
"""
from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

import numpy as np
import scipy.sparse as sp

from tfc.errors import ConfigError, ConvergenceError, Problem

from .sampling import AbsLoad
from .waveforms import Waveform

__all__ = ["SCHEMES", "StepControl", "HeatSystem", "TransientResult", "integrate", "BodyTransient",
           "capacity_per_element"]

log = logging.getLogger(__name__)

#: Time schemes and their order.
SCHEMES = {"backward-euler": 1, "bdf2": 2, "crank-nicolson": 2}
_ERROR_CONSTANT = {"backward-euler": 1.0, "bdf2": 2.0 / 9.0, "crank-nicolson": 1.0 / 12.0}


@dataclass(frozen=True)
class StepControl:
    """Time-step control (SI).

    Attributes
    ----------
    t_end : float
        End time, s.
    dt_initial : float
        First step and the step after every power jump, s.
    dt_max : float
        Largest step, s.
    tolerance : float
        Relative local error per step (adaptive); ignored when ``adaptive`` is False.
    adaptive : bool
        False: constant steps ``dt_initial`` (landing on jumps and store times).
    max_growth : float
        Largest step ratio.
    store_times : tuple of float
        Times at which the whole temperature field is kept (the stepper lands on them).
    solver_tol : float
        Relative residual of the CG solves of the step increments (default 1e-9). The per-step
        energy audit's error is this residual (measured ~1e-10 at 1e-9, against the 1e-6 asked);
        the algebraic error of an increment (~1e-9 of it, measured on the femto body) lies six
        decades below the local error allowed per step (``tolerance`` 1e-4 of the largest rise).
    max_steps : int
    """

    t_end: float
    dt_initial: float = 1e-7
    dt_max: float = float("inf")
    tolerance: float = 1e-3
    adaptive: bool = True
    max_growth: float = 2.0
    store_times: tuple = ()
    solver_tol: float = 1e-9
    max_steps: int = 200000

    def __post_init__(self) -> None:
        p: list[Problem] = []
        if not (np.isfinite(self.t_end) and self.t_end > 0):
            p.append(Problem("transient.t_end", "must be a finite time > 0 s", self.t_end))
        if not (np.isfinite(self.dt_initial) and 0 < self.dt_initial):
            p.append(Problem("transient.dt_initial", "must be a finite time > 0 s", self.dt_initial))
        if not self.dt_max > 0:
            p.append(Problem("transient.dt_max", "must be > 0 s", self.dt_max))
        if not (0 < self.tolerance < 1):
            p.append(Problem("transient.tolerance", "must lie in (0, 1)", self.tolerance))
        if not self.max_growth > 1:
            p.append(Problem("transient.max_growth", "must be > 1", self.max_growth))
        st = np.asarray(self.store_times, float)
        if st.size and not (np.all(np.isfinite(st)) and st.min() >= 0):
            p.append(Problem("transient.store_times", "must be finite times >= 0 s", list(st)))
        if p:
            raise ConfigError(p)


@dataclass(eq=False)
class HeatSystem:
    """:math:`C\\dot\\theta + K\\theta = f_0 + P(t)s` with its energy functionals.

    Attributes
    ----------
    C, K : csr_matrix
        Capacity and conduction matrices.
    f0 : ndarray
        Power-independent load (ABS sink and surface source), W.
    s : ndarray
        Unit-power heater vector (1ᵀs = 1).
    C_diag, K_surrogate :
        Row-sum lumped capacity and the vertex-quadrature conduction surrogate (for AMG).
    losses : dict
        name → (w, c): heat leaving through that boundary, W = w·θ − c.
    source_W : float
        Surface-source power into the body, W.
    order : ndarray of int, optional
        Fill-reducing node order for the sparse LU of small systems.
    """

    C: sp.csr_matrix
    K: sp.csr_matrix
    f0: np.ndarray
    s: np.ndarray
    C_diag: np.ndarray
    K_surrogate: sp.csr_matrix
    losses: dict
    source_W: float = 0.0
    order: np.ndarray | None = None

    def loss_rates(self, theta: np.ndarray) -> dict[str, float]:
        return {k: float(w @ theta - c) for k, (w, c) in self.losses.items()}


@dataclass(eq=False)
class TransientResult:
    """Time history of one transient run (SI).

    Attributes
    ----------
    time, power, dt : ndarray (m,)
        Accepted step times (first entry: the initial state), heater power P(t) at them (W), the
        step that ended there (s; 0 for the initial state).
    probes : dict
        name → ndarray (m,) of the linear functionals given to :func:`integrate`.
    energy : dict
        Cumulative ``heater_J``, ``source_J``, ``stored_J``, ``boundary_J`` and ``loss_<face>_J``
        (m,), and per step ``balance_error`` (relative to the step's gross heat flow) and
        ``cumulative_error`` (relative to the gross energy so far).
    stored : dict
        store time → temperature rise field θ (the initial state and the end are always kept).
    steps, rejected : int
    cg_iterations : int
        Total CG iterations.
    amg_setups : int
        AMG hierarchies built.
    wall_s : float
    """

    time: np.ndarray
    power: np.ndarray
    dt: np.ndarray
    probes: dict
    energy: dict
    stored: dict
    scheme: str
    steps: int
    rejected: int
    cg_iterations: int
    amg_setups: int
    wall_s: float
    updates: list = field(default_factory=list)

    @property
    def final(self) -> np.ndarray:
        return self.stored[max(self.stored)]

    def summary(self) -> dict[str, Any]:
        e = self.energy
        return {"scheme": self.scheme, "steps": self.steps, "rejected_steps": self.rejected,
                "t_end_s": float(self.time[-1]), "smallest_step_s": float(self.dt[1:].min()),
                "largest_step_s": float(self.dt[1:].max()), "cg_iterations": self.cg_iterations,
                "amg_setups": self.amg_setups, "heater_energy_J": float(e["heater_J"][-1]),
                "stored_energy_J": float(e["stored_J"][-1]), "boundary_energy_J": float(e["boundary_J"][-1]),
                "max_step_balance_error": float(np.max(e["balance_error"])),
                "max_cumulative_balance_error": float(np.max(e["cumulative_error"])),
                "abs_updates": len(self.updates), "wall_s": self.wall_s}


class _SurrogateVCycle:
    """Symmetric V(1,1)-cycle for :math:`A = \\gamma(K + rC)` whose fine level is ``A`` itself and
    whose coarse levels are the Ruge–Stüben hierarchy of the bin's surrogate
    :math:`K_s + r_{bin}\\,\\mathrm{diag}(C)` (see :class:`_Solvers`).

    Smoothing with the operator itself (one forward Gauss–Seidel sweep before the coarse
    correction, one backward after: the cycle is symmetric, so it preconditions CG) removes the
    mismatch between the surrogate and the Galerkin matrices at the fine level, the consistent
    capacity's above all (:math:`\\mathrm{diag}(C)^{-1}C` has eigenvalues down to 1/27 on Q1
    hexahedra). Measured on the femto body (55k nodes): 0.56x the CG iterations of the
    surrogate's own pyamg cycle and 0.48x its time per solve.
    The coarse levels see the surrogate's spectrum, spectrally equivalent within the bin's
    factor; the coarsest is solved by sparse LU.
    """

    def __init__(self, surrogate: sp.csr_matrix) -> None:
        import pyamg
        import scipy.sparse.linalg as spla

        ml = pyamg.ruge_stuben_solver(surrogate, max_coarse=400, coarse_solver="splu")
        #: per level above the coarsest: (its operator, None at the fine level; P; R)
        self.levels = [(None if i == 0 else lv.A.tocsr(), lv.P.tocsr(), lv.R.tocsr())
                       for i, lv in enumerate(ml.levels[:-1])]
        self.coarse = spla.splu(ml.levels[-1].A.tocsc()).solve

    @staticmethod
    def _sweep(A: sp.csr_matrix, x: np.ndarray, b: np.ndarray, forward: bool) -> None:
        """One Gauss–Seidel sweep in place (the kernel itself: the wrapper's checks cost a few %)."""
        from pyamg import amg_core

        n = A.shape[0]
        start, stop, step = (0, n, 1) if forward else (n - 1, -1, -1)
        amg_core.gauss_seidel(A.indptr, A.indices, A.data, x, b, start, stop, step)

    def _cycle(self, lvl: int, A: sp.csr_matrix, b: np.ndarray, scale: float) -> np.ndarray:
        if lvl == len(self.levels):
            return self.coarse(b)
        _, P, R = self.levels[lvl]
        x = np.zeros_like(b)
        self._sweep(A, x, b, True)
        # the coarse levels approximate A/γ: their correction solves (γ A_c) e = R r
        rc = (R @ (b - A @ x)) / scale
        A_next = self.levels[lvl + 1][0] if lvl + 1 < len(self.levels) else None
        x += P @ self._cycle(lvl + 1, A_next, rc, 1.0)
        self._sweep(A, x, b, False)
        return x

    def apply(self, A: sp.csr_matrix, gamma: float, b: np.ndarray) -> np.ndarray:
        """One cycle from x = 0 for A x = b, A = γ(K + rC) in CSR."""
        return self._cycle(0, A, np.ascontiguousarray(b, dtype=float), gamma)


class _Solvers:
    """PCG for α C + γ K, one preconditioner per bin of α/γ (see module docstring): the sparse
    LU of the bin's operator for small bodies, else the Ruge–Stüben hierarchy of its surrogate
    under a fine-level smoother with the operator itself (:class:`_SurrogateVCycle`)."""

    BIN = np.log(2.0)
    #: Largest system preconditioned by a sparse LU instead of AMG.
    DIRECT_MAX = 20000
    #: Earlier solutions whose span gives the AMG path's initial guess (:meth:`_start`).
    RECYCLE = 8

    def __init__(self, system: HeatSystem, tol: float) -> None:
        self.tol = float(tol)
        self.set_system(system)
        self.setups = 0
        self.iterations = 0

    def set_system(self, system: HeatSystem, keep_preconditioners: bool = False) -> None:
        """Use ``system`` from now on; ``keep_preconditioners``: its operators differ a little from
        the previous ones' (a quasi-static ABS update), whose preconditioners still serve."""
        self.sys = system
        if not keep_preconditioners:
            self._prec: dict[Any, Any] = {}
            self._recycled: list[np.ndarray] = []   # directions only: still good after an update
        self._A: tuple | None = None

    def _bin(self, ratio: float):
        return "steady" if ratio == 0 else int(np.round(np.log(ratio) / self.BIN))

    def _preconditioner(self, ratio: float, A: sp.csr_matrix, gamma: float):
        import scipy.sparse.linalg as spla

        key = self._bin(ratio)
        if key not in self._prec:
            r = 0.0 if key == "steady" else float(np.exp(key * self.BIN))
            n = self.sys.K.shape[0]
            if n <= self.DIRECT_MAX:  # small bodies: the bin operator's sparse LU (CG then takes a few steps)
                Ab = (self.sys.K + r * self.sys.C).tocsr()
                o = self.sys.order
                if o is None:
                    lu = spla.splu(Ab.tocsc(), permc_spec="MMD_AT_PLUS_A").solve
                else:  # nested dissection of the tensor grid: 2-3x less fill than the default orders
                    lu_o = spla.splu(Ab[o][:, o].tocsc(), permc_spec="NATURAL", options={"SymmetricMode": True})
                    inv = np.empty_like(o)
                    inv[o] = np.arange(o.size)
                    lu = (lambda lu_, o_, inv_: lambda b: lu_.solve(b[o_])[inv_])(lu_o, o, inv)
                self._prec[key] = ("lu", lu)
            else:
                P = (self.sys.K_surrogate + sp.diags(r * self.sys.C_diag)).tocsr()
                self._prec[key] = ("amg", _SurrogateVCycle(P))
            self.setups += 1
        kind, prec = self._prec[key]
        n = A.shape[0]
        if kind == "lu":
            return spla.LinearOperator((n, n), matvec=prec, dtype=float)
        return spla.LinearOperator((n, n), matvec=lambda b: prec.apply(A, gamma, b), dtype=float)

    def _start(self, A: sp.csr_matrix, b: np.ndarray, x0: np.ndarray | None) -> np.ndarray | None:
        """Initial guess: the Galerkin projection of the solution onto the span V of ``x0`` and the
        last :attr:`RECYCLE` solutions, :math:`x = Q(Q^TAQ)^{-1}Q^Tb` with Q an orthonormal basis of
        V — the best guess in V in the energy norm, so never worse than ``x0`` (the predictor's,
        itself a combination of the last increments). The increments of successive steps vary
        smoothly, so V holds most of the next one: on the femto body the start's residual falls
        from ~1e-2 to ~1e-6 and CG takes 2-3x fewer iterations, for one product A Q per solve."""
        if not self._recycled:
            return x0
        V = [*self._recycled, *([] if x0 is None else [x0])]
        Q, R = np.linalg.qr(np.array(V).T)
        Q = Q[:, np.abs(np.diag(R)) > 1e-12 * np.abs(np.diag(R)).max()]   # independent directions
        y = np.linalg.solve(Q.T @ (A @ Q), Q.T @ b)
        return Q @ y

    def solve(self, alpha: float, gamma: float, b: np.ndarray, x0: np.ndarray | None) -> np.ndarray:
        """Solve (α C + γ K) x = b."""
        import scipy.sparse.linalg as spla

        if self._A is None or self._A[0] != (alpha, gamma):
            A = (gamma * self.sys.K + alpha * self.sys.C).tocsr() if alpha else (gamma * self.sys.K).tocsr()
            self._A = ((alpha, gamma), A)
        A = self._A[1]
        nb = float(np.linalg.norm(b))
        if nb == 0.0:
            return np.zeros_like(b)
        M = self._preconditioner(alpha / gamma, A, gamma)
        amg = A.shape[0] > self.DIRECT_MAX   # the LU-preconditioned CG needs no better start
        if amg:
            x0 = self._start(A, b, x0)
        count = [0]

        def cb(_):
            count[0] += 1

        x, info = spla.cg(A, b, x0=x0, rtol=self.tol, atol=0.0, maxiter=2000, M=M, callback=cb)
        rel = float(np.linalg.norm(b - A @ x)) / nb
        self.iterations += count[0]
        if not np.isfinite(rel) or (info != 0 and rel > 10 * self.tol):
            raise ConvergenceError("transient conduction CG", [rel],
                                   f"relative residual {rel:.3e} > tolerance {self.tol:.1e}")
        if amg:
            self._recycled = [*self._recycled, x][-self.RECYCLE:]
        return x


def _predict(hist: list[tuple[float, np.ndarray]], t: float, degree: int) -> tuple[np.ndarray | None, int]:
    """Polynomial extrapolation of the last (up to ``degree`` + 1) states to ``t``; returns
    (θ_pred, the degree used)."""
    if not hist:
        return None, -1
    pts = hist[-(degree + 1):]
    if len(pts) == 1:
        return pts[0][1], 0
    out = np.zeros_like(pts[0][1])
    ts = [p[0] for p in pts]
    for i, (ti, yi) in enumerate(pts):
        w = 1.0
        for j, tj in enumerate(ts):
            if j != i:
                w *= (t - tj) / (ti - tj)
        out += w * yi
    return out, len(pts) - 1


def _imbalance(energies: Mapping[str, float], stored: float) -> float:
    """|stored − (in − out)| relative to the gross heat flow (sum of the magnitudes)."""
    d_in = energies["heater_J"] + energies["source_J"]
    d_out = sum(v for k, v in energies.items() if k.startswith("loss_"))
    gross = sum(abs(v) for v in energies.values()) + abs(stored)
    return abs(stored - (d_in - d_out)) / gross if gross > 0 else 0.0


def integrate(system: HeatSystem, waveform: Waveform, theta0: np.ndarray, control: StepControl,
              scheme: str = "bdf2", probes: Mapping[str, np.ndarray] | None = None,
              update: Callable[[float, np.ndarray], HeatSystem | None] | None = None) -> TransientResult:
    """Integrate :math:`C\\dot\\theta + K\\theta = f_0 + P(t)s` from ``theta0`` at t = 0.

    Parameters
    ----------
    system : HeatSystem
    waveform : Waveform
        Heater power P(t), W.
    theta0 : ndarray (n,)
        Initial temperature rise, K.
    control : StepControl
    scheme : {"backward-euler", "bdf2", "crank-nicolson"}
    probes : mapping, optional
        name → weight vector w (n,): the history records w·θ at every step.
    update : callable, optional
        ``update(t, θ)`` at every store time returns a new :class:`HeatSystem` (same C and s;
        quasi-static ABS coupling) or None.

    Raises
    ------
    ConfigError
        Unknown scheme.
    ConvergenceError
        A linear solve failed, or the step size fell below 1e-6 of ``dt_initial``.
    """
    if scheme not in SCHEMES:
        raise ConfigError([Problem("transient.scheme", "must be one of " + ", ".join(SCHEMES), scheme)])
    t_wall = time.perf_counter()
    p = SCHEMES[scheme]
    cerr = _ERROR_CONSTANT[scheme]
    sysm = system
    solvers = _Solvers(sysm, control.solver_tol)
    probes = dict(probes or {})
    T_end = float(control.t_end)
    jumps = sorted({float(b) for b in waveform.breakpoints if 0.0 <= b < T_end})
    stores = sorted({float(t) for t in control.store_times if 0.0 < t < T_end} | {T_end})
    dt_cap = min(control.dt_max, waveform.max_step, T_end)

    theta = np.array(theta0, float)
    cw = np.asarray(sysm.C.sum(axis=0)).ravel()     # 1ᵀC
    sum_s = float(sysm.s.sum())
    e0 = float(cw @ theta)

    def rate(th: np.ndarray, P: float) -> np.ndarray:
        return sysm.f0 + P * sysm.s - sysm.K @ th

    def in_rates(P: float) -> tuple[float, float]:
        return P * sum_s, sysm.source_W

    t = 0.0
    P_now = waveform.right_power(0.0)
    r_now = rate(theta, P_now)
    hist: list[tuple[float, np.ndarray]] = [(0.0, theta.copy())]   # since the last restart
    dt_prev = None
    inc_prev: dict[str, float] | None = None   # BDF2's previous energy increments
    L_now = sysm.loss_rates(theta)

    times, powers, dts = [0.0], [waveform.initial_power()], [0.0]
    probe_hist = {k: [float(w @ theta)] for k, w in probes.items()}
    cum = {"heater_J": 0.0, "source_J": 0.0, **{f"loss_{k}_J": 0.0 for k in L_now}}
    energy_hist = {k: [0.0] for k in (*cum, "stored_J", "boundary_J", "balance_error", "cumulative_error")}
    stored = {0.0: theta.copy()}
    theta_init = theta.copy()
    scale_T = 1e-30   # largest |θ − θ(0)| so far: the error norm's scale
    dt = min(control.dt_initial, dt_cap)
    steps = rejected = 0
    updates: list[dict] = []

    def restart() -> None:
        nonlocal hist, dt_prev, inc_prev, r_now, dt, L_now
        hist = [(t, theta.copy())]
        dt_prev, inc_prev = None, None
        r_now = rate(theta, P_now)
        L_now = sysm.loss_rates(theta)
        dt = min(control.dt_initial, dt_cap)

    while t < T_end * (1 - 1e-12):
        if steps + rejected >= control.max_steps:
            raise ConvergenceError("transient time stepping", [t], f"more than {control.max_steps} steps "
                                   f"before t_end = {T_end:g} s (t = {t:.4g} s)")
        # land on the next power jump / store time
        target = min([b for b in jumps if b > t * (1 + 1e-12) + 1e-300] + [s for s in stores if s > t * (1 + 1e-12)]
                     + [T_end])
        h = min(dt, dt_cap)
        if t + h >= target * (1 - 1e-9):
            h = target - t
        elif t + 1.5 * h > target:
            h = 0.5 * (target - t)
        t1 = t + h
        P1 = float(waveform.power(t1)) if not any(abs(t1 - b) <= 1e-12 * max(t1, 1e-30) for b in jumps) \
            else float(waveform.power(np.nextafter(t1, -np.inf)))  # P(t1⁻) at a jump
        f1 = sysm.f0 + P1 * sysm.s
        bdf = scheme == "bdf2" and dt_prev is not None and len(hist) >= 2
        be = scheme == "backward-euler" or (scheme == "bdf2" and not bdf)
        pred, deg = _predict(hist, t1, p)
        # solved for the increment δ = θⁿ⁺¹ − θⁿ, whose right-hand side is a heat rate: the CG
        # residual is then relative to the step's heat flow, which keeps the energy audit tight
        d0 = None if pred is None else pred - theta
        Ktheta = sysm.K @ theta
        if be:
            delta = solvers.solve(1.0 / h, 1.0, f1 - Ktheta, d0)
            a = c = None
        elif bdf:
            w = h / dt_prev
            a, c = (1 + 2 * w) / (1 + w), w * w / (1 + w)
            delta = solvers.solve(a / h, 1.0, (c / h) * (sysm.C @ (theta - hist[-2][1])) + f1 - Ktheta, d0)
        else:  # Crank–Nicolson
            delta = solvers.solve(1.0 / h, 0.5, 0.5 * (r_now + f1 - Ktheta), d0)
        theta1 = theta + delta
        # local error estimate (Milne's device with the extrapolation predictor)
        order_ok = deg >= p
        err = 0.0
        if control.adaptive and order_ok:
            scale = max(scale_T, float(np.abs(theta1 - theta_init).max()))
            k = cerr / (1 + cerr) if p == 2 else h / (h + (t - hist[-2][0]))
            err = k * float(np.abs(theta1 - pred).max()) / scale
            if err > control.tolerance and h > 1e-6 * control.dt_initial:
                rejected += 1
                dt = h * max(0.2, 0.9 * (control.tolerance / err) ** (1.0 / (p + 1)))
                continue
        # energy bookkeeping of the step
        L1 = sysm.loss_rates(theta1)
        qin1 = in_rates(P1)
        if be:
            inc = {"heater_J": h * qin1[0], "source_J": h * qin1[1], **{f"loss_{k}_J": h * v for k, v in L1.items()}}
        elif bdf:
            rates1 = {"heater_J": qin1[0], "source_J": qin1[1], **{f"loss_{k}_J": v for k, v in L1.items()}}
            inc = {k: (h * v + c * inc_prev[k]) / a for k, v in rates1.items()}
        else:
            qin0 = in_rates(P_now)
            inc = {"heater_J": 0.5 * h * (qin0[0] + qin1[0]), "source_J": 0.5 * h * (qin0[1] + qin1[1]),
                   **{f"loss_{k}_J": 0.5 * h * (L_now[k] + L1[k]) for k in L1}}
        step_err = _imbalance(inc, float(cw @ delta))
        for k, v in inc.items():
            cum[k] += v
        stored_J = float(cw @ theta1) - e0
        boundary_J = sum(v for k, v in cum.items() if k.startswith("loss_"))
        cum_err = _imbalance(cum, stored_J)
        # accept
        steps += 1
        theta, t = theta1, (target if h == target - t else t1)
        r_now = f1 - sysm.K @ theta
        L_now, P_now = L1, P1
        inc_prev = inc
        dt_prev = h
        hist.append((t, theta.copy()))
        hist = hist[-3:]
        scale_T = max(scale_T, float(np.abs(theta - theta_init).max()))
        times.append(t)
        powers.append(P1)
        dts.append(h)
        for k, w in probes.items():
            probe_hist[k].append(float(w @ theta))
        for k, v in cum.items():
            energy_hist[k].append(v)
        energy_hist["stored_J"].append(stored_J)
        energy_hist["boundary_J"].append(boundary_J)
        energy_hist["balance_error"].append(step_err)
        energy_hist["cumulative_error"].append(cum_err)
        # next step size
        if control.adaptive:
            grow = control.max_growth  # no estimate yet (too few points since the last restart)
            if order_ok and err > 0:
                grow = min(control.max_growth, max(0.2, 0.9 * (control.tolerance / err) ** (1.0 / (p + 1))))
            dt = h * grow
        else:
            dt = control.dt_initial
        at_store = any(abs(t - s) <= 1e-12 * max(s, 1e-30) for s in stores)
        at_jump = any(abs(t - b) <= 1e-12 * max(b, 1e-30) for b in jumps)
        if at_store:
            stored[t] = theta.copy()
            if update is not None and t < T_end * (1 - 1e-12):
                new = update(t, theta)
                if new is not None:
                    sysm = new
                    solvers.set_system(new, keep_preconditioners=True)
                    updates.append({"time_s": t})
                    # the rate jumps with the operator: restart the multistep history (as at a
                    # power jump) but keep the step size
                    dt_keep = dt
                    restart()
                    dt = dt_keep
        if at_jump:
            P_now = waveform.right_power(t)
            dt_keep = dt
            restart()
            if not control.adaptive:
                dt = dt_keep
    stored[T_end] = theta.copy()
    res = TransientResult(np.array(times), np.array(powers), np.array(dts),
                          {k: np.array(v) for k, v in probe_hist.items()},
                          {k: np.array(v) for k, v in energy_hist.items()}, stored, scheme, steps, rejected,
                          solvers.iterations, solvers.setups, time.perf_counter() - t_wall, updates)
    log.info("transient (%s): %d steps (%d rejected) to %.4g s, %d CG iterations, %d AMG set-ups, %.2f s",
             scheme, steps, rejected, T_end, solvers.iterations, solvers.setups, res.wall_s)
    return res


# ----------------------------------------------------------------------------------------
# The slider body
# ----------------------------------------------------------------------------------------

def capacity_per_element(body) -> np.ndarray:
    """ρ c_p per element of a :class:`~fem_models.SliderBody`, J/(m³ K); ConfigError naming every
    material of the body without density or specific heat."""
    bm = body.bm
    mats = [body.body.materials[m] for m in bm.region_materials]
    bad = sorted({m.name for m in mats if not (m.density > 0 and m.specific_heat > 0)})
    if bad:
        raise ConfigError([Problem(f"body.overrides.materials.{n}", "a transient run needs density_kg_m3 "
                                   "and specific_heat_J_kgK > 0 for every material of the body", n)
                           for n in bad])
    return np.array([m.heat_capacity for m in mats])[bm.region_id]


class BodyTransient:
    """Transient conduction and quasi-static thermoelasticity of a :class:`~fem_models.SliderBody`.

    Parameters
    ----------
    body : SliderBody
        Mesh, conduction operators and the elastic solver are reused.
    abs_load : AbsLoad, optional
        ABS heat-transfer load (default: none, h = 0).
    capacity : {"consistent", "lumped"}
        Capacity matrix: the Galerkin one (more accurate) or its row-sum lumping (monotone: no
        early-time undershoot ahead of the heat front, which the consistent matrix shows at the
        0.1 % level on graded meshes with steps far below the element diffusion times). Both
        store the same heat, 1ᵀCθ.
    """

    def __init__(self, body, abs_load: AbsLoad | None = None, capacity: str = "consistent") -> None:
        if capacity not in ("consistent", "lumped"):
            raise ConfigError([Problem("transient.capacity", "must be consistent or lumped", capacity)])
        self.body = body
        cond = body.cond
        C = body.bm.assembler.mass(capacity_per_element(body)).tocsr()
        self.C_diag = np.asarray(C.sum(axis=1)).ravel()
        self.C = C if capacity == "consistent" else sp.diags(self.C_diag).tocsr()
        self.capacity = capacity
        self.abs_load = abs_load if abs_load is not None else AbsLoad(htc=0.0)
        self.system = self.heat_system(self.abs_load)
        self.heater_weights = cond.heater / cond.heater.sum()
        self._adjoints: dict[tuple, np.ndarray] = {}

    # -- operators -----------------------------------------------------------------------
    def heat_system(self, abs_load: AbsLoad) -> HeatSystem:
        """The :class:`HeatSystem` of the body under ``abs_load``."""
        b, cond = self.body, self.body.cond
        Ta = b.ambient_temperature
        xq, yq = cond.abs_points
        h_q, td_q, q_q = abs_load.at(xq, yq, Ta)
        M_abs, f_r, f_s = cond.abs_terms(h_q, td_q - Ta, q_q)
        K = (b.K_fixed + M_abs).tocsr()
        Ks = (b.K_fixed_lumped + M_abs).tocsr()
        losses = {"back": (b.body.h_back * np.asarray(cond.face_mass["back"].sum(axis=0)).ravel(), 0.0),
                  "sides": (b.body.h_sides * np.asarray(cond.face_mass["sides"].sum(axis=0)).ravel(), 0.0),
                  "abs": (np.asarray(M_abs.sum(axis=0)).ravel(), float(f_r.sum()))}
        return HeatSystem(self.C, K, f_r + f_s, cond.heater, self.C_diag, Ks, losses, float(f_s.sum()),
                          b._node_order)

    def with_abs_load(self, abs_load: AbsLoad) -> HeatSystem:
        self.abs_load = abs_load
        self.system = self.heat_system(abs_load)
        return self.system

    def steady(self, power: float, system: HeatSystem | None = None, tol: float = 1e-11) -> np.ndarray:
        """Steady temperature rise θ at heater ``power`` (W): K θ = f0 + P s."""
        s = system or self.system
        if not any(np.any(w) for w, _ in s.losses.values()):
            raise ConfigError([Problem("abs_load.htc", "no heat path to a sink: the ABS, back and side "
                                       "coefficients are all zero (no steady state)", 0.0)])
        return _Solvers(s, tol).solve(0.0, 1.0, s.f0 + float(power) * s.s, None)

    # -- probes --------------------------------------------------------------------------
    def abs_node(self, x: float, y: float) -> int:
        """Node number of the ABS node nearest to (x, y) (m)."""
        bm = self.body.bm
        i = int(np.argmin(np.abs(bm.x - x)))
        j = int(np.argmin(np.abs(bm.y - y)))
        return int(bm.node_id[i, j, 0])

    def temperature_probe(self, x: float, y: float) -> np.ndarray:
        """Weights w with w·θ = θ at the ABS node nearest to (x, y)."""
        w = np.zeros(self.body.cond.n)
        w[self.abs_node(x, y)] = 1.0
        return w

    def protrusion_probe(self, x: float, y: float) -> tuple[np.ndarray, float]:
        """Adjoint functional of the raw protrusion −u_z at the ABS node nearest to (x, y):
        returns (g, p_ref) with −u_z = g·θ + p_ref (p_ref: the ambient − reference offset's share).

        With :math:`u = A^{-1}C_{el}(\\theta + T_a - T_{ref})` (and the rigid projection Π of the
        free body), :math:`-u_z = -e^T\\Pi A^{-1}C_{el}(\\cdot) = g^T(\\cdot)` with
        :math:`g = -C_{el}^T A^{-1}\\Pi^T e` (A symmetric): one elastic solve per point.
        """
        b = self.body
        node = self.abs_node(x, y)
        key = (node, b.constraint)
        if key not in self._adjoints:
            e = np.zeros(b.elast.n)
            e[3 * node + 2] = -1.0
            if b.constraint == "free":
                R, MR, G = b._rigid_proj
                e = e - MR @ (G.T @ (R.T @ e))
            z = b._elastic_solver.solve(e)
            self._adjoints[key] = np.asarray(b.elast.C.T @ z).ravel()
        g = self._adjoints[key]
        uni = b.ambient_temperature - b.reference_temperature
        return g, float(g.sum() * uni)

    # -- runs ----------------------------------------------------------------------------
    def run(self, waveform: Waveform, control: StepControl, scheme: str = "bdf2",
            theta0: np.ndarray | None = None, probes: Mapping[str, np.ndarray] | None = None,
            update: Callable[[float, np.ndarray], AbsLoad | None] | None = None) -> TransientResult:
        """Integrate from ``theta0`` (default: the steady state at P(0⁻)).

        ``update(t, θ)`` (quasi-static coupling) is called at every store time and returns a new
        :class:`AbsLoad` or None.
        """
        if theta0 is None:
            theta0 = self.steady(waveform.initial_power())

        def upd(t, th):
            if update is None:
                return None
            load = update(t, th)
            return None if load is None else self.with_abs_load(load)

        return integrate(self.system, waveform, theta0, control, scheme, probes, upd if update else None)

    def solution(self, theta: np.ndarray, power: float, balance_error: float = 0.0, x0: list | None = None):
        """A :class:`~fem_models.BodySolution` (temperature, quasi-static displacement, heat) of
        the rise ``theta`` at heater ``power`` (W); ``balance_error``: the transient audit's
        (:attr:`TransientResult.energy`), ``x0``: earlier displacements (recycled)."""
        from .solver import BodySolution

        b = self.body
        t0 = time.perf_counter()
        uni = b.ambient_temperature - b.reference_temperature
        u = b._elastic(theta, uni, x0 if x0 is not None else []).reshape(-1, 3)
        T = b.ambient_temperature + theta
        L = self.system.loss_rates(theta)
        an = b.bm.abs_nodes
        heat = {"heater_W": float(power), "abs_source_W": self.system.source_W, "loss_abs_W": L["abs"],
                "loss_back_W": L["back"], "loss_sides_W": L["sides"], "balance_error": float(balance_error)}
        return BodySolution(power=float(power), temperature=T, displacement=u, abs_protrusion=-u[an, 2],
                            abs_temperature=T[an], heat=heat, body_mesh=b.bm, constraint=b.constraint,
                            ambient_temperature=b.ambient_temperature,
                            reference_temperature=b.reference_temperature, dofs=b.dofs,
                            thermal_dofs=int(b.cond.n), wall_s=time.perf_counter() - t0, window=b.window)
