"""Conservative finite-volume discretization of the steady generalized Reynolds equation.

Spec §6.1 (model), §6.5 (discretization). In SI, with the mass flux per unit width divided by
the constant :math:`1/(R T)`,

.. math::
    \\nabla\\cdot\\mathbf q = 0, \\qquad
    \\mathbf q = \\frac{p\\,h\\,\\mathbf U}{2} - \\bar Q(D)\\,\\frac{p\\,h^3}{12\\mu}\\nabla p ,

with :math:`\\mathbf U` the local disk velocity (the slider is at rest), :math:`\\bar Q` the
rarefaction flow factor (spec §6.2) and :math:`D = (\\sqrt\\pi/2)\\,p h/(p_0\\lambda_0)`.

**Face flux (exponential fitting).** In the scaled pressure :math:`P = p/p_0` the flux through a
face between nodes L and R (distance Δ, outward from L) is a convection–diffusion flux
:math:`q = aP - \\Gamma\\,dP/ds` with :math:`a = hU_n/2` and :math:`\\Gamma = \\bar Q h^3 p_0 \\bar P/(12\\mu)`.
Freezing a and Γ on the face, the 1-D flux problem :math:`dq/ds = 0` has the exact solution

.. math::
    F = a P_L + g\\,B(z)\\,(P_L - P_R), \\qquad g = \\Gamma/\\Delta, \\quad z = a/g,
    \\quad B(z) = \\frac{z}{e^z - 1}

(the Scharfetter–Gummel / Il'in–Allen–Southwell weighting, of which Patankar's power law is an
approximation). It is upwind as :math:`|z| \\to \\infty` and central (second order) as
:math:`z \\to 0`, hence stable and accurate at any cell Péclet number. Face quantities use the
mean pressure :math:`\\bar P = (P_L + P_R)/2` and the spacing averaged over the face's dual cell
(the rectangle between the two nodes, one control volume wide), which represents rail edges
inside cells consistently (spec §6.4).

**Newton.** :math:`\\partial F/\\partial P_{L,R}` and :math:`\\partial F/\\partial h` are analytic:

.. math::
    \\partial_{P_L} F = a + gB + \\tfrac12 (P_L-P_R) B(z)B(-z)\\,\\partial_{\\bar P} g, \\quad
    \\partial_{P_R} F = -gB + \\tfrac12 (P_L-P_R) B(z)B(-z)\\,\\partial_{\\bar P} g,

    \\partial_h F = \\tfrac{U_n}{2}\\,[P_L + (P_L-P_R) B'(z)] + (P_L-P_R) B(z)B(-z)\\,\\partial_h g,

using :math:`d(gB(a/g))/dg = B(z)B(-z)` and :math:`B'(z) = B(z)(1 - B(-z))/z`.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..errors import ConvergenceError, CrashError
from ..ordering import tensor_nested_dissection
from . import kernels
from .flow_factors import KN_FACTOR, FlowFactor
from .krylov import stale_lu_gmres

log = logging.getLogger(__name__)

_ZSMALL = 1e-3


def bernoulli(z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:math:`B(z) = z/(e^z-1)`, :math:`B(-z) = z + B(z)` and :math:`B'(z)`, overflow-free.

    From :math:`a = |z|` and :math:`e_m = 1 - e^{-a}`: :math:`B(a) = a e^{-a}/e_m` and
    :math:`B(-a) = a/e_m`, so both B(z) and B(−z) come from one exp and one expm1 without
    cancellation (not z + B(z), which cancels for z ≪ 0); Taylor series for :math:`|z| < 10^{-3}`.
    """
    z = np.asarray(z, dtype=float)
    a = np.abs(z)
    with np.errstate(over="ignore", under="ignore", invalid="ignore", divide="ignore"):
        em = -np.expm1(-a)
        b_pos = a * np.exp(-a) / em          # B(|z|)
        b_neg = a / em                       # B(-|z|)
        pos = z > 0
        b = np.where(pos, b_pos, b_neg)
        bm = np.where(pos, b_neg, b_pos)
        db = b * (1.0 - bm) / z
    small = a < _ZSMALL
    if small.any():
        zs = z[small]
        b[small] = 1.0 - zs / 2.0 + zs * zs / 12.0
        bm[small] = 1.0 + zs / 2.0 + zs * zs / 12.0
        db[small] = -0.5 + zs / 6.0
    return b, bm, db


@dataclass
class FaceFluxes:
    """Flux through each face (m²/s, per unit face length) and its derivatives.

    ``dF_dh`` (per face spacing) or ``dF_dq`` (nf, k: per attitude unknown, series faces).
    """

    F: np.ndarray
    dF_dPL: np.ndarray
    dF_dPR: np.ndarray
    dF_dh: np.ndarray
    dF_dq: np.ndarray | None = None


