"""Exact, vectorized Q1 assembly on tensor-product box meshes.

On a box element with edges :math:`(h_x, h_y, h_z)` and volume :math:`V`, the trilinear basis is
:math:`\\phi_a(\\mathbf x)=\\prod_d N_{a_d}(x_d)` with 1-D hat functions, so every element integral
is a product of three 1-D integrals:

.. math::

    S^{ij}_{ab} = \\int \\partial_i\\phi_a\\,\\partial_j\\phi_b\\,dV
               = \\frac{V}{h_i h_j}\\,\\hat S^{ij}_{ab},\\qquad
    \\int \\phi_b\\,\\partial_p\\phi_a\\,dV = \\frac{V}{h_p}\\,\\hat G^{p}_{ab},\\qquad
    \\int \\phi_a\\phi_b\\,dV = V\\,\\hat M_{ab},

with fixed 8×8 reference matrices built from :math:`\\int N'_aN'_b = \\pm 1`,
:math:`\\int N'_aN_b = \\pm\\tfrac12` and :math:`\\int N_aN_b = (1+\\delta_{ab})/6` on the unit
interval. The elastic element matrix follows from
:math:`a(\\phi_b e_q, \\phi_a e_p) = \\lambda S^{pq}_{ab} + \\mu S^{qp}_{ab} + \\mu\\,\\delta_{pq}\\sum_i S^{ii}_{ab}`.
These are exactly the matrices that 2×2×2 Gauss quadrature gives (checked against scikit-fem in
tests/fem/test_assembly.py), at a fraction of the cost: element matrices are one matrix product
of per-element coefficients with fixed reference blocks.

DOF numbering: scalar fields use the node numbers of the skfem mesh; vector fields interleave
components (``3*node + component``), as ``skfem.ElementVector`` does.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

__all__ = ["BoxAssembler", "ROUNDOFF"]

#: Entries of the elastic stiffness below this fraction of :math:`\sqrt{a_{ii}a_{jj}}` are
#: round-off residues and left out (:meth:`BoxAssembler._blocks`): on a box mesh the element
#: blocks of neighbouring elements of one material cancel in many couplings (e.g. the x–y block
#: of two nodes on one x-edge), and the sums, 1e-16 of the diagonal, were 1.69M of the 10.06M
#: nonzeros of femto-tfc's constrained stiffness at mesh 1.0; without them every product costs
#: 17 % less and the operator changes by round-off only.
ROUNDOFF = 1e-13

_K1 = np.array([[1.0, -1.0], [-1.0, 1.0]])
_G1 = np.array([[-0.5, -0.5], [0.5, 0.5]])   # [a, b] = ∫ N'_a N_b
_M1 = np.array([[2.0, 1.0], [1.0, 2.0]]) / 6.0
_M1_LUMPED = np.array([[0.5, 0.0], [0.0, 0.5]])  # trapezoidal (vertex) quadrature
_LOC = np.array([[ax, ay, az] for az in (0, 1) for ay in (0, 1) for ax in (0, 1)])  # local node -> (ax, ay, az)


def _ref(factors) -> np.ndarray:
    """8×8 tensor product of three 2×2 matrices indexed by local nodes."""
    a, b = _LOC[:, None, :], _LOC[None, :, :]
    out = np.ones((8, 8))
    for d, F in enumerate(factors):
        out = out * F[a[..., d], b[..., d]]
    return out


def _S_hat(i: int, j: int, lumped: bool = False) -> np.ndarray:
    M1 = _M1_LUMPED if lumped else _M1
    f = []
    for d in range(3):
        if d == i and d == j:
            f.append(_K1)
        elif d == i:
            f.append(_G1)
        elif d == j:
            f.append(_G1.T)
        else:
            f.append(M1)
    return _ref(f)


class BoxAssembler:
    """Assembler for a tensor mesh with node planes ``x, y, z`` and node numbering ``node_id``.

    Parameters
    ----------
    x, y, z : ndarray
        Node planes.
    node_id : ndarray (nx, ny, nz)
        Node number of every tensor node.
    element_ijk : ndarray (3, nelements)
        Tensor index of every element (order of the per-element coefficient arrays).
    """

    def __init__(self, x: np.ndarray, y: np.ndarray, z: np.ndarray, node_id: np.ndarray,
                 element_ijk: np.ndarray) -> None:
        i, j, k = element_ijk
        self.h = np.stack([np.diff(x)[i], np.diff(y)[j], np.diff(z)[k]])  # (3, ne)
        self.vol = self.h.prod(axis=0)
        self.conn = node_id[i[:, None] + _LOC[None, :, 0], j[:, None] + _LOC[None, :, 1],
                            k[:, None] + _LOC[None, :, 2]]  # (ne, 8)
        self.n = int(node_id.size)
        self._S = {(p, q): _S_hat(p, q) for p in range(3) for q in range(3)}
        self._SL = {(p, q): _S_hat(p, q, True) for p in range(3) for q in range(3)}
        self._G = [_ref([_G1.T if d == p else _M1 for d in range(3)]) for p in range(3)]  # [a,b]=∫φ_a ∂_p φ_b
        self._M = _ref([_M1, _M1, _M1])
        # built when first needed: the node-pair pattern (_pairs), the scatter matrix (_scatter),
        # the interleaved CSR layouts per block shape (_csr_layout), the elastic reference blocks
        # (_elastic_ref); release() forgets the two large ones after a body's set-up
        self._pattern: tuple | None = None
        self._scatter_matrix: sp.csr_matrix | None = None
        self._layouts: dict = {}
        self._eref: dict = {}

    # -- helpers ------------------------------------------------------------------------
    def _pairs(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """CSR pattern (indptr, indices) of the node pairs sharing an element and, for every
        element's (a, b) local pair (a major), its position in that pattern: computed once, so
        that each operator is summed by bincounts instead of a COO conversion of its 24×24
        element blocks (the elastic stiffness of the 125k-DOF femto body: 22M COO entries)."""
        if self._pattern is None:
            n = self.n
            key = (np.repeat(self.conn, 8, axis=1).astype(np.int64) * n
                   + np.tile(self.conn, (1, 8))).ravel()
            uniq, inv = np.unique(key, return_inverse=True)
            indptr = np.searchsorted(uniq // n, np.arange(n + 1)).astype(np.int32)
            self._pattern = (indptr, (uniq % n).astype(np.int32), inv.ravel())
        return self._pattern

    def _scatter(self) -> sp.csr_matrix:
        """The 0/1 matrix that sums the element entries (element major, then local pair) into
        the pattern positions of :meth:`_pairs`: one sparse product per operator, the entries
        summed in the order of the bincounts it replaces (the same numbers), 1.5x faster."""
        if self._scatter_matrix is None:
            indptr, indices, inv = self._pairs()
            order = np.argsort(inv, kind="stable").astype(np.int32)
            qp = np.zeros(indices.size + 1, dtype=np.int64)
            np.cumsum(np.bincount(inv, minlength=indices.size), out=qp[1:])
            self._scatter_matrix = sp.csr_matrix((np.ones(inv.size), order, qp), shape=(indices.size, inv.size))
        return self._scatter_matrix

    def release(self) -> None:
        """Forget the scatter matrix and the CSR layouts (rebuilt when needed): ~200 MB on
        femto-tfc at mesh 1.0 that a body needs only while its operators are assembled."""
        self._scatter_matrix = None
        self._layouts = {}

    def _blocks(self, loc: np.ndarray, block: tuple[int, int], drop: float = 0.0) -> sp.csr_matrix:
        r"""The matrix with node-pair blocks ``loc`` (ne, 8, 8, *block) summed over elements:
        rows ``block[0]*node + i``, columns ``block[1]*node + j`` (interleaved components),
        built as CSR directly. ``drop`` > 0 (square blocks): entries
        :math:`|a_{ij}| \le` ``drop`` :math:`\sqrt{a_{ii} a_{jj}}` are left out — round-off
        residues of couplings that cancel between neighbouring elements (:meth:`elasticity`)."""
        indptr, indices, inv = self._pairs()
        nnz, (br, bc) = indices.size, block
        data = self._scatter() @ loc.reshape(inv.size, br * bc)          # (nnz, br*bc)
        if block == (1, 1):
            return sp.csr_matrix((data[:, 0], indices, indptr), shape=(self.n, self.n))
        dest, cols, ptr, rows = self._csr_layout(block)
        data = data.reshape(nnz, br, bc)
        if drop > 0:
            diag = data[np.flatnonzero(rows == indices)]                     # (n, br, bc)
            d = np.sqrt(np.abs(np.diagonal(diag, axis1=1, axis2=2)))         # (n, br)
            thr = d[rows][:, :, None] * d[indices][:, None, :]
            thr *= drop
            data[np.abs(data) <= thr] = 0.0
        vals = np.empty(nnz * br * bc)
        vals[dest] = data.ravel()
        if drop > 0:  # (eliminate_zeros compacts the index arrays in place: not the cached ones)
            A = sp.csr_matrix((vals, cols.copy(), ptr.copy()), shape=(br * self.n, bc * self.n))
            A.eliminate_zeros()
            return A
        return sp.csr_matrix((vals, cols, ptr), shape=(br * self.n, bc * self.n))

    def _csr_layout(self, block: tuple[int, int]):
        """``(dest, cols, indptr, rows)`` of the interleaved CSR matrix of node-pair blocks:
        entry (k, r, c) of pattern position k (node row ``rows[k]``) goes to ``dest``; rows
        ``br*i + r`` hold the (k, c) of node row i in order (computed once per block shape)."""
        cache = self._layouts
        if block not in cache:
            indptr, indices, _ = self._pairs()
            nnz, (br, bc) = indices.size, block
            length = np.diff(indptr).astype(np.int64)
            rows = np.repeat(np.arange(self.n), length)
            start = br * bc * indptr[:-1].astype(np.int64)
            dest = ((start[rows] + bc * (np.arange(nnz) - indptr[rows]))[:, None, None]
                    + bc * length[rows][:, None, None] * np.arange(br)[None, :, None]
                    + np.arange(bc)[None, None, :])
            cols = np.empty(nnz * br * bc, dtype=np.int32)
            cols[dest] = np.broadcast_to(bc * indices[:, None, None] + np.arange(bc, dtype=np.int32)[None, None, :],
                                         (nnz, br, bc))
            ptr = np.append((start[:, None] + bc * length[:, None] * np.arange(br)[None, :]).ravel(), nnz * br * bc)
            cache[block] = (dest.ravel().astype(np.int32 if dest.size < 2**31 else np.int64), cols, ptr, rows)
        return cache[block]

    # -- scalar -------------------------------------------------------------------------
    def laplace(self, k: np.ndarray, lumped: bool = False) -> sp.csr_matrix:
        """∫ k ∇u·∇v with per-element k.

        ``lumped=True``: vertex (trapezoidal) quadrature instead — the 7-point M-matrix stencil,
        spectrally equivalent to the Q1 matrix within a factor 9 for any aspect ratio (the 1-D
        consistent and lumped mass matrices are equivalent within [1/3, 1]); used to build
        preconditioners.
        """
        S = self._SL if lumped else self._S
        coef = np.stack([k * self.vol / self.h[d] ** 2 for d in range(3)], axis=1)  # (ne, 3)
        ref = np.stack([S[(d, d)].ravel() for d in range(3)])                       # (3, 64)
        loc = (coef @ ref).reshape(-1, 8, 8)
        return self._blocks(loc, (1, 1))

    def mass(self, c: np.ndarray | float = 1.0) -> sp.csr_matrix:
        """∫ c u v with per-element c."""
        loc = (np.broadcast_to(c, self.vol.shape) * self.vol)[:, None, None] * self._M[None]
        return self._blocks(loc, (1, 1))

    def load(self, f: np.ndarray | float) -> np.ndarray:
        """∫ f v with per-element f (each node of an element receives V f / 8)."""
        w = np.broadcast_to(f, self.vol.shape) * self.vol / 8.0
        return np.bincount(self.conn.ravel(), weights=np.repeat(w, 8), minlength=self.n)

    # -- vector -------------------------------------------------------------------------
    def elasticity(self, lam: np.ndarray, mu: np.ndarray, lumped: bool = False) -> sp.csr_matrix:
        """∫ 2μ ε(u):ε(v) + λ div u div v with per-element λ, μ (interleaved DOFs).

        ``lumped=True``: vertex (trapezoidal) quadrature, a sparser positive semi-definite
        surrogate with the same rigid-body kernel, used to build preconditioners.
        """
        V, h = self.vol, self.h
        pairs = [(p, q) for p in range(3) for q in range(p, 3)]
        s = np.stack([V / (h[p] * h[q]) for p, q in pairs], axis=1)      # (ne, 6): V/(h_p h_q)
        coef = np.concatenate([lam[:, None] * s, mu[:, None] * s], axis=1)  # (ne, 12)
        # element blocks = one product with the reference blocks of the 12 coefficients
        loc = (coef @ self._elastic_ref(lumped)).reshape(-1, 8, 8, 3, 3)
        return self._blocks(loc, (3, 3), drop=0.0 if lumped else ROUNDOFF)

    def _elastic_ref(self, lumped: bool) -> np.ndarray:
        """(12, 576) reference blocks [a, b, p, q] of the coefficients λV/(h_p h_q), then
        μV/(h_p h_q), for p <= q: λ S^{pq} in block (p, q) (and its transpose in (q, p)),
        μ S^{qp} in block (p, q) (and S^{pq} in (q, p)), and for p = q also the trace term
        μ S^{pp} in every diagonal block."""
        cache = self._eref
        if lumped not in cache:
            S = self._SL if lumped else self._S
            pairs = [(p, q) for p in range(3) for q in range(p, 3)]
            ref = np.zeros((12, 8, 8, 3, 3))
            for k, (p, q) in enumerate(pairs):
                ref[k, :, :, p, q] += S[(p, q)]
                ref[6 + k, :, :, p, q] += S[(q, p)]
                if p != q:
                    ref[k, :, :, q, p] += S[(q, p)]
                    ref[6 + k, :, :, q, p] += S[(p, q)]
                else:
                    for d in range(3):
                        ref[6 + k, :, :, d, d] += S[(p, p)]
            cache[lumped] = ref.reshape(12, -1)
        return cache[lumped]

    def coupling(self, beta: np.ndarray) -> sp.csr_matrix:
        """C with C[(a,p), b] = ∫ β φ_b ∂_p φ_a (rows: interleaved displacement DOFs)."""
        ne = self.vol.size
        loc = np.zeros((ne, 8, 8, 3, 1))  # [element, a, b, p]: node-pair blocks
        for p in range(3):
            # ∫ φ_b ∂_p φ_a = (V/h_p) * G_p[b, a]
            loc[:, :, :, p, 0] = ((beta * self.vol / self.h[p])[:, None, None]) * self._G[p].T[None]
        return self._blocks(loc, (3, 1))
