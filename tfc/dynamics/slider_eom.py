"""Slider equations of motion: 3-DOF and 6-DOF rigid slider on a suspension.

Spec §9.2, §9.3, §9.8, §12.5, Appendix A.8, A.9. The frame definition and the derivation of the rotating-frame
(Coriolis, Euler, centrifugal) and gyroscopic terms are in docs/dynamics.md; in short:

Frame and coordinates
---------------------
Right-handed axes :math:`(\\mathbf e_x, \\mathbf e_y, \\mathbf e_z)` fixed to the suspension: x along
the slider length (leading → trailing), y along the width (inner → outer), and
:math:`\\mathbf e_z = \\mathbf e_x\\times\\mathbf e_y` pointing from the slider toward the disk
(docs/dev/contracts.md). Generalized coordinates, in this order,

.. math:: q = (z,\\ \\theta,\\ \\varphi,\\ x,\\ y,\\ \\beta)

(the 3-DOF model uses the first three): ``z`` the rise of the mass centre G away from the disk
(spacing increase), pitch θ (> 0 raises the leading edge), roll φ (> 0 raises the inner edge
y = 0), in-plane displacements x, y of G and yaw β (right-handed about e_z). The small rotation
vector is :math:`\\boldsymbol\\alpha = (\\varphi, -\\theta, \\beta)` and a body point at
:math:`\\boldsymbol\\rho = (\\rho_x, \\rho_y, \\rho_z)` from G (ρ_z > 0 toward the disk) moves by

.. math:: \\mathbf u = (x,\\ y,\\ -z) + \\boldsymbol\\alpha\\times\\boldsymbol\\rho = J(\\boldsymbol\\rho)\\,q,\\qquad
    J = \\begin{bmatrix}0&-\\rho_z&0&1&0&-\\rho_y\\\\0&0&-\\rho_z&0&1&\\rho_x\\\\-1&\\rho_x&\\rho_y&0&0&0\\end{bmatrix}.

A force :math:`\\mathbf F` at ρ contributes the generalized force :math:`Q = J^T\\mathbf F`
(virtual work). The spacing at an ABS point is :math:`h = z + \\theta(x_g - x) + \\varphi(y_g - y)`
plus the surface shape, and the air pressure gives :math:`Q_z = \\iint(p-p_0)dA`,
:math:`Q_\\theta = \\iint(p-p_0)(x_g-x)dA`, :math:`Q_\\varphi = \\iint(p-p_0)(y_g-y)dA` — the arms of
spec (2), with the roll sign made consistent with pitch (A.8 e).

Suspension: springs and dampers act on the displacement :math:`\\mathbf u_L = J(\\boldsymbol\\rho_L)q`
of the load point L on the upper surface, :math:`\\boldsymbol\\rho_L = (x_L-x_g, y_L-y_g, -h_{top})`:
:math:`\\mathbf F_L = (0, 0, F_0) - K_t\\mathbf u_L - C_t\\dot{\\mathbf u}_L`, plus rotational springs
:math:`-k_\\theta(\\theta-\\theta_s) - c_\\theta\\dot\\theta + M_{\\theta 0}` (and roll, yaw alike). So the
pitch moment of the vertical spring is :math:`(F_0 + k_zz_L)(x_L - x_g)`, spec (2)'s
:math:`(k_zz_0 + f_0)(x_0 - x_c)`, and the in-plane springs feed pitch and roll through
:math:`h_{top}` (spec §9.2 bullets).

Rotating suspension (6-DOF only): the frame turns about e_z with :math:`\\omega_s`, :math:`a_s`
about the pivot P; :math:`\\mathbf R = \\mathbf R_0 + (x, y)` is G's position from P
(default :math:`\\mathbf R_0 = (r, 0)`). In the frame,

.. math::
    m\\ddot x &= F_x + 2m\\omega_s\\dot y + ma_sR_y + m\\omega_s^2R_x,\\\\
    m\\ddot y &= F_y - 2m\\omega_s\\dot x - ma_sR_x + m\\omega_s^2R_y,

and Euler's equations with the body rates
:math:`\\omega_1 = \\dot\\varphi + \\omega_s\\theta`, :math:`\\omega_2 = -\\dot\\theta + \\omega_s\\varphi`,
:math:`\\omega_3 = \\dot\\beta + \\omega_s` (small angles) give

.. math::
    I_\\varphi\\ddot\\varphi &= M_\\varphi + (I_\\theta - I_\\beta)\\omega_2\\omega_3 - I_\\varphi(a_s\\theta + \\omega_s\\dot\\theta),\\\\
    I_\\theta\\ddot\\theta &= M_\\theta - (I_\\beta - I_\\varphi)\\omega_3\\omega_1 + I_\\theta(a_s\\varphi + \\omega_s\\dot\\varphi),\\\\
    I_\\beta\\ddot\\beta &= M_\\beta + (I_\\varphi - I_\\theta)\\omega_1\\omega_2 - I_\\beta a_s .

At :math:`\\omega_s = a_s = 0` these reduce to spec (2)'s gyroscopic products (with the sign that
follows from θ being a *negative* rotation about e_y). The printed Coriolis sign of the y equation
(A.8 a) is available as ``ActuatorMotion(literal_signs=True)``.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field, replace
from typing import Callable, Optional

import numpy as np

from ..errors import ConfigError, Problem
from ..units import G_STANDARD

log = logging.getLogger(__name__)

DOF_NAMES = ("z", "pitch", "roll", "x", "y", "yaw")
ALTIC_DENSITY = 4240.0  # kg/m³: Table 6.2's pico mass 1.59 mg / (1.25 × 1.00 × 0.30 mm³)


# ---------------------------------------------------------------------------------------------
# parameters
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class RigidSlider:
    """Rigid slider: ``mass`` (kg), principal inertias ``I_pitch`` (about y), ``I_roll`` (about x),
    ``I_yaw`` (about z) in kg m², mass centre ``x_g, y_g`` in ABS coordinates (m), and the
    distances ``h_abs`` (G to the ABS plane) and ``h_top`` (G to the upper surface), m."""

    mass: float
    I_pitch: float
    I_roll: float
    I_yaw: float
    x_g: float
    y_g: float
    h_abs: float
    h_top: float
    length: float = 0.0
    width: float = 0.0

    @classmethod
    def from_box(cls, length: float, width: float, thickness: float,
                 density: float = ALTIC_DENSITY) -> "RigidSlider":
        """Homogeneous box (spec §9.2: from the dimensions and the AlTiC density):
        :math:`m = \\rho LWT`, :math:`I_\\theta = m(L^2+T^2)/12`, :math:`I_\\varphi = m(W^2+T^2)/12`,
        :math:`I_\\beta = m(L^2+W^2)/12`, G at the centre."""
        if min(length, width, thickness, density) <= 0:
            raise ConfigError(Problem("slider", "dimensions and density must be > 0",
                                      (length, width, thickness, density)))
        m = density * length * width * thickness
        return cls(m, m * (length ** 2 + thickness ** 2) / 12.0, m * (width ** 2 + thickness ** 2) / 12.0,
                   m * (length ** 2 + width ** 2) / 12.0, 0.5 * length, 0.5 * width,
                   0.5 * thickness, 0.5 * thickness, length, width)

    @classmethod
    def femto(cls) -> "RigidSlider":
        """0.85 × 0.70 × 0.23 mm femto slider (spec §12.4, §13)."""
        return cls.from_box(0.85e-3, 0.70e-3, 0.23e-3)

    @classmethod
    def pico(cls) -> "RigidSlider":
        """1.25 × 1.00 × 0.30 mm pico slider (spec §12.6, §13); M = 1.59 mg, J = 2.19e-13 kg m²."""
        return cls.from_box(1.25e-3, 1.00e-3, 0.30e-3)

    def summary(self) -> dict:
        return {"mass_mg": self.mass * 1e6, "I_pitch_kg_m2": self.I_pitch, "I_roll_kg_m2": self.I_roll,
                "I_yaw_kg_m2": self.I_yaw, "x_g_mm": self.x_g * 1e3, "y_g_mm": self.y_g * 1e3,
                "h_abs_mm": self.h_abs * 1e3, "h_top_mm": self.h_top * 1e3}


@dataclass(frozen=True)
class Suspension:
    """Suspension springs/dampers (SI), preload ``F0`` (N, toward the disk), load point offset
    ``offset_x, offset_y`` from G in ABS axes (m), static torques ``M_pitch0, M_roll0`` (N m,
    conjugate to θ, φ) and static attitudes ``pitch_s, roll_s`` (rad; the rotational springs'
    free angles). ``k``/``c`` are ``(k_x, k_y, k_z, k_roll, k_pitch, k_yaw)``-named fields."""

    F0: float = 0.8e-3 * G_STANDARD
    k_x: float = 0.0
    k_y: float = 0.0
    k_z: float = 0.0
    k_roll: float = 0.0
    k_pitch: float = 0.0
    k_yaw: float = 0.0
    c_x: float = 0.0
    c_y: float = 0.0
    c_z: float = 0.0
    c_roll: float = 0.0
    c_pitch: float = 0.0
    c_yaw: float = 0.0
    offset_x: float = 0.0
    offset_y: float = 0.0
    M_pitch0: float = 0.0
    M_roll0: float = 0.0
    pitch_s: float = 0.0
    roll_s: float = 0.0

    @classmethod
    def table_5_1(cls, g: float = G_STANDARD, **changes) -> "Suspension":
        """Spec §12.5 Table 5.1 (0.8 gf; stiffness from an FE suspension model)."""
        s = cls(F0=0.8e-3 * g, k_x=1.316e3, k_y=1.458e3, k_z=1.593e1, k_roll=6.987e-5,
                k_pitch=3.769e-5, k_yaw=4.847e-2, c_x=5.13e-3, c_y=3.94e-3, c_z=4.73e-5,
                c_roll=3.42e-10, c_pitch=2.82e-10, c_yaw=3.20e-6)
        return replace(s, **changes)

    def problems(self) -> list[Problem]:
        p = []
        for f in ("k_x", "k_y", "k_z", "k_roll", "k_pitch", "k_yaw",
                  "c_x", "c_y", "c_z", "c_roll", "c_pitch", "c_yaw"):
            v = getattr(self, f)
            if not (np.isfinite(v) and v >= 0):
                p.append(Problem(f"suspension.{f}", "must be finite and >= 0", v))
        return p

    def summary(self) -> dict:
        return {"preload_gf": self.F0 / (G_STANDARD * 1e-3), "k_x_N_m": self.k_x, "k_y_N_m": self.k_y,
                "k_z_N_m": self.k_z, "k_roll_Nm_rad": self.k_roll, "k_pitch_Nm_rad": self.k_pitch,
                "k_yaw_Nm_rad": self.k_yaw, "c_x_Ns_m": self.c_x, "c_y_Ns_m": self.c_y,
                "c_z_Ns_m": self.c_z, "c_roll_Nms_rad": self.c_roll, "c_pitch_Nms_rad": self.c_pitch,
                "c_yaw_Nms_rad": self.c_yaw, "offset_x_mm": self.offset_x * 1e3,
                "offset_y_mm": self.offset_y * 1e3, "pitch_torque_uNm": self.M_pitch0 * 1e6,
                "roll_torque_uNm": self.M_roll0 * 1e6}


@dataclass(frozen=True)
class ActuatorMotion:
    """Rotation of the suspension frame (spec §9.2): ``omega_s`` (rad/s, at t = 0) and the constant
    ``a_s`` (rad/s²) about e_z, so :math:`\\omega_s(t) = \\omega_s + a_st`, pivot at ``pivot`` (m, in-plane, from G's nominal position; default (-r, 0) with
    ``r`` the suspension length). ``literal_signs`` uses spec (1)'s printed Coriolis/Euler signs
    in the y equation (+2mω_s ẋ, +m a_s r) instead of the derived ones (Appendix A.8 a)."""

    omega_s: float = 0.0
    a_s: float = 0.0
    r: float = 0.0
    pivot: Optional[tuple[float, float]] = None
    literal_signs: bool = False

    def omega_at(self, t: float) -> float:
        """:math:`\\omega_s(t) = \\omega_s + a_s t` (constant angular acceleration from t = 0)."""
        return self.omega_s + self.a_s * t

    @property
    def R0(self) -> tuple[float, float]:
        px, py = self.pivot if self.pivot is not None else (-self.r, 0.0)
        return -px, -py

    @property
    def active(self) -> bool:
        return self.omega_s != 0.0 or self.a_s != 0.0


# ---------------------------------------------------------------------------------------------
# kinematics and generalized forces
# ---------------------------------------------------------------------------------------------
def point_jacobian(rho) -> np.ndarray:
    """:math:`J(\\rho)` (…, 3, 6) of the small-displacement kinematics (module docstring)."""
    rho = np.asarray(rho, dtype=float)
    J = np.zeros(rho.shape[:-1] + (3, 6))
    rx, ry, rz = rho[..., 0], rho[..., 1], rho[..., 2]
    J[..., 0, 1] = -rz
    J[..., 0, 3] = 1.0
    J[..., 0, 5] = -ry
    J[..., 1, 2] = -rz
    J[..., 1, 4] = 1.0
    J[..., 1, 5] = rx
    J[..., 2, 0] = -1.0
    J[..., 2, 1] = rx
    J[..., 2, 2] = ry
    return J


def generalized_from_point_forces(rho, forces, ndof: int = 6) -> np.ndarray:
    """:math:`Q = \\sum_k J(\\rho_k)^T\\mathbf F_k` for forces ``(n, 3)`` (e-frame, e_z toward the
    disk) at body points ``(n, 3)`` relative to G; the first ``ndof`` entries."""
    J = point_jacobian(np.atleast_2d(rho))
    F = np.atleast_2d(np.asarray(forces, dtype=float))
    return np.einsum("kij,ki->j", J, F)[:ndof]


def generalized_from_normal_traction(grid, body: RigidSlider, pressure, ndof: int = 6) -> np.ndarray:
    """Generalized force of a normal ABS traction ``pressure`` (Pa, node field ``(nx, ny)``, > 0
    pushes the slider away from the disk): :math:`Q = \\sum_i p_i A_i\\,(1, -(x_i - x_g),
    -(y_i - y_g), 0, 0, 0)`, node control-volume areas :math:`A_i` from ``grid.cv_area``.

    The normal part of :func:`generalized_from_abs_fields`; vectorized, one pass over the nodes."""
    p = np.asarray(pressure, dtype=float) * np.asarray(grid.cv_area)
    rx = np.asarray(grid.x)[:, None] - body.x_g       # broadcast over the (nx, ny) nodes
    ry = np.asarray(grid.y)[None, :] - body.y_g
    Q = np.zeros(6)
    Q[0] = p.sum()
    Q[1] = -(p * rx).sum()
    Q[2] = -(p * ry).sum()
    return Q[:ndof]


def generalized_from_shear(grid, body: RigidSlider, shear_x, shear_y, ndof: int = 6) -> np.ndarray:
    """Generalized force of the in-plane ABS tractions ``shear_x, shear_y`` (Pa, ABS axes, node
    fields) acting on the ABS plane (:math:`\\rho_z = h_{abs}`): the forces
    :math:`f = \\sum_i \\tau_i A_i`, their pitch/roll moments :math:`-h_{abs} f` and the yaw moment
    :math:`\\sum_i (r_x \\tau_y - r_y \\tau_x) A_i`. The in-plane part of
    :func:`generalized_from_abs_fields`."""
    A = np.asarray(grid.cv_area)
    sx = np.asarray(shear_x, dtype=float) * A
    sy = np.asarray(shear_y, dtype=float) * A
    rx = np.asarray(grid.x)[:, None] - body.x_g
    ry = np.asarray(grid.y)[None, :] - body.y_g
    fx, fy = sx.sum(), sy.sum()
    Q = np.array([0.0, -body.h_abs * fx, -body.h_abs * fy, fx, fy, (rx * sy - ry * sx).sum()])
    return Q[:ndof]


def generalized_from_abs_fields(grid, body: RigidSlider, pressure, shear_x=None, shear_y=None,
                                ndof: int = 6) -> np.ndarray:
    """Generalized force of ABS surface tractions on an ABS grid (node fields ``(nx, ny)``).

    ``pressure`` (Pa, > 0 pushes the slider away from the disk, e.g. :math:`p - p_0` or the contact
    pressure minus adhesion stress) and the in-plane shear tractions ``shear_x, shear_y`` (Pa, in
    ABS axes) act on the ABS plane (:math:`\\rho_z = h_{abs}`); node control-volume areas from
    ``grid.cv_area``: the sum of :func:`generalized_from_normal_traction` and
    :func:`generalized_from_shear` (a caller that needs the parts uses those).
    """
    Q = generalized_from_normal_traction(grid, body, pressure, ndof)
    if shear_x is None and shear_y is None:
        return Q
    zero = np.zeros(np.shape(pressure))
    return Q + generalized_from_shear(grid, body, zero if shear_x is None else shear_x,
                                      zero if shear_y is None else shear_y, ndof)


def generalized_from_resultants(body: RigidSlider, fz: float, m_pitch: float, m_roll: float,
                                fx: float = 0.0, fy: float = 0.0, m_yaw: float = 0.0,
                                ndof: int = 6) -> np.ndarray:
    """Generalized force of air-bearing/contact resultants about the mass centre.

    ``fz`` (N, away from the disk), ``m_pitch = ∬p(x_g - x)dA`` and ``m_roll = ∬p(y_g - y)dA``
    (N m, conjugate to θ, φ), in-plane ``fx, fy`` (N, acting in the ABS plane, so they add
    :math:`-h_{abs}f_x` to pitch and :math:`-h_{abs}f_y` to roll) and ``m_yaw`` (N m about e_z
    through G). Returns :math:`(Q_z, Q_\\theta, Q_\\varphi, Q_x, Q_y, Q_\\beta)[:ndof]`.
    """
    Q = np.array([fz, m_pitch - body.h_abs * fx, m_roll - body.h_abs * fy, fx, fy, m_yaw])
    return Q[:ndof]


def pivot_reaction(body: RigidSlider, fx: float, fy: float) -> np.ndarray:
    r"""(ΔQ_θ, ΔQ_φ) of the in-plane reaction at the pivot in the 3-DOF model.

    The 3-DOF slider has x, y and yaw fixed: the flexure holds it at the load point on the upper
    surface (:math:`\rho_z = -h_{top}`), where the reaction :math:`-(f_x, f_y)` balances the
    in-plane ABS tractions :math:`(f_x, f_y)` (air shear, friction). Its generalized force
    :math:`J(\rho_L)^T(-f_x, -f_y, 0)` adds :math:`-h_{top}f_x` to pitch and :math:`-h_{top}f_y` to
    roll, so with the tractions' own :math:`-h_{abs}f` the moment about the pivot has the lever
    :math:`h_{abs} + h_{top}` (the slider thickness), as in the static balance
    (:class:`tfc.airbearing.shear.ShearMoment`). The 6-DOF model carries this through its
    in-plane springs at the load point instead.
    """
    return np.array([-body.h_top * fx, -body.h_top * fy])


def jacobian_about(J_ref, x_ref: float, y_ref: float, x_g: float, y_g: float) -> np.ndarray:
    """Transform a 3×3 air-bearing Jacobian :math:`\\partial(F, M_\\theta, M_\\varphi)/\\partial(h, \\theta, \\varphi)`
    taken about a reference point (x_ref, y_ref) — spacing and moments there — to the mass centre.

    With :math:`q_{ref} = Tq`, :math:`T = [[1, x_g - x_{ref}, y_g - y_{ref}], [0,1,0], [0,0,1]]`,
    virtual work gives :math:`Q = T^TQ_{ref}` and :math:`J = T^TJ_{ref}T`.
    """
    T = np.array([[1.0, x_g - x_ref, y_g - y_ref], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    return T.T @ np.asarray(J_ref, dtype=float) @ T


# ---------------------------------------------------------------------------------------------
# the equations of motion
# ---------------------------------------------------------------------------------------------
ExternalForce = Callable[[np.ndarray, np.ndarray, float], np.ndarray]


@dataclass
class SliderEOM:
    """``M q̈ = Q_susp(q, q̇) + Q_inertial(q, q̇, t) + Q_ext(q, q̇, t)`` for ``ndof`` = 3 or 6.

    ``Q_ext`` (air bearing, contact, adhesion, friction) is supplied by the caller, e.g. with
    :func:`generalized_from_abs_fields`; :meth:`integrator` wraps everything for Newmark-β.
    """

    body: RigidSlider
    suspension: Suspension
    ndof: int = 3
    motion: ActuatorMotion = field(default_factory=ActuatorMotion)

    def __post_init__(self) -> None:
        problems = self.suspension.problems()
        if self.ndof not in (3, 6):
            problems.append(Problem("dynamics.dof", "must be 3 or 6", self.ndof))
        for f in ("mass", "I_pitch", "I_roll", "I_yaw"):
            if not getattr(self.body, f) > 0:
                problems.append(Problem(f"slider.{f}", "must be > 0", getattr(self.body, f)))
        if self.ndof == 3 and self.motion.active:
            problems.append(Problem("dynamics.omega_s", "the 3-DOF model has no rotating-frame "
                                    "terms (spec §9.3); use dof = 6", self.motion.omega_s))
        if problems:
            raise ConfigError(problems)
        b, s = self.body, self.suspension
        self.rho_L = np.array([s.offset_x, s.offset_y, -b.h_top])
        JL = point_jacobian(self.rho_L)
        if self.ndof == 3:
            JL = JL[2:3, :3]                 # only the vertical spring acts (x, y, yaw fixed)
            kt, ct = np.array([s.k_z]), np.array([s.c_z])
            kr = np.array([0.0, s.k_pitch, s.k_roll])
            cr = np.array([0.0, s.c_pitch, s.c_roll])
            self._preload = np.array([s.F0])
        else:
            kt, ct = np.array([s.k_x, s.k_y, s.k_z]), np.array([s.c_x, s.c_y, s.c_z])
            kr = np.array([0.0, s.k_pitch, s.k_roll, 0.0, 0.0, s.k_yaw])
            cr = np.array([0.0, s.c_pitch, s.c_roll, 0.0, 0.0, s.c_yaw])
            self._preload = np.array([0.0, 0.0, s.F0])
        self.JL = JL
        self.K_susp = JL.T @ np.diag(kt) @ JL + np.diag(kr)
        self.C_susp = JL.T @ np.diag(ct) @ JL + np.diag(cr)
        n = self.ndof
        q_s = np.zeros(n)
        q_s[1], q_s[2] = s.pitch_s, s.roll_s
        Q0 = JL.T @ self._preload
        Q0[1] += s.M_pitch0
        Q0[2] += s.M_roll0
        # constant part: preload at the load point, static torques, free angles of the springs
        self.Q_susp0 = Q0 + np.diag(kr) @ q_s

    # -- matrices ---------------------------------------------------------------------------
    def mass_matrix(self) -> np.ndarray:
        b = self.body
        d = [b.mass, b.I_pitch, b.I_roll, b.mass, b.mass, b.I_yaw]
        return np.diag(d[: self.ndof])

    # -- forces -----------------------------------------------------------------------------
    def suspension_forces(self, q, qd) -> np.ndarray:
        """:math:`Q_s = Q_{s0} - K_sq - C_s\\dot q` (exact for the small-angle kinematics)."""
        return self.Q_susp0 - self.K_susp @ np.asarray(q, float) - self.C_susp @ np.asarray(qd, float)

    def gyroscopic_forces(self, q, qd) -> np.ndarray:
        """Euler-equation products at :math:`\\omega_s = 0` (6-DOF; zero for 3-DOF)."""
        return self._inertial(q, qd, 0.0, 0.0)

    def rotating_frame_forces(self, q, qd, t: float = 0.0) -> np.ndarray:
        """Coriolis, Euler and centrifugal terms of the rotating suspension frame (6-DOF):
        the inertial forces minus their value at :math:`\\omega_s = a_s = 0`."""
        m = self.motion
        return self._inertial(q, qd, m.omega_at(t), m.a_s) - self._inertial(q, qd, 0.0, 0.0)

    def inertial_forces(self, q, qd, t: float = 0.0) -> np.ndarray:
        m = self.motion
        return self._inertial(q, qd, m.omega_at(t), m.a_s)

    def _inertial(self, q, qd, w: float, a: float) -> np.ndarray:
        Q = np.zeros(self.ndof)
        if self.ndof == 3:
            return Q
        b = self.body
        z, th, ph, x, y, be = np.asarray(q, float)
        zd, thd, phd, xd, yd, bed = np.asarray(qd, float)
        R0x, R0y = self.motion.R0
        Rx, Ry = R0x + x, R0y + y
        w1, w2, w3 = phd + w * th, -thd + w * ph, bed + w
        m = b.mass
        Q[3] = 2 * m * w * yd + m * a * Ry + m * w * w * Rx
        if self.motion.literal_signs:
            Q[4] = 2 * m * w * xd + m * a * Rx + m * w * w * Ry
        else:
            Q[4] = -2 * m * w * xd - m * a * Rx + m * w * w * Ry
        Q[2] = (b.I_pitch - b.I_yaw) * w2 * w3 - b.I_roll * (a * th + w * thd)
        Q[1] = -(b.I_yaw - b.I_roll) * w3 * w1 + b.I_pitch * (a * ph + w * phd)
        Q[5] = (b.I_roll - b.I_pitch) * w1 * w2 - b.I_yaw * a
        return Q

    def forces(self, q, qd, t: float, external: Optional[ExternalForce] = None) -> np.ndarray:
        """Total generalized force :math:`f(q, \\dot q, t)` of :math:`M\\ddot q = f`."""
        f = self.suspension_forces(q, qd) + self.inertial_forces(q, qd, t)
        if external is not None:
            f = f + np.asarray(external(q, qd, t), dtype=float)[: self.ndof]
        return f

    # -- linearization ----------------------------------------------------------------------
    def linearized(self, ab_jacobian=None, ab_damping_jacobian=None, q0=None, t: float = 0.0
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(M, C, K)`` of the motion about ``q0`` (default 0) with :math:`\\dot q = 0`.

        Parameters
        ----------
        ab_jacobian : (3, 3) or (ndof, ndof) array_like, optional
            :math:`\\partial(F, M_\\theta, M_\\varphi)/\\partial(z, \\theta, \\varphi)` of the air bearing
            about G (:func:`jacobian_about` moves it there); the usual positive air-bearing
            stiffness is its negative. A 3×3 block is embedded in the first three DOFs.
        ab_damping_jacobian : same shape, optional
            :math:`\\partial(F, M_\\theta, M_\\varphi)/\\partial(\\dot z, \\dot\\theta, \\dot\\varphi)`.

        Returns :math:`K = K_s - J_{ab} - \\partial Q_{in}/\\partial q`,
        :math:`C = C_s - D_{ab} - \\partial Q_{in}/\\partial\\dot q` (the inertial terms are at most
        quadratic, so their central-difference derivatives are exact).
        """
        n = self.ndof
        q0 = np.zeros(n) if q0 is None else np.asarray(q0, float)
        K = self.K_susp.copy()
        C = self.C_susp.copy()
        for mat, jac in ((K, ab_jacobian), (C, ab_damping_jacobian)):
            if jac is not None:
                J = np.asarray(jac, dtype=float)
                k = J.shape[0]
                if J.shape != (k, k) or k > n:
                    raise ConfigError(Problem("dynamics.ab_jacobian", f"must be square with size <= {n}",
                                              J.shape))
                mat[:k, :k] -= J
        if n == 6:
            qd0 = np.zeros(n)
            for j in range(n):
                e = np.zeros(n)
                e[j] = 1.0
                K[:, j] -= (self.inertial_forces(q0 + e, qd0, t) - self.inertial_forces(q0 - e, qd0, t)) / 2.0
                C[:, j] -= (self.inertial_forces(q0, qd0 + e, t) - self.inertial_forces(q0, qd0 - e, t)) / 2.0
        return self.mass_matrix(), C, K

    def integrator(self, external: Optional[ExternalForce] = None, external_tangent=None, params=None):
        """A :class:`~tfc.dynamics.newmark.NewmarkIntegrator` for these equations.

        ``external_tangent(q, qd, t) -> (K_ext, C_ext)`` is an (approximate) stiffness/damping of the
        external force (e.g. :math:`-J_{ab}`, :math:`-D_{ab}` of the air bearing); the suspension and
        inertial parts are added exactly.
        """
        from .newmark import NewmarkIntegrator

        def force(q, qd, t):
            return self.forces(q, qd, t, external)

        _, C0, K0 = self.linearized()      # exact for 3-DOF; 6-DOF: at rest, rates of q̇ = 0

        def tangent(q, qd, t):
            K, C = K0, C0
            if external_tangent is not None:
                ke, ce = external_tangent(q, qd, t)
                if ke is not None:
                    K = K + np.asarray(ke, float)
                if ce is not None:
                    C = C + np.asarray(ce, float)
            return K, C

        return NewmarkIntegrator(self.mass_matrix(), force, tangent, params)

    def kinetic_energy(self, qd) -> float:
        qd = np.asarray(qd, float)
        return 0.5 * float(qd @ self.mass_matrix() @ qd)


