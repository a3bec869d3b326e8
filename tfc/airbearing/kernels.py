"""Compiled face-flux kernels of the Reynolds network, and the policy that chooses them.

The face fluxes of :mod:`tfc.airbearing.reynolds` (the plain exponentially fitted faces and the
rail-edge faces of sub-segments in series, spec §6.4–§6.5) and the slip flow factor inside them
(spec §6.2) are evaluated either by NumPy (the reference, many full-length temporaries per face
set) or by two compiled loops over the faces (:mod:`._numba_kernels`, numba) that compute each
face's flux and its derivatives in one pass, in the reference's operation order: the same
numbers to round-off (tests/airbearing/test_kernels.py), 2.4–2.8× less time per evaluation at
128² (measured, docs/dynamics_coupled.md §5.4). The face network's control-volume sums (residual,
Jacobian values, attitude sensitivity) have kernels too, bit-identical to NumPy's bincounts. Both
the static and the transient air bearing go through them.

Policy: the environment variable :data:`KERNELS_ENV` (``TFC_KERNELS``) is one of
:data:`KERNEL_CHOICES`: ``"auto"`` (default: numba when it imports, ``pip install tfc[fast]``),
``"numba"`` (numba; the NumPy path with a warning when it does not import) or ``"numpy"``. A slip
model without a closed form the kernels know (:attr:`~tfc.airbearing.flow_factors.FlowFactor.family`
empty, e.g. a user-registered one) always takes the NumPy path. Nothing is compiled at import:
each kernel compiles on its first call (cached on disk next to the module by numba).
"""
from __future__ import annotations

import logging
import os

import numpy as np

from ..errors import ConfigError, Problem
from .flow_factors import D_MIN, FK_WB2_BAND, FK_WB2_SWITCH, KN_FACTOR, SIGMA_P_BGK, FlowFactor, fk_interpolant

log = logging.getLogger(__name__)

#: environment variable choosing the face-flux kernels
KERNELS_ENV = "TFC_KERNELS"
KERNEL_CHOICES = ("auto", "numba", "numpy")

_NUMBA: object | None = None       # the kernel module once imported, False when numba is missing
_WARNED = False
_CODES = {"poly": 0, "fk": 1, "fk-wb2": 2}
_PARAMS: dict[tuple, tuple] = {}


def _numba_module():
    global _NUMBA
    if _NUMBA is None:
        try:
            from . import _numba_kernels
        except ImportError:
            _NUMBA = False
        except Exception as exc:   # numba imports but cannot set the kernels up (e.g. no writable cache)
            log.warning("compiled face-flux kernels unavailable (%s): NumPy face fluxes", exc)
            _NUMBA = False
        else:
            _NUMBA = _numba_kernels
    return _NUMBA


def numba_available() -> bool:
    """True when numba imports (the optional extra ``fast``)."""
    return bool(_numba_module())


def kernel_backend() -> str:
    """``"numba"`` or ``"numpy"``: the face-flux path :data:`KERNELS_ENV` asks for and this
    installation has (ConfigError on a value outside :data:`KERNEL_CHOICES`)."""
    global _WARNED
    choice = os.environ.get(KERNELS_ENV, "auto").strip().lower() or "auto"
    if choice not in KERNEL_CHOICES:
        raise ConfigError([Problem(f"environment {KERNELS_ENV}", f"must be one of {', '.join(KERNEL_CHOICES)}",
                                   choice)])
    if choice == "numpy":
        return "numpy"
    if numba_available():
        return "numba"
    if choice == "numba" and not _WARNED:
        _WARNED = True
        log.warning("%s=numba but numba does not import (pip install tfc[fast]): NumPy face fluxes", KERNELS_ENV)
    return "numpy"


def _model_parameters(model: FlowFactor) -> tuple:
    """(code, kp, knots, coef) of the kernels' flow factor (module docstring of _numba_kernels)."""
    key = (model.family, model.coefficients)
    if key not in _PARAMS:
        k1, k2 = model.coefficients if model.family == "poly" else (4.0 * KN_FACTOR, 3.0 * KN_FACTOR ** 2)
        fk = fk_interpolant()
        kp = np.array([k1, k2, fk.l0, fk.l1, fk._inv_step, fk.a0, fk.b0, fk.c1, fk.c2, SIGMA_P_BGK,
                       FK_WB2_SWITCH, FK_WB2_BAND, D_MIN], dtype=float)
        knots = np.ascontiguousarray(fk._knots, dtype=float)
        coef = np.ascontiguousarray(np.stack(fk._coef), dtype=float)
        _PARAMS[key] = (_CODES[model.family], kp, knots, coef)
    return _PARAMS[key]


def _active(model: FlowFactor):
    """The kernel module when the compiled path applies to ``model``, else None."""
    if model.family not in _CODES or kernel_backend() != "numba":
        return None
    return _numba_module()


