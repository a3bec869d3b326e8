"""Contact- and adhesion-aware static flying attitude, multiple roots and rpm continuation (spec §6.6).

:class:`ContactAwareAirBearing` extends :class:`~tfc.airbearing.steady.StaticAirBearing` with the
interface stresses of spec §6.6 applied per ABS node (control volume ``grid.cv_area``, spec §3.6):
rough interfaces use asperity adhesion minus asperity contact (net adhesion, spec §5.6), flat
interfaces the intermolecular stress of spec §5.3, both as functions of the local spacing FH between
the mean surface planes (the air-bearing spacing field; :math:`d = FH - y_s - t` is formed once inside
the contact / adhesion models, Appendix A.14). The attitude balance is

.. math::

    F_{air} + F_{contact} - F_{adh} - F_0 = 0,\\qquad
    M_{p} + T_p = 0,\\qquad M_{r} + T_r = 0,

where every stress σ (air :math:`p-p_0`, contact :math:`p_c`, adhesion :math:`-p_{adh}`) contributes
:math:`\\int\\sigma\\,dA`, :math:`\\int\\sigma(x_p-x)\\,dA` (pitch-up) and :math:`\\int\\sigma(y_p-y)\\,dA`
(roll-up) about the load point (the conventions of :meth:`StaticAirBearing.forces`).

Spacing ≤ 0. With a repulsive contact model (``contact_model != "none"``) the interface model is
defined for FH ≤ 0 (asperity contact with ``below_zero="extend"`` continues to d* = −3 and then
linearly), so a negative spacing is no crash. The Reynolds solver needs h > 0, so its spacing
(nodes and faces) is clamped at ``spacing_floor`` (default 0.1 nm): the *air-bearing spacing floor*.
The clamp only acts where the interface carries the load; its derivative (zero below the floor) is
in the attitude Jacobian. Without a contact model (adhesion only, or no interface) spacing ≤ 0 keeps
the crash behaviour of :class:`StaticAirBearing` (``CrashError``).

Multiple roots (spec §6.6, §12.3): :func:`continuation_in_rpm` sweeps the disk speed downward with
warm-started natural-parameter continuation, detects folds (sign change of det of the 3×3 attitude
Jacobian, Newton failure or a jump of the attitude) and then traces the branch through the folds with
pseudo-arclength continuation; all roots crossing each requested rpm are polished and classified.

Stability criterion (documented choice): with the generalized force on the slider
:math:`G(q) = (F_{tot}-F_0,\\ M_p+T_p,\\ M_r+T_r)` acting in the +q senses (q = (h, θ, φ); +h away
from the disk, pitch-up, roll-up), the linearized motion is :math:`M\\ddot{\\delta q} = J\\,\\delta q`,
:math:`J = \\partial G/\\partial q`. A root is *stable* when all eigenvalues of the scaled Jacobian
:math:`J_s = D J D` (:math:`D = \\mathrm{diag}(1, 1/L, 1/W)`: rotations as edge displacements,
moments per edge lever; a congruence, so symmetric parts keep their inertia) have negative real
parts, i.e. the stiffness :math:`K = -J` is restoring. A fold is where one real eigenvalue crosses
zero, i.e. det J changes sign (this is scaling-independent).
"""
from __future__ import annotations

import dataclasses
import logging
import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from ..errors import ConvergenceError, CrashError
from ..geometry.grid import ABSGrid
from ..progress import VERBOSE, progress
from .conditions import Attitude, OperatingConditions, SuspensionLoad
from .flow_factors import FlowFactor
from .results import StaticResult, build_result
from .reynolds import CrashWatch
from .steady import PressureSolution, StaticAirBearing

log = logging.getLogger(__name__)

#: default air-bearing spacing floor (m) used by the Reynolds solve when contact carries the load
DEFAULT_SPACING_FLOOR = 0.1e-9
#: length scale (m) of the dimensionless continuation unknowns x = (h, θL, φW)/H_REF
H_REF = 1e-9


# ==================================================================================================
# interface loads


@dataclass(frozen=True)
class InterfaceLoads:
    """Integrated interface loads at one attitude (SI), about the load point.

    Attributes
    ----------
    fh : ndarray
        Local spacing FH between the mean surface planes (m, nodes), unclamped.
    contact_pressure, adhesion_stress : ndarray
        Asperity contact pressure and adhesion stress (Pa, attraction > 0) per node.
    area_fraction : ndarray
        Real-area fraction A/A_n per node.
    contact : ndarray, shape (3,)
        (F, M_p, M_r) of the contact pressure (push away from the disk, N; N m).
    adhesion : ndarray, shape (3,)
        (F, M_p, M_r) of the adhesion stress taken as a *pull toward* the disk (positive numbers for
        attraction); it enters the balance with a minus sign.
    stiffness : ndarray, shape (3, 3)
        :math:`\\partial(F_c - F_a, M_{p,c} - M_{p,a}, M_{r,c} - M_{r,a})/\\partial(h, \\theta, \\varphi)`.
    contact_area : float
        Real contact area (m²), :math:`\\sum (A/A_n)_i s_i`.
    """

    fh: np.ndarray
    contact_pressure: np.ndarray
    adhesion_stress: np.ndarray
    area_fraction: np.ndarray
    contact: np.ndarray
    adhesion: np.ndarray
    stiffness: np.ndarray
    contact_area: float

    @property
    def net(self) -> np.ndarray:
        """(F, M_p, M_r) of contact minus adhesion (the interface's contribution to the balance)."""
        return self.contact - self.adhesion


def _as_interface(interface: Any, case: Any = None):
    """``InterfaceParameters`` from an instance, an ``[interface]`` dict, ``"none"`` / None (→ None)."""
    from ..contact.interface import InterfaceParameters

    if interface is None and case is not None:
        interface = getattr(case, "interface", None)
    if interface is None or (isinstance(interface, str) and interface == "none"):
        return None
    if isinstance(interface, InterfaceParameters):
        return interface
    if isinstance(interface, Mapping):
        return InterfaceParameters.from_dict(interface, "interface")
    raise TypeError(f"interface must be InterfaceParameters, a dict, 'none' or None, got {type(interface)!r}")


# ==================================================================================================
# results