# ---------------------------------------------------------------------------------------------
# modal analysis and diagnostics
# ---------------------------------------------------------------------------------------------
@dataclass
class ModalResult:
    """Modes of :math:`M\\ddot q + C\\dot q + Kq = 0`, sorted by natural frequency.

    ``frequencies_hz`` (undamped natural :math:`|\\lambda|/2\\pi`), ``damping_ratios``
    (:math:`-\\mathrm{Re}\\,\\lambda/|\\lambda|`), ``damped_frequencies_hz`` (:math:`\\mathrm{Im}\\,\\lambda/2\\pi`),
    ``shapes`` (ndof, nmodes; complex, normalised to unit max modulus), ``eigenvalues``.
    Overdamped/rigid modes (real λ) are listed with damped frequency 0 and ζ = 1 (decaying) or
    -1 (growing); a zero eigenvalue (free rigid-body DOF) has frequency 0.
    """

    frequencies_hz: np.ndarray
    damping_ratios: np.ndarray
    damped_frequencies_hz: np.ndarray
    shapes: np.ndarray
    eigenvalues: np.ndarray

    def summary(self) -> dict:
        return {"modes": [{"frequency_kHz": float(f) * 1e-3, "damping_ratio": float(z),
                           "damped_frequency_kHz": float(fd) * 1e-3}
                          for f, z, fd in zip(self.frequencies_hz, self.damping_ratios,
                                              self.damped_frequencies_hz)]}


