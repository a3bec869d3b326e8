"""Coupled partial-contact dynamics of a 3-DOF / 6-DOF slider (spec §8.3–§8.4, §9.1–§9.7).

Per time step :math:`t_n \\to t_{n+1} = t_n + \\Delta t` the unknowns are the slider coordinates
:math:`q_{n+1}` (Newmark-β, :mod:`tfc.dynamics.newmark`) and, implicitly, the film pressure
:math:`P_{n+1}` (BDF2 time-dependent Reynolds, :mod:`tfc.airbearing.transient`). The generalized
force of the Newmark residual

.. math:: R(q_{n+1}) = M a_{n+1} - Q_{susp}(q_{n+1}, \\dot q_{n+1})
          - Q_{air}\\big(P_{n+1}(q_{n+1})\\big) - Q_{if}(q_{n+1}, t_{n+1}) = 0

evaluates, for a trial :math:`q_{n+1}`, one implicit Reynolds step from the committed film state at
:math:`t_n` with the spacing at :math:`t_{n+1}` (attitude + recess + frozen protrusion − moving
disk surface, spec §6.1, §8.3, §9.6), then the per-cell interface forces (elastic contact, asperity
contact, adhesion, friction, air shear, :mod:`tfc.dynamics.interface_forces`, spec §9.5). The coupling is
solved by the integrator's quasi-Newton iteration (Broyden updates) started from the **linearized
air bearing** — the static stiffness matrix :math:`\\partial(F, M_\\theta, M_\\varphi)/\\partial(z, \\theta, \\varphi)`
and the squeeze-film damping matrix, moved to the mass centre — plus the current asperity/adhesion
stiffness; that is spec §9.1's "solve contact and Reynolds repeatedly until the motion equations
converge", with a super-linear rate. Non-converging steps are subdivided by the integrator; the
film state is committed only for accepted (sub)steps.

Coordinates (docs/dynamics.md §2.1): :math:`q = q_{ref} + \\tilde q` with the reference
:math:`q_{ref} = (z, \\theta, \\varphi)` of the static flying attitude, z the plane spacing below the
mass centre G. The suspension of :class:`~tfc.dynamics.slider_eom.SliderEOM` acts on :math:`\\tilde q`
with the preload at the static position and the static torques :math:`T(\\theta_{ref}, \\varphi_{ref})`
of the static problem, so that :math:`\\tilde q = 0` with the steady film *is* the static
equilibrium (spec §6.6) on a flat disk without contact. The spacing is

.. math:: h(x, y, t) = h_{TEC} + \\theta(L - x) + \\varphi(W/2 - y) + s(x, y) - \\delta(x, y) - z_d(x, y, t),
          \\qquad h_{TEC} = z + \\theta(x_g - L) + \\varphi(y_g - W/2).
"""
from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, replace
from typing import Callable, Optional

import numpy as np

from ..airbearing.conditions import Attitude, SuspensionLoad
from ..airbearing.steady import StaticAirBearing
from ..airbearing.transient import TransientAirBearing
from ..errors import ConfigError, ConvergenceError, Problem
from ..progress import progress
from ..units import G_STANDARD
from .energy import ENERGY_FIELDS, EnergyAudit
from .film_modes import FilmModalResult, film_modal_analysis
from .interface_forces import InterfaceForces, InterfaceModel, InterfaceSolver
from .newmark import NewmarkIntegrator, NewmarkParameters, _StepFailed
from .slider_eom import (RigidSlider, SliderEOM, Suspension, generalized_from_normal_traction,
                         generalized_from_shear, modal_analysis,
                         offtrack_downtrack, pivot_reaction)
from .tracks import TrackProfile, track_height_on_grid
from ..threads import blas_limited

log = logging.getLogger(__name__)

#: approximate tangents of the per-step quasi-Newton coupling (see :class:`CoupledSlider`)
TANGENTS = ("film", "static")

#: names of the recorded time histories (SI) and their display unit/factor
HISTORY_FIELDS = {
    "t": ("us", 1e6), "fh_transducer": ("nm", 1e9), "min_spacing": ("nm", 1e9), "min_gap": ("nm", 1e9),
    "z": ("nm", 1e9), "pitch": ("urad", 1e6), "roll": ("urad", 1e6), "fh_tec": ("nm", 1e9),
    "air_force": ("mN", 1e3), "contact_force": ("mN", 1e3), "elastic_force": ("mN", 1e3),
    "asperity_force": ("mN", 1e3), "adhesion_force": ("mN", 1e3), "friction_x": ("mN", 1e3),
    "friction_y": ("mN", 1e3), "shear_x": ("mN", 1e3), "shear_y": ("mN", 1e3),
    "contact_cells": ("count", 1.0), "disk_height_transducer": ("nm", 1e9),
    "friction_heat": ("mW", 1e3),
    "protrusion_transducer": ("nm", 1e9),   # a protrusion series only (the dynamics workflow adds it)
    "iterations": ("count", 1.0), "halvings": ("count", 1.0),
    "x": ("nm", 1e9), "y": ("nm", 1e9), "yaw": ("urad", 1e6),
    "offtrack": ("nm", 1e9), "downtrack": ("nm", 1e9),
    # the energy audit (tfc.dynamics.energy): cumulative works and the mechanical energies
    **{k: ("pJ", 1e12) for k in ENERGY_FIELDS},
}