@dataclass
class ContactStaticResult(StaticResult):
    """:class:`StaticResult` with the interface loads (SI; spec §6.6).

    ``spacing``/``min_spacing*`` are the true local spacing FH (may be ≤ 0 in contact);
    ``air_spacing`` is the spacing the Reynolds solve used (clamped at ``spacing_floor``);
    ``load`` is the air load; ``stiffness`` the total (air + interface + suspension-free) stiffness
    ∂(F, M_p, M_r)/∂(h, θ, φ), ``air_stiffness`` and ``interface_stiffness`` its parts.
    ``eigenvalues`` are those of the scaled Jacobian J_s of the module docstring (incl. suspension
    stiffness), ``stable`` its classification.
    """

    air_spacing: np.ndarray | None = None
    contact_pressure: np.ndarray | None = None
    adhesion_stress: np.ndarray | None = None
    area_fraction: np.ndarray | None = None
    contact_force: float = 0.0
    adhesion_force: float = 0.0
    contact_pitch_moment: float = 0.0
    contact_roll_moment: float = 0.0
    adhesion_pitch_moment: float = 0.0
    adhesion_roll_moment: float = 0.0
    contact_area: float = 0.0
    preload: float = 0.0
    air_stiffness: np.ndarray | None = None
    interface_stiffness: np.ndarray | None = None
    eigenvalues: np.ndarray | None = None
    stable: bool = True
    jacobian_det: float = 0.0
    clamped_nodes: int = 0
    spacing_floor: float = 0.0
    interface_model: str = "none"
    rpm: float = 0.0

    def summary(self) -> dict[str, Any]:
        """Display-unit summary: :meth:`StaticResult.summary` plus the interface keys."""
        out = super().summary()
        mN, uNm = 1e3, 1e6
        ev = np.asarray(self.eigenvalues if self.eigenvalues is not None else [], dtype=complex)
        out.update({
            "air_force_mN": self.load * mN,
            "contact_force_mN": self.contact_force * mN,
            "adhesion_force_mN": self.adhesion_force * mN,
            "net_interface_force_mN": (self.contact_force - self.adhesion_force) * mN,
            "contact_pitch_moment_uNm": self.contact_pitch_moment * uNm,
            "contact_roll_moment_uNm": self.contact_roll_moment * uNm,
            "adhesion_pitch_moment_uNm": self.adhesion_pitch_moment * uNm,
            "adhesion_roll_moment_uNm": self.adhesion_roll_moment * uNm,
            "contact_area_um2": self.contact_area * 1e12,
            "max_contact_pressure_MPa": float(np.max(self.contact_pressure, initial=0.0)) * 1e-6
            if self.contact_pressure is not None else 0.0,
            "max_adhesion_stress_MPa": float(np.max(self.adhesion_stress, initial=0.0)) * 1e-6
            if self.adhesion_stress is not None else 0.0,
            "preload_mN": self.preload * mN,
            "contact_onset": bool(contact_onset(self)),
            "stable": bool(self.stable),
            "jacobian_det": float(self.jacobian_det),
            "eigenvalues_real": [float(v.real) for v in ev],
            "eigenvalues_imag": [float(v.imag) for v in ev],
            "clamped_nodes": int(self.clamped_nodes),
            "spacing_floor_nm": self.spacing_floor * 1e9,
            "interface_model": self.interface_model,
            "rpm": float(self.rpm),
        })
        return out


def contact_onset(result: Any, threshold: float = 1e-3) -> bool:
    """Touch-down criterion "contact onset": contact force > ``threshold`` × preload.

    Parameters
    ----------
    result : ContactStaticResult
        (or any object with ``contact_force`` and ``preload`` in N).
    threshold : float
        Fraction of the preload (default 1e-3).
    """
    F = float(getattr(result, "contact_force", 0.0))
    F0 = float(getattr(result, "preload", 0.0))
    return bool(F0 > 0.0 and F > threshold * F0)


def contact_force_threshold(preload: float, threshold: float = 1e-3) -> float:
    """The contact force (N) above which :func:`contact_onset` reports contact."""
    return float(threshold) * float(preload)


def stability(J: np.ndarray, length: float = 1.0, width: float = 1.0) -> tuple[bool, np.ndarray]:
    """Classify an equilibrium from the Jacobian J = ∂G/∂q of the generalized force (module docstring).

    Parameters
    ----------
    J : ndarray, shape (n, n)
        Jacobian of the net force on the slider w.r.t. its coordinates (for the attitude:
        q = (h, θ, φ), rows (F, M_p, M_r)); n = 1 gives the scalar analogue.
    length, width : float
        L and W for the congruence scaling D = diag(1, 1/L, 1/W) (n = 3 only).

    Returns
    -------
    stable : bool
        All eigenvalues of D J D have negative real parts (restoring stiffness).
    eigenvalues : ndarray (complex)
    """
    J = np.atleast_2d(np.asarray(J, dtype=float))
    if J.shape[0] == 3:
        D = np.array([1.0, 1.0 / length, 1.0 / width])
        J = D[:, None] * J * D[None, :]
    ev = np.linalg.eigvals(J) if np.all(np.isfinite(J)) else np.full(J.shape[0], np.nan + 0j)
    return bool(np.all(ev.real < 0.0)), ev


# ==================================================================================================
# the solver