def modal_analysis(M, C, K) -> ModalResult:
    """Complex modal analysis through the first-order form
    :math:`\\dot s = As`, :math:`A = [[0, I], [-M^{-1}K, -M^{-1}C]]`; each oscillatory mode is one
    conjugate pair (the member with Im λ > 0 is reported)."""
    M = np.atleast_2d(np.asarray(M, float))
    C = np.atleast_2d(np.asarray(C, float))
    K = np.atleast_2d(np.asarray(K, float))
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    lam, vec = np.linalg.eig(A)
    scale = max(np.max(np.abs(lam)), 1e-300)
    keep = []
    for i, l in enumerate(lam):
        if l.imag > 1e-10 * scale:
            keep.append(i)
        elif abs(l.imag) <= 1e-10 * scale:
            keep.append(i)
    lam_k = lam[keep]
    shapes = vec[:n, keep]
    shapes = shapes / np.max(np.abs(shapes), axis=0, keepdims=True)
    mod = np.abs(lam_k)
    osc = np.abs(lam_k.imag) > 1e-10 * scale
    zeta = np.where(mod > 0, -lam_k.real / np.where(mod > 0, mod, 1.0), 0.0)
    zeta = np.where(osc, zeta, np.sign(-lam_k.real))
    fn = mod / (2 * math.pi)
    fd = np.where(osc, lam_k.imag / (2 * math.pi), 0.0)
    order = np.lexsort((np.abs(lam_k.real), fn))
    return ModalResult(fn[order], zeta[order], fd[order], shapes[:, order], lam_k[order])