def mass_centre_maps(x_ref: float, y_ref: float, x_p: float, y_p: float, x_g: float, y_g: float
                     ) -> tuple[np.ndarray, np.ndarray]:
    """``(S, T)``: :math:`T = \\partial(h_{ref}, \\theta, \\varphi)/\\partial(z, \\theta, \\varphi)` with
    :math:`h_{ref} = z + \\theta(x_g - x_{ref}) + \\varphi(y_g - y_{ref})` the spacing at
    (x_ref, y_ref), and S the map of (F, M_p, M_r) about (x_p, y_p) to (F, M_θ, M_φ) about G,
    :math:`M_G = M_p + F(x_g - x_p)`, since :math:`M = \\iint(p-p_0)(x_\\cdot - x)\\,dA`."""
    T = np.array([[1.0, x_g - x_ref, y_g - y_ref], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    S = np.array([[1.0, 0.0, 0.0], [x_g - x_p, 1.0, 0.0], [y_g - y_p, 0.0, 1.0]])
    return S, T


def moments_to_mass_centre(J_ref: np.ndarray, x_ref: float, y_ref: float, x_p: float, y_p: float,
                           x_g: float, y_g: float) -> np.ndarray:
    """Move :math:`\\partial(F, M_p, M_r)/\\partial(h_{ref}, \\theta, \\varphi)` — spacing at
    (x_ref, y_ref), moments about (x_p, y_p) in the pitch-up/roll-up senses — to G for both:
    :math:`J_G = S\\,J_{ref}\\,T` (:func:`mass_centre_maps`)."""
    S, T = mass_centre_maps(x_ref, y_ref, x_p, y_p, x_g, y_g)
    return S @ np.asarray(J_ref, float) @ T


@dataclass
class CoupledResult:
    """Time histories (SI arrays keyed by :data:`HISTORY_FIELDS`), final state and run data."""

    history: dict
    q_final: np.ndarray
    v_final: np.ndarray
    p_final: np.ndarray
    steps: int
    wall_s: float
    timings: dict
    reference: dict
    ndof: int
    dt: float
    reynolds_factorizations: int
    force_evaluations: int
    interface: InterfaceForces | None = None
    #: time-mean frictional heat flux q = μ p_c |U| (W/m², nodes) over t >= heat_map_start, None
    #: without an interface (the source of the dynamic touch-down's friction heating)
    friction_heat_flux: np.ndarray | None = None

    def summary(self) -> dict:
        h = self.history
        it = h["iterations"]
        out = {"steps": self.steps, "dt_ns": self.dt * 1e9, "duration_us": float(h["t"][-1] - h["t"][0]) * 1e6,
               "ndof": self.ndof, "wall_s": self.wall_s,
               "steps_per_s": self.steps / self.wall_s if self.wall_s > 0 else 0.0,
               "mean_iterations_per_step": float(np.mean(it[1:])) if it.size > 1 else 0.0,
               "max_iterations_per_step": int(np.max(it)) if it.size else 0,
               "subdivided_steps": int(np.count_nonzero(h["halvings"])),
               "force_evaluations": self.force_evaluations,
               "reynolds_factorizations": self.reynolds_factorizations,
               "final_fh_transducer_nm": float(h["fh_transducer"][-1]) * 1e9,
               "final_pitch_urad": float(h["pitch"][-1]) * 1e6, "final_roll_urad": float(h["roll"][-1]) * 1e6,
               "final_min_spacing_nm": float(h["min_spacing"][-1]) * 1e9,
               "timings_s": {k: float(v) for k, v in self.timings.items()}}
        out["reference"] = {"fh_transducer_nm": self.reference["fh_transducer"] * 1e9,
                            "pitch_urad": self.reference["pitch"] * 1e6, "roll_urad": self.reference["roll"] * 1e6}
        return out


class _CoupledIntegrator(NewmarkIntegrator):
    """Newmark integrator that commits the film state after every accepted (sub)step."""

    def __init__(self, mass, force, tangent, params, on_accept: Callable[[], None],
                 on_reject: Callable[[], None]):
        super().__init__(mass, force, tangent, params)
        self._on_accept, self._on_reject = on_accept, on_reject

    def on_accept(self) -> None:
        self._on_accept()

    def on_reject(self) -> None:
        self._on_reject()


class CoupledSlider:
    r"""A slider flying over a (moving) disk with partial contact (spec §8.4 step 3, §9).

    Parameters
    ----------
    airbearing : StaticAirBearing
        Grid, geometry, slip model and operating conditions (the transient solver reuses them).
    body : RigidSlider
        Mass, inertias, mass centre and heights (G is assumed at ``body.x_g, body.y_g``).
    suspension : Suspension
        Dynamic springs/dampers; its ``F0``, ``offset_x/y`` must match ``static_suspension``
        (checked); ``pitch_s``/``roll_s``/``M_*0`` are replaced by the static balance.
    static_suspension : SuspensionLoad
        The static load (preload, torques) of the flying attitude (spec §6.6).
    interface : InterfaceModel, optional
        Contact/adhesion/friction/shear; None: air bearing only.
    ndof : {3, 6}
    protrusion : (nx, ny) array or ProtrusionSeries, optional
        Frozen thermal protrusion on the grid (m, toward the disk; spec §8.3), or a time series of
        them (:class:`~tfc.dynamics.protrusion_series.ProtrusionSeries`, e.g. a heater step).
    track : TrackProfile, optional
        Disk track (spec §9.6, §10); None: flat disk.
    track_mode : {"moving", "frozen", "flat"}
    xi0 : float
        Track position under the slider origin at t = 0 (m).
    reynolds : dict
        Options of :class:`TransientAirBearing` (``scheme``, ``tol``, ...).
    newmark : NewmarkParameters, optional
        Default: average acceleration, quasi-Newton, atol (1e-14 m, 1e-11 rad, ...), 12 iterations,
        6 halvings.
    tangent : {"film", "static"}
        Start matrix of the per-step quasi-Newton (Broyden) coupling: ``"film"`` — the previous
        step's implicit film sensitivity (:meth:`TransientAirBearing.step_sensitivity`, moved to
        G) as the stiffness; ``"static"`` — the static stiffness matrix plus the squeeze-film
        damping matrix. Both add the suspension exactly and the asperity/adhesion stiffness
        :math:`\sum_i \partial p_i/\partial FH\,A_i\,b_ib_i^T`, :math:`b_i = (1, x_g-x_i, y_g-y_i)`.
    tangent_every : int
        Steps for which one ``"film"`` sensitivity serves as the start matrix (default 2: the
        quasi-Newton iteration converges as fast with it and the sensitivity costs ~15 % of a step).
    """

    def __init__(self, airbearing: StaticAirBearing, body: RigidSlider, suspension: Suspension,
                 static_suspension: SuspensionLoad, interface: InterfaceModel | None = None, *,
                 ndof: int = 3, protrusion: np.ndarray | None = None, track: TrackProfile | None = None,
                 track_mode: str = "moving", xi0: float = 0.0, reynolds: dict | None = None,
                 newmark: NewmarkParameters | None = None, tangent: str = "film", tangent_every: int = 2):
        self.ab = airbearing
        self.grid = airbearing.grid
        self.body = body
        self.static_susp = SuspensionLoad.from_obj(static_suspension)
        problems = []
        if abs(suspension.F0 - self.static_susp.preload) > 1e-9 * self.static_susp.preload:
            problems.append(Problem("dynamics.suspension.preload", "must equal the case's static preload",
                                    suspension.F0))
        if (abs(suspension.offset_x - self.static_susp.offset_x) > 1e-12
                or abs(suspension.offset_y - self.static_susp.offset_y) > 1e-12):
            problems.append(Problem("dynamics.suspension.offset", "must equal the static load offsets",
                                    (suspension.offset_x, suspension.offset_y)))
        if abs(body.x_g - 0.5 * airbearing.L) > 1e-12 or abs(body.y_g - 0.5 * airbearing.W) > 1e-12:
            log.info("mass centre off the slider centre: load offsets are taken from G")
        if tangent not in TANGENTS:
            from ..registry import did_you_mean

            problems.append(Problem("dynamics.tangent", f"unknown tangent {tangent!r}"
                                    f"{did_you_mean(tangent, TANGENTS)}; allowed: {', '.join(TANGENTS)}",
                                    tangent))
        if problems:
            raise ConfigError(problems)
        self.tangent_kind = tangent
        self.tangent_every = max(1, int(tangent_every))
        self.suspension = suspension
        self.ndof = int(ndof)
        self.tr = TransientAirBearing(airbearing, **(reynolds or {}))
        self.interface = InterfaceSolver(interface, self.grid, airbearing.cond) if interface is not None else None
        self.interface_model = interface
        # a ProtrusionSeries (tfc.dynamics.protrusion_series) varies in time: its t = 0 field is
        # the reference state's, and added_height(t) interpolates it
        self.protrusion_series = protrusion if hasattr(protrusion, "at") else None
        if self.protrusion_series is not None:
            protrusion = self.protrusion_series.at(0.0)
        self.protrusion = None if protrusion is None else np.asarray(protrusion, float)
        if self.protrusion is not None and self.protrusion.shape != self.grid.shape:
            raise ConfigError(Problem("dynamics.protrusion", f"must have the grid shape {self.grid.shape}",
                                      self.protrusion.shape))
        self.track, self.track_mode, self.xi0 = track, track_mode, float(xi0)
        c = airbearing.cond
        self.disk_speed = c.speed
        atol = [1e-14, 1e-11, 1e-11, 1e-12, 1e-12, 1e-10][: self.ndof]
        self.newmark = newmark or NewmarkParameters(solver="quasi-newton", rtol=1e-12, atol=atol,
                                                    max_iter=12, max_halvings=6)
        X, Y = self.grid.mesh()
        self._rx, self._ry = body.x_g - X, body.y_g - Y
        self._xp, self._yp = airbearing.load_point(self.static_susp)
        pois = list(getattr(airbearing.slider, "points_of_interest", []) or [])
        if pois:
            self.transducer = (float(pois[0].x), float(pois[0].y))
        else:
            self.transducer = (airbearing.L, 0.5 * airbearing.W)
        # the ABS surface offset exactly at the transducer (not interpolated across a pad edge), so
        # that the transducer spacing is defined as the static solver's point-of-interest spacing
        xt, yt = self.transducer
        self._s_transducer = float(np.asarray(airbearing.slider.surface_offset(np.array([xt]), np.array([yt])))
                                   .ravel()[0])
        self.timings = {"airbearing": 0.0, "interface": 0.0, "integration": 0.0}
        # the step's disk height (track, (t, mode, xi0), heights) and frictional heat map (forces, q):
        # a step's coupling iterations and its output row see the same disk and forces
        self._disk_cache: tuple | None = None
        self._heat_cache: tuple | None = None

    # ------------------------------------------------------------------------------------
    def disk_height(self, t: float) -> np.ndarray | None:
        """Disk surface height on the grid nodes at time ``t`` (m; None on a flat disk). The last
        time's is kept: a step's coupling iterations and its output row sample the same disk."""
        if self.track is None or self.track_mode == "flat":
            return None
        key = (t, self.track_mode, self.xi0)
        cached = self._disk_cache
        if cached is not None and cached[0] is self.track and cached[1] == key:
            return cached[2]
        zd = track_height_on_grid(self.track, self.grid.x, self.grid.y, t, self.disk_speed,
                                  self.ab.cond.skew, self.track_mode, self.xi0)
        self._disk_cache = (self.track, key, zd)
        return zd

    def added_height(self, t: float) -> np.ndarray | None:
        """Protrusion + disk surface (m, (nx, ny)), subtracted from the spacing."""
        zd = self.disk_height(t)
        prot = self.protrusion if self.protrusion_series is None else self.protrusion_series.at(t)
        if zd is None:
            return prot
        return zd if prot is None else prot + zd

    def transducer_spacing(self, att: Attitude, added: np.ndarray | None) -> float:
        """Spacing at the transducer (m): attitude plane + ABS offset there − the interpolated
        protrusion and disk height, the static solver's point-of-interest definition
        (:func:`tfc.airbearing.results.build_result`), so that a run on a flat disk starts at, and
        stays at, the static transducer FH on any grid."""
        xt, yt = self.transducer
        h = att.plane(xt, yt, self.ab.L, self.ab.W) + self._s_transducer
        if added is not None:
            h -= float(self.grid.interpolate(added, xt, yt))
        return float(h)

    def attitude(self, q) -> Attitude:
        """Static-solver attitude of absolute coordinates ``q`` (z, θ, φ, ...)."""
        b = self.body
        z, th, ph = float(q[0]), float(q[1]), float(q[2])
        return Attitude(z + th * (b.x_g - self.ab.L) + ph * (b.y_g - 0.5 * self.ab.W), th, ph)

    def coordinates(self, att: Attitude) -> np.ndarray:
        b = self.body
        q = np.zeros(self.ndof)
        q[:3] = (att.h_tec - att.pitch * (b.x_g - self.ab.L) - att.roll * (b.y_g - 0.5 * self.ab.W),
                 att.pitch, att.roll)
        return q

    # ------------------------------------------------------------------------------------
    def reference_from_static(self, static_result) -> None:
        """Set the reference state from a converged static solve (``StaticResult``) on this grid."""
        att = Attitude(static_result.fh, static_result.pitch, static_result.roll)
        self.set_reference(att, static_result.pressure)

    def set_reference(self, att: Attitude, p: np.ndarray) -> None:
        """Reference coordinates, suspension balance and linearized air bearing at ``att``."""
        self.q_ref = self.coordinates(att)
        tp, tr_, dtp, dtr = self.static_susp.torques(att.pitch, att.roll)
        s = self.suspension
        self.eom = SliderEOM(self.body, replace(s, pitch_s=0.0, roll_s=0.0, M_pitch0=tp, M_roll0=tr_),
                             self.ndof)
        self.p_ref = np.asarray(p, float)
        sol = self.ab.solve_pressure(att, self.protrusion, self.p_ref)
        b = self.body
        J = self.ab.attitude_sensitivity(sol, self._xp, self._yp, self.protrusion)
        share = self._shear_share()
        if share:
            J = J + share * self.ab.shear_stiffness(sol)
        D = self.tr.squeeze_damping(sol.p, att, self._xp, self._yp, self.protrusion)
        self.J_ab = moments_to_mass_centre(J, self.ab.L, 0.5 * self.ab.W, self._xp, self._yp, b.x_g, b.y_g)
        self.D_ab = moments_to_mass_centre(D, self.ab.L, 0.5 * self.ab.W, self._xp, self._yp, b.x_g, b.y_g)
        self.p_ref = sol.p
        self._ref_info = {"fh_transducer": self.transducer_spacing(att, self.protrusion), "pitch": att.pitch,
                          "roll": att.roll, "h_tec": att.h_tec}

    def _shear_share(self) -> float:
        """Fraction of the static shear moment about the pivot (lever z_l) that the linearized air
        bearing carries: all of it in the 3-DOF model (ABS traction + pivot reaction), the ABS
        part h_abs/z_l in the 6-DOF one (its pivot part acts through the in-plane springs); 0
        without the shear moment."""
        zl = float(getattr(self.ab, "pivot_height", 0.0))
        if not (getattr(self.ab, "shear_moment", False) and zl > 0):
            return 0.0
        return 1.0 if self.ndof == 3 else self.body.h_abs / zl

    def linearized(self):
        """``(M, C, K)`` of small motions about the reference (air bearing + suspension; spec §9.3).

        Uses the static stiffness matrix and the squeeze-film damping matrix at the mass centre
        (:meth:`TransientAirBearing.squeeze_damping`); for :func:`modal_analysis`."""
        return self.eom.linearized(self.J_ab, self.D_ab)

    def modes(self):
        """Quasi-static modal analysis: :func:`modal_analysis` of :meth:`linearized` (valid where
        the modes lie far below the film's relaxation rate; see :meth:`film_modes`)."""
        return modal_analysis(*self.linearized())

    def film_modes(self, **options) -> FilmModalResult:
        """Air-bearing modes of the slider on its compressible film about the reference
        (:func:`~tfc.dynamics.film_modes.film_modal_analysis`; options as there): the slider's
        coordinates with the suspension (the in-plane ones of the 6-DOF slider couple through
        it), the film's linearized state equation and no contact. These are the modes a small free oscillation of :meth:`run` shows
        at the real slider mass. ``pressure_shapes`` are on the grid, (nx, ny, nmodes), Pa."""
        b = self.body
        att = self.attitude(self.q_ref)
        lin = self.tr.linearization(self.p_ref, att, self.protrusion)
        S, T = mass_centre_maps(self.ab.L, 0.5 * self.ab.W, self._xp, self._yp, b.x_g, b.y_g)
        M, C, K = self.eom.linearized()
        nd = self.ndof                      # in-plane DOFs: through the suspension only
        T_q = np.zeros((3, nd))
        T_q[:, :3] = T
        G = np.zeros((nd, lin.P.size))
        W = self.ab.force_weights(self._xp, self._yp)
        share = self._shear_share()
        if share:   # the shear's moment about the pivot: through the pressure and, directly, the attitude
            gP, gq = self.ab._shear_gradients(self.p_ref, self.ab.spacing(att, self.protrusion))
            W = W.copy()
            W[1:] += share * gP
            Jq = np.zeros((3, 3))
            Jq[1:] = share * gq
            K = K.copy()
            K[:3, :3] -= moments_to_mass_centre(Jq, self.ab.L, 0.5 * self.ab.W, self._xp, self._yp, b.x_g, b.y_g)
        G[:3] = S @ W
        res = film_modal_analysis(lin, M, K, C, T_q, G, **options)
        g, k = self.grid, res.eigenvalues.size
        full = np.zeros(g.shape + (k,), complex)              # the Dirichlet boundary is ambient
        full[1:-1, 1:-1] = res.pressure_shapes.reshape(g.nx - 2, g.ny - 2, k)
        res.pressure_shapes = full
        return res

    # ------------------------------------------------------------------------------------
    def _interface_tangent(self, f: InterfaceForces | None) -> np.ndarray:
        """:math:`-\\partial Q_{if}/\\partial q` from the per-cell asperity/adhesion derivatives:
        the normal tractions (rows z, θ, φ through :math:`b = (1, x_g - x, y_g - y)`) and the
        friction :math:`\\mu_f p_c\\,\\mathbf e_t` they carry, whose moment arm is the ABS depth
        :math:`h_{abs}` below G (pitch/roll rows, and the in-plane rows of the 6-DOF slider)."""
        K = np.zeros((self.ndof, self.ndof))
        if f is None:
            return K
        A = self.grid.cv_area
        w = f.dp_dfh * A
        if not np.any(w):
            return K
        b = np.stack([np.ones_like(self._rx), self._rx, self._ry]).reshape(3, -1)     # ∂FH/∂(z, θ, φ)
        K[:3, :3] = -(b * w.ravel()) @ b.T
        wc = (f.dpc_dfh * A).ravel()
        if self.interface_model.mu_f and np.any(wc):
            ix = self.interface.ex.ravel()
            iy = self.interface.ey.ravel()
            dfx = self.interface_model.mu_f * (b * (wc * ix)).sum(axis=1)     # ∂F_fx/∂q
            dfy = self.interface_model.mu_f * (b * (wc * iy)).sum(axis=1)
            K[1, :3] += self.body.h_abs * dfx
            K[2, :3] += self.body.h_abs * dfy
            if self.ndof == 6:
                K[3, :3] -= dfx
                K[4, :3] -= dfy
        return K

    @blas_limited
    def run(self, duration: float, dt: float, *, perturbation=None, velocity=None, pressure=None,
            t0: float = 0.0, output_every: int = 1,
            callback: Optional[Callable[[float, np.ndarray], None]] = None,
            heat_map_start: float = 0.0) -> CoupledResult:
        """Integrate from the reference state (plus ``perturbation`` of q and ``velocity``, SI)
        for ``duration`` s.

        The frictional heat flux :math:`q = \\mu p_c |U|` (W/m²; p_c the elastic + asperity
        contact pressure, U the disk velocity) is averaged over the accepted steps ending after
        ``heat_map_start`` (s) into :attr:`CoupledResult.friction_heat_flux`.

        The film starts from the node pressure ``pressure`` (Pa, grid shape), by default steady at
        the reference attitude (the static pressure): the physical state of a slider settled on
        a flat disk before the track or contact acts.
        """
        if not hasattr(self, "q_ref"):
            raise RuntimeError("call reference_from_static() first")
        if not (dt > 0 and duration > 0):
            raise ConfigError(Problem("dynamics.step_ns", "step and duration must be > 0", (dt, duration)))
        nsteps = int(round(duration / dt))
        if nsteps < 1 or abs(nsteps * dt - duration) > 1e-6 * duration:
            raise ConfigError(Problem("dynamics.step_ns", f"step {dt:.4g} s must divide the duration "
                                      f"{duration:.4g} s", dt))
        n = self.ndof
        q = np.zeros(n) if perturbation is None else np.asarray(perturbation, float).copy()
        v = np.zeros(n) if velocity is None else np.asarray(velocity, float).copy()
        att0 = self.attitude(self.q_ref + q)
        # the film: steady pressure at the reference, one state per committed time
        p_start = self.p_ref if pressure is None else np.asarray(pressure, float)
        if p_start.shape != self.grid.shape:
            raise ConfigError(Problem("dynamics.pressure", f"must have the grid shape {self.grid.shape}",
                                      p_start.shape))
        self._committed = self.tr.state_from_pressure(p_start, att0, self.added_height(t0), t0)
        self._P_last = self._committed.P
        self._P_prev, self._dt_prev, self._first_eval = None, 0.0, True
        self._att_c, self._att_prev = np.array(att0.as_tuple()), None
        self._dPdq, self._att_last = None, None
        self._Jf, self._Jf_age = None, 0
        self._q_weight = np.array([1.0, self.ab.L ** 2, self.ab.W ** 2])
        self._pending = None
        self._last_eval: dict | None = None
        self._added: tuple = (None, None)
        t_wall = time.perf_counter()
        self.timings = {"airbearing": 0.0, "interface": 0.0, "integration": 0.0}
        fac0 = self.tr.factorizations
        eom = self.eom
        last_if: list = [None]

        def external(qt, vt, t):
            return self._external(qt, vt, t, last_if)

        def force(qt, vt, t):
            return eom.forces(qt, vt, t, external)

        _, C0, K0 = eom.linearized()

        def tangent(qt, vt, t):
            Ki = self._interface_tangent(last_if[0])
            # the step's own first evaluation (new time, predicted q) when there is one
            e = self._pending if self._pending is not None else self._last_eval
            if self.tangent_kind == "film" and e is not None and e.get("sol") is not None:
                if self._Jf is None or self._Jf_age >= self.tangent_every:
                    # the film sensitivity costs a flux evaluation with spacing derivatives and
                    # three back-substitutions; one a step old is as good a start for the
                    # quasi-Newton coupling (its Broyden updates correct the drift), and dP/dq
                    # is kept up to date in between by the secant corrections of _external
                    Jf, self._dPdq = self.tr.step_sensitivity(e["sol"], e["att"], self._xp, self._yp, e["added"],
                                                              return_dP=True)
                    b = self.body
                    self._Jf = moments_to_mass_centre(Jf, self.ab.L, 0.5 * self.ab.W, self._xp, self._yp,
                                                      b.x_g, b.y_g)
                    self._Jf_age = 0
                self._Jf_age += 1
                return K0 - self._embed(self._Jf) + Ki, C0
            return K0 - self._embed(self.J_ab) + Ki, C0 - self._embed(self.D_ab)

        integ = _CoupledIntegrator(eom.mass_matrix(), force, tangent, self.newmark,
                                   self._accept, self._reject)
        a = integ.initial_acceleration(q, v, t0)
        self._accept()
        audit = EnergyAudit(eom, self.grid, self.body, self.ab.cond.p0, n)
        audit.record(q, v, t0, self._last_eval)
        rows = [{**self._row(t0, q, 0, 0), **audit.values()}]
        heat_sum, heat_time = np.zeros(self.grid.shape), 0.0
        with progress("coupled dynamics", total=nsteps, logger=log) as prog:
            every = max(1, nsteps // 20)
            for k in range(nsteps):
                t = t0 + k * dt
                q, v, a, info = integ.step(t, q, v, a, dt)
                audit.record(q, v, t + dt, self._last_eval)
                if t + dt > heat_map_start + 1e-15 and self.interface is not None:
                    heat_sum += dt * self._friction_heat_flux(self._last_eval.get("forces"))
                    heat_time += dt
                if (k + 1) % output_every == 0 or k + 1 == nsteps:
                    rows.append({**self._row(t + dt, q, info.iterations, info.halvings), **audit.values()})
                if callback is not None:
                    callback(t + dt, self.q_ref + q)
                if (k + 1) % every == 0:
                    r = rows[-1]
                    prog.step(f"t={r['t'] * 1e6:.2f} us FH={r['fh_transducer'] * 1e9:.3f} nm "
                              f"Fc={r['contact_force'] * 1e3:.3g} mN", n=every)
        wall = time.perf_counter() - t_wall
        self.timings["integration"] = max(wall - self.timings["airbearing"] - self.timings["interface"], 0.0)
        hist = {k: np.array([r[k] for r in rows]) for k in rows[0]}
        return CoupledResult(hist, self.q_ref + q, v, self._last_p(), nsteps, wall, dict(self.timings),
                             self._ref_info, n, dt, self.tr.factorizations - fac0,
                             integ.force_evaluations, self._last_eval.get("forces") if self._last_eval else None,
                             friction_heat_flux=(heat_sum / heat_time if heat_time > 0 else heat_sum)
                             if self.interface is not None else None)

    def _friction_heat_flux(self, f: InterfaceForces | None) -> np.ndarray:
        """:math:`q = \\mu_f (p_{elastic} + p_{asperity}) |U|` (W/m², nodes): the Coulomb friction
        of :class:`~tfc.dynamics.interface_forces.InterfaceSolver` times the sliding speed (3-DOF: the
        slider has no in-plane motion)."""
        if f is None or self.interface is None:
            return np.zeros(self.grid.shape)
        cached = self._heat_cache
        if cached is not None and cached[0] is f:      # the step's heat map and its output row
            return cached[1]
        s = self.interface
        q = self.interface_model.mu_f * (f.p_elastic + f.p_asperity) * np.hypot(s.Ux, s.Uy)
        self._heat_cache = (f, q)
        return q

    # ------------------------------------------------------------------------------------
    def _embed(self, J3: np.ndarray) -> np.ndarray:
        out = np.zeros((self.ndof, self.ndof))
        out[:3, :3] = J3
        return out

    def _last_p(self) -> np.ndarray:
        g = self.grid
        p = np.full(g.shape, self.ab.cond.p0)
        p[1:-1, 1:-1] = self._committed.P.reshape(g.nx - 2, g.ny - 2) * self.ab.cond.p0
        return p

    def _external(self, qt, vt, t, last_if) -> np.ndarray:
        qa = self.q_ref + qt
        att = self.attitude(qa)
        if self._added[0] != t:
            # all coupling iterations of a step see the same disk: sample the track once per time
            self._added = (t, self.added_height(t))
        added = self._added[1]
        dt = t - self._committed.t
        t1 = time.perf_counter()
        if dt > 1e-18:
            guess = self._P_last
            dq = None
            if self._first_eval and self._P_prev is not None and self._dt_prev > 0:
                # first evaluation of a step: linear extrapolation of the committed pressures
                Pc = self._committed.P
                w = dt / self._dt_prev
                guess = Pc + w * (Pc - self._P_prev)
                if self._dPdq is not None and self._att_prev is not None:
                    # plus the film's first-order response to the departure of the predicted
                    # attitude from the linear extrapolation of the committed ones (the
                    # predictor carries the acceleration), so that one fresh Newton step suffices
                    att_lin = self._att_c + w * (self._att_c - self._att_prev)
                    guess = guess + self._dPdq @ (np.array(att.as_tuple()) - att_lin)
                guess = np.maximum(guess, 0.5 * Pc)
            elif not self._first_eval and self._dPdq is not None and self._att_last is not None:
                # a coupling iteration: first-order update of the last film for the new attitude
                dq = np.array(att.as_tuple()) - np.array(self._att_last.as_tuple())
                guess = np.maximum(self._P_last + self._dPdq @ dq, 0.5 * self._P_last)
            # the first evaluation of a step is never the one the step keeps (the integrator
            # corrects the predicted q at least once), so its film may stay provisional: one flux
            # evaluation less a step; _accept confirms a provisional film should it be kept
            provisional, self._first_eval = self._first_eval, False
            # the step's tangent (after this first evaluation) takes a fresh film sensitivity: its
            # attitude derivatives of the fluxes come with this evaluation's
            sens = provisional and self.tangent_kind == "film" and (self._Jf is None
                                                                     or self._Jf_age >= self.tangent_every)
            try:
                sol = self.tr.step(self._committed, dt, att, added, P_guess=guess, provisional=provisional,
                                   want_sensitivity=sens)
                self._att_last = att
            except ConvergenceError as exc:      # let the integrator subdivide the step
                self.timings["airbearing"] += time.perf_counter() - t1
                raise _StepFailed(exc.history if hasattr(exc, "history") else [],
                                  f"Reynolds step failed: {exc.detail if hasattr(exc, 'detail') else exc}")
            if dq is not None:
                # secant (Broyden) correction of dP/dq along the coupling correction just taken:
                # the next correction is nearly parallel, so its pressure guess starts closer
                # (attitude components weighted as the spacing change they cause at the edges)
                wdq = dq * self._q_weight
                den = float(dq @ wdq)
                if den > 0.0:
                    self._dPdq = self._dPdq + np.outer(sol.state.P - self._P_last - self._dPdq @ dq, wdq / den)
            self._P_last = sol.state.P
            p, h_air, state = sol.p, sol.h, sol.state
        else:                                   # the initial instant: the committed film
            sol = None
            p = self._last_p()
            h_air, state = self.tr.node_spacing(att, added), self._committed
        t2 = time.perf_counter()
        self.timings["airbearing"] += t2 - t1
        h = h_air
        forces = None
        trac_n = p - self.ab.cond.p0
        tx = ty = None
        if self.interface is not None:
            try:
                forces = self.interface.evaluate(h, p, h)
            except ConvergenceError as exc:      # contact solve failed: subdivide the step
                self.timings["interface"] += time.perf_counter() - t2
                raise _StepFailed(list(getattr(exc, "history", []) or []),
                                  f"contact solve failed: {getattr(exc, 'detail', exc)}")
            trac_n = trac_n + forces.normal_traction
            tx, ty = forces.tau_x, forces.tau_y
        elif getattr(self.ab, "shear_moment", False):
            # the air shear and its moment act as in the static balance (tfc.airbearing.shear.ShearMoment)
            tx, ty = self.ab.shear.stresses(p, np.maximum(h_air, 1e-12))
        last_if[0] = forces
        self.timings["interface"] += time.perf_counter() - t2
        Q = generalized_from_normal_traction(self.grid, self.body, trac_n, ndof=self.ndof)
        Q_tangential = None   # friction + air shear (+ the pivot's reaction to them): the energy audit's group
        if tx is not None:
            Q_shear = generalized_from_shear(self.grid, self.body, tx, ty, ndof=self.ndof)
            Q = Q + Q_shear
            Q_tangential = Q_shear.copy()
            if self.ndof == 3:   # x, y held at the pivot: the moment of its reaction
                R = pivot_reaction(self.body, self.grid.integrate(tx), self.grid.integrate(ty))
                Q[1:3] += R
                Q_tangential[1:3] += R
        self._pending = {"state": state, "sol": sol, "p": p, "h": h, "forces": forces, "att": att, "added": added,
                         "Q_tangential": Q_tangential,
                         "air_force": float(np.sum((p - self.ab.cond.p0) * self.grid.cv_area))}
        return Q

    def _accept(self) -> None:
        pend = self._pending
        if pend is not None and pend["sol"] is not None and not pend["sol"].confirmed:
            sol = self.tr.confirm(self._committed, pend["sol"], pend["att"], pend["added"])
            self._P_last = sol.state.P
            pend.update(sol=sol, state=sol.state, p=sol.p,
                        air_force=float(np.sum((sol.p - self.ab.cond.p0) * self.grid.cv_area)))
        if self._pending is not None:
            new = self._pending["state"]
            if new is not self._committed:
                self._P_prev, self._dt_prev = self._committed.P, new.t - self._committed.t
                self._att_prev, self._att_c = self._att_c, np.array(self._pending["att"].as_tuple())
            self._committed = new
            self._last_eval = self._pending
        self._pending = None
        self._first_eval = True

    def _reject(self) -> None:
        self._pending = None
        self._P_last = self._committed.P
        self._P_prev, self._dt_prev = None, 0.0        # the next (half) step restarts the history
        self._att_prev = None
        self._first_eval = True

    def _row(self, t: float, q: np.ndarray, its: int, halv: int) -> dict:
        e = self._last_eval
        qa = self.q_ref + q
        att = self.attitude(qa)
        h = e["h"]
        added = e["added"]
        zd = self.disk_height(t)
        h_mean = h if zd is None else h + zd           # spacing to the disk mean plane
        f = e["forces"]
        xt, yt = self.transducer
        row = {"t": t, "fh_transducer": self.transducer_spacing(att, added),
               "min_spacing": float(np.min(h_mean)), "min_gap": float(np.min(h)),
               "z": float(qa[0]), "pitch": float(qa[1]), "roll": float(qa[2]), "fh_tec": att.h_tec,
               "air_force": e["air_force"],
               "contact_force": f.contact_force if f else 0.0, "elastic_force": f.elastic_force if f else 0.0,
               "asperity_force": f.asperity_force if f else 0.0,
               "adhesion_force": f.adhesion_force if f else 0.0,
               "friction_x": f.friction_x if f else 0.0, "friction_y": f.friction_y if f else 0.0,
               "shear_x": f.shear_x if f else 0.0, "shear_y": f.shear_y if f else 0.0,
               "contact_cells": f.contact_cells if f else 0,
               "friction_heat": float(np.sum(self._friction_heat_flux(f) * self.grid.cv_area)) if f else 0.0,
               "disk_height_transducer": 0.0 if zd is None else float(self.grid.interpolate(zd, xt, yt)),
               "iterations": its, "halvings": halv}
        if self.ndof == 6:
            gc = math.hypot(self.ab.L - self.body.x_g, 0.5 * self.ab.W - self.body.y_g)
            off, down = offtrack_downtrack(qa[3], qa[4], qa[5], gc, self.ab.cond.skew)
            row.update({"x": float(qa[3]), "y": float(qa[4]), "yaw": float(qa[5]),
                        "offtrack": float(off), "downtrack": float(down)})
        return row


def dynamic_suspension(static_suspension: SuspensionLoad, **springs: float) -> Suspension:
    """:class:`Suspension` with the static preload and offsets and the given springs/dampers
    (``k_z``, ``c_z``, ``k_pitch``, ...). With ``use_stiffness`` in the static load, the pitch/roll
    stiffnesses default to the static ones (so the dynamic torque law continues the static one)."""
    s = SuspensionLoad.from_obj(static_suspension)
    kw = dict(springs)
    if s.use_stiffness:
        kw.setdefault("k_pitch", s.pitch_stiffness)
        kw.setdefault("k_roll", s.roll_stiffness)
    return Suspension(F0=s.preload, offset_x=s.offset_x, offset_y=s.offset_y, **kw)


def gf(newton: float) -> float:
    """N → gram-force."""
    return newton / (G_STANDARD * 1e-3)
