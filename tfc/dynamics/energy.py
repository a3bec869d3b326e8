"""Energy audit of a coupled slider run: the work of each force group and the slider's mechanical
energy, accumulated over the accepted time steps (docs/dynamic_touchdown.md §energy).

For :math:`M\\ddot q = Q` integrated by average-acceleration Newmark (β = 1/4, γ = 1/2) the
kinetic energy change of a step equals the trapezoidal work of the total force exactly,

.. math:: \\tfrac12 v_{n+1}^T M v_{n+1} - \\tfrac12 v_n^T M v_n
          = \\tfrac12 (Q_n + Q_{n+1}) \\cdot (q_{n+1} - q_n),

so with the groups :math:`Q = Q_{air} + Q_{contact} + Q_{adhesion} + Q_{tangential} + Q_{spring} +
Q_{damping} + Q_{inertial}` the balance

.. math:: \\Delta E_{mech} = \\Delta K + \\Delta V_{spring}
          = W_{air} + W_{contact} + W_{adhesion} + W_{tangential} + W_{damping} + W_{inertial}

closes to the coupling tolerance of the steps; :math:`-W_{air}` is the energy the film takes out
of the slider (the air-bearing dissipation, the squeeze-film damping), :math:`-W_{damping}` the
suspension's. Each group's generalized force comes from its ABS tractions
(:func:`~tfc.dynamics.slider_eom.generalized_from_normal_traction`, ``..._shear``): air :math:`p - p_0`, contact
:math:`p_{elastic} + p_{asperity}`, adhesion :math:`-p_{adhesion}`, tangential
:math:`(\\tau_x, \\tau_y)` (friction + air shear, with the pivot's reaction to them in the 3-DOF
model); the suspension's linear law
:math:`Q_s = Q_{s0} - K_s q - C_s\\dot q` splits into the spring (potential
:math:`V = -Q_{s0}\\cdot q + \\tfrac12 q^T K_s q`) and the damper.
"""
from __future__ import annotations

import numpy as np

from .slider_eom import generalized_from_normal_traction

#: cumulative works and energies the audit adds to a run's history (J; reported in pJ)
ENERGY_FIELDS = ("kinetic_energy", "spring_energy", "work_air", "work_contact", "work_adhesion",
                 "work_tangential", "work_damping", "work_inertial")
WORK_GROUPS = ("air", "contact", "adhesion", "tangential", "damping", "inertial")


class EnergyAudit:
    """Trapezoidal works of the force groups over accepted steps (module doc)."""

    def __init__(self, eom, grid, body, p0: float, ndof: int):
        self.eom, self.grid, self.body, self.p0, self.n = eom, grid, body, float(p0), int(ndof)
        self.M = eom.mass_matrix()
        self.work = dict.fromkeys(WORK_GROUPS, 0.0)
        self._last: tuple | None = None

    def _groups(self, q, v, t, ev) -> dict[str, np.ndarray]:
        g, b, n = self.grid, self.body, self.n
        out = {"air": generalized_from_normal_traction(g, b, ev["p"] - self.p0, ndof=n)}
        f = ev.get("forces")
        if f is not None:
            out["contact"] = generalized_from_normal_traction(g, b, f.p_elastic + f.p_asperity, ndof=n)
            out["adhesion"] = generalized_from_normal_traction(g, b, -f.p_adhesion, ndof=n)
        else:
            out["contact"] = out["adhesion"] = np.zeros(n)
        # friction + air shear, with the pivot's reaction to them in the 3-DOF model (as in the step)
        qt = ev.get("Q_tangential")
        out["tangential"] = np.zeros(n) if qt is None else np.asarray(qt, float)
        out["damping"] = -self.eom.C_susp @ v
        out["inertial"] = self.eom.inertial_forces(q, v, t)
        return out

    def record(self, q, v, t: float, ev: dict | None) -> None:
        """Add the step from the previous recorded state to ``(q, v)`` at ``t`` (``ev``: the
        accepted force evaluation there, with ``p`` and ``forces``)."""
        if ev is None:
            return
        q, v = np.asarray(q, float).copy(), np.asarray(v, float).copy()
        groups = self._groups(q, v, t, ev)
        if self._last is not None:
            q0, _, g0 = self._last
            dq = q - q0
            for k in WORK_GROUPS:
                self.work[k] += 0.5 * float((g0[k] + groups[k]) @ dq)
        self._last = (q, v, groups)

    def values(self) -> dict[str, float]:
        """Cumulative works and the current energies (J), keyed by :data:`ENERGY_FIELDS`."""
        if self._last is None:
            return dict.fromkeys(ENERGY_FIELDS, 0.0)
        q, v, _ = self._last
        e = self.eom
        out = {"kinetic_energy": 0.5 * float(v @ self.M @ v),
               "spring_energy": float(-e.Q_susp0 @ q + 0.5 * q @ e.K_susp @ q)}
        out.update({f"work_{k}": w for k, w in self.work.items()})
        return out


def energy_balance(hist, t_start: float) -> dict[str, float]:
    """The balance over the window ``t >= t_start`` of a history with :data:`ENERGY_FIELDS` (pJ).

    Returns the changes of the kinetic and spring energies, the work of each group, the
    air-bearing dissipation ``-W_air``, and the residual
    :math:`\\Delta K + \\Delta V - \\sum W` absolute and relative to :math:`\\sum |W|`."""
    t = np.asarray(hist["t"], float)
    i = int(np.searchsorted(t, t_start - 1e-15))
    i = min(i, t.size - 1)

    def d(k):
        x = np.asarray(hist[k], float)
        return float(x[-1] - x[i]) * 1e12

    out = {"window_start_us": float(t[i]) * 1e6, "window_end_us": float(t[-1]) * 1e6,
           "delta_kinetic_pJ": d("kinetic_energy"), "delta_spring_pJ": d("spring_energy")}
    works = {k: d(f"work_{k}") for k in WORK_GROUPS}
    out.update({f"work_{k}_pJ": w for k, w in works.items()})
    out["delta_mechanical_pJ"] = out["delta_kinetic_pJ"] + out["delta_spring_pJ"]
    out["air_bearing_dissipation_pJ"] = -works["air"]
    res = out["delta_mechanical_pJ"] - sum(works.values())
    scale = sum(abs(w) for w in works.values()) + abs(out["delta_kinetic_pJ"]) + abs(out["delta_spring_pJ"])
    out["residual_pJ"] = res
    out["relative_residual"] = abs(res) / scale if scale > 0 else 0.0
    return out