def disk_direction(skew: float) -> np.ndarray:
    """Unit vector of the disk velocity in ABS axes, :math:`\\mathbf e_t = (\\cos\\psi_{sk}, -\\sin\\psi_{sk})`
    (skew > 0: flow from the outer leading toward the inner trailing edge, docs/dev/contracts.md);
    the direction of the friction force on the slider (spec §9.4)."""
    return np.array([math.cos(skew), -math.sin(skew)])


def offtrack_downtrack(x_c, y_c, beta, gc: float, skew: float, literal: bool = False):
    """Off-track and down-track displacement of the trailing-edge centre C (spec §9.2 eq. 3).

    C sits at :math:`G + |GC|(\\cos\\beta, \\sin\\beta)` in the suspension frame (C on +x of G). The
    disk moves along :math:`\\mathbf e_t = (\\cos\\psi_{sk}, -\\sin\\psi_{sk})` (contracts skew sign), the
    off-track axis is :math:`\\mathbf e_n = (\\sin\\psi_{sk}, \\cos\\psi_{sk})`; with
    :math:`P = (x_c + |GC|\\cos\\beta,\\ y_c + |GC|\\sin\\beta) - (|GC|, 0)`:

    .. math:: \\text{off} = \\sin\\psi_{sk}P_x + \\cos\\psi_{sk}P_y,\\qquad
              \\text{down} = \\cos\\psi_{sk}P_x - \\sin\\psi_{sk}P_y,

    a proper rotation; the off-track row is spec (3)'s, and the down-track row carries the sign
    lost in extraction (A.9). ``literal=True`` uses both printed "+" rows.
    """
    x_c, y_c, beta = (np.asarray(v, dtype=float) for v in (x_c, y_c, beta))
    Px = x_c + gc * np.cos(beta) - gc
    Py = y_c + gc * np.sin(beta)
    s, c = math.sin(skew), math.cos(skew)
    off = s * Px + c * Py
    down = (s * Py + c * Px) if literal else (c * Px - s * Py)
    return off, down


def forced_response_1dof(F0: float, K: float, f, fn: float, zeta: float):
    """Steady-state amplitude and phase lag of a harmonically forced 1-DOF (spec §9.8 [D 5.4]).

    .. math:: X = \\frac{F_0}{K_s}\\Big/\\sqrt{(1-r^2)^2 + (2\\zeta r)^2},\\qquad
              \\phi = \\operatorname{atan2}(2\\zeta r,\\ 1-r^2),\\qquad r = f/f_n,

    for :math:`m\\ddot x + c\\dot x + K_s x = F_0\\cos(2\\pi f t)` with the response
    :math:`x = X\\cos(2\\pi f t - \\phi)`. Diagnostic use (spec §9.8): :math:`K_s` = suspension
    X-stiffness, :math:`f_n` the in-plane mode, :math:`F_0 = \\mu_f\\times` half the peak-to-peak contact force.
    """
    r = np.asarray(f, dtype=float) / fn
    X = (F0 / K) / np.sqrt((1.0 - r * r) ** 2 + (2.0 * zeta * r) ** 2)
    phase = np.arctan2(2.0 * zeta * r, 1.0 - r * r)
    return X, phase
