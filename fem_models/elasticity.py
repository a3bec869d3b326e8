"""Linear thermoelasticity of the slider body with mixed materials (spec §7.8, §7.9, §13).

.. math::

    -\\nabla\\cdot\\sigma = 0,\\qquad
    \\sigma = 2\\mu\\,\\varepsilon(u) + \\lambda\\,\\mathrm{tr}\\,\\varepsilon(u)\\,I
              - \\beta\\,(T - T_{ref})\\,I,\\qquad \\beta = \\frac{E\\alpha}{1-2\\nu},

traction-free except for the displacement constraints. :math:`T_{ref}` is the stress-free
reference temperature (default 25 °C), separate from the ambient temperature, so a body that is
warmer than :math:`T_{ref}` expands even with the heater off. Galerkin Q1 vector elements give

.. math::

    A\\,u = C\\,(T - T_{ref}),\\qquad A_{ij} = \\int \\sigma(\\phi_j):\\varepsilon(\\phi_i),\\quad
    C_{ij} = \\int \\beta\\,\\psi_j\\,\\nabla\\cdot\\phi_i ,

with :math:`\\psi_j` the temperature basis; :math:`A` and :math:`C` are assembled once per mesh.
Since :math:`\\nabla\\cdot r = 0` for every infinitesimal rigid motion :math:`r` (which the Q1
space contains exactly), :math:`R^T C = 0`: the thermal load is exactly self-equilibrated, so the
free body with 3-2-1 point constraints carries no reactions and its deformation does not depend
on the constraint choice (only its rigid motion does).

Constraints (spec §7.9):

* ``back-fixed`` — CML convention: ``u_z = 0`` on the back face and the two back corners at the
  leading edge fixed fully;
* ``back-roller`` — as ``back-fixed``, but the second corner (0, W, T) only fixed in x (a roller
  along y): the in-plane supports are then statically determinate, so a uniform temperature
  change (the drive's ambient away from the stress-free temperature) expands a homogeneous body
  free of stress, u = α ΔT (x − x₁), whereas ``back-fixed`` holds the width between the two
  corners and adds a constraint stress of the order E α ΔT near the leading edge;
* ``back-clamped`` — all back-face displacements zero;
* ``free`` — 3-2-1: point 1 fixes (x, y, z), point 2 fixes (y, z), point 3 fixes z. The rigid
  motion is then removed by the L2(Ω) projection :math:`u \\leftarrow u - R(R^TMR)^{-1}R^TMu`
  onto the complement of the six rigid modes (M the mass matrix), which makes the displacement
  field unique and identical for every admissible 3-2-1 choice.

Solver: preconditioned CG on the Q1 operator, preconditioned by Ruge–Stüben AMG V-cycles on the
displacement-component blocks of the vertex-quadrature surrogate (see :class:`AMGSolver`).
"""
from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from skfem import BilinearForm
from skfem.helpers import ddot, div, sym_grad, trace

from tfc.errors import ConfigError, ConvergenceError, Problem

__all__ = ["ElasticOperators", "assemble_elasticity", "rigid_modes", "constrained_dofs",
           "CONSTRAINTS", "AMGSolver"]

log = logging.getLogger(__name__)

CONSTRAINTS = ("back-fixed", "back-roller", "back-clamped", "free")


@BilinearForm
def elastic_form(u, v, w):
    """∫ 2μ ε(u):ε(v) + λ tr ε(u) tr ε(v)."""
    eu, ev = sym_grad(u), sym_grad(v)
    return 2.0 * w.mu * ddot(eu, ev) + w.lam * trace(eu) * trace(ev)


@BilinearForm
def thermal_coupling(t, v, w):
    """∫ β t ∇·v (trial: temperature, test: displacement)."""
    return w.beta * t * div(v)


def rigid_modes(p: np.ndarray, center: np.ndarray | None = None) -> np.ndarray:
    """The six infinitesimal rigid motions at nodes ``p`` (3, n), interleaved DOFs, shape (3n, 6).

    Columns: translations x, y, z and rotations about x, y, z (about ``center``).
    """
    n = p.shape[1]
    c = p.mean(axis=1) if center is None else np.asarray(center)
    d = p - c[:, None]
    R = np.zeros((3 * n, 6))
    for a in range(3):
        R[a::3, a] = 1.0
    # rotation about x: (0, -z, y); about y: (z, 0, -x); about z: (-y, x, 0)
    R[1::3, 3], R[2::3, 3] = -d[2], d[1]
    R[0::3, 4], R[2::3, 4] = d[2], -d[0]
    R[0::3, 5], R[1::3, 5] = -d[1], d[0]
    return R


