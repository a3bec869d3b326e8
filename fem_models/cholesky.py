"""Sparse Cholesky factorization of the FE body's SPD operators, and the solve policy.

The elastic stiffness of the slider never changes in a coupled TFC loop (spec §8.1 step 4): only
its right-hand side :math:`C\\,(T - T_{ref})` does. A factorization :math:`P A P^T = L L^T`
computed once turns every later elastic solve into two triangular solves,

.. math::

    x = P^T L^{-T} L^{-1} P\\, b ,

and the conduction matrix of each ABS load (:math:`K + M_{abs}`, new per coupling iteration, its
Robin term changed a little) is solved by CG preconditioned with the factor of an earlier ABS
load's matrix (:meth:`OperatorSolver.refresh`), factorized anew when that CG contracts poorly.

The factorization is CHOLMOD's supernodal Cholesky through one of two optional bindings, imported
lazily, the first of :data:`CHOLESKY_BACKENDS` that imports: ``cvxopt`` (GPL-3, a wheel with its
own SuiteSparse; ``pip install tfc[direct-gpl]``) or ``scikit-sparse`` (BSD-2, built against the
system SuiteSparse; ``pip install tfc[direct]``). Both run CHOLMOD on the same order and give the
same numbers; cvxopt factorizes 1.4–2× faster, scikit-sparse solves as fast or faster with a third
of the memory (measured, docs/fem.md), hence cvxopt first where both are installed. The fill-reducing order is a geometric nested dissection of the
tensor-product node grid (:func:`tensor_nested_dissection`): on the slider's thin graded meshes it
factorizes 1.6× faster and with less fill than CHOLMOD's default AMD order (measured,
docs/fem.md). Without either package every solve stays AMG-preconditioned CG
(:class:`fem_models.elasticity.AMGSolver`).

Policy (:class:`OperatorSolver`, ``method``):

* ``"amg"`` — AMG-PCG for every solve;
* ``"direct"`` — factorize at the first solve (AMG-PCG when the package is missing);
* ``"auto"`` (default) — AMG-PCG until the caller announces that the operator will be solved
  again (:meth:`OperatorSolver.expect_resolves`; :class:`fem_models.SliderBody` does at the
  second ABS load, a coupled loop before its first), then factorize once.
"""
from __future__ import annotations

import copy
import logging
import os
import time

import numpy as np
import scipy.sparse as sp

from tfc.errors import ConfigError, ConvergenceError, Problem
from tfc.ordering import tensor_nested_dissection

__all__ = ["SOLVER_METHODS", "CHOLESKY_BACKENDS", "cholmod_available", "cholesky_backend",
           "tensor_nested_dissection", "constrain", "CholeskySolver", "OperatorSolver", "check_method"]

log = logging.getLogger(__name__)
_NO_PACKAGE_LOGGED = False

SOLVER_METHODS = ("auto", "amg", "direct")


def check_method(name: str, value: str) -> str:
    """``value`` if it is one of :data:`SOLVER_METHODS`, else a ConfigError naming ``name``."""
    if value not in SOLVER_METHODS:
        raise ConfigError([Problem(name, f"must be one of {', '.join(SOLVER_METHODS)}", value)])
    return value


#: CHOLMOD bindings in order of preference (the faster factorization first, docs/fem.md).
CHOLESKY_BACKENDS = ("cvxopt", "scikit-sparse")
_BACKEND_MODULES = {"scikit-sparse": "sksparse.cholmod", "cvxopt": "cvxopt.cholmod"}


def _module_imports(backend: str) -> bool:
    import importlib

    try:
        importlib.import_module(_BACKEND_MODULES[backend])
    except ImportError:
        return False
    return True


#: environment variable that pins the binding ("cvxopt", "scikit-sparse") or turns the direct path
#: off ("none"), so that runs on machines with different extras installed take the same solve path
BACKEND_ENV = "TFC_CHOLESKY"


def cholesky_backend() -> str | None:
    """The CHOLMOD binding to use, or None for AMG-PCG only.

    The first of :data:`CHOLESKY_BACKENDS` whose binding imports, unless the environment variable
    :data:`BACKEND_ENV` names one of them (used when it imports) or is ``"none"``.
    """
    pinned = os.environ.get(BACKEND_ENV, "").strip().lower()
    if pinned == "none":
        return None
    if pinned:
        if pinned not in CHOLESKY_BACKENDS:
            raise ConfigError([Problem(f"environment {BACKEND_ENV}", f"must be one of {', '.join(CHOLESKY_BACKENDS)} "
                                              "or none", pinned)])
        return pinned if _module_imports(pinned) else None
    return next((name for name in CHOLESKY_BACKENDS if _module_imports(name)), None)


