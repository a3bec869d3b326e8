"""Time-dependent generalized Reynolds equation on the static solver's grid (spec §6.1, §9.1, §9.6).

In SI, with the same scaled pressure :math:`P = p/p_0` and the same face fluxes as the steady
solver (:mod:`tfc.airbearing.reynolds`), mass conservation of the film over a control volume
:math:`V_i` (area :math:`A_i`) reads

.. math::
    A_i\\,\\frac{d(P\\bar h)_i}{dt} + \\sum_{f\\in\\partial V_i} \\pm F_f\\,\\ell_f = 0,
    \\qquad F_f = a P_L + g B(z)(P_L - P_R),

which is spec §6.1's :math:`\\nabla\\cdot(\\bar Q PH^3\\nabla P - \\Lambda PH) = \\sigma\\,\\partial(PH)/\\partial T`
multiplied through by :math:`p_0 h_m^3/(12\\mu)` (the squeeze number
:math:`\\sigma = 12\\mu\\omega L^2/(p_a h_m^2)` is exactly the factor that turns :math:`\\partial/\\partial T`
into :math:`\\partial/\\partial t`). :math:`\\bar h_i` is the control-volume mean spacing: the
attitude plane at the node plus the CV average of the recess map (sub-sampled like the face
averages of the steady solver, so rail edges inside a CV carry their true film volume) minus the
added height (thermal protrusion + the disk surface under the slider, spec §9.6).

Time discretization (implicit, variable step): BDF2

.. math::
    \\frac{d y}{dt}\\Big|_{n+1} \\approx \\frac{1}{\\Delta t_n}\\Big[\\frac{1+2\\omega}{1+\\omega}y^{n+1}
    - (1+\\omega)y^n + \\frac{\\omega^2}{1+\\omega}y^{n-1}\\Big],\\qquad \\omega = \\Delta t_n/\\Delta t_{n-1},

(second order, A-stable, L-stable in the constant-step limit) started with one backward-Euler
step, or backward Euler throughout (``scheme="bdf1"``, first order). The observed orders are
asserted in ``tests/dynamics_coupled/test_transient_reynolds.py``.

Newton per step: the Jacobian is the steady flux Jacobian (:meth:`FluxNetwork.jacobian`) plus
the diagonal :math:`c_0 A_i\\bar h_i/\\Delta t` of the time term. The LU factorization is kept
between Newton iterations *and between time steps*. Within the step that factorized it, it is
used as a chord (modified Newton) iteration; in later steps, where the Jacobian has drifted (by
~10 % a step in moving partial contact, so that a chord iteration would contract the residual only
~10×), it preconditions GMRES on the current Jacobian, which gives the exact Newton step in a few
back-substitutions (:mod:`tfc.airbearing.krylov`, which can also recycle the span of the last
Newton corrections, ``krylov_recycle``). The LU is refreshed
when GMRES does not converge in two cycles of ``krylov_iterations``, when the contraction of the
residual is poorer than ``refactor_ratio``, when at the observed contraction more than
``max_chord`` further chord iterations would be needed to reach the tolerance (a factorization
costs about four residual evaluations), or when it has served ``max_lu_age`` later steps (a
fresher LU also sharpens the film sensitivity that starts the coupling iteration) — at
:math:`\\Delta t = 10^{-7}` s one factorization serves several steps, in flight and in partial contact.

A full Newton step (GMRES on the current Jacobian, or the LU just factorized) is accepted without
the residual evaluation that would only confirm it when its predicted residual — the linear residual
GMRES left plus ``newton_estimate_safety`` times the recently observed quadratic contraction
:math:`r_{k+1}/r_k^2` times :math:`r_k^2` — is within the tolerance: the later coupling iterations
of a dynamics step start ~1e-6 from the solution and land ~1e-12 from it. A ``provisional`` step
(the coupling's first film of a time step, which the integrator always corrects) stops at
:data:`PROVISIONAL_FACTOR` × tol; :meth:`TransientAirBearing.confirm` finishes one that is kept.

Where the slider touches the disk the film is closed; the air bearing ignores contact (spec §9.5)
and the air spacing is floored at ``h_floor`` (default 0.1 nm) so that the flux stays finite.
"""
from __future__ import annotations

import collections
import logging
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse.linalg as spla

from ..errors import ConvergenceError
from .conditions import Attitude
from .krylov import RecycledGMRES
from .reynolds import factorize
from .steady import StaticAirBearing, _offset_tensor, _sub_midpoints

log = logging.getLogger(__name__)

