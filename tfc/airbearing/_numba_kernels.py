"""Compiled (numba) face-flux kernels of the Reynolds network; imported only by :mod:`.kernels`.

Each flux kernel is one loop over the faces that computes a face's flux and all its derivatives
in registers, with the formulas of the NumPy reference (:func:`tfc.airbearing.reynolds._face_fluxes`,
:func:`~tfc.airbearing.reynolds._series_face_fluxes`, :mod:`tfc.airbearing.flow_factors`) in their
order, except the Bernoulli pair from one exponential and the series fold with one division per
sub-segment: the two paths agree to round-off (and libm's ``exp``/``log`` against NumPy's, an ulp).
The network kernels (:func:`face_balance`, :func:`jacobian_data`) add in the bincounts' order: the
same sums. Compiled on first call, cached on disk (``cache=True``).

Flow-factor parameters ``kp`` (float64): ``[k1, k2, l0, l1, inv_step, a0, b0, c1, c2, sigma,
switch, band, d_min]`` with ``code`` 0 (poly :math:`1 + k_1/D + k_2/D^2`), 1 (FK), 2 (FK-WB2,
whose WB2 part is the poly of ``k1, k2``); ``knots`` and ``coef`` (4, nk−1) the FK spline.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .flow_factors import KN_FACTOR as _KN
from .flow_factors import SQRT_PI as _SQRT_PI
from .reynolds import _ZSMALL   # the Bernoulli function's Taylor range (reynolds is loaded first)


@njit(cache=True, inline="always")
def _scalars(kp):
    """``kp`` as a tuple of scalars: values in registers for the whole loop (an array's entries
    would be re-read at every face, as the output arrays might alias it: 2× the time)."""
    return (kp[0], kp[1], kp[2], kp[3], kp[4], kp[5], kp[6], kp[7], kp[8], kp[9], kp[10], kp[11], kp[12])


@njit(cache=True, inline="always")
def _poly(D, k1, k2):
    inv = 1.0 / D
    return 1.0 + inv * (k1 + k2 * inv), -inv * inv * (k1 + 2.0 * k2 * inv)


@njit(cache=True, inline="always")
def _fk(D, kp, knots, coef):
    """FK :math:`\\bar Q = 1 + 6r/D` and its D-derivative (flow_factors._FKInterpolant, _fk)."""
    l0, l1 = kp[2], kp[3]
    lnD = math.log(D)
    if lnD < l0:
        r = kp[5] - lnD / _SQRT_PI + kp[6] * D
        s = -1.0 / _SQRT_PI + kp[6] * D
    elif lnD > l1:
        inv = 1.0 / D
        r = kp[9] + inv * (kp[7] + kp[8] * inv)
        s = -inv * (kp[7] + 2.0 * kp[8] * inv)
    elif lnD == lnD:
        i = min(int((lnD - l0) * kp[4]), knots.size - 2)
        dx = lnD - knots[i]
        c3, c2, c1, c0 = coef[0, i], coef[1, i], coef[2, i], coef[3, i]
        r = ((c3 * dx + c2) * dx + c1) * dx + c0
        s = (3.0 * c3 * dx + 2.0 * c2) * dx + c1
    else:   # NaN D: NaN out (as NumPy), never an index from it
        r = s = lnD
    inv = 1.0 / D
    return 1.0 + 6.0 * r * inv, 6.0 * (s - r) * inv * inv


@njit(cache=True, inline="always")
def _flow_factor(D, h, code, kp, knots, coef):
    """(Q̄, ∂Q̄/∂D, ∂Q̄/∂h) at D clamped at D_MIN (FlowFactor.evaluate)."""
    if D < kp[12]:    # np.maximum(D, D_MIN), NaN kept
        D = kp[12]
    if code == 0:
        q, dq = _poly(D, kp[0], kp[1])
        return q, dq, 0.0
    q, dq = _fk(D, kp, knots, coef)
    if code == 2 and h < kp[10] + kp[11]:     # fk-wb2 below its switch band: blend with wb2
        qw, dqw = _poly(D, kp[0], kp[1])
        t = min(max((h - (kp[10] - kp[11])) / (2.0 * kp[11]), 0.0), 1.0)
        w = t * t * t * (10.0 + t * (-15.0 + 6.0 * t))
        u = 1.0 - t
        dw = 30.0 * t * t * (u * u) / (2.0 * kp[11])
        return w * q + (1 - w) * qw, w * dq + (1 - w) * dqw, dw * (q - qw)
    return q, dq, 0.0


@njit(cache=True, inline="always")
def _bernoulli(z):
    """B(z), B(−z), B'(z) (reynolds.bernoulli) from one exponential: :math:`e^{-a}` and
    :math:`1 - e^{-a}` (a = |z|) from ``expm1`` below a = 1 and from ``exp`` above, where the
    other follows without cancellation (both to ~2 ulp)."""
    a = abs(z)
    if a < _ZSMALL:
        zz = z * z / 12.0
        return 1.0 - z / 2.0 + zz, 1.0 + z / 2.0 + zz, -0.5 + z / 6.0
    if a < 1.0:
        em = -math.expm1(-a)
        e = 1.0 - em
    else:
        e = math.exp(-a)
        em = 1.0 - e
    b_neg = a / em                  # B(-|z|)
    b_pos = b_neg * e               # B(|z|)
    if z > 0:
        b, bm = b_pos, b_neg
    else:
        b, bm = b_neg, b_pos
    return b, bm, b * (1.0 - bm) / z


@njit(cache=True)
def plain_face_fluxes(PL, PR, h, Un, delta, p0, mu, lam, code, kp, knots, coef, want_dh,
                      F, dL, dR, dh):
    """Exponentially fitted face flux F and ∂F/∂P_L, ∂F/∂P_R (and ∂F/∂h with ``want_dh``) into
    the output arrays (reynolds._face_fluxes)."""
    kp = _scalars(kp)
    for f in range(PL.size):
        pl, pr, hf, un = PL[f], PR[f], h[f], Un[f]
        Pm = 0.5 * (pl + pr)
        D = _KN * Pm * hf / lam
        q, dq_dD, dq_dh = _flow_factor(D, hf, code, kp, knots, coef)
        c = p0 / (12.0 * mu * delta[f])
        h2 = hf * hf
        g = c * q * h2 * hf * Pm
        a = 0.5 * hf * un
        b, bm, db = _bernoulli(a / g)
        dP = pl - pr
        gb = g * b
        bb = b * bm
        dg_dP = c * h2 * hf * (q + D * dq_dD)
        half = 0.5 * dP * bb * dg_dP
        F[f] = a * pl + gb * dP
        dL[f] = a + gb + half
        dR[f] = -gb + half
        if want_dh:
            dg_dh = c * Pm * h2 * (3.0 * q + D * dq_dD + hf * dq_dh)
            dh[f] = 0.5 * un * (pl + dP * db) + dP * bb * dg_dh


@njit(cache=True)
def series_face_fluxes(PL, PR, h_seg, Un, delta, p0, mu, lam, code, kp, knots, coef, basis,
                       F, dL, dR, dFq):
    """Chains of sub-segments in series (along), channels in parallel (across), folded face by face
    with forward derivatives by P_L, P_R and, with a non-empty ``basis`` (m, n, nf, nq) = ∂h_seg/∂q,
    the attitude unknowns (reynolds._series_face_fluxes). ``h_seg`` is (m, n, nf)."""
    m, n, nf = h_seg.shape
    nq = basis.shape[3]
    dak = np.empty(nq)
    dbk = np.empty(nq)
    dAq = np.empty(nq)
    dBq = np.empty(nq)
    kp = _scalars(kp)
    for f in range(nf):
        pl, pr, un = PL[f], PR[f], Un[f]
        Pm = 0.5 * (pl + pr)
        c = p0 / (12.0 * mu * (delta[f] / m))
        sF = sL = sR = 0.0
        for iq in range(nq):
            dFq[f, iq] = 0.0
        for j in range(n):
            alpha = beta = dA = dB = 0.0
            for k in range(m):
                hk = h_seg[k, j, f]
                D = _KN * Pm * hk / lam
                q, dq_dD, dq_dh = _flow_factor(D, hk, code, kp, knots, coef)
                h2 = hk * hk
                g = c * q * h2 * hk * Pm
                a = 0.5 * hk * un
                b, bm, db = _bernoulli(a / g)
                S = g * b
                bb = b * bm
                dS_dP = bb * c * h2 * hk * (q + D * dq_dD)
                ak = a + S
                if nq:
                    dS_dh = db * 0.5 * un + bb * c * Pm * h2 * (3.0 * q + D * dq_dD + hk * dq_dh)
                    for iq in range(nq):
                        dak[iq] = (0.5 * un + dS_dh) * basis[k, j, f, iq]
                        dbk[iq] = dS_dh * basis[k, j, f, iq]
                if k == 0:
                    alpha, beta, dA, dB = ak, S, dS_dP, dS_dP
                    for iq in range(nq):
                        dAq[iq], dBq[iq] = dak[iq], dbk[iq]
                    continue
                rden = 1.0 / (beta + ak)     # one division per fold (the reference's six, to round-off)
                ddP = dB + dS_dP
                na, nb = alpha * ak * rden, beta * S * rden
                ra, rb = na * rden, nb * rden
                dA_new = (dA * ak + alpha * dS_dP) * rden - ra * ddP
                dB_new = (dB * S + beta * dS_dP) * rden - rb * ddP
                for iq in range(nq):
                    ddq = dBq[iq] + dak[iq]
                    dAq[iq] = (dAq[iq] * ak + alpha * dak[iq]) * rden - ra * ddq
                    dBq[iq] = (dBq[iq] * S + beta * dbk[iq]) * rden - rb * ddq
                alpha, beta, dA, dB = na, nb, dA_new, dB_new
            half = 0.5 * (dA * pl - dB * pr)
            sL += alpha + half
            sR += -beta + half
            sF += alpha * pl - beta * pr
            for iq in range(nq):
                dFq[f, iq] += dAq[iq] * pl - dBq[iq] * pr
        F[f], dL[f], dR[f] = sF / n, sL / n, sR / n
        for iq in range(nq):
            dFq[f, iq] /= n


@njit(cache=True)
def face_balance(left, right, W, out, neg):
    """``out[i] = Σ_{left_f = i} W_f − Σ_{right_f = i} W_f`` (rows of W per face, index −1: a
    Dirichlet node, skipped): FluxNetwork.residual/sensitivity's two bincounts, each accumulated in
    face order, then subtracted (the same sums)."""
    k = W.shape[1]
    out[:] = 0.0
    neg[:] = 0.0
    for f in range(left.size):
        i, j = left[f], right[f]
        if i >= 0:
            for c in range(k):
                out[i, c] += W[f, c]
        if j >= 0:
            for c in range(k):
                neg[j, c] += W[f, c]
    for i in range(out.shape[0]):
        for c in range(k):
            out[i, c] -= neg[i, c]


@njit(cache=True)
def jacobian_data(left, right, dL, dR, length, inverse, data):
    """CSR values of the flux Jacobian: the entries (∂F/∂P_L ℓ at (L, L); ∂F/∂P_R ℓ at (L, R);
    −∂F/∂P_L ℓ at (R, L); −∂F/∂P_R ℓ at (R, R)) summed into their positions ``inverse`` in the
    order of FluxNetwork.jacobian's concatenation (the same sums as its bincount)."""
    data[:] = 0.0
    pos = 0
    for f in range(left.size):
        if left[f] >= 0:
            data[inverse[pos]] += dL[f] * length[f]
            pos += 1
    for f in range(left.size):
        if left[f] >= 0 and right[f] >= 0:
            data[inverse[pos]] += dR[f] * length[f]
            pos += 1
    for f in range(left.size):
        if left[f] >= 0 and right[f] >= 0:
            data[inverse[pos]] += -(dL[f] * length[f])
            pos += 1
    for f in range(left.size):
        if right[f] >= 0:
            data[inverse[pos]] += -(dR[f] * length[f])
            pos += 1