def cholmod_available() -> bool:
    """True when an optional CHOLMOD binding (:data:`CHOLESKY_BACKENDS`) imports."""
    return cholesky_backend() is not None


def constrain(A: sp.spmatrix, fixed: np.ndarray) -> tuple[sp.csr_matrix, np.ndarray]:
    """``A`` with the rows and columns of the ``fixed`` DOFs zeroed and their diagonal kept
    (homogeneous Dirichlet constraints that leave the matrix SPD), and the 0/1 mask of free DOFs."""
    keep = np.ones(A.shape[0])
    fixed = np.asarray(fixed, dtype=int)
    if fixed.size == 0:  # nothing to constrain (the conduction operators): no products
        Am = sp.csr_matrix(A, copy=True)
        Am.eliminate_zeros()
        return Am, keep
    keep[fixed] = 0.0
    D = sp.diags(keep)
    d = A.diagonal()
    d = np.where(d > 0, d, 1.0)
    Am = (D @ A @ D + sp.diags((1.0 - keep) * d)).tocsr()
    Am.eliminate_zeros()
    return Am, keep


class CholeskySolver:
    """CHOLMOD supernodal Cholesky of an SPD matrix, factorized at construction.

    Parameters
    ----------
    A : sparse matrix
        Symmetric positive definite (constraints already applied).
    order : ndarray of int, optional
        Fill-reducing elimination order (default CHOLMOD's AMD).
    backend : {"cvxopt", "scikit-sparse"}, optional
        The CHOLMOD binding (default :func:`cholesky_backend`).

    Raises
    ------
    ImportError
        Without a CHOLMOD binding.
    ArithmeticError
        When ``A`` is not positive definite.
    """

    def __init__(self, A: sp.spmatrix, order: np.ndarray | None = None, backend: str | None = None) -> None:
        backend = backend or cholesky_backend()
        if backend is None:
            raise ImportError("no CHOLMOD binding: pip install tfc[direct]")
        self.n, self.backend = A.shape[0], backend
        t = time.perf_counter()
        if backend == "scikit-sparse":
            self._init_sksparse(A, order)
        else:
            self._init_cvxopt(A, order)
        self.factor_s = time.perf_counter() - t

    def _init_sksparse(self, A: sp.spmatrix, order: np.ndarray | None) -> None:
        from sksparse.cholmod import CholmodNotPositiveDefiniteError, cholesky

        # scikit-sparse 0.4 takes no user order: factorize P A Pᵀ in its natural order instead
        self._perm = None if order is None else np.asarray(order, dtype=np.int64)
        Ap = A if self._perm is None else sp.csr_matrix(A)[self._perm][:, self._perm]
        Ap = sp.csc_matrix(Ap)
        Ap.sort_indices()
        try:
            self._F = cholesky(Ap, mode="supernodal",
                               ordering_method="default" if self._perm is None else "natural")
        except CholmodNotPositiveDefiniteError as e:
            raise ArithmeticError(str(e)) from e

    def _init_cvxopt(self, A: sp.spmatrix, order: np.ndarray | None) -> None:
        import cvxopt
        import cvxopt.cholmod as cholmod

        n = self.n
        lo = sp.tril(A, format="coo")
        M = cvxopt.spmatrix(cvxopt.matrix(lo.data.astype(float)),
                            cvxopt.matrix(lo.row.astype(np.int64), tc="i"),
                            cvxopt.matrix(lo.col.astype(np.int64), tc="i"), (n, n))
        del lo
        cholmod.options["supernodal"] = 2  # LLᵀ, supernodal (BLAS-3 dense blocks)
        if order is None:
            self._F = cholmod.symbolic(M, uplo="L")
        else:
            self._F = cholmod.symbolic(M, p=cvxopt.matrix(np.asarray(order, dtype=np.int64), tc="i"), uplo="L")
        cholmod.numeric(M, self._F)
        self._cvxopt, self._cholmod = cvxopt, cholmod

    def solve(self, b: np.ndarray) -> np.ndarray:
        """``A⁻¹ b`` for one (n,) or several (n, k) right-hand sides."""
        if self.backend == "scikit-sparse":
            B = np.asarray(b, dtype=float).reshape(self.n, -1)
            if self._perm is None:
                return self._F(B).reshape(np.shape(b))
            x = np.empty_like(B)
            x[self._perm] = self._F(B[self._perm])
            return x.reshape(np.shape(b))
        B = self._cvxopt.matrix(np.array(b, dtype=float, order="F").reshape(self.n, -1))
        self._cholmod.solve(self._F, B)
        return np.array(B).reshape(np.shape(b))