SCHEMES = ("bdf2", "bdf1")

#: a provisional step (``TransientAirBearing.step(..., provisional=True)``) returns after a full
#: Newton step whose predicted residual is within this factor of the tolerance
PROVISIONAL_FACTOR = 100.0

#: time steps an observed Newton contraction serves the residual prediction (then a step is
#: confirmed by its residual evaluation again, which observes the contraction afresh)
QUADRATIC_MAX_AGE = 8


def _norm(r: np.ndarray) -> float:
    """Euclidean norm by a pairwise sum (no BLAS call: ``np.linalg.norm`` goes through a threaded
    BLAS that is 50–2000× slower on a shared 2-core machine for the 10⁴–10⁵ sizes here)."""
    return float(np.sqrt(np.sum(r * r)))


@dataclass
class TransientState:
    """Committed film state at time ``t``: interior scaled pressure ``P`` (n,), film mass
    :math:`P\\bar h` (n, m) at ``t`` and at the previous time (``PH_prev``, or None after a
    restart), and the previous step ``dt_prev`` (s)."""

    t: float
    P: np.ndarray
    PH: np.ndarray
    PH_prev: np.ndarray | None = None
    dt_prev: float = 0.0


@dataclass
class TransientSolution:
    """Result of one implicit step: pressure (Pa, nodes), node spacing (m), the new state,
    Newton iterations and the final scaled residual."""

    p: np.ndarray
    h: np.ndarray
    state: TransientState
    iterations: int
    residual: float
    factorizations: int
    history: list = field(default_factory=list)
    dt: float = 0.0
    c0: float = 1.0
    #: False for a provisional solution (``step(..., provisional=True)``): its last Newton step was
    #: not confirmed and ``residual`` is the predicted one, up to :data:`PROVISIONAL_FACTOR` × tol
    confirmed: bool = True
    #: :math:`\partial R_{flux}/\partial q` (n, 3) at the step's first iterate, with
    #: ``step(..., want_sensitivity=True)`` (else None): :meth:`TransientAirBearing.step_sensitivity`
    #: then needs no flux evaluation of its own
    flux_sensitivity: np.ndarray | None = None


@dataclass
class FilmLinearization:
    r"""Semi-discrete film equation linearized about a steady state (see
    :meth:`TransientAirBearing.linearization`) for q = (h_TEC, θ, φ): steady scaled pressure
    ``P`` (n,), control-volume ``area`` :math:`A_i` and mean ``spacing`` :math:`\bar h_i`, the CV
    ``plane_basis`` B = ∂h̄/∂q (n, 3), and the flux residual's ``jacobian`` J (n, n, sparse) and
    attitude ``sensitivity`` S (n, 3); ``p0`` the ambient pressure (Pa)."""

    P: np.ndarray
    area: np.ndarray
    spacing: np.ndarray
    plane_basis: np.ndarray
    jacobian: Any
    sensitivity: np.ndarray
    p0: float

    @property
    def capacity(self) -> np.ndarray:
        r""":math:`A_i\bar h_i`, the coefficient of :math:`\delta\dot P`."""
        return self.area * self.spacing

    @property
    def squeeze(self) -> np.ndarray:
        r""":math:`A P^* B` (n, 3), the coefficient of :math:`\delta\dot q`."""
        return (self.area * self.P)[:, None] * self.plane_basis