@dataclass(eq=False)
class ElasticOperators:
    """Mesh-fixed elastic operators: stiffness A, thermal coupling C, rigid modes R."""

    n: int
    A: sp.csr_matrix
    A_lumped: sp.csr_matrix
    C: sp.csr_matrix
    R: np.ndarray


def assemble_elasticity(bm, lam: np.ndarray, mu: np.ndarray, beta: np.ndarray) -> ElasticOperators:
    """Assemble A (stiffness) and C (thermal coupling) for per-element λ, μ, β (exact box
    integration, :mod:`fem_models.assembly`)."""
    a = bm.assembler
    lam, mu = np.asarray(lam, float), np.asarray(mu, float)
    A = a.elasticity(lam, mu)
    AL = a.elasticity(lam, mu, lumped=True)
    C = a.coupling(np.asarray(beta, float))
    return ElasticOperators(3 * a.n, A, AL, C, rigid_modes(bm.mesh.p))


def constrained_dofs(constraint: str, bm, points=None) -> np.ndarray:
    """DOF numbers (interleaved x, y, z per node) fixed by ``constraint``.

    Parameters
    ----------
    constraint : {"back-fixed", "back-roller", "back-clamped", "free"}
    bm : BodyMesh
    points : sequence of three (x, y, z), optional
        3-2-1 points for ``free`` (snapped to the nearest nodes). Default: ABS corners
        (0, 0, 0), (L, 0, 0), (0, W, 0).
    """
    if constraint not in CONSTRAINTS:
        from tfc.registry import did_you_mean
        raise ConfigError([Problem("body.constraint", f"unknown constraint {constraint!r}"
                                   + did_you_mean(constraint, CONSTRAINTS)
                                   + "; allowed: " + ", ".join(CONSTRAINTS), constraint)])
    nid = bm.node_id
    back = nid[:, :, -1].ravel()
    if constraint == "back-clamped":
        return np.sort(np.concatenate([3 * back, 3 * back + 1, 3 * back + 2]))
    if constraint in ("back-fixed", "back-roller"):
        c1, c2 = nid[0, 0, -1], nid[0, -1, -1]
        corner2 = [3 * c2, 3 * c2 + 1] if constraint == "back-fixed" else [3 * c2]
        d = np.concatenate([3 * back + 2, [3 * c1, 3 * c1 + 1], corner2])
        return np.unique(d)
    L, W = bm.x[-1], bm.y[-1]
    pts = np.asarray(points if points is not None else [(0, 0, 0), (L, 0, 0), (0, W, 0)], float)
    if pts.shape != (3, 3):
        raise ConfigError([Problem("body.free_points", "need three (x, y, z) points", points)])
    p = bm.mesh.p
    ids = [int(np.argmin(np.sum((p - q[:, None]) ** 2, axis=0))) for q in pts]
    a, b, c = (p[:, i] for i in ids)
    ab = b - a
    nrm = np.cross(ab, c - a)
    ax2 = int(np.argmax(np.abs(ab)))  # point 2 is free along the a->b direction
    fixed2 = [k for k in range(3) if k != ax2]
    ax3 = int(np.argmax(np.abs(nrm)))  # point 3 is held normal to the plane of the points
    d = np.array(sorted([3 * ids[0], 3 * ids[0] + 1, 3 * ids[0] + 2]
                        + [3 * ids[1] + k for k in fixed2] + [3 * ids[2] + ax3]))
    # the six constraints must remove the six rigid modes: R[d] (6x6) nonsingular
    Rd = rigid_modes(p[:, ids], center=p[:, ids[0]])
    sel = np.concatenate([[0, 1, 2], [3 + k for k in fixed2], [6 + ax3]])
    if len(set(ids)) < 3 or np.linalg.matrix_rank(Rd[sel], tol=1e-9 * max(L, W)) < 6:
        raise ConfigError([Problem("body.free_points", "3-2-1 points must be three distinct, "
                                   "non-collinear nodes that remove all six rigid motions",
                                   pts.tolist())])
    return d