class ContactAwareAirBearing(StaticAirBearing):
    """Static air bearing whose attitude balance includes asperity contact and adhesion (spec §6.6).

    Parameters
    ----------
    slider, grid, conditions, slip_model
        As :class:`StaticAirBearing`.
    interface : InterfaceParameters, dict, "none" or None
        The interface (``case.interface``); ``None``/``"none"`` or both models ``"none"``: the
        solver behaves exactly as :class:`StaticAirBearing`.
    spacing_floor : float
        Air-bearing spacing floor (m, > 0) of the Reynolds solve when a contact model is active.
    **kwargs
        Passed to :class:`StaticAirBearing` (``n_sub``, ``tol``, ``max_newton``, ``face_model``).
    """

    def __init__(self, slider: Any, grid: ABSGrid, conditions: OperatingConditions,
                 slip_model: str | FlowFactor = "fk-wb2", *, interface: Any = None,
                 spacing_floor: float = DEFAULT_SPACING_FLOOR, **kwargs: Any):
        super().__init__(slider, grid, conditions, slip_model, **kwargs)
        if not (spacing_floor > 0.0 and math.isfinite(spacing_floor)):
            raise ValueError(f"spacing_floor must be a finite length > 0 m, got {spacing_floor!r}")
        self.spacing_floor = float(spacing_floor)
        self.interface = _as_interface(interface)
        ip = self.interface
        if ip is None:
            self.contact_name = self.adhesion_name = "none"
            self.surface = self.contact = self.adhesion = None
        else:
            self.contact_name, self.adhesion_name = str(ip.contact_model), str(ip.adhesion_model)
            self.surface = ip.surface
            self.contact = ip.make_contact()
            self.adhesion = ip.make_adhesion()
        #: the interface adds stresses to the balance
        self.active = self.contact_name != "none" or self.adhesion_name != "none"
        #: the interface carries repulsion, so spacing ≤ 0 is allowed (air spacing clamped)
        self.repulsive = self.contact_name != "none"
        self._node_basis3 = np.stack([np.ones_like(self.X), self.L - self.X, 0.5 * self.W - self.Y])
        self._cv = np.asarray(grid.cv_area, dtype=float)

    @property
    def interface_model(self) -> str:
        """``"contact+adhesion"`` names, e.g. ``"ke+ke-idmt"``, or ``"none"``."""
        return "none" if not self.active else f"{self.contact_name}+{self.adhesion_name}"

    @classmethod
    def from_solver(cls, ab: StaticAirBearing, interface: Any = None, **kwargs: Any) -> "ContactAwareAirBearing":
        """A contact-aware solver on the same slider, grid, conditions and slip model as ``ab``."""
        opts = {"n_sub": ab.n_sub, "tol": ab.tol, "max_newton": ab.max_newton, "face_model": ab.face_model,
                "shear_moment": ab.shear_moment}
        opts.update(kwargs)
        return cls(ab.slider, ab.grid, ab.cond, ab.model, interface=interface, **opts)

    # ------------------------------------------------------------------------------------------
    def interface_loads(self, fh: np.ndarray, xp: float, yp: float) -> InterfaceLoads:
        """Contact and adhesion per node and their integrals about (xp, yp) (spec §3.6, §5.6, §6.6).

        ``fh`` is the local spacing between the mean surface planes (m, nodes); the stiffness uses
        :math:`\\partial FH/\\partial(h, \\theta, \\varphi) = (1, L - x, W/2 - y)`.
        """
        fh = np.asarray(fh, dtype=float)
        z = np.zeros(3)
        if not self.active:
            zz = np.zeros_like(fh)
            return InterfaceLoads(fh, zz, zz.copy(), zz.copy(), z, z.copy(), np.zeros((3, 3)), 0.0)
        from ..adhesion import net_adhesion_stress

        na = net_adhesion_stress(self.contact, self.adhesion, self.surface, fh, reference="surface")
        pc = np.nan_to_num(np.asarray(na.contact, float))
        pa = np.nan_to_num(np.asarray(na.adhesion, float))
        dnet = np.nan_to_num(np.asarray(na.dnet, float))
        lever = np.stack([np.ones_like(fh), xp - self.X, yp - self.Y])          # (3, nx, ny)
        wc = lever * (pc * self._cv)
        wa = lever * (pa * self._cv)
        fc = wc.reshape(3, -1).sum(axis=1)
        fa = wa.reshape(3, -1).sum(axis=1)
        # σ = p_c − p_adh = −p_net → ∂σ/∂FH = −dnet
        k = (lever * (-dnet * self._cv)).reshape(3, -1) @ self._node_basis3.reshape(3, -1).T
        area = float((np.asarray(na.area_fraction, float) * self._cv).sum())
        return InterfaceLoads(fh, pc, pa, np.asarray(na.area_fraction, float), fc, fa, k, area)

    # ------------------------------------------------------------------------------------------
    def _clamping(self) -> bool:
        return self.active and self.repulsive

    def interface_spacing(self, attitude: Attitude, added_height: np.ndarray | None = None) -> np.ndarray:
        """Local spacing FH (m, nodes) between the mean surface planes, never clamped (spec §3.6)."""
        return StaticAirBearing.spacing(self, attitude, added_height)

    def _clamp(self, h):
        return np.maximum(h, self.spacing_floor) if self._clamping() else h

    def spacing(self, attitude: Attitude, added_height: np.ndarray | None = None) -> np.ndarray:
        """Air-bearing node spacing: :meth:`StaticAirBearing.spacing`, clamped at :attr:`spacing_floor`
        when a contact model is active (the Reynolds solve needs h > 0)."""
        return self._clamp(super().spacing(attitude, added_height))

    def face_spacing(self, attitude: Attitude, added_height: np.ndarray | None = None) -> np.ndarray:
        """Face spacings of :meth:`StaticAirBearing.face_spacing`, clamped like :meth:`spacing`."""
        return self._clamp(super().face_spacing(attitude, added_height))

    def segment_spacing(self, attitude: Attitude, added_height: np.ndarray | None = None) -> np.ndarray:
        """Sub-cell spacings of :meth:`StaticAirBearing.segment_spacing`, clamped like :meth:`spacing`."""
        return self._clamp(super().segment_spacing(attitude, added_height))  # type: ignore[misc]

    def _spacing_moves(self, h: np.ndarray) -> np.ndarray | None:
        return h > self.spacing_floor if self._clamping() else None

    def attitude_sensitivity(self, sol: PressureSolution, xp: float, yp: float,
                             added_height: np.ndarray | None = None) -> np.ndarray:
        """Air stiffness as :meth:`StaticAirBearing.attitude_sensitivity`; faces (and sub-cells)
        clamped at the spacing floor have ∂h/∂q = 0 (the derivative of the clamp)."""
        if not self._clamping():
            return super().attitude_sensitivity(sol, xp, yp, added_height)
        f = self.spacing_floor
        mf = StaticAirBearing.face_spacing(self, sol.attitude, added_height) > f
        seg = self.face_model == "series" and hasattr(StaticAirBearing, "segment_spacing") \
            and getattr(self, "seg_basis", None) is not None and np.size(self.seg_basis) > 0
        ms = StaticAirBearing.segment_spacing(self, sol.attitude, added_height) > f if seg else None
        if mf.all() and (ms is None or ms.all()):
            return super().attitude_sensitivity(sol, xp, yp, added_height)
        fb, sb = self.face_basis, getattr(self, "seg_basis", None)
        try:
            self.face_basis = fb * mf[..., None]
            if ms is not None:
                self.seg_basis = sb * ms[..., None]
            return super().attitude_sensitivity(sol, xp, yp, added_height)
        finally:
            self.face_basis = fb
            if sb is not None:
                self.seg_basis = sb

    # ------------------------------------------------------------------------------------------
    def balance(self, attitude: Attitude, suspension: Any, added_height: np.ndarray | None = None,
                p_init: np.ndarray | None = None, *, tol: float | None = None, jacobian: bool = True,
                history: list | None = None) -> dict[str, Any]:
        """Residual and Jacobian of the static balance at one attitude.

        Returns a dict with ``sol`` (PressureSolution), ``air`` and ``interface`` (InterfaceLoads)
        forces, ``G`` = (F_tot − F0, M_p + T_p, M_r + T_r) (N, N m), ``residual`` = G/(F0, F0 L, F0 W),
        and with ``jacobian``: ``K_air``, ``J`` = ∂G/∂q (3×3, includes the suspension stiffness).
        """
        susp = SuspensionLoad.from_obj(suspension)
        F0 = float(susp.preload)
        xp, yp = self.load_point(susp)
        sol = self.solve_pressure(attitude, added_height, p_init, history=history, tol=tol)
        fa = self.forces(sol.p, xp, yp)
        il = self.interface_loads(self.interface_spacing(attitude, added_height), xp, yp)
        tp, tr, dtp, dtr = susp.torques(attitude.pitch, attitude.roll)
        G = fa + il.net + np.array([-F0, tp, tr])
        G[1:] += self.shear_torques(sol)   # the shear moment about the pivot (ShearMoment)
        out = {"sol": sol, "air": fa, "interface": il, "G": G,
               "residual": G / np.array([F0, F0 * self.L, F0 * self.W])}
        if jacobian:
            K = self.attitude_sensitivity(sol, xp, yp, added_height)
            out["K_air"] = K
            out["J"] = K + self.shear_stiffness(sol) + il.stiffness + np.diag([0.0, dtp, dtr])
        return out

    # ------------------------------------------------------------------------------------------
    def solve_attitude(self, suspension: Any, initial: Attitude | None = None,
                       added_height: np.ndarray | None = None, p_init: np.ndarray | None = None, *,
                       tol: float = 1e-5, max_iterations: int = 60, crash_patience: int = 8,
                       contact_step: float | None = None, stall_patience: int = 10) -> ContactStaticResult:
        """Flying attitude with contact and adhesion in the balance (spec §6.6) → :class:`ContactStaticResult`.

        Newton on (h_TEC, θ, φ) with the exact Jacobian: air stiffness by direct sensitivity plus
        the interface term
        :math:`\\sum_i (1, x_p-x_i, y_p-y_i)\\,\\partial\\sigma_i/\\partial FH_i\\,\\partial FH_i/\\partial q\\,s_i`;
        residual :math:`(|F_{tot}-F_0| + |M_p+T_p|/L + |M_r+T_r|/W)/F_0 <` ``tol`` (as
        :meth:`StaticAirBearing.solve_attitude`), backtracking on the residual. Step limit: each
        node's spacing may fall by at most 70 % of its height above the floor plus
        ``contact_step`` (default σ_s/2 of the equivalent surface with a contact model, 0 without),
        so iterates can cross FH = 0 only when contact carries the load. Without an active
        interface this *is* :meth:`StaticAirBearing.solve_attitude` (identical result).

        Raises
        ------
        CrashError
            Spacing ≤ 0 without a contact model (or the iteration drives into the disk).
        ConvergenceError
            No convergence in ``max_iterations``, or no decrease of the residual in
            ``stall_patience`` consecutive iterations (with the residual history).
        """
        t0 = time.perf_counter()
        susp = SuspensionLoad.from_obj(suspension)
        rpm = self.cond.omega * 30.0 / math.pi
        if not self.active:
            base = super().solve_attitude(susp, initial, added_height, p_init, tol=tol,
                                          max_iterations=max_iterations, crash_patience=crash_patience)
            xp, yp = self.load_point(susp)
            il = self.interface_loads(base.spacing, xp, yp)
            _, _, dtp, dtr = susp.torques(base.pitch, base.roll)
            J = np.asarray(base.stiffness, float) + np.diag([0.0, dtp, dtr])
            return self._wrap(base, base.spacing, il, susp, np.asarray(base.stiffness, float), J, rpm)
        F0, xp, yp, q, scale = self._balance_setup(susp, initial)
        allow = (0.5 * self.surface.sigma_s if contact_step is None else float(contact_step)) \
            if self.repulsive else 0.0
        floor = self.spacing_floor if self.repulsive else 0.0
        hist: list[dict] = []
        newton_total = 0
        ptol = min(self.tol, 1e-2 * tol)

        def evaluate(qv, pinit, pt):
            b = self.balance(Attitude(*qv), susp, added_height, pinit, tol=pt, jacobian=False, history=hist)
            return b, b["residual"]

        b, e = evaluate(q, p_init, ptol)
        newton_total += b["sol"].info.iterations
        crash, stall = CrashWatch(crash_patience), 0
        with progress("contact-aware static attitude", total=None, logger=log, level=VERBOSE) as prog:
            for it in range(max_iterations + 1):
                res = float(np.sum(np.abs(e)))
                il = b["interface"]
                hist.append({"iteration": it, "residual": res, "h_tec_nm": q[0] * 1e9,
                             "pitch_urad": q[1] * 1e6, "roll_urad": q[2] * 1e6,
                             "contact_mN": il.contact[0] * 1e3, "adhesion_mN": il.adhesion[0] * 1e3,
                             "newton": b["sol"].info.iterations})
                prog.step(f"it {it}: residual {res:.3e}, h_tec {q[0] * 1e9:.4f} nm")
                if res < tol and b["sol"].info.residual > ptol:
                    b, e = evaluate(q, b["sol"].p, ptol)
                    newton_total += b["sol"].info.iterations
                    res = float(np.sum(np.abs(e)))
                    hist[-1]["residual"] = res
                Kair = self.attitude_sensitivity(b["sol"], xp, yp, added_height)
                _, _, dtp, dtr = susp.torques(q[1], q[2])
                J = Kair + self.shear_stiffness(b["sol"]) + b["interface"].stiffness + np.diag([0.0, dtp, dtr])
                if res < tol:
                    break
                if it == max_iterations:
                    raise ConvergenceError("contact-aware static attitude", hist,
                                           f"residual {res:.3e} > tolerance {tol:.1e}")
                try:
                    dq = np.linalg.solve(J / scale[:, None], -e)
                except np.linalg.LinAlgError as exc:
                    raise ConvergenceError("contact-aware static attitude", hist,
                                           "singular attitude Jacobian") from exc
                if not np.all(np.isfinite(dq)):
                    raise ConvergenceError("contact-aware static attitude", hist, "non-finite Newton step")
                hnode = b["interface"].fh
                dh = np.tensordot(dq, self._node_basis3, axes=1)
                neg = dh < 0
                alpha = 1.0
                if neg.any():
                    room = 0.7 * np.maximum(hnode[neg] - floor, 0.0) + allow
                    amax = float(np.min(room / -dh[neg])) if np.any(room > 0) else 0.0
                    alpha = min(1.0, amax) if amax > 0 else 1e-3
                    if not self.repulsive:
                        crash.observe(hnode, dh, hist, " and no contact model carries the load")
                best = None
                for _ in range(8):
                    qn = q + alpha * dq
                    try:
                        bn, en = evaluate(qn, b["sol"].p, max(ptol, min(1e-4, 1e-4 * res)))
                    except (ConvergenceError, CrashError) as exc:
                        if isinstance(exc, CrashError) and self.repulsive:
                            raise
                        alpha *= 0.5
                        continue
                    newton_total += bn["sol"].info.iterations
                    rn = float(np.sum(np.abs(en)))
                    if best is None or rn < best[0]:
                        best = (rn, qn, bn, en)
                    if rn < res or rn < tol:
                        break
                    alpha *= 0.5
                if best is None:
                    raise ConvergenceError("contact-aware static attitude", hist,
                                           "pressure solves failed along the step")
                stall = stall + 1 if best[0] >= res else 0
                if stall >= stall_patience:
                    raise ConvergenceError("contact-aware static attitude", hist,
                                           f"no descent in {stall} iterations at residual {res:.3e}: no root "
                                           f"near this attitude (beyond a fold?); continue in a parameter, "
                                           f"e.g. continuation_in_rpm")
                _, q, b, e = best
        wall = time.perf_counter() - t0
        base = build_result(self, b["sol"], susp, Kair, hist, it, newton_total, wall, added_height)
        return self._wrap(base, b["interface"].fh, b["interface"], susp, Kair, J, rpm)

    def _wrap(self, base: StaticResult, fh: np.ndarray, il: InterfaceLoads, susp: SuspensionLoad,
              Kair: np.ndarray, J: np.ndarray, rpm: float) -> ContactStaticResult:
        kw = {f.name: getattr(base, f.name) for f in dataclasses.fields(StaticResult)}
        air_spacing = kw["spacing"]
        fh = np.asarray(fh, dtype=float)
        k = int(np.argmin(fh))
        i, j = np.unravel_index(k, fh.shape)
        kw.update(spacing=fh, min_spacing=float(fh[i, j]), min_spacing_x=float(self.grid.x[i]),
                  min_spacing_y=float(self.grid.y[j]), stiffness=np.asarray(Kair + il.stiffness, float))
        stable, ev = stability(J, self.L, self.W)
        return ContactStaticResult(
            **kw, air_spacing=np.asarray(air_spacing, float), contact_pressure=il.contact_pressure,
            adhesion_stress=il.adhesion_stress, area_fraction=il.area_fraction,
            contact_force=float(il.contact[0]), adhesion_force=float(il.adhesion[0]),
            contact_pitch_moment=float(il.contact[1]), contact_roll_moment=float(il.contact[2]),
            adhesion_pitch_moment=float(il.adhesion[1]), adhesion_roll_moment=float(il.adhesion[2]),
            contact_area=float(il.contact_area), preload=float(susp.preload), air_stiffness=np.asarray(Kair, float),
            interface_stiffness=np.asarray(il.stiffness, float), eigenvalues=ev, stable=stable,
            jacobian_det=float(np.linalg.det(J)),
            clamped_nodes=int(np.count_nonzero(fh <= self.spacing_floor)) if self._clamping() else 0,
            spacing_floor=self.spacing_floor if self._clamping() else 0.0,
            interface_model=self.interface_model, rpm=float(rpm))