class TransientAirBearing:
    """Implicit time stepping of the generalized Reynolds equation (spec §6.1 with σ∂(PH)/∂T).

    Parameters
    ----------
    static : StaticAirBearing
        Supplies the grid, geometry, slip model, disk velocities and the flux network.
    scheme : {"bdf2", "bdf1"}
        Variable-step BDF2 (started by one backward-Euler step) or backward Euler.
    tol : float
        Newton tolerance: :math:`\\max_i|R_i| \\le` tol × the largest face flux.
    max_newton : int
        Newton (chord) iterations per step before ConvergenceError.
    refactor_ratio : float
        Refactorize the Jacobian when :math:`\\|R_{k+1}\\|/\\|R_k\\|` exceeds this.
    max_chord : int
        Refactorize the Jacobian when, at the observed contraction, more than this many chord
        iterations would still be needed to reach ``tol``.
    krylov_iterations : int
        GMRES restart length of the Newton steps preconditioned by an LU from an earlier step
        (two cycles at most before the Jacobian is refactorized).
    max_lu_age : int or None
        Time steps a carried factorization serves before a step refactorizes at its first Newton
        iteration (None: until the Krylov steps stall). A fresher LU needs fewer Krylov
        iterations and gives the coupling a better film sensitivity (fewer coupling iterations);
        at Δt = 10⁻⁷ s in moving contact 5 costs least. 0 refactorizes every step.
    krylov_recycle : int
        Previous Newton corrections kept as a recycled Krylov subspace of those GMRES solves
        (:class:`~tfc.airbearing.krylov.RecycledGMRES`; 0, the default: plain GMRES). The same
        Newton step to the linear tolerance with ~15–20 % fewer back-substitutions in moving
        contact at 128², but the projections on the recycled space cost more than they save
        there (one back-substitution is only ~25 sparse products), so it is off by default.
    newton_estimate_safety : float or None
        A full Newton step (GMRES on the current Jacobian, or the LU just factorized) is accepted
        without the residual evaluation that would confirm it when its predicted residual — the
        linear residual GMRES left plus the quadratic term :math:`C r^2` with C the largest recent
        observed contraction :math:`r_{k+1}/r_k^2`, the latter times this safety factor — is within ``tol``
        (:meth:`_predicted_residual`). In the coupled dynamics the later coupling iterations of a
        step start ~1e-6 from the solution, where one Newton step lands ~1e-12: the flux
        evaluation that only confirmed it is saved. None: every step is confirmed.
    h_floor : float
        Minimum air spacing (m) in contact regions.
    n_sub : int
        Sub-samples per direction of the control-volume average of the recess map.
    """

    def __init__(self, static: StaticAirBearing, *, scheme: str = "bdf2", tol: float = 1e-9,
                 max_newton: int = 40, refactor_ratio: float = 0.25, h_floor: float = 0.1e-9,
                 n_sub: int = 4, max_chord: int = 2, krylov_iterations: int = 12,
                 krylov_recycle: int = 0, max_lu_age: int | None = 5,
                 newton_estimate_safety: float | None = 10.0):
        if scheme not in SCHEMES:
            from ..errors import ConfigError, Problem
            from ..registry import did_you_mean

            raise ConfigError(Problem("dynamics.reynolds_scheme", f"unknown scheme {scheme!r}"
                                      f"{did_you_mean(scheme, SCHEMES)}; allowed: {', '.join(SCHEMES)}",
                                      scheme))
        self.ab = static
        self.grid = static.grid
        self.scheme = scheme
        self.tol, self.max_newton = float(tol), int(max_newton)
        self.refactor_ratio = float(refactor_ratio)
        self.max_chord = int(max_chord)
        self.krylov_iterations = int(krylov_iterations)
        self.h_floor = float(h_floor)
        g = self.grid
        xs = _sub_midpoints(g.x_faces[:-1], g.x_faces[1:], n_sub)
        ys = _sub_midpoints(g.y_faces[:-1], g.y_faces[1:], n_sub)
        off_cv = _offset_tensor(static.slider, xs, ys).reshape(g.nx, n_sub, g.ny, n_sub).mean(axis=(1, 3))
        self.offset_cv = off_cv[1:-1, 1:-1].ravel()
        self.area = static.area_interior
        self._plane_basis = static.node_basis.reshape(g.nx, g.ny, 3)[1:-1, 1:-1].reshape(-1, 3)
        self._diag_idx = self._diag_positions()
        self._lu = None
        self._lu_t = None            # start time of the step that factorized the current LU
        # every film solve of a time step sees the same added height: the static solver keeps its
        # face basis and that height's face and sub-cell parts (face_spacing)
        static.keep_spacing_parts()
        self.factorizations = 0
        self._lu_age, self._step_t = 0, None
        self.max_lu_age = None if max_lu_age is None else int(max_lu_age)
        # the carried-LU Newton steps recycle the span of their last solutions (tfc.airbearing.krylov)
        self._krylov = RecycledGMRES(keep=int(krylov_recycle), restart=self.krylov_iterations)
        self.newton_estimate_safety = None if newton_estimate_safety is None else float(newton_estimate_safety)
        # observed quadratic contraction constants r_{k+1}/r_k² of full Newton steps (recent ones)
        self._quadratic: collections.deque = collections.deque(maxlen=16)
        self._observe_above = math.sqrt(self.tol)
        self._quadratic_age = 0          # time steps since the last observation

    # ------------------------------------------------------------------------------------
    def _diag_positions(self) -> np.ndarray:
        """Positions of the diagonal entries in the flux Jacobian's CSR data."""
        pat = self.ab.net.pattern
        pos = np.empty(pat.n, dtype=np.int64)
        for_rows = np.repeat(np.arange(pat.n), np.diff(pat.indptr))
        hit = np.flatnonzero(pat.indices == for_rows)
        pos[for_rows[hit]] = hit
        return pos

    def _interior(self, a: np.ndarray | None) -> np.ndarray | float:
        if a is None:
            return 0.0
        return np.asarray(a, float)[1:-1, 1:-1].ravel()

    def cv_spacing(self, attitude: Attitude, added_height: np.ndarray | None = None) -> np.ndarray:
        """Control-volume mean air spacing :math:`\\bar h_i` (m) of the interior nodes, floored."""
        q = np.array(attitude.as_tuple())
        h = self._plane_basis @ q + self.offset_cv - self._interior(added_height)
        return np.maximum(h, self.h_floor)

    def face_spacing(self, attitude: Attitude, added_height: np.ndarray | None = None):
        """Floored face spacings in the form the static solver's face model takes: the dual-cell
        means (nf,), or for ``face_model="series"`` the pair (means, sub-cell spacings of the faces
        with a rail edge) — so that the steady limit is exactly the static discretization: the
        static solver's :meth:`~StaticAirBearing.face_spacing` and ``segment_spacing`` (with an
        override's clamp, e.g. the contact-aware solver's), floored, on the parts it keeps for the
        time step's added height (:meth:`StaticAirBearing.keep_spacing_parts`)."""
        ab = self.ab
        hf = np.maximum(ab.face_spacing(attitude, added_height), self.h_floor)
        if getattr(ab, "face_model", "average") != "series":
            return hf
        return (hf, np.maximum(ab.segment_spacing(attitude, added_height), self.h_floor))

    def node_spacing(self, attitude: Attitude, added_height: np.ndarray | None = None) -> np.ndarray:
        """Geometric node spacing (m, may be ≤ 0 in contact), (nx, ny)."""
        return self.ab.spacing(attitude, added_height)

    def state_from_pressure(self, p: np.ndarray | None, attitude: Attitude,
                            added_height: np.ndarray | None = None, t: float = 0.0) -> TransientState:
        """State at time ``t`` from a node pressure (Pa; None → ambient) at ``attitude``."""
        if p is None:
            P = np.ones(self.ab.n)
        else:
            P = np.asarray(p, float)[1:-1, 1:-1].ravel() / self.ab.cond.p0
        return TransientState(float(t), P.copy(), P * self.cv_spacing(attitude, added_height), None, 0.0)

    def _coefficients(self, state: TransientState, dt: float) -> tuple[float, np.ndarray]:
        """(c0, history term) of :math:`d(P\\bar h)/dt \\approx (c_0 y^{n+1} + hist)/\\Delta t`."""
        if self.scheme == "bdf1" or state.PH_prev is None or state.dt_prev <= 0.0:
            return 1.0, -state.PH
        w = dt / state.dt_prev
        return (1.0 + 2.0 * w) / (1.0 + w), -(1.0 + w) * state.PH + (w * w / (1.0 + w)) * state.PH_prev

    def residual_parts(self, P: np.ndarray, hf: np.ndarray, want_dh: bool = False):
        ab = self.ab
        ff = ab.flux_function(hf, want_dh)(*ab.net.gather(P))
        return ff, ab.net.residual(ff.F)

    def _factor(self, ff, diag: np.ndarray, history: list, t: float):
        J = self.ab.net.jacobian(ff)
        J.data[self._diag_idx] += diag
        # the steady solver's ordering (minimum degree on Aᵀ+A, diagonal pivots): the Jacobian is
        # structurally symmetric and the time term strengthens its diagonal, so this has ~half the
        # fill of COLAMD — every chord back-substitution is 2.5× faster; small supernodes and
        # panels suit this 5-point fill pattern (factorization ~25 % faster than SuperLU's defaults)
        try:
            self._lu = spla.splu(J.tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.1, relax=2,
                                 panel_size=6, options={"SymmetricMode": True})
        except RuntimeError as exc:
            raise ConvergenceError("transient Reynolds step", history, f"singular Jacobian ({exc})") from exc
        self._lu_t = t
        self._lu_age = 0
        self.factorizations += 1

    def step(self, state: TransientState, dt: float, attitude: Attitude,
             added_height: np.ndarray | None = None, P_guess: np.ndarray | None = None,
             provisional: bool = False, want_sensitivity: bool = False) -> TransientSolution:
        """Advance the film from ``state`` (at ``state.t``) by ``dt`` with the slider at
        ``attitude`` and the added height (protrusion + disk surface, m, (nx, ny)) at the new time.

        ``provisional``: the caller iterates on (a coupling iteration that will solve the film again
        at a corrected attitude from this pressure), so a full Newton step whose predicted residual
        (:meth:`_predicted_residual`) is within :data:`PROVISIONAL_FACTOR` × ``tol`` is returned
        unconfirmed (``confirmed`` False); :meth:`confirm` finishes it should it be kept.
        ``want_sensitivity``: the first residual evaluation also differentiates the fluxes by the
        attitude (``flux_sensitivity`` of the solution, for :meth:`step_sensitivity`).

        The returned :class:`TransientSolution` carries the *candidate* state at
        ``state.t + dt``; the caller commits it (the coupled run does so only for accepted steps).
        A failure from the guess ``P_guess`` is retried once from the committed pressure with a
        fresh factorization before :class:`ConvergenceError` is raised.
        """
        try:
            return self._step(state, dt, attitude, added_height, P_guess, provisional, want_sensitivity)
        except ConvergenceError:
            if P_guess is None:
                raise
            log.debug("transient step from the guess failed; retrying from the committed state")
            self._lu = None
            return self._step(state, dt, attitude, added_height, None, provisional, want_sensitivity)

    def confirm(self, state: TransientState, sol: TransientSolution, attitude: Attitude,
                added_height: np.ndarray | None = None) -> TransientSolution:
        """``sol`` converged to ``tol``: a provisional solution is finished by Newton from its
        pressure (usually its residual evaluation alone); a confirmed one is returned as is."""
        if sol.confirmed:
            return sol
        return self.step(state, sol.dt, attitude, added_height, P_guess=sol.state.P)

    def _step(self, state: TransientState, dt: float, attitude: Attitude,
              added_height: np.ndarray | None = None, P_guess: np.ndarray | None = None,
              provisional: bool = False, want_sensitivity: bool = False) -> TransientSolution:
        if not dt > 0.0:
            raise ValueError(f"time step must be > 0, got {dt}")
        ab = self.ab
        hf = self.face_spacing(attitude, added_height)
        hc = self.cv_spacing(attitude, added_height)
        c0, hist = self._coefficients(state, dt)
        m = self.area / dt
        diag = c0 * m * hc
        P = np.array(state.P if P_guess is None else P_guess, dtype=float)
        history: list[float] = []
        nfac0 = self.factorizations

        def resid(Pv, want_dh=False):
            ff, Rf = self.residual_parts(Pv, hf, want_dh)
            return ff, Rf + m * (c0 * Pv * hc + hist)

        # a provisional step stops at PROVISIONAL_FACTOR × tol
        target = self.tol * (PROVISIONAL_FACTOR if provisional else 1.0)
        ff, R = resid(P, want_sensitivity)
        # ∂R_flux/∂q at the first iterate: the same fluxes, differentiated by the attitude too
        flux_sens = ab.net.sensitivity(ff, ab.face_basis) if want_sensitivity else None
        scale = max(float(np.max(np.abs(ff.F * ab.net.length))), float(np.max(np.abs(diag))), 1e-300)
        rn = _norm(R)
        fresh = False
        carried = self._lu_t != state.t
        if state.t != self._step_t:            # a new time step: the carried LU ages by one
            self._step_t = state.t
            self._lu_age += 1
            self._quadratic_age += 1
        if (self._lu is None or self._lu.shape[0] != ab.n
                or (carried and self.max_lu_age is not None and self._lu_age > self.max_lu_age)):
            self._factor(ff, diag, history, state.t)
            fresh, carried = True, False
        for it in range(1, self.max_newton + 1):
            rmax = float(np.max(np.abs(R))) / scale
            history.append(rmax)
            if rmax <= target:
                sol = self._finish(state, dt, P, hc, attitude, added_height, it - 1, rmax, nfac0, history, flux_sens)
                sol.confirmed = rmax <= self.tol
                return sol
            krylov = False
            r_lin = 0.0                  # max |R + J dP| / scale of the step (0: an exact LU solve)
            if carried and not fresh:
                dP = self._krylov_step(ff, diag, R, rmax)
                krylov = dP is not None
                if not krylov:
                    self._factor(ff, diag, history, state.t)
                    fresh, carried = True, False
                else:
                    r_lin = self._krylov.last_residual_max / scale
            # a Newton step with the current Jacobian (GMRES, or the LU just factorized at P), not
            # a chord step with the LU of an earlier iterate
            exact = krylov or fresh
            if not krylov:
                dP = self._lu.solve(-R)
            if not np.all(np.isfinite(dP)):
                raise ConvergenceError("transient Reynolds step", history, "non-finite Newton step")
            if float(np.max(np.abs(dP))) < 1e-14:        # converged to round-off in P
                return self._finish(state, dt, P, hc, attitude, added_height, it - 1, rmax, nfac0, history, flux_sens)
            neg = dP < 0
            alpha = 1.0
            if neg.any():
                alpha = min(1.0, float(np.min(0.5 * P[neg] / -dP[neg])))
            Pn = P + alpha * dP
            if exact and alpha == 1.0:
                predicted = self._predicted_residual(rmax, r_lin)
                if predicted <= target:
                    history.append(predicted)
                    sol = self._finish(state, dt, Pn, hc, attitude, added_height, it, predicted, nfac0, history,
                                       flux_sens)
                    sol.confirmed = predicted <= self.tol
                    return sol
            ffn, Rn = resid(Pn)
            rnn = _norm(Rn)
            ratio = rnn / rn if rn > 0 else 0.0
            if exact and alpha == 1.0 and rmax >= self._observe_above:
                # an upper bound of the quadratic term: |R(P + dP)| + |R + J dP|
                self._quadratic.append((float(np.max(np.abs(Rn))) / scale + r_lin) / (rmax * rmax))
                self._quadratic_age = 0
            if not np.isfinite(rnn) or ratio > 1.0:
                if fresh:
                    # a fresh Jacobian that does not decrease the residual: backtrack
                    for _ in range(10):
                        alpha *= 0.5
                        Pn = P + alpha * dP
                        ffn, Rn = resid(Pn)
                        rnn = _norm(Rn)
                        if np.isfinite(rnn) and rnn < rn:
                            break
                    else:
                        raise ConvergenceError("transient Reynolds step", history,
                                               "line search failed with a fresh Jacobian")
                else:
                    self._factor(ff, diag, history, state.t)   # stale factorization: refresh, retry
                    fresh = True
                    continue
            P, ff, R, rn = Pn, ffn, Rn, rnn
            if ratio > self.refactor_ratio or (not krylov and self._chord_iterations(
                    ratio, float(np.max(np.abs(R))) / scale) > self.max_chord):
                self._factor(ff, diag, history, state.t)
                fresh = True
            else:
                fresh = False
        raise ConvergenceError("transient Reynolds step", history,
                               f"no convergence in {self.max_newton} iterations (dt={dt:.3e} s)")

    def _krylov_step(self, ff, diag: np.ndarray, R: np.ndarray, rmax: float) -> np.ndarray | None:
        """Newton step with the current Jacobian by GMRES preconditioned with the LU carried over
        from an earlier time step (None when it does not converge in two restart cycles of
        ``krylov_iterations``).

        The film Jacobian drifts by ~10 % a step in moving contact, so the carried LU alone
        contracts the residual only ~10× per chord iteration, whereas a handful of preconditioned
        Krylov iterations (one back-substitution each, ~1/30 of a factorization) give the exact
        Newton step (:class:`~tfc.airbearing.krylov.RecycledGMRES`, lean: no per-iteration
        operator wrappers). The relative
        tolerance is set so that the linear error stays a tenth of what the Newton tolerance allows
        from the current residual (also in a provisional step: the observed Newton contractions
        of :meth:`_predicted_residual` then stay clear of the linear error, and its full Newton
        step is accepted on its predicted residual; a tenth of the provisional target instead
        saves 1.5 back-substitutions per coupled step at 128² but costs 0.7 flux evaluations more,
        whose predicted residuals then miss the target)."""
        J = self.ab.net.jacobian(ff)
        J.data[self._diag_idx] += diag
        rtol = min(0.1, max(0.1 * self.tol / rmax, 1e-12))
        dP, ok = self._krylov.solve(J, -R, self._lu.solve, rtol=rtol, max_cycles=2)
        return dP if ok else None

    def _predicted_residual(self, rmax: float, r_lin: float) -> float:
        r"""Bound on the scaled residual after a full Newton step from ``rmax``:
        :math:`r_{lin} + s\,C r^2` (∞ while fewer than 4 contractions have been observed or
        with ``newton_estimate_safety`` None).

        :math:`R(P + \delta P) = (R + J\delta P) + O(|\delta P|^2)`: the linear part ``r_lin`` is what
        GMRES left (0 after a solve with the LU of the current Jacobian), the quadratic constant C
        the largest observed :math:`r_{k+1}/r_k^2` of the recent full Newton steps taken from
        :math:`r_k \ge \sqrt{tol}` (where the quadratic term dominates) within the last
        :data:`QUADRATIC_MAX_AGE` time steps, and s the safety factor."""
        if (self.newton_estimate_safety is None or len(self._quadratic) < 4
                or self._quadratic_age > QUADRATIC_MAX_AGE):
            return math.inf
        return r_lin + self.newton_estimate_safety * max(self._quadratic) * rmax * rmax

    def _chord_iterations(self, ratio: float, rmax: float) -> float:
        """Chord iterations still needed to bring the scaled residual ``rmax`` to the tolerance at
        the observed contraction ``ratio`` (∞ when it does not contract)."""
        if rmax <= self.tol:
            return 0.0
        if not 0.0 < ratio < 1.0:
            return 0.0 if ratio <= 0.0 else math.inf
        return math.log(self.tol / rmax) / math.log(ratio)

    def _finish(self, state, dt, P, hc, attitude, added_height, its, rmax, nfac0, history, flux_sens=None):
        g = self.grid
        p = np.full(g.shape, self.ab.cond.p0)
        p[1:-1, 1:-1] = P.reshape(g.nx - 2, g.ny - 2) * self.ab.cond.p0
        new = TransientState(state.t + dt, P, P * hc, state.PH, dt)
        c0, _ = self._coefficients(state, dt)
        return TransientSolution(p, self.node_spacing(attitude, added_height), new, its, rmax,
                                 self.factorizations - nfac0, history, dt, c0, flux_sensitivity=flux_sens)

    def step_sensitivity(self, sol: TransientSolution, attitude: Attitude, xp: float, yp: float,
                         added_height: np.ndarray | None = None, return_dP: bool = False):
        """Tangent of one implicit step: :math:`d(F, M_p, M_r)/d(h_{TEC}, \\theta, \\varphi)_{n+1}`
        (moments about (xp, yp)) of the film at the end of the step, with the history fixed.

        :math:`dP/dq = -J_t^{-1}(\\partial R_{flux}/\\partial q + c_0 A P B/\\Delta t)` with the
        transient Jacobian :math:`J_t` (its current factorization: exact right after a refresh,
        a close approximation when it was factorized at an earlier iterate or step — the coupling's
        quasi-Newton corrects the rest) — the discrete film's stiffness including
        the squeeze/compression response over the step. Three back-substitutions. With
        ``return_dP`` also :math:`dP/dq` (n, 3), the first-order pressure update for a new attitude.
        """
        ab = self.ab
        P = sol.state.P
        if sol.flux_sensitivity is not None:
            # the fluxes differentiated at the step's first iterate: a start matrix as good (the
            # iterate is ~1e-4 from the solution, far closer than the carried LU to the Jacobian)
            C = sol.flux_sensitivity.copy()
        else:
            hf = self.face_spacing(attitude, added_height)
            ff = ab.flux_function(hf, want_dh=True)(*ab.net.gather(P))
            C = ab.net.sensitivity(ff, ab.face_basis)
        C += (sol.c0 * self.area / sol.dt * P)[:, None] * self._plane_basis
        dP = -self._lu.solve(C)
        G = ab.force_weights(xp, yp)
        return (G @ dP, dP) if return_dP else G @ dP

    # ------------------------------------------------------------------------------------
    def linearization(self, p: np.ndarray, attitude: Attitude,
                      added_height: np.ndarray | None = None) -> FilmLinearization:
        r"""Linearization of the semi-discrete film equation about a steady pressure ``p`` (Pa).

        :math:`A\,d(P\bar h)/dt + R_{flux}(P, q) = 0` perturbed about the steady state
        :math:`(P^*, q^*)` with :math:`R_{flux}(P^*, q^*) = 0` gives

        .. math:: A\bar h^*\,\delta\dot P + A P^* B\,\delta\dot q + J\,\delta P + S\,\delta q = 0,

        with the steady flux Jacobian :math:`J = \partial R/\partial P`, the attitude sensitivity
        :math:`S = \partial R/\partial q` (q = (h_TEC, θ, φ)) and the CV plane basis
        B — the film's own state equation, valid at any squeeze number (no quasi-static
        elimination of δP, unlike :meth:`squeeze_damping`).
        """
        ab = self.ab
        P = np.asarray(p, float)[1:-1, 1:-1].ravel() / ab.cond.p0
        hf = self.face_spacing(attitude, added_height)
        ff = ab.flux_function(hf, want_dh=True)(*ab.net.gather(P))
        return FilmLinearization(P=P, area=self.area, spacing=self.cv_spacing(attitude, added_height),
                                 plane_basis=self._plane_basis, jacobian=ab.net.jacobian(ff).tocsr(),
                                 sensitivity=ab.net.sensitivity(ff, ab.face_basis), p0=ab.cond.p0)

    # ------------------------------------------------------------------------------------
    def squeeze_damping(self, p: np.ndarray, attitude: Attitude, xp: float, yp: float,
                        added_height: np.ndarray | None = None) -> np.ndarray:
        """Low-frequency air-bearing damping :math:`D = \\partial(F, M_p, M_r)/\\partial(\\dot h_{TEC},
        \\dot\\theta, \\dot\\varphi)` (N s/m, ...; moments about (xp, yp)) at a steady pressure.

        First-order expansion in the frequency of the semi-discrete equation
        :math:`A\\,d(P\\bar h)/dt + R_{flux}(P, q) = 0` about the steady state: for slow motion
        :math:`P = P^*(q) + \\delta P` with the quasi-static sensitivity
        :math:`\\partial P^*/\\partial q = -J^{-1}\\partial R_{flux}/\\partial q`, and the time term
        :math:`A(\\bar h\\,\\partial P^*/\\partial q + P B)\\,\\dot q` (film compression + squeeze)
        is balanced by :math:`J\\,\\delta P`, so

        .. math:: D = G\\,\\big(-J^{-1} A\\,[\\bar h\\,\\partial P^*/\\partial q + P B]\\big)

        with the steady flux Jacobian J, the attitude basis B and the force/moment weights G. Verified
        in the tests against the out-of-phase force of slow prescribed oscillations of the full
        transient solver. Negative diagonal entries mean a force opposing the motion.
        """
        lin = self.linearization(p, attitude, added_height)
        lu = factorize(lin.jacobian, "squeeze damping")
        dPs = -lu.solve(lin.sensitivity)
        rhs = -(lin.capacity[:, None] * dPs + lin.squeeze)
        return self.ab.force_weights(xp, yp) @ lu.solve(rhs)

    def squeeze_source_pressure(self, p_init: np.ndarray, attitude: Attitude, rates: np.ndarray,
                                added_height: np.ndarray | None = None) -> np.ndarray:
        """Quasi-steady pressure (Pa, nodes) with a prescribed spacing rate: solves
        :math:`A_i P_i\\,\\partial\\bar h_i/\\partial t + \\sum F\\ell = 0` with
        :math:`\\partial\\bar h/\\partial t = B\\,\\dot q` for ``rates`` = (ḣ_TEC, θ̇, φ̇) (the
        squeeze-film limit of a film whose pressure changes slowly, e.g. the start of a
        parallel-plate squeeze)."""
        ab = self.ab
        hf = self.face_spacing(attitude, added_height)
        src = self.area * (self._plane_basis @ np.asarray(rates, float))
        P = np.asarray(p_init, float)[1:-1, 1:-1].ravel() / ab.cond.p0
        history: list[float] = []
        for _ in range(50):
            ff, Rf = self.residual_parts(P, hf)
            R = Rf + src * P
            scale = max(float(np.max(np.abs(ff.F * ab.net.length))), float(np.max(np.abs(src))), 1e-300)
            history.append(float(np.max(np.abs(R))) / scale)
            if history[-1] <= 1e-12:
                break
            J = ab.net.jacobian(ff)
            J.data[self._diag_idx] += src
            dP = spla.spsolve(J.tocsc(), -R)
            neg = dP < 0
            alpha = min(1.0, float(np.min(0.5 * P[neg] / -dP[neg]))) if neg.any() else 1.0
            P = P + alpha * dP
            if alpha * float(np.max(np.abs(dP))) < 1e-14:   # converged to round-off
                break
        else:
            raise ConvergenceError("squeeze-source pressure", history, "no convergence in 50 Newton iterations")
        out = np.full(self.grid.shape, ab.cond.p0)
        out[1:-1, 1:-1] = P.reshape(self.grid.nx - 2, self.grid.ny - 2) * ab.cond.p0
        return out


def transient_from_static(static: StaticAirBearing, **options: Any) -> TransientAirBearing:
    """Convenience constructor (options as :class:`TransientAirBearing`)."""
    return TransientAirBearing(static, **options)