class OperatorSolver:
    """Solves ``A x = b`` with the DOFs ``fixed`` held at zero, by AMG-PCG or a Cholesky factor
    computed once (policy in the module docstring).

    Parameters
    ----------
    A, fixed, P, ncomp, tol, maxiter, coarse_modes :
        As :class:`fem_models.elasticity.AMGSolver` (``P`` the preconditioner surrogate,
        ``coarse_modes`` the vectors its CG deflates).
    order : ndarray of int, optional
        Node elimination order (:func:`tensor_nested_dissection`); DOF ``ncomp*i + c`` follows
        node ``i``.
    method : {"auto", "amg", "direct"}
    name : str
        Names the operator in log lines.

    Attributes
    ----------
    Am : csr_matrix
        The constrained operator. ``history`` and :attr:`iterations` as AMGSolver's (0 iterations
        for a factorized solve, whose history is its one relative residual).
    """

    def __init__(self, A: sp.spmatrix, fixed: np.ndarray, P: sp.spmatrix | None = None, *,
                 ncomp: int = 1, tol: float = 1e-10, maxiter: int = 1000,
                 order: np.ndarray | None = None, method: str = "auto", name: str = "operator",
                 coarse_modes: np.ndarray | None = None) -> None:
        self.method = check_method("solver method", method)
        self.Am, self._keep = constrain(A, fixed)
        self._P, self._fixed = P, np.asarray(fixed, dtype=int)
        self.ncomp, self.tol, self.maxiter, self.name = int(ncomp), float(tol), int(maxiter), name
        self._modes = coarse_modes
        self._order = None if order is None else (
            self.ncomp * np.asarray(order, dtype=np.int64)[:, None] + np.arange(self.ncomp)).ravel()
        self._amg = None
        self._chol: CholeskySolver | None = None
        self._want_factor = method == "direct"
        self._direct_failed = False
        self._stale = self._refactor_next = False
        self._hist_max: list[float] = []
        self.history: list[float] = []
        self.last_product: np.ndarray | None = None
        self.timings: dict[str, float] = {}

    def expect_resolves(self) -> None:
        """Announce further solves with this operator: ``auto`` factorizes at the next solve."""
        if self.method == "auto":
            self._want_factor = True

    def detached(self) -> "OperatorSolver":
        """A copy whose solves leave this solver's state (history, stale-factor flags, AMG
        tolerance) alone; the operator, the factor and the AMG hierarchy are shared."""
        new = copy.copy(self)
        if self._amg is not None:
            new._amg = copy.copy(self._amg)
        new.history, new._hist_max, new.timings = list(self.history), list(self._hist_max), dict(self.timings)
        return new

    @property
    def factorized(self) -> bool:
        return self._chol is not None

    @property
    def stale(self) -> bool:
        """The factor is of an earlier operator (:meth:`refresh`): solves are CG on it."""
        return self._stale

    def factorize(self) -> bool:
        """Factorize now if the policy asks for it; True when solves use the factor."""
        return self._factor() is not None

    def _factor(self) -> CholeskySolver | None:
        if self._chol is None and self._want_factor and not self._direct_failed:
            try:
                self._chol = CholeskySolver(self.Am, self._order)
            except ImportError:
                self._direct_failed = True
                global _NO_PACKAGE_LOGGED
                if not _NO_PACKAGE_LOGGED:   # once per process, not once per conduction operator
                    _NO_PACKAGE_LOGGED = True
                    log.info("no sparse Cholesky package (pip install tfc[direct]): the FE body solves "
                             "by AMG-PCG")
            except ArithmeticError as e:
                self._direct_failed = True
                log.warning("%s: Cholesky factorization failed (%s); AMG-PCG", self.name, e)
            else:
                self.timings["factor_s"] = self._chol.factor_s
                log.info("%s: %d dofs factorized in %.2f s (%s)", self.name, self.Am.shape[0],
                         self._chol.factor_s, self._chol.backend)
        return self._chol

    def amg(self):
        """The AMG-PCG solver (built at first use)."""
        if self._amg is None:
            from .elasticity import AMGSolver

            t = time.perf_counter()
            self._amg = AMGSolver(self.Am, self._fixed, P=self._P, ncomp=self.ncomp, tol=self.tol,
                                  maxiter=self.maxiter, constrained=True, coarse_modes=self._modes)
            self.timings["amg_setup_s"] = time.perf_counter() - t
        return self._amg

    def set_tolerance(self, tol: float) -> None:
        """Relative residual tolerance of the solves from now on."""
        self.tol = float(tol)
        if self._amg is not None:
            self._amg.tol = self.tol

    def borrow_amg(self, other: "OperatorSolver") -> None:
        """Precondition the AMG-PCG solves of this operator with the hierarchy of ``other`` (a
        nearby operator with the same constrained DOFs: the conduction matrix of an earlier ABS
        load, whose Robin term differs a little), instead of building one: the hierarchy's
        setup is skipped and CG on the exact operator keeps the tolerance."""
        amg = other.amg().with_operator(self.Am)
        amg.tol = self.tol
        self._amg = amg
        self.timings["amg_setup_s"] = 0.0

    def refresh(self, A: sp.spmatrix, P: sp.spmatrix | None = None) -> None:
        """Replace the operator (same constrained DOFs) by a nearby one, e.g. the conduction matrix
        of the next ABS load. A factor of an earlier operator is kept as the preconditioner of CG
        on the new one (a few iterations when the two differ a little); when that CG needs more
        than ``stale_iterations`` iterations the new operator is factorized for the next solves."""
        self.Am, _ = constrain(A, self._fixed)
        self._P, self._amg = P, None
        self._stale = self._chol is not None

    #: CG iterations on a stale factor above which the operator is factorized anew.
    stale_iterations = 8

    def _stale_pcg(self, b: np.ndarray, x0: np.ndarray | None) -> np.ndarray:
        import scipy.sparse.linalg as spla

        if b.ndim == 2:
            cols = [self._stale_pcg(b[:, j], None if x0 is None else x0[:, j]) for j in range(b.shape[1])]
            self.history = self._hist_max
            return np.stack(cols, axis=1)
        bm = b * self._keep
        nb = float(np.linalg.norm(bm))
        if nb == 0.0:
            return np.zeros_like(b)
        n = bm.size
        hist: list[float] = []
        M = spla.LinearOperator((n, n), matvec=lambda r: self._chol.solve(r * self._keep) * self._keep,
                                dtype=float)
        x, info = spla.cg(self.Am, bm, x0=None if x0 is None else x0 * self._keep, rtol=self.tol, atol=0.0,
                          maxiter=4 * self.stale_iterations, M=M, callback=lambda xk: hist.append(np.nan))
        rel = float(np.linalg.norm(bm - self.Am @ x)) / nb
        if not np.isfinite(rel) or (info != 0 and rel > 10 * self.tol):
            log.debug("%s: CG on the stale factor stopped at %.2e; refactorizing", self.name, rel)
            self._refactor()
            return self.solve(b)
        if len(hist) > self.stale_iterations:
            self._refactor_next = True
        self.history = hist + [rel]
        if len(self.history) > len(self._hist_max):
            self._hist_max = self.history
        return x * self._keep

    def _refactor(self) -> None:
        self._chol, self._stale, self._refactor_next = None, False, False
        self._factor()

    def solve(self, b: np.ndarray, x0: np.ndarray | None = None) -> np.ndarray:
        """Solution with zero at the fixed DOFs for one (n,) or several (n, k) right-hand sides;
        ConvergenceError if the tolerance is not met. ``last_product`` is then A x (masked) of an
        AMG-PCG solve of one right-hand side, else None."""
        self.last_product = None
        if self._stale:
            if self._refactor_next:
                self._refactor()
            else:
                self._hist_max = []
                return self._stale_pcg(b, x0)
        chol = self._factor()
        if chol is None:
            if b.ndim == 2:
                return np.stack([self.solve(b[:, j], None if x0 is None else x0[:, j])
                                 for j in range(b.shape[1])], axis=1)
            amg = self.amg()
            x = amg.solve(b, x0)
            self.history, self.last_product = amg.history, amg.last_product
            return x
        keep = self._keep if b.ndim == 1 else self._keep[:, None]
        bm = b * keep
        if b.ndim == 2:  # a zero right-hand side (no sink/source field) costs no triangular solve
            live = np.flatnonzero(np.any(bm != 0.0, axis=0))
            x = np.zeros_like(bm)
            if live.size:
                x[:, live] = chol.solve(bm[:, live]) * keep
        else:
            x = chol.solve(bm) * keep
        nb = np.linalg.norm(bm, axis=0)
        rel = np.linalg.norm(bm - self.Am @ x, axis=0) / np.where(nb > 0, nb, 1.0)
        rel = float(np.max(rel))
        self.history = [rel]
        if not np.isfinite(rel) or rel > 10 * self.tol:
            raise ConvergenceError(f"{self.name} Cholesky solve", [rel],
                                   f"relative residual {rel:.3e} > tolerance {self.tol:.1e}")
        return x

    @property
    def iterations(self) -> int:
        return max(len(self.history) - 1, 0)

    @property
    def uses(self) -> str:
        """``"direct"`` once factorized, else ``"amg"``."""
        return "direct" if self._chol is not None else "amg"
