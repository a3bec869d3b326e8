"""Operating conditions, attitude and suspension load of the static air bearing (spec §6.4, §6.6)."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class OperatingConditions:
    """Disk motion and ambient air, SI.

    Parameters
    ----------
    omega : float
        Disk angular speed (rad/s).
    radius : float
        Radial position of the slider centre (m).
    skew : float
        Skew angle (rad); > 0: the air flows from the outer leading edge toward the inner
        trailing edge (spec §6.4).
    p0, mean_free_path, viscosity : float
        Ambient pressure (Pa), mean free path at p0 (m), viscosity (Pa s) (spec §6.2).
    accommodation : float
        Momentum accommodation coefficient α (shear only, spec §6.3).
    """

    omega: float
    radius: float
    skew: float = 0.0
    p0: float = 101325.0
    mean_free_path: float = 63.5e-9
    viscosity: float = 1.806e-5
    accommodation: float = 1.0

    @property
    def speed(self) -> float:
        """Disk speed at the slider centre, Ω r (m/s)."""
        return self.omega * self.radius

    def velocity(self, x, y, length: float, width: float):
        """Disk velocity (U_x, U_y) in slider axes at (x, y) (m/s), rigid rotation about the disk centre.

        The slider centre sits at ``r (sin ψ, cos ψ)`` from the disk centre in slider axes, so
        ``U = Ω (Y, −X)`` with ``X = x − L/2 + r sin ψ``, ``Y = y − W/2 + r cos ψ``; at the centre
        ``U = Ω r (cos ψ, −sin ψ)`` (toward +x, and toward −y, the inner edge, for ψ > 0).
        """
        X = x - 0.5 * length + self.radius * math.sin(self.skew)
        Y = y - 0.5 * width + self.radius * math.cos(self.skew)
        return self.omega * Y, -self.omega * X


@dataclass(frozen=True)
class Attitude:
    """Flying attitude: spacing at the trailing-edge centre (m), pitch and roll (rad).

    Spacing (spec §6.1, §6.4): :math:`h(x,y) = h_{TEC} + \\theta (L - x) + \\varphi (W/2 - y)
    + s(x, y) - a(x, y)` with the surface offset s (recess) and an added height a (protrusion).
    """

    h_tec: float
    pitch: float = 0.0
    roll: float = 0.0

    def as_tuple(self) -> tuple[float, float, float]:
        return (self.h_tec, self.pitch, self.roll)

    def plane(self, x, y, length: float, width: float):
        """The attitude's plane :math:`h_{TEC} + \\theta (L - x) + \\varphi (W/2 - y)` (m) at ``x, y``
        (m; scalars or arrays) of a slider ``length`` × ``width`` (m), before recess and protrusion."""
        return self.h_tec + self.pitch * (length - x) + self.roll * (0.5 * width - y)


@dataclass(frozen=True)
class SuspensionLoad:
    """Preload and torques at the load point (spec §6.6, CML run.dat semantics), SI.

    ``offset_x``/``offset_y`` locate the load point from the slider centre (+x to the trailing
    edge, +y to the outer edge). The applied torques act in the pitch-up (leading edge away from
    the disk) and roll-up (inner edge away) senses: ``pitch_torque`` (xfs), ``roll_torque`` (yfs),
    or, with ``use_stiffness``, ``(pitch_static − θ)·pitch_stiffness`` and
    ``(roll_static − φ)·roll_stiffness``. Equilibrium: air force = preload, air moment + torque
    (+ the shear's moment about the pivot, :class:`tfc.airbearing.shear.ShearMoment`) = 0.
    """

    preload: float
    offset_x: float = 0.0
    offset_y: float = 0.0
    pitch_torque: float = 0.0
    roll_torque: float = 0.0
    pitch_static: float = 0.0
    roll_static: float = 0.0
    pitch_stiffness: float = 0.0
    roll_stiffness: float = 0.0
    use_stiffness: bool = False

    def torques(self, pitch: float, roll: float) -> tuple[float, float, float, float]:
        """(T_p, T_r, ∂T_p/∂θ, ∂T_r/∂φ)."""
        if self.use_stiffness:
            return ((self.pitch_static - pitch) * self.pitch_stiffness,
                    (self.roll_static - roll) * self.roll_stiffness,
                    -self.pitch_stiffness, -self.roll_stiffness)
        return self.pitch_torque, self.roll_torque, 0.0, 0.0

    @classmethod
    def from_obj(cls, s: Any) -> "SuspensionLoad":
        """From any object with the ``case.suspension`` attribute names (duck typing)."""
        if isinstance(s, SuspensionLoad):
            return s
        names = ("preload", "offset_x", "offset_y", "pitch_torque", "roll_torque", "pitch_static",
                 "roll_static", "pitch_stiffness", "roll_stiffness", "use_stiffness")
        kw = {n: getattr(s, n) for n in names if getattr(s, n, None) is not None}
        kw["use_stiffness"] = bool(kw.get("use_stiffness", False))
        return cls(**{k: (v if k == "use_stiffness" else float(v)) for k, v in kw.items()})