# ==================================================================================================
# generic continuation engine (scalar / n-dimensional), used by continuation_in_rpm


@dataclass
class ContinuationPoint:
    """One converged point of a branch.

    ``lam`` is the parameter (rpm for :func:`continuation_in_rpm`), ``x`` the dimensionless state
    (there: (h, θL, φW)/1 nm), ``det`` det ∂r/∂x, ``eigenvalues``/``stable`` per :func:`stability`,
    ``result`` the full result object when the problem provides one.
    """

    lam: float
    x: np.ndarray
    det: float
    eigenvalues: np.ndarray
    stable: bool
    method: str = "natural"
    result: Any = None

    def summary(self) -> dict[str, Any]:
        return {"lam": float(self.lam), "x": [float(v) for v in self.x], "det": float(self.det),
                "stable": bool(self.stable), "method": self.method,
                "eigenvalues_real": [float(v.real) for v in self.eigenvalues]}


@dataclass
class Fold:
    """A detected fold (turning point) between two consecutive points of a trace."""

    lam: float
    x: np.ndarray
    kind: str                 # "det-sign" | "turning-point" | "newton-failure" | "jump"
    index: int = -1

    def summary(self) -> dict[str, Any]:
        return {"lam": float(self.lam), "x": [float(v) for v in self.x], "kind": self.kind}


