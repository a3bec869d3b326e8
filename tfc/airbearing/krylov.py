"""Right-preconditioned GMRES with a recycled subspace, for sequences of nearby Reynolds systems.

The implicit film steps of the coupled dynamics (:mod:`tfc.airbearing.transient`) solve one Newton
system :math:`J_k\\,x_k = b_k` per coupling iteration, with Jacobians that drift slowly from step to
step and a preconditioner :math:`M` (the LU of an earlier Jacobian) that is kept for many steps.
The preconditioned error :math:`M^{-1}J_k - I` is concentrated in the few hundred cells where the
spacing is smallest, the contact zone that the moving track changes every step (at 128², 150–350
Jacobian rows drift by more than 1 % between factorizations, the median row by 0.02 %), so the Newton
corrections of successive systems span nearly the same few directions. GCRO-type recycling
(Parks, de Sturler et al., SIAM J. Sci. Comput. 28:1651, 2006; de Sturler 1999) keeps the last
``k`` corrections :math:`U` and, for a new system,

1. forms :math:`C = J U` (``k`` sparse products, no preconditioner) and orthonormalizes it,
   :math:`C = Q R` (Cholesky QR, twice), so that :math:`J\\,(U R^{-1}) = Q` with orthonormal Q;
2. takes the best solution in span(U): :math:`x_0 = U R^{-1} Q^T b`,
   :math:`r_0 = (I - QQ^T) b`;
3. runs GMRES on the projected operator :math:`(I - QQ^T) J M^{-1}` from :math:`r_0`
   (Arnoldi vectors orthogonal to Q), minimizing the true residual over
   span(U) ⊕ M⁻¹K_m exactly.

The answer is the same linear solution as plain GMRES (to the requested relative residual
``rtol``); only the number of preconditioner applications (LU back-substitutions) falls. Measured on
the 128² femto film in moving partial contact (carried LU at most 5 steps old): 8.1 → 7.1 (k = 4)
and 6.7 (k = 8) back-substitutions per time step — but the k sparse products and the k×n
projections cost more than the ~1.4 back-substitutions they save, so the transient solver keeps
``keep = 0`` (plain GMRES, whose lean loop here has no per-iteration operator wrappers) by default.
"""
from __future__ import annotations

import math
from typing import Callable

import numpy as np