class _VCycle:
    """One symmetric V(1,1)-cycle from x = 0 on a Ruge–Stüben hierarchy: a forward Gauss–Seidel
    sweep before each coarse correction and a backward one after it (so the cycle is a symmetric
    preconditioner for CG; pyamg's default symmetric sweeps on both sides cost twice the smoothing
    for one more iteration in 43, measured on femto-tfc), the coarsest level by its pseudo-inverse.
    The cycle runs on the hierarchy's matrices directly: pyamg's ``aspreconditioner`` adds two
    fine-level residual norms and a tolerance check to every application."""

    def __init__(self, ml) -> None:
        import scipy.linalg as sla
        from pyamg import amg_core

        self.levels = [(lv.A.tocsr(), lv.P.tocsr(), lv.R.tocsr()) for lv in ml.levels[:-1]]
        self.coarse = sla.pinv(ml.levels[-1].A.toarray())  # as pyamg's "pinv" coarse solver
        self._gauss_seidel = amg_core.gauss_seidel

    def __call__(self, b: np.ndarray) -> np.ndarray:
        return self._cycle(0, np.ascontiguousarray(b, dtype=float))

    def _cycle(self, lvl: int, b: np.ndarray) -> np.ndarray:
        if lvl == len(self.levels):
            return self.coarse @ b
        A, P, R = self.levels[lvl]
        n = A.shape[0]
        x = np.zeros_like(b)
        self._gauss_seidel(A.indptr, A.indices, A.data, x, b, 0, n, 1)
        x += P @ self._cycle(lvl + 1, R @ (b - A @ x))
        self._gauss_seidel(A.indptr, A.indices, A.data, x, b, n - 1, -1, -1)
        return x