@dataclass
class ContinuationResult:
    """Branches, roots per parameter value and their stability.

    Attributes
    ----------
    branches : list of list of ContinuationPoint
        Pieces of the traced solution curve, split at folds (each piece has one stability type).
    roots_by_rpm : dict
        Parameter value → list of ContinuationPoint (all distinct roots found there).
    stability : dict
        Parameter value → list of bools (stable?) in the order of ``roots_by_rpm``.
    folds : list of Fold
    trace : list of ContinuationPoint
        All points in tracing order (natural sweep, then arclength).
    """

    branches: list
    roots_by_rpm: dict
    stability: dict
    folds: list = field(default_factory=list)
    trace: list = field(default_factory=list)

    def max_roots(self) -> int:
        return max((len(v) for v in self.roots_by_rpm.values()), default=0)

    def summary(self) -> dict[str, Any]:
        return {"roots_per_rpm": {f"{k:g}": len(v) for k, v in self.roots_by_rpm.items()},
                "stable_per_rpm": {f"{k:g}": [bool(s) for s in v] for k, v in self.stability.items()},
                "folds": [f.summary() for f in self.folds], "branches": len(self.branches),
                "points": len(self.trace)}


class ContinuationProblem:
    """Interface of a parameter-dependent root problem r(x, λ) = 0 for the continuation engine.

    Subclasses implement :meth:`evaluate` (residual, ∂r/∂x, optionally ∂r/∂λ) and may override
    :meth:`solve` (a robust fixed-λ solver, default plain Newton), :meth:`classify` and
    :meth:`result`.
    """

    tol: float = 1e-10
    max_newton: int = 40

    def evaluate(self, x: np.ndarray, lam: float, want_lam: bool = False):  # pragma: no cover
        raise TypeError("abstract")

    def classify(self, x: np.ndarray, lam: float, Jx: np.ndarray) -> tuple[bool, np.ndarray]:
        return stability(Jx)

    def solve(self, x0: np.ndarray, lam: float) -> np.ndarray:
        """Newton at fixed λ with backtracking; ConvergenceError on failure."""
        x = np.array(x0, dtype=float)
        hist = []
        r, J, _ = self.evaluate(x, lam)
        for _ in range(self.max_newton):
            nr = float(np.sum(np.abs(r)))
            hist.append(nr)
            if nr < self.tol:
                return x
            try:
                dx = np.linalg.solve(np.atleast_2d(J), -r)
            except np.linalg.LinAlgError as exc:
                raise ConvergenceError("continuation corrector", hist, "singular Jacobian") from exc
            a = 1.0
            for _ in range(20):
                try:
                    rn, Jn, _ = self.evaluate(x + a * dx, lam)
                except (ConvergenceError, CrashError):
                    a *= 0.5
                    continue
                if float(np.sum(np.abs(rn))) < nr:
                    break
                a *= 0.5
            else:
                raise ConvergenceError("continuation corrector", hist, "line search failed")
            x, r, J = x + a * dx, rn, Jn
        raise ConvergenceError("continuation corrector", hist, "too many iterations")

    def result(self, x: np.ndarray, lam: float) -> Any:
        return None

    def point(self, x: np.ndarray, lam: float, method: str) -> ContinuationPoint:
        _, J, _ = self.evaluate(x, lam)
        J = np.atleast_2d(J)
        st, ev = self.classify(x, lam, J)
        return ContinuationPoint(float(lam), np.array(x, float), float(np.linalg.det(J)), ev, st, method,
                                 self.result(x, lam))


def _arclength(problem: ContinuationProblem, x0: np.ndarray, lam0: float, lam_lo: float, lam_hi: float,
               direction: float, *, ds: float, ds_min: float, ds_max: float, max_steps: int,
               tol: float, lam_scale: float = 1.0) -> list[tuple[np.ndarray, float]]:
    """Pseudo-arclength continuation (Keller) of r(x, λ) = 0 from a root (x0, λ0).

    Tangent t from [r_x r_λ; t_prevᵀ] t = [0; 1] (normalized, initial sign so that dλ has the sign of
    ``direction``); predictor y + ds t; corrector Newton on [r; tᵀ(y − y_pred)] = 0; ds halves on
    failure, grows ×1.5 after fast convergence. Stops when λ leaves [lam_lo, lam_hi]. The curve
    is parametrized in (x, λ/lam_scale), so that both parts of the arclength have comparable size.
    """
    n = len(x0)
    ls = float(lam_scale)

    def ev(yy):
        r_, Jx_, Jl_ = problem.evaluate(yy[:n], yy[n] * ls, want_lam=True)
        return r_, Jx_, np.asarray(Jl_, float) * ls

    y = np.concatenate([np.asarray(x0, float), [float(lam0) / ls]])
    out = [(y[:n].copy(), float(y[n]) * ls)]
    r, Jx, Jl = ev(y)
    A = np.hstack([np.atleast_2d(Jx), np.asarray(Jl, float).reshape(n, 1)])
    t_prev = np.zeros(n + 1)
    t_prev[n] = direction
    for _ in range(max_steps):
        M = np.vstack([A, t_prev])
        rhs = np.zeros(n + 1)
        rhs[n] = 1.0
        try:
            t = np.linalg.solve(M, rhs)
        except np.linalg.LinAlgError:
            _, _, vt = np.linalg.svd(A)
            t = vt[-1]
        t /= np.linalg.norm(t)
        if float(t @ t_prev) < 0:
            t = -t
        accepted = False
        while ds >= ds_min:
            yp = y + ds * t
            yc = yp.copy()
            ok = False
            for k in range(12):
                try:
                    r, Jx, Jl = ev(yc)
                except (ConvergenceError, CrashError):
                    break
                g = np.concatenate([r, [t @ (yc - yp)]])
                if float(np.sum(np.abs(r))) < tol and abs(g[n]) < 1e-9 * max(1.0, ds):
                    ok = True
                    break
                Ab = np.vstack([np.hstack([np.atleast_2d(Jx), np.asarray(Jl, float).reshape(n, 1)]), t])
                try:
                    dy = np.linalg.solve(Ab, -g)
                except np.linalg.LinAlgError:
                    break
                yc = yc + dy
                if not np.all(np.isfinite(yc)):
                    break
            if ok:
                accepted = True
                break
            ds *= 0.5
        if not accepted:
            log.info("arclength continuation stopped: step below %.3g at lam=%.6g", ds_min, y[n] * ls)
            break
        y = yc
        A = np.hstack([np.atleast_2d(Jx), np.asarray(Jl, float).reshape(n, 1)])
        t_prev = t
        out.append((y[:n].copy(), float(y[n]) * ls))
        if k <= 3:
            ds = min(ds * 1.5, ds_max)
        if not (lam_lo <= y[n] * ls <= lam_hi):
            break
    return out


