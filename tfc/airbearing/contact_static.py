"""Contact- and adhesion-aware static flying attitude and its stability (spec §6.6).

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

Multiple roots (spec §6.6, §12.3): :mod:`tfc.airbearing.rpm_continuation` (versus disk rpm, through
the folds) and :mod:`tfc.airbearing.spacing_scan` (every root in a range of spacings).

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
from dataclasses import dataclass
from typing import Any, Mapping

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
    friction : ndarray, shape (2,)
        Coulomb friction force on the slider (F_fx, F_fy) (N), in the ABS plane.
    friction_torque : ndarray, shape (2,)
        Its (pitch-up, roll-up) moment about the pivot, :math:`-z_l (F_{fx}, F_{fy})` (N m).
    """

    fh: np.ndarray
    contact_pressure: np.ndarray
    adhesion_stress: np.ndarray
    area_fraction: np.ndarray
    contact: np.ndarray
    adhesion: np.ndarray
    stiffness: np.ndarray
    contact_area: float
    friction: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(2))
    friction_torque: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(2))

    @property
    def net(self) -> np.ndarray:
        """(F, M_p, M_r) of contact minus adhesion plus the friction moment about the pivot (the
        interface's contribution to the balance)."""
        return self.contact - self.adhesion + np.array([0.0, *self.friction_torque])


def _as_interface(interface: Any, case: Any = None):
    """``InterfaceParameters`` from an instance, an ``[interface]`` dict, ``"none"`` / None (→ None)."""
    from ..contact.interface_parameters import InterfaceParameters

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
    friction_force_x: float = 0.0
    friction_force_y: float = 0.0
    friction_pitch_moment: float = 0.0
    friction_roll_moment: float = 0.0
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
            "friction_force_mN": math.hypot(self.friction_force_x, self.friction_force_y) * mN,
            "friction_pitch_moment_uNm": self.friction_pitch_moment * uNm,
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
        #: where the asperity law acts (spec §2.7; the interface's ``asperity_cutoff``)
        self.cutoff = getattr(ip, "asperity_cutoff", "glide-height") if ip is not None else "glide-height"
        #: Coulomb friction of the contact (spec §9.4; with the interface's ``friction_moment``) and its
        #: moment arm about the pivot: the slider thickness (the dimple on the back face holds it in plane)
        self.mu_f = float(ip.friction_coefficient) if (ip is not None and self.contact_name != "none"
                                                       and getattr(ip, "friction_moment", False)) else 0.0
        self.friction_lever = float(getattr(slider, "thickness", 0.0) or 0.0)
        Ux, Uy = self.shear.Ux, self.shear.Uy
        speed = np.hypot(Ux, Uy)
        safe = np.where(speed > 0, speed, 1.0)
        self._e_disk = np.stack([np.where(speed > 0, Ux / safe, 1.0), np.where(speed > 0, Uy / safe, 0.0)])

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
        """Contact, adhesion and friction per node and their integrals about (xp, yp) (spec §2.7, §3.6,
        §5.6, §6.6, §9.4).

        ``fh`` is the local spacing between the mean surface planes (m, nodes). The asperity contact
        law is the interface's, acting where :func:`tfc.contact.asperity.asperity_band` says (below
        the glide height with ``asperity_cutoff = "glide-height"``; the asperity law, continued by
        ``below_zero``, also carries FH ≤ 0, where the dynamics has its elastic contact): the law of
        the dynamics (:class:`tfc.dynamics.interface_forces.InterfaceSolver`) at FH > 0. With the
        interface's ``friction_moment`` the Coulomb friction :math:`\\mu_f p_c \\mathbf e_U` (spec §9.4,
        along the local disk velocity; not in spec §6.6's balance) acts in the ABS
        plane and the pivot holds the slider in plane, so it adds the moment
        :math:`T^f = -z_l (F_{fx}, F_{fy})` about the pivot (lever z_l the slider thickness, as the
        air shear's :class:`~tfc.airbearing.shear.ShearMoment` and the dynamics' pivot reaction):
        the steady state of the dynamics in contact. The stiffness uses
        :math:`\\partial FH/\\partial(h, \\theta, \\varphi) = (1, L - x, W/2 - y)`.
        """
        fh = np.asarray(fh, dtype=float)
        z = np.zeros(3)
        if not self.active:
            zz = np.zeros_like(fh)
            return InterfaceLoads(fh, zz, zz.copy(), zz.copy(), z, z.copy(), np.zeros((3, 3)), 0.0)
        from ..adhesion import adhesion_stress
        from ..contact.asperity import banded_asperity_contact

        c = banded_asperity_contact(self.contact, self.surface, fh, cutoff=self.cutoff)
        a = adhesion_stress(self.adhesion, self.surface, fh, reference="surface")
        pc = np.nan_to_num(np.asarray(c.pressure, float))
        pa = np.nan_to_num(np.asarray(a.stress, float))
        dpc = np.nan_to_num(np.asarray(c.dpressure, float))
        # σ = p_c − p_adh → ∂σ/∂FH
        dsig = dpc - np.nan_to_num(np.asarray(a.dstress, float))
        lever = np.stack([np.ones_like(fh), xp - self.X, yp - self.Y])          # (3, nx, ny)
        wc = lever * (pc * self._cv)
        wa = lever * (pa * self._cv)
        fc = wc.reshape(3, -1).sum(axis=1)
        fa = wa.reshape(3, -1).sum(axis=1)
        basis = self._node_basis3.reshape(3, -1)
        k = (lever * (dsig * self._cv)).reshape(3, -1) @ basis.T
        friction, torque = np.zeros(2), np.zeros(2)
        if self.mu_f > 0.0 and self.friction_lever > 0.0:
            w = self.mu_f * self._cv * self._e_disk                            # (2, nx, ny): N/Pa
            friction = (w * pc).reshape(2, -1).sum(axis=1)
            torque = -self.friction_lever * friction
            k[1:] -= self.friction_lever * ((w * dpc).reshape(2, -1) @ basis.T)
        area = float((np.asarray(c.area_fraction, float) * self._cv).sum())
        return InterfaceLoads(fh, pc, pa, np.asarray(c.area_fraction, float), fc, fa, k, area, friction, torque)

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
        kept = self._face_basis     # None unless kept (keep_spacing_parts): then it stays unkept
        try:
            self.face_basis = fb * mf[..., None]
            if ms is not None:
                self.seg_basis = sb * ms[..., None]
            return super().attitude_sensitivity(sol, xp, yp, added_height)
        finally:
            self.face_basis = kept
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
            contact_area=float(il.contact_area), friction_force_x=float(il.friction[0]),
            friction_force_y=float(il.friction[1]), friction_pitch_moment=float(il.friction_torque[0]),
            friction_roll_moment=float(il.friction_torque[1]), preload=float(susp.preload),
            air_stiffness=np.asarray(Kair, float),
            interface_stiffness=np.asarray(il.stiffness, float), eigenvalues=ev, stable=stable,
            jacobian_det=float(np.linalg.det(J)),
            clamped_nodes=int(np.count_nonzero(fh <= self.spacing_floor)) if self._clamping() else 0,
            spacing_floor=self.spacing_floor if self._clamping() else 0.0,
            interface_model=self.interface_model, rpm=float(rpm))




__all__ = ["ContactAwareAirBearing", "ContactStaticResult", "InterfaceLoads", "contact_onset",
           "contact_force_threshold", "stability", "DEFAULT_SPACING_FLOOR"]