class AMGSolver:
    """Preconditioned CG for ``A x = b`` with the DOFs ``fixed`` held at zero.

    The preconditioner is built from a *surrogate* matrix ``P`` (default ``A``): per node
    component, one classical Ruge–Stüben AMG V-cycle on the component block
    ``P[c::ncomp, c::ncomp]`` (block-diagonal "unknown" approach, :class:`_VCycle`). With ``P``
    the vertex-quadrature (lumped) operator of :mod:`fem_models.assembly` — an M-matrix stencil
    whose strong couplings follow the mesh anisotropy — this converges in a few tens of
    iterations on the strongly graded tensor meshes of the slider (aspect ratios of several
    hundred), where smoothed aggregation on the Q1 matrix itself needs 100–140 (measured,
    docs/fem.md).

    **Deflation** (``coarse_modes``, the six rigid motions for the elastic body): the component
    blocks see a rigid in-plane motion held only by the corner constraints as a stiff one, so the
    preconditioned operator has an isolated small eigenvalue (4.9e-3 against a bulk in
    [0.11, 1.72] on femto-tfc at mesh 1.0, κ 352 instead of 16) that costs about 15 of 42
    iterations. Deflated CG (Saad, Yeung, Erhel & Guyomarc'h 2000) keeps every search direction
    A-orthogonal to the constrained modes :math:`W` (:math:`W^TAW = I`):

    .. math::

        x_0 \\leftarrow x_0 + W W^T r_0,\\qquad
        p_{j+1} = z_{j+1} + \\beta_j p_j - W (AW)^T z_{j+1},

    which solves the same system (the residual is :math:`W`-orthogonal from the start, the
    tolerance is on the true residual) at one small projection per iteration.

    Constraints are imposed by zeroing rows and columns and keeping the original diagonal, which
    leaves the system symmetric positive definite.

    Parameters
    ----------
    A : sparse matrix
        Symmetric positive (semi-)definite operator before constraints.
    fixed : ndarray of int
        Constrained DOFs (homogeneous Dirichlet).
    P : sparse matrix, optional
        Surrogate for the preconditioner (same shape and constraints as ``A``).
    ncomp : int
        Number of interleaved components (3 for elasticity).
    tol : float
        Relative residual tolerance.
    constrained : bool
        ``A`` has the constraints applied already (:func:`fem_models.cholesky.constrain`).
    coarse_modes : ndarray (n, k), optional
        Vectors to deflate (masked by the constraints here; A-orthonormalized, dependent ones
        dropped).

    Attributes
    ----------
    last_product : ndarray
        ``A x`` of the last solution (from its true-residual check): the recycling bases of
        :class:`fem_models.SliderBody` keep it, so that a Galerkin guess costs no product.
    """

    def __init__(self, A: sp.spmatrix, fixed: np.ndarray, P: sp.spmatrix | None = None,
                 ncomp: int = 1, tol: float = 1e-10, maxiter: int = 1000, constrained: bool = False,
                 coarse_modes: np.ndarray | None = None) -> None:
        import pyamg

        from .cholesky import constrain

        if constrained:
            self.Am = A.tocsr()
            self._keep = np.ones(A.shape[0])
            self._keep[np.asarray(fixed, dtype=int)] = 0.0
        else:
            self.Am, self._keep = constrain(A, fixed)
        Pm = self.Am if P is None else constrain(P, fixed)[0]
        self.ncomp, self.tol, self.maxiter = int(ncomp), float(tol), int(maxiter)
        self.levels = [pyamg.ruge_stuben_solver(Pm[c::ncomp, c::ncomp].tocsr(), max_coarse=400)
                       for c in range(ncomp)]
        self._prec = [_VCycle(ml) for ml in self.levels]
        self._modes = None if coarse_modes is None else np.asarray(coarse_modes, float)
        self._deflation()
        self.history: list[float] = []
        self.last_product: np.ndarray | None = None

    def _deflation(self) -> None:
        """``W`` (A-orthonormal, masked) and ``AW`` of the coarse modes for the current ``Am``."""
        self._W = self._AW = None
        if self._modes is None:
            return
        W = self._modes * self._keep[:, None]
        AW = self.Am @ W
        e = np.sqrt(np.maximum(np.einsum("ij,ij->j", W, AW), 0.0))
        live = e > 0
        if not live.any():
            return
        W, AW = W[:, live] / e[live], AW[:, live] / e[live]   # unit energy: G's scale is O(1)
        lam, V = np.linalg.eigh(W.T @ AW)
        ok = lam > 1e-8 * lam.max()   # (nearly) dependent modes add nothing
        T = V[:, ok] / np.sqrt(lam[ok])
        W, AW = W @ T, AW @ T
        # one re-orthonormalization: WᵀAW = I to round-off, which the projections rely on
        L = np.linalg.cholesky(W.T @ AW)
        Li = np.linalg.inv(L).T
        self._W, self._AW = W @ Li, AW @ Li

    def with_operator(self, Am: sp.spmatrix) -> "AMGSolver":
        """A copy that solves with the (constrained) operator ``Am`` on this one's hierarchy."""
        import copy

        new = copy.copy(self)
        new.Am = Am.tocsr()
        new._deflation()
        new.history, new.last_product = [], None
        return new

    def _apply(self, r: np.ndarray) -> np.ndarray:
        if self.ncomp == 1:
            return self._prec[0](r)
        z = np.empty_like(r)
        for c, M in enumerate(self._prec):
            z[c::self.ncomp] = M(r[c::self.ncomp])
        return z

    def solve(self, b: np.ndarray, x0: np.ndarray | None = None) -> np.ndarray:
        """Solve with zero at the fixed DOFs; ConvergenceError if the tolerance is not met."""
        A, W, AW = self.Am, self._W, self._AW
        bm = b * self._keep
        nb = float(np.linalg.norm(bm))
        if nb == 0.0:
            self.history = [0.0]
            self.last_product = np.zeros_like(bm)
            return np.zeros_like(b)
        x = np.zeros_like(bm) if x0 is None else x0 * self._keep
        r = bm - A @ x if x0 is not None else bm.copy()
        if W is not None:  # the W-part of the error exactly: r ⊥ W from here on
            c = W.T @ r
            x += W @ c
            r -= AW @ c
        hist: list[float] = []
        stop = self.tol * nb
        rn = float(np.linalg.norm(r))
        p = rz = None
        while rn > stop and len(hist) < self.maxiter:
            z = self._apply(r)
            rz_new = float(r @ z)
            if W is not None:
                z -= W @ (AW.T @ z)
            if p is None:
                p = z
            else:
                p *= rz_new / rz
                p += z
            rz = rz_new
            q = A @ p
            alpha = rz / float(p @ q)
            x += alpha * p
            r -= alpha * q
            rn = float(np.linalg.norm(r))
            hist.append(rn / nb)
            if not np.isfinite(rn):
                break
        Ax = A @ x
        rel = float(np.linalg.norm(bm - Ax)) / nb
        self.history = hist + [rel]
        if not np.isfinite(rel) or rel > 10 * self.tol:
            raise ConvergenceError("AMG-preconditioned CG", [h for h in self.history if np.isfinite(h)],
                                   f"relative residual {rel:.3e} > tolerance {self.tol:.1e}")
        self.last_product = Ax * self._keep
        return x * self._keep

    @property
    def iterations(self) -> int:
        return max(len(self.history) - 1, 0)