def continuation(problem: ContinuationProblem, lams: Sequence[float], x0: np.ndarray, *,
                 arclength: str = "auto", jump: float = 0.25, ds: float | None = None,
                 max_steps: int = 400, tol: float | None = None, lam_scale: float | None = None,
                 ds_max: float | None = None, lam_start: float | None = None,
                 overshoot: float = 1.0) -> ContinuationResult:
    """Natural-parameter continuation in λ (descending order of ``lams``) with warm starts and fold
    detection, then pseudo-arclength through the folds; all roots at each λ of ``lams``.

    Parameters
    ----------
    problem : ContinuationProblem
    lams : sequence of float
        Parameter values (swept from the largest to the smallest, spec §12.3).
    x0 : ndarray
        Initial guess at the largest λ.
    arclength : {"auto", "always", "never"}
        "auto": trace with pseudo-arclength when the natural sweep detects a fold.
    jump : float
        Relative jump of ‖x‖ between neighbours (beyond the secant prediction) flagged as a fold.
    ds, ds_max : float
        Initial and largest arclength step in the scaled variables (x, λ/lam_scale).
    lam_scale : float
        Scale of λ in the arclength (default: the problem's ``lam_scale`` attribute or 1).
    lam_start : float, optional
        A larger λ where ``x0`` is a good guess: the sweep (and the arclength trace) starts there;
        its root is in ``trace`` but not in ``roots_by_rpm``.
    overshoot : float
        The arclength trace may leave the swept range upward by this fraction of the range (a
        branch that turns back at a fold can come back down); it stops below the range.

    Raises
    ------
    ConvergenceError
        When no root is found at any λ of the natural sweep.
    """
    tol = problem.tol if tol is None else tol
    lv = np.array(sorted({float(v) for v in lams}, reverse=True))
    if lv.size == 0:
        raise ValueError("need at least one parameter value")
    trace: list[ContinuationPoint] = []
    folds: list[Fold] = []
    roots: dict[float, list[ContinuationPoint]] = {float(v): [] for v in lv}
    x = np.asarray(x0, float)
    prev: list[ContinuationPoint] = []
    fold_found = False
    sweep = list(lv)
    if lam_start is not None and float(lam_start) > lv[0]:
        sweep.insert(0, float(lam_start))
    for k, lam in enumerate(sweep):
        guess = x
        if len(prev) >= 2:   # secant predictor
            p1, p2 = prev[-2], prev[-1]
            guess = p2.x + (p2.x - p1.x) * (lam - p2.lam) / (p2.lam - p1.lam)
        try:
            xs = problem.solve(guess, lam)
        except (ConvergenceError, CrashError) as exc:
            log.info("natural continuation: no root near the prediction at lam=%g (%s)", lam, exc)
            if prev:
                folds.append(Fold(prev[-1].lam, prev[-1].x, "newton-failure", len(trace) - 1))
            fold_found = True
            try:
                xs = problem.solve(x, lam)
            except (ConvergenceError, CrashError):
                continue
        pt = problem.point(xs, lam, "natural")
        if prev:
            q = prev[-1]
            scale_x = max(np.linalg.norm(q.x), 1e-300)
            jumped = np.linalg.norm(pt.x - guess) > jump * scale_x
            if np.sign(pt.det) != np.sign(q.det) or jumped:
                folds.append(Fold(0.5 * (pt.lam + q.lam), 0.5 * (pt.x + q.x),
                                  "jump" if jumped else "det-sign", len(trace)))
                fold_found = True
        trace.append(pt)
        if float(lam) in roots:
            roots[float(lam)].append(pt)
        prev.append(pt)
        x = xs
    if not trace:
        raise ConvergenceError("natural continuation", [], f"no root found at any of the parameter values "
                               f"{sweep[:3]}... from the initial guess {np.asarray(x0).tolist()}")
    arc: list[ContinuationPoint] = []
    if trace and (arclength == "always" or (arclength == "auto" and fold_found)):
        start = trace[0]
        span = float(lv[0] - lv[-1]) if lv.size > 1 else max(abs(lv[0]), 1.0)
        ls = float(lam_scale if lam_scale is not None else getattr(problem, "lam_scale", 1.0))
        d0 = ds if ds is not None else span / ls / max(8, 2 * lv.size)
        lo = float(lv[-1]) - 1e-9 * span
        hi = max(float(lv[0]), start.lam)
        hi += overshoot * (hi - lo)               # let the curve turn back above the range
        ys = _arclength(problem, start.x, start.lam, lo, hi, -1.0, ds=d0, ds_min=d0 * 1e-4,
                        ds_max=ds_max if ds_max is not None else 4 * d0, max_steps=max_steps, tol=tol,
                        lam_scale=ls)
        arc = [problem.point(xx, ll, "arclength") for xx, ll in ys[1:]]
        seq = [start] + arc
        for i in range(1, len(seq)):
            a, b = seq[i - 1], seq[i]
            turn = i >= 2 and (seq[i - 1].lam - seq[i - 2].lam) * (b.lam - a.lam) < 0
            if np.sign(a.det) != np.sign(b.det) or turn:
                w = abs(a.det) / (abs(a.det) + abs(b.det)) if (a.det or b.det) else 0.5
                folds.append(Fold(a.lam + w * (b.lam - a.lam), a.x + w * (b.x - a.x),
                                  "turning-point" if turn else "det-sign", len(trace) + i - 1))
        # crossings of the traced curve with each requested λ → polished roots
        for lam in lv:
            for i in range(1, len(seq)):
                a, b = seq[i - 1], seq[i]
                if (a.lam - lam) * (b.lam - lam) > 0 or a.lam == b.lam:
                    continue
                w = (lam - a.lam) / (b.lam - a.lam)
                guess = a.x + w * (b.x - a.x)
                if b.lam == lam:
                    guess = b.x
                try:
                    xs = problem.solve(guess, float(lam))
                except (ConvergenceError, CrashError):
                    continue
                if all(np.linalg.norm(xs - rp.x) > 1e-6 * max(1.0, np.linalg.norm(xs)) for rp in roots[float(lam)]):
                    roots[float(lam)].append(problem.point(xs, float(lam), "arclength"))
    # branches: split the arclength trace (or the natural trace) at stability changes
    seq = ([trace[0]] + arc) if arc else trace
    branches: list[list[ContinuationPoint]] = []
    for p in seq:
        if branches and branches[-1][-1].stable == p.stable and not _is_jump(branches[-1][-1], p, jump):
            branches[-1].append(p)
        else:
            branches.append([p])
    for v in roots:
        roots[v].sort(key=lambda p: float(p.x[0]))
    stab = {v: [p.stable for p in roots[v]] for v in roots}
    return ContinuationResult(branches, roots, stab, folds, trace + arc)


def _is_jump(a: ContinuationPoint, b: ContinuationPoint, jump: float) -> bool:
    return bool(np.linalg.norm(b.x - a.x) > 2.0 * jump * max(np.linalg.norm(a.x), 1e-300) and b.method == "natural")


class ScalarProblem(ContinuationProblem):
    """A scalar root problem g(x, λ) = 0 (the 1-D analogue of the attitude balance).

    ``g(x, lam) -> (value, dg/dx, dg/dlam)``; stable roots have dg/dx < 0 (restoring).
    """

    def __init__(self, g: Callable[[float, float], tuple[float, float, float]], tol: float = 1e-12):
        self.g, self.tol = g, float(tol)

    def evaluate(self, x, lam, want_lam=False):
        v, dx, dl = self.g(float(np.asarray(x).ravel()[0]), float(lam))
        return np.array([v]), np.array([[dx]]), np.array([dl])


# ==================================================================================================
# continuation in disk rpm