def _array(a, shape: tuple) -> np.ndarray:
    """``a`` as a writable C-contiguous float array of ``shape`` (a copy only where it is not one):
    one compiled specialization per kernel (numba types read-only and strided arrays apart)."""
    a = np.asarray(a, dtype=float)
    if a.shape != shape:
        a = np.broadcast_to(a, shape)
    if not (a.flags.c_contiguous and a.flags.writeable):
        a = np.array(a, dtype=float, order="C")
    return a


def _vector(a, n: int) -> np.ndarray:
    return _array(a, (n,))


def plain_face_fluxes(PL, PR, h, Un, delta, *, p0: float, mu: float, mean_free_path: float,
                      model: FlowFactor, want_dh: bool):
    """(F, ∂F/∂P_L, ∂F/∂P_R, ∂F/∂h) of :func:`tfc.airbearing.reynolds.face_fluxes` by the compiled
    kernel, or None where the NumPy path applies (policy, model)."""
    shape = np.broadcast_shapes(*(np.shape(a) for a in (PL, PR, h, Un, delta)))
    mod = _active(model)
    if mod is None or len(shape) != 1:
        return None
    n = shape[0]
    args = [_vector(a, n) for a in (PL, PR, h, Un, delta)]
    F, dL, dR = np.empty(n), np.empty(n), np.empty(n)
    dh = np.empty(n if want_dh else 0)
    mod.plain_face_fluxes(*args, float(p0), float(mu), float(mean_free_path), *_model_parameters(model),
                          bool(want_dh), F, dL, dR, dh)
    return F, dL, dR, dh


def series_face_fluxes(PL, PR, h_seg, Un, delta, *, p0: float, mu: float, mean_free_path: float,
                       model: FlowFactor, basis_seg: np.ndarray | None):
    """(F, ∂F/∂P_L, ∂F/∂P_R, ∂F/∂q or None) of :func:`tfc.airbearing.reynolds.series_face_fluxes`
    by the compiled kernel, or None where the NumPy path applies (policy, model)."""
    mod = _active(model)
    if mod is None:
        return None
    h_seg = np.asarray(h_seg, dtype=float)
    nf = h_seg.shape[-1]
    h3 = _array(h_seg if h_seg.ndim == 3 else h_seg[:, None, :], h_seg.shape[:1] + (h_seg.shape[1:-1] or (1,)) + (nf,))
    args = [_vector(a, nf) for a in (PL, PR)] + [h3] + [_vector(a, nf) for a in (Un, delta)]
    if basis_seg is None:
        basis = np.zeros(h3.shape + (0,))
    else:
        basis = np.asarray(basis_seg, dtype=float)
        basis = _array(basis if basis.ndim == 4 else basis[:, None], h3.shape + basis.shape[-1:])
    F, dL, dR = np.empty(nf), np.empty(nf), np.empty(nf)
    dFq = np.empty((nf, basis.shape[3]))
    mod.series_face_fluxes(*args, float(p0), float(mu), float(mean_free_path), *_model_parameters(model), basis,
                           F, dL, dR, dFq)
    return F, dL, dR, (dFq if basis_seg is not None else None)


def _network_kernels():
    return _numba_module() if kernel_backend() == "numba" else None


def face_balance(left: np.ndarray, right: np.ndarray, W: np.ndarray, n: int) -> np.ndarray | None:
    """:meth:`~tfc.airbearing.reynolds.FluxNetwork.residual`'s control-volume sums of the face
    values ``W`` (nf,) or (nf, k) by the compiled kernel (n,) or (n, k), or None (NumPy path)."""
    mod = _network_kernels()
    if mod is None:
        return None
    W = np.asarray(W, dtype=float)
    W2 = _array(W if W.ndim == 2 else W[:, None], (W.shape[0], W.shape[1] if W.ndim == 2 else 1))
    out = np.empty((n, W2.shape[1]))
    mod.face_balance(np.asarray(left, dtype=np.intp), np.asarray(right, dtype=np.intp), W2, out, np.empty_like(out))
    return out if W.ndim == 2 else out[:, 0]


def jacobian_data(left, right, dL, dR, length, inverse: np.ndarray, nnz: int) -> np.ndarray | None:
    """CSR values of :meth:`~tfc.airbearing.reynolds.FluxNetwork.jacobian` by the compiled kernel,
    or None (NumPy path)."""
    mod = _network_kernels()
    if mod is None:
        return None
    nf = len(left)
    data = np.empty(nnz)
    mod.jacobian_data(np.asarray(left, dtype=np.intp), np.asarray(right, dtype=np.intp), _vector(dL, nf),
                      _vector(dR, nf), _vector(length, nf), np.asarray(inverse, dtype=np.int32), data)
    return data
