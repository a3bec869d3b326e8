"""Air-bearing modes of a slider on its compressible film (spec §9.1, §9.3).

The slider's small motions about its flying attitude are coupled to the film's pressure, which at
the slider's frequencies (squeeze number :math:`\\sigma = 12\\mu\\omega L^2/(p_a h^2) \\sim 10^7`)
is not slaved to the attitude: the film is a compressible gas spring with its own slow
relaxation, and no constant stiffness and damping matrices represent it (the quasi-static
analysis of :func:`~tfc.dynamics.slider_eom.modal_analysis` then predicts overdamped modes).
Here the film's semi-discrete equation stays in the state (:meth:`TransientAirBearing.linearization`):

.. math::
    \\begin{aligned}
    A\\bar h^*\\,\\delta\\dot P &= -J\\,\\delta P - S\\,T\\,\\delta q - A P^* B\\,T\\,\\delta v,\\\\
    \\delta\\dot q &= \\delta v,\\\\
    M\\,\\delta\\dot v &= G\\,\\delta P - K_s\\,\\delta q - C_s\\,\\delta v,
    \\end{aligned}

with q = (z, θ, φ) at the mass centre, T the map to the film's (h_TEC, θ, φ), G the pressure →
(F, M_θ, M_φ) map about the mass centre and the suspension :math:`K_s, C_s`. The eigenvalues of
this state matrix are those of the coupled run's semi-discrete system, so a small free
oscillation of :class:`~tfc.dynamics.coupled.CoupledSlider` rings and decays at them (asserted in
``tests/dynamics_coupled/test_coupled_flat_disk.py`` at the real slider mass). All eigenvalues are
computed for up to ``dense_limit`` states; above it, shift-invert Arnoldi at imaginary shifts
one octave apart over ``band_hz``.

The slider (air-bearing) modes are the oscillatory eigenvalues with damping ratio below
``max_damping_ratio`` whose *participation* — the share of the slider's motion in the film-mass
change of the mode, :math:`\\|B T\\delta q\\|^2 / (\\|B T\\delta q\\|^2 + \\|\\bar h\\,\\delta P/P^*\\|^2)`
(RMS over the control volumes) — is largest; the rest are film modes (pressure relaxing through
the film with the slider nearly at rest). The 6-DOF slider's in-plane (suspension) modes, whose
in-plane displacement exceeds their spacing change, are reported besides them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..airbearing.transient import FilmLinearization
from .slider_eom import ModalResult


@dataclass
class FilmModalResult(ModalResult):
    """:class:`ModalResult` of the air-bearing modes plus, per mode, the film's part of the
    eigenvector: ``pressure_shapes`` (Pa, interior nodes, (n, nmodes); scaled with ``shapes``, so
    that :math:`(q, \\dot q, p) = \\mathrm{Re}[(\\phi, \\lambda\\phi, \\psi)\\,e^{\\lambda t}]` is
    the mode), ``participation`` (see the module doc) and ``all_eigenvalues`` (every eigenvalue
    computed, film modes included)."""

    pressure_shapes: np.ndarray = None
    participation: np.ndarray = None
    all_eigenvalues: np.ndarray = None


def state_matrix(lin: FilmLinearization, M, K_s, C_s, T, G) -> sp.csr_matrix:
    """Sparse state matrix of :math:`(\\delta P, \\delta q, \\delta v)` (module doc)."""
    M, K_s, C_s, T, G = (np.asarray(a, float) for a in (M, K_s, C_s, T, G))
    inv_c = sp.diags(1.0 / lin.capacity)
    Minv = np.linalg.inv(M)
    nd = M.shape[0]
    film = [-(inv_c @ lin.jacobian), sp.csr_matrix(-(lin.sensitivity @ T) / lin.capacity[:, None]),
            sp.csr_matrix(-(lin.squeeze @ T) / lin.capacity[:, None])]
    mech_q = [None, None, sp.identity(nd)]
    mech_v = [sp.csr_matrix(Minv @ G), sp.csr_matrix(-Minv @ K_s), sp.csr_matrix(-Minv @ C_s)]
    return sp.bmat([film, mech_q, mech_v], format="csr")


def _shift_invert(L: sp.csr_matrix, n: int, sigma: complex) -> spla.LinearOperator:
    r""":math:`(L - \sigma I)^{-1}` by the bordered elimination of the few mechanical states: the
    film block keeps its 5-point sparsity (one sparse LU), the dense coupling rows and columns
    enter through a small Schur complement."""
    A = L[:n, :n].astype(complex).tocsc() - sigma * sp.identity(n, dtype=complex, format="csc")
    B = L[:n, n:].toarray().astype(complex)
    C = L[n:, :n].toarray().astype(complex)
    D = L[n:, n:].toarray().astype(complex) - sigma * np.eye(L.shape[0] - n)
    lu = spla.splu(A, permc_spec="MMD_AT_PLUS_A")
    Y = lu.solve(B)
    schur = np.linalg.inv(D - C @ Y)

    def solve(r):
        r = np.asarray(r, complex).ravel()
        u = lu.solve(r[:n])
        xm = schur @ (r[n:] - C @ u)
        return np.concatenate([u - Y @ xm, xm])

    return spla.LinearOperator(L.shape, matvec=solve, dtype=complex)


def _eigen(L: sp.csr_matrix, n: int, dense_limit: int, band_hz: tuple[float, float], per_shift: int,
           tol: float):
    N = L.shape[0]
    if N <= dense_limit:
        return np.linalg.eig(L.toarray())
    from threadpoolctl import threadpool_limits

    Lc = L.astype(complex)
    lo, hi = band_hz
    shifts = 2j * math.pi * np.geomspace(lo, hi, max(2, int(round(math.log2(hi / lo))) + 1))
    lam, vec = [], []
    # ARPACK's many level-2 BLAS calls on vectors of 10⁴–10⁵ entries: a threaded OpenBLAS makes
    # each of them milliseconds long on a busy 2-core machine (observed 120× slower in total)
    with threadpool_limits(limits=1, user_api="blas"):
        for s in shifts:
            w, v = spla.eigs(Lc, k=per_shift, sigma=s, which="LM", OPinv=_shift_invert(L, n, s), tol=tol)
            for i in range(w.size):
                if all(abs(w[i] - x) > 1e-6 * abs(w[i]) for x in lam):
                    lam.append(w[i])
                    vec.append(v[:, i])
    return np.array(lam), np.stack(vec, 1)


def film_modal_analysis(lin: FilmLinearization, M, K_s, C_s, T, G, *, n_modes: int = 3,
                        max_damping_ratio: float = 0.5, dense_limit: int = 1000,
                        band_hz: tuple[float, float] = (3e4, 2e6), per_shift: int = 6,
                        tol: float = 1e-10) -> FilmModalResult:
    """Air-bearing modes of the slider + compressible film (module doc).

    Parameters
    ----------
    lin : FilmLinearization
        The film linearized about the flying state.
    M, K_s, C_s : (nd, nd)
        Mass and suspension stiffness/damping (with the inertial terms) of the slider's
        coordinates (z, θ, φ at G, and x, y, yaw for nd = 6).
    T : (3, nd)
        :math:`\\partial(h_{TEC}, \\theta, \\varphi)/\\partial q`.
    G : (nd, n)
        Generalized air force per scaled pressure :math:`\\partial Q/\\partial P`.
    n_modes : int
        Air-bearing modes to report (the most participating candidates); for nd = 6 the in-plane
        (suspension) modes are reported besides them.
    max_damping_ratio : float
        Oscillatory eigenvalues with a larger damping ratio are not candidates.
    dense_limit : int
        All eigenvalues (LAPACK) up to this many states; shift-invert Arnoldi above it.
    band_hz, per_shift, tol
        Shift-invert: imaginary shifts one octave apart over ``band_hz``, ``per_shift``
        eigenvalues nearest each, ARPACK's relative tolerance.
    """
    L = state_matrix(lin, M, K_s, C_s, T, G)
    n, nd = lin.capacity.size, np.asarray(M).shape[0]
    # similarity scaling D⁻¹LD of the states (P ~ 1; q ~ the film spacing over the slider's
    # extents; v ~ q times the band's mid frequency): the blocks of L span 14 decades in SI,
    # which spoils the accuracy of the shift-invert solves; eigenvalues are unchanged
    extent = np.ptp(lin.plane_basis, axis=0)            # (0, L, W) of the film's (h, θ, φ)
    extent = np.where(extent > 0, extent, 1.0)
    # 6-DOF: in-plane x, y (m) and yaw (rad), the latter as a displacement over the larger extent
    inplane_length = np.array([1.0, 1.0, extent.max()])[:max(nd - 3, 0)]
    q_scale = float(np.min(lin.spacing)) / np.concatenate([extent, inplane_length])[:nd]
    w_ref = 2 * math.pi * math.sqrt(band_hz[0] * band_hz[1])
    d = np.concatenate([np.ones(n), q_scale, q_scale * w_ref])
    Ls = (sp.diags(1.0 / d) @ L @ sp.diags(d)).tocsr()
    lam, vec = _eigen(Ls, n, dense_limit, band_hz, per_shift, tol)
    vec = vec * d[:, None]
    mod = np.abs(lam)
    zeta = -lam.real / np.where(mod > 0, mod, 1.0)
    cand = np.flatnonzero((lam.imag > 1e-9 * np.max(mod)) & (zeta < max_damping_ratio))
    Vp, Vq = vec[:n, cand], vec[n:n + nd, cand]
    a = np.mean(np.abs(lin.plane_basis @ (np.asarray(T, float) @ Vq)) ** 2, axis=0)
    b = np.mean(np.abs((lin.spacing / lin.P)[:, None] * Vp) ** 2, axis=0)
    part = np.divide(a, a + b, out=np.zeros_like(a), where=(a + b) > 0)
    # 6-DOF: modes whose in-plane displacement exceeds the out-of-plane spacing change are
    # suspension (in-plane) modes, reported besides the air-bearing ones
    inplane = np.zeros(cand.size, bool)
    if nd > 3:
        a_in = np.sum(np.abs(Vq[3:] * inplane_length[:, None]) ** 2, axis=0)
        inplane = a_in > a
        part = np.where(inplane, a_in / (a_in + b), part)
    ab_modes = np.flatnonzero(~inplane)
    top = np.concatenate([ab_modes[np.argsort(-part[ab_modes])][:n_modes], np.flatnonzero(inplane)])
    keep, keep_part = cand[top], part[top]
    order = np.argsort(np.abs(lam[keep]))
    keep, keep_part = keep[order], keep_part[order]
    lk = lam[keep]
    shapes = vec[n:n + nd, keep]
    scale = np.max(np.abs(shapes), axis=0, keepdims=True)
    scale = np.where(scale > 0, scale, 1.0)
    shapes = shapes / scale
    pshapes = vec[:n, keep] / scale * lin.p0
    mk = np.abs(lk)
    return FilmModalResult(mk / (2 * math.pi), -lk.real / mk, lk.imag / (2 * math.pi), shapes, lk,
                           pressure_shapes=pshapes, participation=keep_part, all_eigenvalues=lam)