class _RpmProblem(ContinuationProblem):
    """The attitude balance as r(x, rpm) with x = (h_TEC, θL, φW)/H_REF and r = G/(F0, F0L, F0W)."""

    lam_scale = 100.0     # rpm per unit of arclength (x is in nm)

    def __init__(self, slider, grid, conditions, slip_model, interface, suspension, added_height,
                 tol, max_iterations, solver_options):
        self.slider, self.grid, self.cond0, self.slip = slider, grid, conditions, slip_model
        self.interface, self.susp, self.added = interface, SuspensionLoad.from_obj(suspension), added_height
        self.tol, self.max_iterations, self.opts = float(tol), int(max_iterations), dict(solver_options)
        self._solvers: dict[float, ContactAwareAirBearing] = {}
        self._p = None
        ab = self.solver(conditions.omega * 30.0 / math.pi)
        self.L, self.W = ab.L, ab.W
        self.xs = np.array([H_REF, H_REF / self.L, H_REF / self.W])     # q = xs * x
        F0 = self.susp.preload
        self.rs = np.array([F0, F0 * self.L, F0 * self.W])

    def solver(self, rpm: float) -> ContactAwareAirBearing:
        key = round(float(rpm), 9)
        ab = self._solvers.get(key)
        if ab is None:
            if len(self._solvers) > 8:
                self._solvers.clear()
            cond = dataclasses.replace(self.cond0, omega=float(rpm) * math.pi / 30.0)
            ab = ContactAwareAirBearing(self.slider, self.grid, cond, self.slip, interface=self.interface,
                                        **self.opts)
            self._solvers[key] = ab
        return ab

    def evaluate(self, x, lam, want_lam=False):
        q = self.xs * np.asarray(x, float)
        b = self.solver(lam).balance(Attitude(*q), self.susp, self.added, self._p, tol=1e-2 * self.tol)
        self._p = b["sol"].p
        r = b["residual"]
        Jx = b["J"] / self.rs[:, None] * self.xs[None, :]
        Jl = None
        if want_lam:
            dl = 1e-5 * max(abs(lam), 1.0)
            b2 = self.solver(lam + dl).balance(Attitude(*q), self.susp, self.added, self._p,
                                               tol=1e-2 * self.tol, jacobian=False)
            Jl = (b2["residual"] - r) / dl
        return r, Jx, Jl

    def solve(self, x0, lam):
        q0 = self.xs * np.asarray(x0, float)
        res = self.solver(lam).solve_attitude(self.susp, Attitude(*q0), self.added, self._p, tol=self.tol,
                                              max_iterations=self.max_iterations)
        self._p = res.pressure
        self._last = res
        return np.array([res.fh, res.pitch, res.roll]) / self.xs

    def classify(self, x, lam, Jx):
        # Jx = R⁻¹ J X with R = F0 diag(1, L, W), X = H_REF diag(1, 1/L, 1/W) = (H_REF/F0) D J D
        ev = np.linalg.eigvals(Jx)
        return bool(np.all(ev.real < 0.0)), ev

    def result(self, x, lam):
        q = self.xs * np.asarray(x, float)
        last = getattr(self, "_last", None)
        if (last is not None and math.isclose(last.rpm, lam, rel_tol=1e-12)
                and np.allclose([last.fh, last.pitch, last.roll], q, rtol=1e-12)):
            return last
        return self.solver(lam).solve_attitude(self.susp, Attitude(*q), self.added, self._p, tol=self.tol,
                                               max_iterations=self.max_iterations)


def continuation_in_rpm(problem: Any, rpms: Sequence[float], interface: Any = None, *,
                        grid: ABSGrid | None = None, nx: int | None = None, ny: int | None = None,
                        initial: Attitude | None = None, added_height: np.ndarray | None = None,
                        arclength: str = "auto", tol: float | None = None, max_iterations: int | None = None,
                        spacing_floor: float = DEFAULT_SPACING_FLOOR, max_steps: int = 300,
                        ds: float = 0.5, ds_max: float = 2.0, start_rpm: float | None = None) -> ContinuationResult:
    """Static roots versus disk rpm with contact and adhesion (spec §6.6, §12.3).

    Sweeps ``rpms`` downward (natural-parameter continuation, each solve warm-started from the
    secant prediction of the last two roots and the last pressure), detects folds (det of the 3×3
    attitude Jacobian changes sign, Newton failure, or a jump of the attitude) and, with
    ``arclength="auto"`` after a fold (or ``"always"``), traces the solution curve from the top rpm
    by pseudo-arclength continuation in (h, θ, φ, rpm), which passes the folds; every crossing of
    the curve with a requested rpm is polished by the attitude Newton and classified
    (:func:`stability`). ``roots_by_rpm[rpm]`` lists the distinct roots (``.result`` is a
    :class:`ContactStaticResult`, ``.x`` = (h_TEC, θL, φW)/1 nm) sorted by h_TEC.

    Parameters
    ----------
    problem : StaticProblem
        The static problem (of a case: :func:`tfc.assembly.static_problem`).
    rpms : sequence of float
        Disk speeds (rpm).
    interface : InterfaceParameters, dict, "none" or None
        The interface in the balance (None: none).
    grid, nx, ny
        The ABS grid (default: the problem's graded grid, ``nx``/``ny`` overriding its size).
    ds, ds_max : float
        Initial / largest pseudo-arclength step in the scaled variables ((h, θL, φW) in nm,
        rpm/100).
    start_rpm : float, optional
        Where the sweep starts from the problem's initial attitude (default: the problem's own
        rpm when above ``max(rpms)``, else ``max(rpms)``); the start root is not reported.
    """
    from .setup import make_grid

    pb = problem
    ip = _as_interface(interface)
    if grid is None:
        kind = pb.grid_kind if pb.grid_kind in ("uniform", "graded") else "graded"
        grid = make_grid(pb.slider, int(nx or pb.nx), int(ny or pb.ny), kind)
    opts = {"spacing_floor": spacing_floor}
    for k in ("face_model", "n_sub", "shear_moment"):
        if hasattr(pb, k):
            opts[k] = getattr(pb, k)
    lv = sorted({float(r) for r in rpms}, reverse=True)
    if not lv or min(lv) <= 0:
        raise ValueError(f"rpms must be positive, got {list(rpms)!r}")
    rpm_case = pb.conditions.omega * 30.0 / math.pi
    if start_rpm is None:
        start_rpm = rpm_case if rpm_case > lv[0] else lv[0]
    cond = dataclasses.replace(pb.conditions, omega=max(lv[0], float(start_rpm)) * math.pi / 30.0)
    prob = _RpmProblem(pb.slider, grid, cond, pb.slip_model, ip, pb.suspension, added_height,
                       tol if tol is not None else min(pb.tolerance, 1e-7),
                       max_iterations or max(pb.max_iterations, 80), opts)
    a0 = initial or pb.initial
    x0 = np.array(a0.as_tuple()) / prob.xs
    with progress("rpm continuation", total=None, logger=log) as p:
        out = continuation(prob, lv, x0, arclength=arclength, max_steps=max_steps, ds=ds, ds_max=ds_max,
                           lam_start=float(start_rpm))
        p.step(f"{len(out.trace)} points, {len(out.folds)} fold(s), up to {out.max_roots()} root(s)")
    return out


@dataclass
class SpacingScan:
    """Result of :func:`equilibria_in_spacing`.

    Attributes
    ----------
    h, force_residual : ndarray
        Scanned transducer spacings h_TEC (m) and the vertical force residual F_tot − F0 (N) with
        the pitch and roll moments balanced (NaN where that inner solve failed).
    pitch, roll : ndarray
        The moment-balanced pitch and roll (rad) at each h.
    roots : list of ContactStaticResult
        Every equilibrium found in the range, sorted by h_TEC (``.stable`` classifies it).
    """

    h: np.ndarray
    force_residual: np.ndarray
    pitch: np.ndarray
    roll: np.ndarray
    roots: list

    def summary(self) -> dict[str, Any]:
        return {"roots": [{"fh_nm": r.fh * 1e9, "pitch_urad": r.pitch * 1e6, "roll_urad": r.roll * 1e6,
                           "min_spacing_nm": r.min_spacing * 1e9, "stable": bool(r.stable),
                           "contact_force_mN": r.contact_force * 1e3, "adhesion_force_mN": r.adhesion_force * 1e3}
                          for r in self.roots],
                "h_range_nm": [float(self.h.min()) * 1e9, float(self.h.max()) * 1e9], "points": int(self.h.size)}