#: faces evaluated at once by :func:`face_fluxes` (bounds its ~30 full-length temporaries)
FLUX_BLOCK = 1 << 16


def face_fluxes(PL, PR, h, Un, delta, *, p0: float, mu: float, mean_free_path: float,
                model: FlowFactor, want_dh: bool = False) -> FaceFluxes:
    """Exponentially fitted Poiseuille–Couette flux F(P_L, P_R; h, U_n) (see module docstring).

    Elementwise in the faces, so large face sets are evaluated in blocks of :data:`FLUX_BLOCK`
    (the temporaries of one block only; spec §6.5, issue 17 memory); by the compiled kernel of
    :mod:`tfc.airbearing.kernels` where its policy (``TFC_KERNELS``) and the model allow, in one
    pass without temporaries.
    """
    fast = kernels.plain_face_fluxes(PL, PR, h, Un, delta, p0=p0, mu=mu, mean_free_path=mean_free_path,
                                     model=model, want_dh=want_dh)
    if fast is not None:
        return FaceFluxes(*fast)
    args = [np.asarray(a) for a in (PL, PR, h, Un, delta)]
    n = args[0].size
    if n <= FLUX_BLOCK or any(a.shape != (n,) for a in args):
        return _face_fluxes(*args, p0=p0, mu=mu, mean_free_path=mean_free_path, model=model, want_dh=want_dh)
    F, dL, dR = np.empty(n), np.empty(n), np.empty(n)
    dh = np.empty(n) if want_dh else np.zeros(0)
    for s in range(0, n, FLUX_BLOCK):   # blocks of faces, not single faces
        sl = slice(s, min(n, s + FLUX_BLOCK))
        r = _face_fluxes(*(a[sl] for a in args), p0=p0, mu=mu, mean_free_path=mean_free_path, model=model,
                         want_dh=want_dh)
        F[sl], dL[sl], dR[sl] = r.F, r.dF_dPL, r.dF_dPR
        if want_dh:
            dh[sl] = r.dF_dh
    return FaceFluxes(F, dL, dR, dh)


def _face_fluxes(PL, PR, h, Un, delta, *, p0: float, mu: float, mean_free_path: float,
                 model: FlowFactor, want_dh: bool = False) -> FaceFluxes:
    Pm = 0.5 * (PL + PR)
    D = KN_FACTOR * Pm * h / mean_free_path
    q, dq_dD, dq_dh = model.evaluate(D, h if model.depends_on_h else None)
    c = p0 / (12.0 * mu * delta)
    h2 = h * h
    g = c * q * h2 * h * Pm
    a = 0.5 * h * Un
    z = a / g
    b, bm, db = bernoulli(z)
    dP = PL - PR
    gb = g * b
    bb = b * bm
    dg_dP = c * h2 * h * (q + D * dq_dD)
    half = 0.5 * dP * bb * dg_dP
    F = a * PL + gb * dP
    dL = a + gb + half
    dR = -gb + half
    if want_dh:
        dg_dh = c * Pm * h2 * (3.0 * q + D * dq_dD + h * dq_dh)
        dh = 0.5 * Un * (PL + dP * db) + dP * bb * dg_dh
    else:
        dh = np.zeros(0)
    return FaceFluxes(F, dL, dR, dh)