class RecycledGMRES:
    """Restarted, right-preconditioned GMRES that recycles the span of its last ``keep`` solutions.

    Parameters
    ----------
    keep : int
        Number of previous solutions kept as the recycled subspace (0: plain GMRES).
    restart : int
        Arnoldi vectors per cycle.
    """

    def __init__(self, keep: int = 8, restart: int = 12):
        self.keep, self.restart = int(keep), int(restart)
        self._U: list[np.ndarray] = []
        # the Arnoldi and preconditioned vectors (V, Z) of _cycle, kept between solves: allocating
        # them afresh (2 × 13 vectors, 3.2 MB at 128²) cost 0.3–0.8 ms of a 2.5–5 ms solve there
        self._basis: tuple[np.ndarray, np.ndarray] | None = None
        self.preconditioner_calls = 0
        #: max-norm of the true residual :math:`b - Ax` of the last :meth:`solve` (what the Newton
        #: step leaves of the linear residual: its nonlinear residual is this plus O(|x|²))
        self.last_residual_max = math.nan

    def reset(self) -> None:
        """Forget the recycled subspace (another grid or a restarted history)."""
        self._U = []

    def solve(self, A, b: np.ndarray, psolve: Callable[[np.ndarray], np.ndarray], *, rtol: float,
              max_cycles: int = 2) -> tuple[np.ndarray, bool]:
        """Solve ``A x = b`` to :math:`\\|b - Ax\\| \\le` rtol :math:`\\|b\\|`.

        ``A`` supports ``A @ x`` (sparse matrix); ``psolve`` applies :math:`M^{-1}`. Returns
        ``(x, converged)``; the convergence is judged on the true residual, and a converged
        solution joins the recycled subspace.
        """
        b = np.asarray(b, dtype=float)
        bnorm = float(np.sqrt(b @ b))
        if bnorm == 0.0:
            self.last_residual_max = 0.0
            return np.zeros_like(b), True
        target = rtol * bnorm
        if self._U and self._U[0].shape != b.shape:
            self.reset()
        x = np.zeros_like(b)
        r = b.copy()
        proj = self._recycled_basis(A) if self._U else None
        if proj is not None:
            U, Q = proj
            c = Q @ r
            x += c @ U
            r -= c @ Q
        converged = float(np.sqrt(r @ r)) <= target
        for _ in range(0 if converged else max_cycles):
            dz = self._cycle(A, r, psolve, None if proj is None else proj[1], target)
            w = A @ dz
            if proj is not None:                         # keep the update's image off range(Q)
                U, Q = proj
                c = Q @ w
                dz -= c @ U
                w -= c @ Q
            x += dz
            r -= w
            converged = float(np.sqrt(r @ r)) <= target
            if converged:
                break
        if converged and proj is not None:             # the updated residual, checked once
            r = b - A @ x
            converged = float(np.sqrt(r @ r)) <= target
        self.last_residual_max = float(np.max(np.abs(r)))
        if converged and self.keep > 0:
            self._U.append(x / max(float(np.sqrt(x @ x)), 1e-300))
            del self._U[:-self.keep]
        return x, converged

    def _recycled_basis(self, A) -> tuple[np.ndarray, np.ndarray] | None:
        """``(U, Q)`` (rows) with :math:`A U^T = Q^T` and orthonormal Q from the kept solutions.

        Cholesky QR, twice (CholQR2: orthonormal to round-off while cond(AU) < 10⁷), on the
        k×k Gram matrix — no n×k Householder QR; when the kept directions have become nearly
        dependent, modified Gram–Schmidt drops the dependent ones. None when none is left."""
        U = np.array(self._U)                          # (k, n)
        C = (A @ U.T).T                                # one sparse × (n, k) product
        try:
            for _ in range(2):
                L = np.linalg.cholesky(C @ C.T)        # C Cᵀ = L Lᵀ: rows of L⁻¹C orthonormal
                if not np.all(np.isfinite(L)) or np.min(np.abs(np.diag(L))) <= 1e-7 * np.max(np.abs(np.diag(L))):
                    raise np.linalg.LinAlgError("nearly dependent")
                C = np.linalg.solve(L, C)
                U = np.linalg.solve(L, U)
            return U, C
        except np.linalg.LinAlgError:
            pass
        Us: list[np.ndarray] = []
        Qs: list[np.ndarray] = []
        for u in reversed(self._U):                    # newest first
            c = A @ u
            u = u.copy()
            c0 = float(np.sqrt(c @ c))
            for _ in range(2):
                for q, v in zip(Qs, Us):
                    h = float(q @ c)
                    c -= h * q
                    u -= h * v
            cn = float(np.sqrt(c @ c))
            if cn <= 1e-8 * c0:
                continue
            Qs.append(c / cn)
            Us.append(u / cn)
        return (np.array(Us), np.array(Qs)) if Qs else None

    def _cycle(self, A, r0: np.ndarray, psolve, proj, target: float) -> np.ndarray:
        """One GMRES cycle on :math:`(I - QQ^T) A M^{-1}` from residual r0, Q the orthonormal
        rows ``proj`` (None: plain GMRES): returns :math:`Z y` (Z the preconditioned Arnoldi vectors,
        y the least-squares coefficients); the caller removes the update's component along U."""
        m = self.restart
        beta = float(np.sqrt(r0 @ r0))
        n = r0.size
        if self._basis is None or self._basis[1].shape != (m, n):
            self._basis = (np.empty((m + 1, n)), np.empty((m, n)))
        V, Z = self._basis                          # overwritten before read; the result is y @ Z, a new array
        H = np.zeros((m + 1, m))
        cs, sn = np.zeros(m), np.zeros(m)
        g = np.zeros(m + 1)
        g[0] = beta
        np.divide(r0, beta, out=V[0])
        k = 0
        for j in range(m):
            Z[j] = psolve(V[j])
            self.preconditioner_calls += 1
            w = A @ Z[j]
            if proj is not None:
                w -= (proj @ w) @ proj
            for _ in range(2):                      # classical Gram–Schmidt, twice
                h = V[: j + 1] @ w
                w -= h @ V[: j + 1]
                H[: j + 1, j] += h
            H[j + 1, j] = float(np.sqrt(w @ w))
            if H[j + 1, j] > 0.0:
                np.divide(w, H[j + 1, j], out=V[j + 1])
            for i in range(j):                      # the previous Givens rotations
                t = cs[i] * H[i, j] + sn[i] * H[i + 1, j]
                H[i + 1, j] = -sn[i] * H[i, j] + cs[i] * H[i + 1, j]
                H[i, j] = t
            den = float(np.hypot(H[j, j], H[j + 1, j]))
            cs[j], sn[j] = (H[j, j] / den, H[j + 1, j] / den) if den > 0.0 else (1.0, 0.0)
            H[j, j] = den
            H[j + 1, j] = 0.0
            g[j + 1] = -sn[j] * g[j]
            g[j] = cs[j] * g[j]
            k = j + 1
            if abs(g[j + 1]) <= 0.5 * target or den == 0.0:   # margin: the true residual decides
                break
        y = np.linalg.solve(np.triu(H[:k, :k]), g[:k])
        return y @ Z[:k]


#: Arnoldi vectors of :func:`stale_lu_gmres`: more preconditioned iterations than this and a new
#: factorization is cheaper (at 193² an LU costs ≈ 25 back-substitutions).
STALE_LU_RESTART = 12


def stale_lu_gmres(A, b: np.ndarray, psolve: Callable[[np.ndarray], np.ndarray], *, rtol: float,
                   restart: int | None = None) -> np.ndarray | None:
    """``A x = b`` by one cycle of right-preconditioned GMRES with ``psolve`` (the LU of an earlier,
    nearby Jacobian) to :math:`\\|b - Ax\\|_2 \\le` ``rtol`` :math:`\\|b\\|_2`, judged on the true
    residual; ``None`` when ``restart`` (default :data:`STALE_LU_RESTART`) preconditioned
    iterations do not reach it (the caller
    factorizes instead). The static Newton of the coupled TFC loop (:mod:`tfc.airbearing.steady`)
    carries its last LU from one coupling iteration to the next this way, as the transient solver
    carries its LU from step to step."""
    m = STALE_LU_RESTART if restart is None else int(restart)
    x, ok = RecycledGMRES(keep=0, restart=m).solve(A, b, psolve, rtol=rtol, max_cycles=1)
    if not ok or not np.all(np.isfinite(x)):
        return None
    return x