def equilibria_in_spacing(ab: ContactAwareAirBearing, suspension: Any, h_values: Sequence[float], *,
                          initial: Attitude | None = None, added_height: np.ndarray | None = None,
                          tol: float = 1e-7, inner_iterations: int = 30) -> SpacingScan:
    """Every static root in a range of transducer spacings: continuation in spacing (spec §6.6).

    For each h_TEC of ``h_values`` (swept downward, each step warm-started from the last pitch,
    roll and pressure) the pitch and roll moments are balanced by Newton on (θ, φ) with the exact
    2×2 block of the attitude Jacobian, which leaves the vertical force residual
    g(h) = F_tot − F0 on that moment-balanced curve. Every sign change of g between neighbours is
    polished by the full attitude Newton (:meth:`ContactAwareAirBearing.solve_attitude`) started at
    the linear interpolate, and classified (:func:`stability`); a polish that lands outside its
    bracket, or on a root already found, is dropped. Unlike the rpm continuation this finds the
    unstable roots between the flying and contact branches directly, whatever the fold structure,
    as long as neighbouring roots are more than one h step apart.
    """
    susp = SuspensionLoad.from_obj(suspension)
    hs = np.array(sorted({float(h) for h in h_values}, reverse=True))
    if hs.size < 2:
        raise ValueError("h_values needs at least two spacings")
    a0 = initial or Attitude(hs[0], 100e-6, 0.0)
    th, ph = float(a0.pitch), float(a0.roll)
    p = None
    g = np.full(hs.size, np.nan)
    pitch = np.full(hs.size, np.nan)
    roll = np.full(hs.size, np.nan)
    F0 = float(susp.preload)
    for k, h in enumerate(hs):
        ok = False

        def moment_residual(bb):
            r_ = bb["G"][1:]
            return abs(r_[0]) / (F0 * ab.L) + abs(r_[1]) / (F0 * ab.W)

        b = ab.balance(Attitude(h, th, ph), susp, added_height, p)
        p = b["sol"].p
        for _ in range(inner_iterations):
            res0 = moment_residual(b)
            if res0 < 1e-2 * tol:
                ok = True
                break
            try:
                d = np.linalg.solve(b["J"][1:, 1:], -b["G"][1:])
            except np.linalg.LinAlgError:
                break
            # the pitch and roll steps move the leading / outer edges by at most 20 nm; backtrack
            lam = min(1.0, 20e-9 / max(abs(d[0]) * ab.L, abs(d[1]) * ab.W, 1e-30))
            for _ in range(8):
                bt = ab.balance(Attitude(h, th + lam * d[0], ph + lam * d[1]), susp, added_height, p)
                if moment_residual(bt) < res0:
                    break
                lam *= 0.5
            th, ph, b, p = th + lam * d[0], ph + lam * d[1], bt, bt["sol"].p
        if ok:
            g[k], pitch[k], roll[k] = b["G"][0], th, ph
        else:
            log.info("spacing scan: the moment balance did not converge at h_TEC = %.4g nm", h * 1e9)
            th, ph = (pitch[k - 1], roll[k - 1]) if k and np.isfinite(pitch[k - 1]) else (a0.pitch, a0.roll)
    # the moment-balanced curve as a sequence of (h, θ, φ, g): the natural sweep up to its first
    # failure, then (where the curve folds in h: heavy contact) its pseudo-arclength trace
    ok = np.isfinite(g)
    first_bad = int(np.argmin(ok)) if not ok.all() else hs.size
    curve = [(hs[k], pitch[k], roll[k], g[k]) for k in range(first_bad)]
    if first_bad < hs.size and first_bad >= 1:
        log.info("spacing scan: the moment-balanced curve folds near h_TEC = %.4g nm; tracing it by "
                 "pseudo-arclength", hs[first_bad] * 1e9)
        curve += _trace_moment_curve(ab, susp, added_height, curve[-1], hs, tol, p_last=p)
    # the natural points after a failure (a separate piece of the curve) bracket roots among themselves
    tail = [(hs[k], pitch[k], roll[k], g[k]) for k in range(first_bad, hs.size)]
    roots: list = []
    for piece in (curve, tail):
        for a, b in zip(piece[:-1], piece[1:]):
            if not (np.isfinite(a[3]) and np.isfinite(b[3])) or a[3] * b[3] > 0:
                continue
            w = a[3] / (a[3] - b[3]) if a[3] != b[3] else 0.5
            att = Attitude(*(a[i] + w * (b[i] - a[i]) for i in range(3)))
            try:
                res = ab.solve_attitude(susp, att, added_height, tol=tol)
            except Exception as e:             # noqa: BLE001 - a failed polish drops that bracket only
                log.info("spacing scan: no root polished between h_TEC %.4g and %.4g nm (%s)", a[0] * 1e9,
                         b[0] * 1e9, e)
                continue
            lo, hi = min(a[0], b[0]), max(a[0], b[0])
            slack = 0.05 * (hs[0] - hs[-1]) / (hs.size - 1)
            if not (lo - slack <= res.fh <= hi + slack):
                continue
            if any(abs(res.fh - q.fh) < 1e-4 * (hs[0] - hs[-1]) and abs(res.pitch - q.pitch) < 1e-3 * abs(q.pitch)
                   for q in roots):
                continue
            roots.append(res)
    return SpacingScan(hs, g, pitch, roll, sorted(roots, key=lambda r: r.fh))


class _MomentCurve:
    """The moment balance M_p + T_p = 0, M_r + T_r = 0 at a given h_TEC as a continuation problem
    in λ = h_TEC (nm), x = (θL, φW) (nm of edge motion), residual scaled by (F0 L, F0 W)."""

    def __init__(self, ab, susp, added_height, p):
        self.ab, self.susp, self.added, self.p = ab, susp, added_height, p
        F0 = float(susp.preload)
        self.rs = np.array([F0 * ab.L, F0 * ab.W])
        self.xs = np.array([1e-9 / ab.L, 1e-9 / ab.W])     # (θ, φ) = xs * x
        self.g: dict = {}                                  # (λ, x) → the force residual F_tot − F0

    def attitude(self, x, lam) -> Attitude:
        return Attitude(float(lam) * 1e-9, float(x[0] * self.xs[0]), float(x[1] * self.xs[1]))

    def evaluate(self, x, lam, want_lam=False):
        b = self.ab.balance(self.attitude(x, lam), self.susp, self.added, self.p)
        self.p = b["sol"].p
        self.g[(float(lam), float(x[0]), float(x[1]))] = float(b["G"][0])
        J = b["J"]
        r = b["G"][1:] / self.rs
        Jx = J[1:, 1:] * self.xs[None, :] / self.rs[:, None]
        Jl = J[1:, 0] * 1e-9 / self.rs
        return r, Jx, Jl


def _trace_moment_curve(ab, susp, added_height, start, hs, tol, p_last=None, max_steps=None):
    """Pseudo-arclength trace (:func:`_arclength`) of the moment-balanced curve from ``start`` =
    (h, θ, φ, g) toward smaller h, through its folds, while h stays in the scan's range
    → [(h, θ, φ, g), ...] (the start excluded)."""
    prob = _MomentCurve(ab, susp, added_height, p_last)
    x0 = np.array([start[1], start[2]]) / prob.xs
    dh = float(hs[0] - hs[-1]) * 1e9 / (hs.size - 1)
    lo, hi = float(hs[-1]) * 1e9, float(hs[0]) * 1e9
    ys = _arclength(prob, x0, float(start[0]) * 1e9, lo - 1e-9 * dh, hi + 1e-9 * dh, -1.0, ds=0.5 * dh,
                    ds_min=1e-4 * dh, ds_max=dh, max_steps=max_steps or 6 * hs.size, tol=1e-2 * tol)
    out = []
    for x, lam in ys[1:]:
        gk = prob.g.get((float(lam), float(x[0]), float(x[1])))
        if gk is None:
            continue
        a = prob.attitude(x, lam)
        out.append((a.h_tec, a.pitch, a.roll, gk))
    return out


__all__ = ["ContactAwareAirBearing", "ContactStaticResult", "InterfaceLoads", "ContinuationResult",
           "ContinuationPoint", "ContinuationProblem", "Fold", "ScalarProblem", "continuation",
           "continuation_in_rpm", "contact_onset", "contact_force_threshold", "stability",
           "DEFAULT_SPACING_FLOOR", "SpacingScan", "equilibria_in_spacing"]