def series_face_fluxes(PL, PR, h_seg, Un, delta, *, p0: float, mu: float, mean_free_path: float,
                       model: FlowFactor, basis_seg: np.ndarray | None = None) -> FaceFluxes:
    r"""Face flux of a chain of ``m`` equal sub-segments with their own spacings (spec §6.4).

    A rail edge inside the segment between two nodes is resolved to the sub-segment length:
    each sub-segment k is an exact frozen-coefficient 1-D element
    :math:`F = \alpha_k P_{in} - \beta_k P_{out}` with :math:`\beta_k = g_k B(z_k)`,
    :math:`\alpha_k = a_k + \beta_k = g_k B(-z_k) > 0` (module docstring, length Δ/m), and
    elements in series combine exactly (the interface pressure eliminated):

    .. math::  \alpha = \frac{\alpha_1\alpha_2}{\beta_1 + \alpha_2},\qquad
               \beta = \frac{\beta_1\beta_2}{\beta_1 + \alpha_2}

    (so α − β = a for a uniform film: free-stream consistent). All sub-segments use the face
    mean pressure :math:`\bar P` in D and Γ. Derivatives w.r.t. P_L, P_R and (with
    ``basis_seg``, (m, nf, k) = ∂h_seg/∂q) the attitude unknowns are carried through the fold
    by forward differentiation. With ``h_seg`` of shape (m, n, nf) the face is ``n`` parallel
    channels (sub-strips across the face, equal widths), each a series chain; their fluxes add.

    Evaluated in blocks of faces of at most :data:`FLUX_BLOCK` sub-segments (elementwise in the
    faces, so the same numbers, with the temporaries of one block only: at 769², 46 k rail-edge
    faces of 16 sub-segments, ≈ 100 MB of them unblocked; issue 17 memory), or face by face by
    the compiled kernel of :mod:`tfc.airbearing.kernels` (as :func:`face_fluxes`).
    """
    fast = kernels.series_face_fluxes(PL, PR, h_seg, Un, delta, p0=p0, mu=mu, mean_free_path=mean_free_path,
                                      model=model, basis_seg=basis_seg)
    if fast is not None:
        return FaceFluxes(*fast[:3], np.zeros(0), fast[3])
    args = [np.asarray(a) for a in (PL, PR, Un, delta)]
    h_seg = np.asarray(h_seg)
    nf = h_seg.shape[-1]
    block = max(1, FLUX_BLOCK // max(1, h_seg[..., :1].size))
    if nf <= block or any(a.shape != (nf,) for a in args):
        return _series_face_fluxes(*args[:2], h_seg, *args[2:], p0=p0, mu=mu, mean_free_path=mean_free_path,
                                   model=model, basis_seg=basis_seg)
    F, dL, dR = np.empty(nf), np.empty(nf), np.empty(nf)
    dFq = None if basis_seg is None else np.empty((nf, basis_seg.shape[-1]))
    for s in range(0, nf, block):   # blocks of faces, not single faces
        sl = slice(s, min(nf, s + block))
        PLb, PRb, Unb, db = (a[sl] for a in args)
        r = _series_face_fluxes(PLb, PRb, h_seg[..., sl], Unb, db, p0=p0, mu=mu, mean_free_path=mean_free_path,
                                model=model, basis_seg=None if basis_seg is None else basis_seg[..., sl, :])
        F[sl], dL[sl], dR[sl] = r.F, r.dF_dPL, r.dF_dPR
        if dFq is not None:
            dFq[sl] = r.dF_dq
    return FaceFluxes(F, dL, dR, np.zeros(0), dFq)


def _series_face_fluxes(PL, PR, h_seg, Un, delta, *, p0: float, mu: float, mean_free_path: float,
                        model: FlowFactor, basis_seg: np.ndarray | None = None) -> FaceFluxes:
    """One block of faces of :func:`series_face_fluxes`."""
    m = h_seg.shape[0]
    Pm = 0.5 * (PL + PR)
    c = p0 / (12.0 * mu * (delta / m))
    nq = 0 if basis_seg is None else basis_seg.shape[2]
    alpha = beta = dA = dB = None
    dAq = dBq = None
    # the element coefficients of all sub-segments in one pass (elementwise, so the same numbers
    # as sub-segment by sub-segment, with a third of the array calls)
    hh = h_seg
    Dh = KN_FACTOR * Pm * hh / mean_free_path
    qh, dq_dDh, dq_dhh = model.evaluate(Dh, hh if model.depends_on_h else None)
    h2h = hh * hh
    gh = c * qh * h2h * hh * Pm
    ah = 0.5 * hh * Un
    bh, bmh, dbh = bernoulli(ah / gh)
    Sh = gh * bh
    bbh = bh * bmh
    dS_dPh = bbh * c * h2h * hh * (qh + Dh * dq_dDh)
    for k in range(m):  # fold the chain of sub-segments (m is small), every face at once
        a, S, dS_dP = ah[k], Sh[k], dS_dPh[k]
        ak, bk = a + S, S
        if nq:
            h, h2, q, D, dq_dD, dq_dh, db, bb = (hh[k], h2h[k], qh[k], Dh[k], dq_dDh[k], dq_dhh[k],
                                                  dbh[k], bbh[k])
            dS_dh = db * 0.5 * Un + bb * c * Pm * h2 * (3.0 * q + D * dq_dD + h * dq_dh)
            dak = (0.5 * Un + dS_dh)[..., None] * basis_seg[k]
            dbk = dS_dh[..., None] * basis_seg[k]
        if k == 0:
            alpha, beta, dA, dB = ak, bk, dS_dP, dS_dP
            if nq:
                dAq, dBq = dak, dbk
            continue
        den = beta + ak
        ddP = dB + dS_dP
        na, nb = alpha * ak / den, beta * bk / den
        dA_new = (dA * ak + alpha * dS_dP) / den - na * ddP / den
        dB_new = (dB * bk + beta * dS_dP) / den - nb * ddP / den
        if nq:
            ddq = dBq + dak
            dAq = (dAq * ak[..., None] + alpha[..., None] * dak) / den[..., None] - (na / den)[..., None] * ddq
            dBq = (dBq * bk[..., None] + beta[..., None] * dbk) / den[..., None] - (nb / den)[..., None] * ddq
        alpha, beta, dA, dB = na, nb, dA_new, dB_new
    half = 0.5 * (dA * PL - dB * PR)
    dL, dR = alpha + half, -beta + half
    F = alpha * PL - beta * PR
    dFq = None if not nq else dAq * PL[:, None] - dBq * PR[:, None]
    if alpha.ndim == 2:  # parallel channels across the face: their fluxes add (mean per length)
        F, dL, dR = F.mean(axis=0), dL.mean(axis=0), dR.mean(axis=0)
        dFq = None if dFq is None else dFq.mean(axis=0)
    return FaceFluxes(F, dL, dR, np.zeros(0), dFq)


class SparsePattern:
    """Fixed CSR pattern for entries (rows, cols) with duplicates summed, built once per grid."""

    def __init__(self, rows: np.ndarray, cols: np.ndarray, n: int):
        # np.unique(key, return_inverse=True) without its int64 copies: one stable argsort, the
        # sorted keys, int32 group numbers (at 769², 4.7 M entries: 254 → ~110 MB transient)
        key = rows.astype(np.int64) * n + cols
        perm = np.argsort(key, kind="stable")
        key = key[perm]
        first = np.empty(key.size, dtype=bool)
        first[:1] = True
        np.not_equal(key[1:], key[:-1], out=first[1:])
        uniq = key[first]
        del key
        group = np.cumsum(first, dtype=np.int32)
        group -= 1
        del first
        #: CSR position of each entry (int32: nnz < 2³¹)
        self.inverse = np.empty(perm.size, dtype=np.int32)
        self.inverse[perm] = group
        del perm, group
        self.n = n
        self.nnz = uniq.size
        self.indices = (uniq % n).astype(np.int32)
        self.indptr = np.searchsorted(uniq // n, np.arange(n + 1)).astype(np.int32)

    def matrix(self, values: np.ndarray) -> sp.csr_matrix:
        data = np.bincount(self.inverse, weights=values, minlength=self.nnz)
        return sp.csr_matrix((data, self.indices, self.indptr), shape=(self.n, self.n))


@dataclass
class NewtonInfo:
    """Outcome of one pressure solve."""

    iterations: int
    residual: float
    history: list = field(default_factory=list)
    factorizations: int = 0
    #: False when chord steps followed the last factorization: its LU is of an earlier iterate
    lu_current: bool = True


class FluxNetwork:
    """Control-volume balance over a set of faces linking unknown and Dirichlet nodes.

    ``left``/``right`` are unknown indices (−1 for a Dirichlet node with value ``P_bc``),
    ``length`` the face length (1 in 1-D). Shared by the 2-D and the 1-D solvers, so both use
    exactly the same flux discretization.
    """

    def __init__(self, left: np.ndarray, right: np.ndarray, length: np.ndarray, n: int,
                 grid_shape: tuple[int, int] | None = None):
        self.left, self.right, self.length, self.n = left, right, length, n
        #: linear solver of the Newton steps (:func:`factorize`'s ``solver``: "lu" or "amg")
        self.linear_solver = "lu"
        self._grid_shape, self._order = grid_shape, None
        self.vl, self.vr = left >= 0, right >= 0
        both = self.vl & self.vr
        rows = np.concatenate([left[self.vl], left[both], right[both], right[self.vr]], dtype=np.int32)
        cols = np.concatenate([left[self.vl], right[both], left[both], right[self.vr]], dtype=np.int32)
        self._both = both
        self.pattern = SparsePattern(rows, cols, n)

    @property
    def order(self) -> np.ndarray | None:
        """Elimination order of the Jacobian's LU: nested dissection when the unknowns are a
        row-major ``grid_shape`` tensor grid (5-point stencil), else None (minimum degree); built
        on first use, and None with the AMG solver, which needs none (memory)."""
        if self.linear_solver != "lu" or self._grid_shape is None:
            return None
        if self._order is None:
            self._order = tensor_nested_dissection(np.arange(self.n).reshape(self._grid_shape), leaf=ND_LEAF)
        return self._order

    def gather(self, P: np.ndarray, P_bc: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
        """(P_L, P_R) of every face: the unknowns, ``P_bc`` at a Dirichlet node (index −1, which
        takes the value appended after the unknowns: one gather a side, no mask)."""
        Pe = np.empty(self.n + 1)
        Pe[:-1] = P
        Pe[-1] = P_bc
        return Pe.take(self.left), Pe.take(self.right)

    def residual(self, F: np.ndarray) -> np.ndarray:
        """Net outflow of each control volume, :math:`\\sum_{faces} \\pm F\\,\\ell` (m³/s)."""
        w = F * self.length
        fast = kernels.face_balance(self.left, self.right, w, self.n)
        if fast is not None:
            return fast
        return (np.bincount(self.left[self.vl], w[self.vl], self.n)
                - np.bincount(self.right[self.vr], w[self.vr], self.n))

    def jacobian(self, ff: FaceFluxes) -> sp.csr_matrix:
        pat = self.pattern
        data = kernels.jacobian_data(self.left, self.right, ff.dF_dPL, ff.dF_dPR, self.length, pat.inverse, pat.nnz)
        if data is not None:
            return sp.csr_matrix((data, pat.indices, pat.indptr), shape=(pat.n, pat.n))
        L = self.length
        dL, dR = ff.dF_dPL * L, ff.dF_dPR * L
        b = self._both
        vals = np.concatenate([dL[self.vl], dR[b], -dL[b], -dR[self.vr]])
        return self.pattern.matrix(vals)

    def sensitivity(self, ff: FaceFluxes, basis: np.ndarray | None = None) -> np.ndarray:
        """∂R/∂q for face spacing derivatives ``∂h_f/∂q = basis[:, k]`` → (n, k).

        Faces that carry ``dF_dq`` (series faces) use it directly.
        """
        if ff.dF_dq is not None:
            w = ff.dF_dq * self.length[:, None]
        else:
            w = (ff.dF_dh * self.length)[:, None] * basis
        fast = kernels.face_balance(self.left, self.right, w, self.n)
        if fast is not None:
            return fast
        out = np.zeros((self.n, w.shape[1]))
        for k in range(w.shape[1]):  # a handful of attitude unknowns, not grid nodes
            out[:, k] = (np.bincount(self.left[self.vl], w[self.vl, k], self.n)
                         - np.bincount(self.right[self.vr], w[self.vr, k], self.n))
        return out


def newton_pressure(network: FluxNetwork, flux_fn, P0: np.ndarray, *, tol: float = 1e-10,
                    max_iter: int = 100, what: str = "Reynolds pressure solve",
                    chord_ratio: float = 0.0, preconditioner=None) -> tuple[np.ndarray, NewtonInfo, object]:
    """Damped Newton for ``R(P) = 0`` with positivity of P (spec §6.5).

    ``flux_fn(PL, PR) -> FaceFluxes``. Convergence: :math:`\\max|R| \\le tol\\cdot s` with
    :math:`s = \\max_f |F_f^{conv}|\\ell_f` (the largest face flux), or a Newton step below
    ``1e-12`` in P. The step is limited so that P stays ≥ half its current value, and a
    backtracking line search on ‖R‖₂ globalizes the iteration.

    Once a full Newton step has contracted ‖R‖₂ by ``chord_ratio`` or better, the next steps are
    chord (modified Newton) steps :math:`\\delta P = -J(P_k)^{-1} R(P_{k+j})` on that
    factorization, kept while each contracts ‖R‖₂ by ``chord_ratio`` (as the transient solver
    does); a poorer chord step is discarded and the Jacobian refactorized at the current iterate.
    ``chord_ratio = 0`` (default) gives plain Newton: with 0.25 the static attitude solve takes
    11 instead of 14 LUs, but the rpm continuation through the adhesion hysteresis loop
    (tests/contact_static) then follows another path and fails, so it is not yet the default.
    ``preconditioner`` (the LU of a nearby Jacobian, e.g. the last one of the previous coupling
    iteration): the Newton systems are solved by GMRES preconditioned with it
    (:func:`~tfc.airbearing.krylov.stale_lu_gmres`, to :data:`STALE_LU_RTOL` of ‖R‖₂) instead of a
    new factorization each; where GMRES does not converge in its few iterations, the Jacobian is
    factorized and the iteration goes on as plain Newton. The converged P is the same to ``tol``.
    Returns (P, info, LU) with the LU factorization of the
    Jacobian at the last factorized iterate (for sensitivities; ``info.lu_current`` False when
    chord steps followed it, so that exact sensitivities need a new factorization);
    ``info.factorizations`` counts them.
    """
    P = np.array(P0, dtype=float)
    history: list[float] = []
    lu = preconditioner
    ff = flux_fn(*network.gather(P))
    R = network.residual(ff.F)
    scale = max(float(np.max(np.abs(ff.F * network.length))), 1e-300)
    rn = float(np.linalg.norm(R))
    nfac = 0
    chord = False
    stale = preconditioner is not None
    for it in range(1, max_iter + 1):
        rmax = float(np.max(np.abs(R))) / scale if R.size else 0.0
        history.append(rmax)
        if rmax <= tol and lu is not None:
            # converged: the factorization of an earlier iterate (steps of O(tol) away, in the
            # fast-contracting phase) serves the sensitivities; no new factorization is needed
            return P, NewtonInfo(it - 1, rmax, history, nfac, not stale), lu
        if chord:
            dP = lu.solve(-R)
            if np.all(np.isfinite(dP)) and not np.any(P + dP < 0.5 * P):
                Pn = P + dP
                ffn = flux_fn(*network.gather(Pn))
                Rn = network.residual(ffn.F)
                rnn = float(np.linalg.norm(Rn))
                if np.isfinite(rnn) and rnn <= chord_ratio * rn:
                    P, ff, R, rn = Pn, ffn, Rn, rnn
                    stale = True
                    continue
            chord = False  # poor contraction: refactorize at the current iterate
        J = network.jacobian(ff)
        ff = ffn = None  # the line search replaces them: their face arrays go before the factorization (memory)
        dP = None
        if preconditioner is not None:
            dP = stale_lu_gmres(J, -R, preconditioner.solve, rtol=STALE_LU_RTOL)
            if dP is None:   # the carried LU is too far from this Jacobian: factorize from now on
                preconditioner = None
        if dP is None:
            lu = None  # release the previous factorization first: one LU alive at a time (memory)
            lu = factorize(J, what, history, network.order, solver=network.linear_solver)
            del J
            nfac += 1
            stale = False
            if rmax <= tol:
                return P, NewtonInfo(it - 1, rmax, history, nfac), lu
            dP = lu.solve(-R)
        J = None
        if not np.all(np.isfinite(dP)):
            raise ConvergenceError(what, history, "non-finite Newton step")
        neg = dP < 0
        alpha = 1.0
        if neg.any():
            alpha = min(1.0, float(np.min(0.5 * P[neg] / -dP[neg])))
        accepted = False
        best = None
        for _ in range(12):
            Pn = P + alpha * dP
            ffn = Rn = None  # a worse trial's face fluxes go before the next are evaluated
            ffn = flux_fn(*network.gather(Pn))
            Rn = network.residual(ffn.F)
            rnn = float(np.linalg.norm(Rn))
            if np.isfinite(rnn) and (best is None or rnn < best[0]):
                best = (rnn, Pn, ffn, Rn)
            if np.isfinite(rnn) and rnn <= (1.0 - 1e-4 * alpha) * rn:
                accepted = True
                break
            alpha *= 0.5
        if best is None:
            raise ConvergenceError(what, history, "residual is not finite along the Newton step")
        rnn, Pn, ffn, Rn = best
        best = None
        step = float(np.max(np.abs(Pn - P)))
        chord = accepted and alpha == 1.0 and rnn <= chord_ratio * rn
        P, ff, R, rn = Pn, ffn, Rn, rnn
        if not accepted:
            log.debug("%s: line search failed at iteration %d (|R|=%.3e)", what, it, rn)
        if step < 1e-13:
            rmax = float(np.max(np.abs(R))) / scale
            if rmax <= max(tol, 1e-8):
                history.append(rmax)
                return P, NewtonInfo(it, rmax, history, nfac, not stale), lu
            raise ConvergenceError(what, history, "Newton stagnated")
    raise ConvergenceError(what, history, f"no convergence in {max_iter} Newton iterations")


#: relative residual ‖J δP + R‖₂/‖R‖₂ of the GMRES Newton steps on a carried LU
#: (:func:`newton_pressure`'s ``preconditioner``, the bordered Newton's too): each step contracts
#: the residual ten-thousandfold, so the warm-started solves of the coupled loop still converge in
#: their two or three Newton steps (benchmarks/static_carried_lu.py, 193², 0-30 mW: 31 → 11 LUs,
#: FH within 1e-10 nm of plain Newton; 1e-3: the same LUs, 7 % less CPU, FH within 4e-9 nm)
STALE_LU_RTOL = 1e-4


#: Largest box of grid unknowns the nested dissection leaves in grid order: on the 191² interior
#: of a 193² Reynolds grid leaves of 16 factorize 1.6× faster than SuperLU's minimum degree on
#: AᵀA (0.088 against 0.141 CPU s; leaves of 4/64/256: 0.104/0.105/0.189 s).
ND_LEAF = 16


class PermutedLU:
    """LU of :math:`J_{pp} = J[p][:, p]` solving :math:`J x = b` in the original numbering."""

    def __init__(self, lu, order: np.ndarray):
        self.lu, self.order = lu, order
        self.shape, self.nnz = lu.shape, lu.nnz

    def solve(self, b: np.ndarray) -> np.ndarray:
        b = np.asarray(b, dtype=float)
        x = np.empty_like(b)
        x[self.order] = self.lu.solve(np.ascontiguousarray(b[self.order]))
        return x


#: linear solvers of the Reynolds Newton steps: "lu" (sparse LU), "amg" (:class:`AMGKrylovSolve`),
#: "auto" (the LU up to :data:`AMG_MIN_UNKNOWNS` unknowns, AMG-Krylov above)
LINEAR_SOLVERS = ("auto", "lu", "amg")
#: unknowns above which "auto" solves with AMG-Krylov: the LU's fill grows as n log n and at 769²
#: (588 k unknowns) its build alone peaks above 0.6 GB (issue 17); every shipped grid (≤ 513²,
#: 261 k unknowns) stays on the LU, so their numbers are unchanged
AMG_MIN_UNKNOWNS = 300_000


def resolve_linear_solver(name: str, n: int) -> str:
    """The linear solver ("lu" or "amg") that ``name`` (one of :data:`LINEAR_SOLVERS`) means for ``n`` unknowns."""
    if name not in LINEAR_SOLVERS:
        raise ValueError(f"linear_solver must be one of {LINEAR_SOLVERS}, got {name!r}")
    if name == "auto":
        return "amg" if n > AMG_MIN_UNKNOWNS else "lu"
    return name


class AMGKrylovSolve:
    r"""Solves :math:`J x = b` by BiCGStab preconditioned with one smoothed-aggregation V-cycle of
    J (pyamg), in the place of an LU (same ``solve``; issue 17 memory).

    The hierarchy keeps about 1.34 × nnz(J) entries (operator complexity) against the LU's
    ≈ 14 × nnz(J) at 769², and BiCGStab eight vectors. Set-up choices for the nonsymmetric
    convection–diffusion Jacobian: aggregation on the symmetric strength of connection, tentative
    prolongator smoothed by one Jacobi step with locally (row-sum) scaled weights (the default
    spectral-radius estimate costs 15× the rest of the set-up), symmetric Gauss–Seidel smoothing.
    The hierarchy is built and applied in single precision (``precision``, default float32): it
    is only the preconditioner, so the Krylov iteration, J and every residual stay double and the
    answer is the same to ``rtol``, while the set-up's transient and the operators it keeps shrink
    by a quarter (769²: set-up peak 253 → 192 MB above its input, same iteration counts).
    At 769² (TFC3) a solve to 1e-10 takes ≈ 30 BiCGStab iterations (GMRES(20): 72, GMRES(20) with
    two Gauss–Seidel sweeps: 43). Each solve reaches :math:`\|b - Jx\|_2 \le` ``rtol``
    :math:`\|b\|_2` on the true residual: BiCGStab runs on the unit residual (scipy's breakdown
    test is absolute, :math:`|\rho| < \varepsilon^2`, and at 769² stopped it 1.6e-9 short on the
    O(1e-12) m³/s Reynolds residuals) and restarts from its iterate on the true residual while a
    restart gains tenfold; a breakdown or a poorer restart is finished by the lean restarted GMRES
    of :mod:`tfc.airbearing.krylov`; else ConvergenceError. The Newton iterations built on it then
    converge to the same discrete solution as with the LU, within their tolerance.
    """

    #: BiCGStab restarts from the iterate on the true residual before GMRES takes over
    RESTARTS = 3
    #: Arnoldi vectors per cycle of the GMRES that finishes a stalled BiCGStab (it keeps 2 × this
    #: many vectors of the grid's size: the memory the restart length buys)
    GMRES_RESTART = 10

    def __init__(self, J: sp.spmatrix, what: str = "Reynolds pressure solve", history: list | None = None, *,
                 rtol: float = 1e-10, max_iterations: int = 400, precision: type = np.float32):
        import pyamg  # a dependency of the FE body solvers already; imported only where used

        self.J = J.tocsr()
        self.what, self.history = what, history
        self.rtol, self.max_iterations = float(rtol), int(max_iterations)
        self.precision = np.dtype(precision)
        A = self.J
        if A.dtype != self.precision:   # the values only: the index arrays are J's (read, not copied)
            A = sp.csr_matrix((A.data.astype(self.precision), A.indices, A.indptr), shape=A.shape)
        self.ml = pyamg.smoothed_aggregation_solver(
            A, symmetry="nonsymmetric", max_coarse=500, improve_candidates=None,
            smooth=("jacobi", {"omega": 4.0 / 3.0, "weighting": "local"}))
        del A
        # the closure holds the cycle and the precision, not self: no reference cycle keeps a
        # released hierarchy alive until the garbage collector runs (one alive at a time)
        cycle, precision = self.ml.aspreconditioner(cycle="V"), self.precision
        self.M = spla.LinearOperator(self.J.shape, dtype=float,
                                     matvec=lambda r: cycle.matvec(r.astype(precision)).astype(float))
        self.shape = self.J.shape
        #: entries of the hierarchy's operators (the figure the benchmark reports as an LU's nnz)
        self.nnz = int(sum(level.A.nnz for level in self.ml.levels))
        #: Krylov iterations of every solve so far
        self.iterations: list[int] = []

    def solve(self, b: np.ndarray) -> np.ndarray:
        b = np.asarray(b, dtype=float)
        if b.ndim == 2:   # a few right-hand sides (attitude sensitivities), one Krylov solve each
            x = np.empty_like(b)
            for k in range(b.shape[1]):
                x[:, k] = self._solve(np.ascontiguousarray(b[:, k]))
            return x
        return self._solve(b)

    def _solve(self, b: np.ndarray) -> np.ndarray:
        from .krylov import RecycledGMRES

        nb = float(np.linalg.norm(b))
        if nb == 0.0:
            return np.zeros_like(b)
        count = [0]

        def tick(*_):
            count[0] += 1

        x = np.zeros_like(b)
        rel = 1.0
        for _ in range(1 + self.RESTARTS):
            r = b - self.J @ x
            nr = float(np.linalg.norm(r))
            # on the unit residual: scipy's breakdown test (|ρ| < ε², absolute) must not fire on the
            # small magnitudes of the Reynolds residual (m³/s); the same relative tolerance of ‖b‖
            dx, _ = spla.bicgstab(self.J, r / nr, M=self.M, rtol=min(self.rtol * nb / nr, 0.5), atol=0.0,
                                  maxiter=max(1, self.max_iterations - count[0]), callback=tick)
            xn = x + nr * dx
            reln = float(np.linalg.norm(b - self.J @ xn)) / nb
            gained = np.isfinite(reln) and reln < 0.1 * rel
            if np.isfinite(reln) and reln < rel:
                x, rel = xn, reln
            if not gained or rel <= self.rtol or count[0] >= self.max_iterations:
                break                       # converged, or a breakdown / no real gain: GMRES finishes
        if rel > self.rtol and count[0] < self.max_iterations:
            r = b - self.J @ x
            gmres = RecycledGMRES(keep=0, restart=self.GMRES_RESTART)
            cycles = max(1, (self.max_iterations - count[0]) // self.GMRES_RESTART)
            dx, _ = gmres.solve(self.J, r, self.M.matvec, rtol=self.rtol * nb / float(np.linalg.norm(r)),
                                max_cycles=cycles)
            count[0] += gmres.preconditioner_calls
            xn = x + dx
            reln = float(np.linalg.norm(b - self.J @ xn)) / nb
            if np.isfinite(reln) and reln < rel:
                x, rel = xn, reln
        self.iterations.append(count[0])
        if not (np.isfinite(rel) and rel <= 10.0 * self.rtol):
            raise ConvergenceError(self.what, list(self.history or []),
                                   f"AMG-preconditioned Krylov solve reached |b - Jx|/|b| = {rel:.2e} > "
                                   f"{self.rtol:.0e} in {count[0]} iterations")
        return x


def factorize(J: sp.csr_matrix, what: str = "Reynolds pressure solve", history: list | None = None,
              order: np.ndarray | None = None, solver: str = "lu"):
    """Sparse LU of the Reynolds Jacobian (SuperLU, preferring diagonal pivots: the
    finite-volume Jacobian is nearly diagonally dominant), in the elimination ``order`` when
    given (:attr:`FluxNetwork.order`, nested dissection), else minimum degree on Aᵀ+A.
    ``solver="amg"``: an :class:`AMGKrylovSolve` of J instead (same ``solve``)."""
    if solver == "amg":
        return AMGKrylovSolve(J, what, history)
    try:
        if order is None:
            return spla.splu(J.tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.1,
                             options={"SymmetricMode": True})
        Jp = J.tocsr()[order][:, order].tocsc()
        return PermutedLU(spla.splu(Jp, permc_spec="NATURAL", diag_pivot_thresh=0.1,
                                    options={"SymmetricMode": True}), order)
    except RuntimeError as exc:  # singular Jacobian
        raise ConvergenceError(what, list(history or []), f"singular Jacobian ({exc})") from exc


class CrashWatch:
    """Crash detection of the attitude iterations (spec §6.6).

    The slider is driven into the disk when the full Newton step would put the spacing ≤ 0 in
    ``patience`` consecutive iterations while the minimum spacing fell tenfold since that streak
    began; a single such step is only limited, not fatal.
    """

    def __init__(self, patience: int):
        self.patience, self.count, self.start = int(patience), 0, np.inf

    def observe(self, hnode: np.ndarray, dh: np.ndarray, history: list | None, detail: str = "") -> None:
        hmin = float(hnode.min())
        if float((hnode + dh).min()) <= 0.0:
            self.count += 1
            if self.count == 1:
                self.start = hmin
        else:
            self.count = 0
        if self.count >= self.patience and hmin < 0.1 * self.start:
            raise CrashError(f"slider crashes: the attitude iteration drives the minimum spacing "
                             f"to zero (now {hmin * 1e9:.3g} nm){detail}", history)


def check_spacing(h: np.ndarray, history: list | None = None, where: str = "") -> None:
    """CrashError if any spacing is ≤ 0 (no contact model in the air bearing)."""
    hmin = float(np.min(h))
    if not np.isfinite(hmin) or hmin <= 0.0:
        raise CrashError(f"slider crashed: minimum spacing {hmin * 1e9:.4g} nm ≤ 0{where}", history)
