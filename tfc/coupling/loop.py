"""The static TFC loop: air bearing ⇄ HDI heat transfer ⇄ FE slider body (spec §8.1, §7.8, §7.9).

One coupled equilibrium at heater power P is the fixed point of

.. math:: a \\mapsto g(a) = \\Pi\\big(\\mathrm{FE}(P,\\ \\mathrm{HDI}(\\mathrm{AB}(a)))\\big)

where ``a`` is the protrusion field on the ABS grid, AB the static flying attitude with the
ABS lowered by ``a`` (spacing h = attitude plane + recess − a), HDI the heat-transfer model
giving the ABS Robin coefficient, sink temperature and viscous surface source (spec §7.8), FE the
body's temperature and thermoelastic displacement, and Π the mapping of the ABS normal
displacement onto the grid (CML: minus its minimum over the mapping window, spec §7.9). The
iteration is relaxed with Aitken's Δ² method (:func:`tfc.coupling.solve_fixed_point`) and
converges when the transducer FH and the pitch change less than the tolerances of
``[coupling]`` between iterations. Everything built once per case (grid, Reynolds operator,
FE mesh and operators, their preconditioners) is reused for every iteration and every power.
"""
from __future__ import annotations

import copy
import inspect
import logging
import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..airbearing.conditions import Attitude, SuspensionLoad
from ..airbearing.results import StaticResult
from ..airbearing.setup import interface_active, make_air_bearing, problem_grid, warm_start
from ..heat import ABSThermalLoad, abs_thermal_load
from ..progress import VERBOSE
from .fixed_point import solve_fixed_point
from .surface_spacing import surface_spacings
from ..threads import blas_limited

log = logging.getLogger(__name__)

ZERO_C = 273.15

#: Inexact FE solves inside the loop (:meth:`CoupledTFC._fe_tolerance`): the CG tolerance of an
#: FE solve is this fraction of the protrusion change between the loop's last two iterates
#: (relative to the ABS displacement), so the solver error stays two orders below the step the
#: loop is taking; as the loop settles the tolerance falls toward the body's loop tolerances
#: (1e-8 / 1e-6). The iterates differ from the exact ones by that error, and Aitken's factor,
#: a ratio of residual differences, amplifies it in the last iterations: the loop may stop at
#: another iterate within its tolerance (as it does from another start), e.g. the ambient
#: sweep's coarse 30 mW rows (49², 6 coupling iterations) moved 0.009 nm of FH. The converged fields are those of the
#: last iterate, solved to 1 % of the last step (a heat-balance error up to ~2e-6 instead of
#: ~1e-9). Measured on the quick start's body (193², 127.5k elastic DOFs, AMG-PCG), 0–50 mW:
#: 336 → 165 conduction and 219 → 167 elastic CG iterations, 29.1 → 25.1 CPU s, the same
#: coupling iteration counts, the equilibria within 6e-5 nm of FH (coupling tolerance 0.01 nm).
FE_FORCING = 0.01
#: The loosest FE tolerance the loop asks for (its first iterate at a power). The air bearing
#: flies on the protrusion that iterate returns: at 1e-4 a homogeneous body's uniform expansion
#: (55 nm of ABS displacement, no protrusion) left 0.017 nm of solver noise in it and 1.03e-3 nm
#: in the FH (tests/workflows/test_ambient_sweep.py bounds it by 1e-3 nm); 1e-5 keeps it below.
FE_TOLERANCE_MAX = 1e-5

#: Columns of :meth:`TFCPoint.row` (the touch-down CSV).
ROW_COLUMNS = ("power_mW", "fh_transducer_nm", "min_spacing_nm", "pitch_urad", "roll_urad", "peak_protrusion_nm",
               "max_abs_temperature_C", "abs_heat_W", "coupling_iterations")

#: Heater quantities (fem_models.heater) that :meth:`TFCPoint.summary` reports.
HEATER_SUMMARY = ("heater_mean_temperature_C", "heater_peak_temperature_C", "heater_resistance_ohm",
                  "heater_resistance_change_percent", "heater_voltage_V")


@dataclass
class TFCPoint:
    """One converged coupled equilibrium (SI fields on the air-bearing grid)."""

    power: float
    static: StaticResult
    protrusion: np.ndarray          # the field the air bearing flew on (m, toward the disk)
    protrusion_raw: np.ndarray      # ABS normal displacement on the grid (m)
    abs_temperature: np.ndarray     # K on the grid
    abs_heat_flux: np.ndarray       # W/m², leaving the slider through the ABS
    thermal_load: ABSThermalLoad
    body: Any                       # fem_models BodySolution
    iterations: int
    history: list = field(default_factory=list)
    wall_s: dict = field(default_factory=dict)
    heat_balance_errors: list = field(default_factory=list)

    @property
    def transducer_fh(self) -> float:
        return float(self.static.poi_fh[0]) if self.static.poi_fh else float(self.static.fh)

    def row(self) -> dict[str, float]:
        """The touch-down CSV row (display units, unit in every column name)."""
        s = self.static
        values = (self.power * 1e3, self.transducer_fh * 1e9, s.min_spacing * 1e9, s.pitch * 1e6, s.roll * 1e6,
                  float(self.protrusion.max()) * 1e9, float(self.abs_temperature.max()) - ZERO_C,
                  float(self.body.heat["loss_abs_W"]), self.iterations)
        return dict(zip(ROW_COLUMNS, values))

    def summary(self) -> dict[str, Any]:
        out = self.row()
        out.update({"fh_nm": self.static.fh * 1e9, "min_spacing_x_mm": self.static.min_spacing_x * 1e3,
                    "min_spacing_y_mm": self.static.min_spacing_y * 1e3,
                    "heat_balance_error": float(self.body.heat["balance_error"]),
                    "wall_airbearing_s": self.wall_s.get("airbearing", 0.0),
                    "wall_heat_s": self.wall_s.get("heat", 0.0), "wall_fe_s": self.wall_s.get("fe", 0.0)})
        out.update({k: v for k, v in getattr(self.body, "heater", {}).items() if k in HEATER_SUMMARY})
        return out


class CoupledTFC:
    """Air bearing, heat-transfer model and FE body of one case, set up once for many powers.

    Built from a case by :func:`tfc.assembly.coupled_loop`.

    Parameters
    ----------
    case : tfc.config.Case
        The case (its ``[coupling]`` and ``[heat]`` options, slider and suspension).
    problem : tfc.airbearing.setup.StaticProblem
        The static air-bearing problem, at the grid size the loop flies on. The loop flies on the
        problem's grid (:func:`tfc.airbearing.setup.problem_grid`): with ``grid_kind = "adaptive"``
        the grid adapted once to the unheated slider, the same grid ``tfc static`` uses, kept fixed
        for every power.
    air : tfc.air.AirProperties
        The case's air at its ambient temperature (:func:`tfc.assembly.air_properties`).
    disk_temperature : float
        Disk temperature (K).
    body : fem_models.SliderBody, or a function returning one
        The FE body (a function is called after the air bearing is set up, so the set-up times of
        the two are reported apart).
    """

    def __init__(self, case, problem, *, air, disk_temperature: float, body):
        from fem_models import AbsLoad

        self._AbsLoad = AbsLoad
        self.case = case
        pb = problem
        self.problem = pb
        t0 = time.perf_counter()
        self.grid, first = problem_grid(pb)
        self._start = warm_start(self.grid, first)
        self.airbearing = make_air_bearing(pb, self.grid)
        # successive attitude solves of the loop differ by a small protrusion change: each one's
        # Newton systems are solved by GMRES on the last one's LU (issue 18)
        self.airbearing.carry_factorization = True
        self.contact_aware = interface_active(pb.interface)
        self.suspension = SuspensionLoad.from_obj(case.suspension)
        self.air = air
        self.disk_temperature = disk_temperature
        self.heat_options = case.heat
        X, Y = self.grid.mesh()
        self.velocity = pb.conditions.velocity(X, Y, pb.slider.length, pb.slider.width)
        t1 = time.perf_counter()
        self.body = body() if callable(body) else body
        if hasattr(self.body, "expect_resolves"):  # a coupled loop re-solves the body every iteration
            self.body.expect_resolves()
        self._fe_inexact = "tolerance" in inspect.signature(self.body.solve).parameters
        self.setup_wall_s = {"airbearing": t1 - t0, "fe": time.perf_counter() - t1}
        log.info("coupled TFC model: air-bearing grid %dx%d %s, FE %d dofs, setup %.1f s",
                 pb.nx, pb.ny, pb.grid_kind, self.body.dofs, time.perf_counter() - t0)

    def companion(self, grid: tuple[int, int] | None = None, body=None) -> "CoupledTFC":
        """The same loop on another air-bearing grid size and/or FE body (the grid-convergence
        companions of :class:`tfc.coupling.resolution.GridCheck`)."""
        pb = self.problem if grid is None else replace(self.problem, nx=int(grid[0]), ny=int(grid[1]))
        return CoupledTFC(self.case, pb, air=self.air, disk_temperature=self.disk_temperature,
                          body=self.body if body is None else body)

    def detached(self) -> "CoupledTFC":
        """The same loop whose solves leave this one's solver caches alone (and see none of the
        later solves of this one): the FE body's copy from ``body.detached()`` where it has one
        (meshes, operators and factors shared, the caches a solve updates copied); the
        air bearing's copy starts without the carried LU of this one's last solve. Independent companion solves
        (:func:`tfc.coupling.companions.run_independent`) give the same numbers in any order."""
        new = copy.copy(self)
        new.airbearing = copy.copy(self.airbearing)
        new.airbearing._carried = None   # no LU of this loop's solves: the same numbers in any order
        if hasattr(self.body, "detached"):
            new.body = self.body.detached()
        return new

    def grid_info(self) -> dict[str, Any]:
        """The air-bearing grid of the coupled runs (size and kind, as ``[solver]`` says)."""
        return {"grid": self.grid.describe(), "grid_kind": self.problem.grid_kind}

    # ---------------------------------------------------------------------------------------
    def static(self, added_height=None, initial: Attitude | None = None, p_init=None) -> StaticResult:
        pb = self.problem
        return self.airbearing.solve_attitude(self.suspension, initial or pb.initial, added_height, p_init,
                                              tol=pb.tolerance, max_iterations=pb.max_iterations)

    def _lifted(self, att: Attitude, added, previous: StaticResult | None) -> Attitude:
        """Start attitude for a new protrusion: lift the slider if the protrusion would touch.

        A grown protrusion can put the previous attitude's spacing below zero, where the air
        bearing is undefined; raising h_TEC until the minimum spacing is half the previous one
        (or 2 nm) gives Newton a physical start without changing the equilibrium it finds.
        """
        if added is None:
            return att
        hmin = float(self.airbearing.spacing(att, added).min())
        target = 0.5 * previous.min_spacing if previous is not None else 2e-9
        target = max(target, 1e-9)
        if hmin >= target:
            return att
        return Attitude(att.h_tec + (target - hmin), att.pitch, att.roll)

    def _abs_load(self, load: ABSThermalLoad):
        """FE boundary data of a thermal load. A uniform sink temperature goes as a scalar, so
        that interpolation round-off cannot create a spurious temperature difference (with the
        heater off and the disk at ambient the body then stays exactly undeformed)."""
        sink = np.asarray(load.sink_temperature, float)
        if sink.ndim == 0 or np.all(sink == sink.flat[0]):
            sink = float(sink.flat[0])
        source = load.surface_source if np.any(load.surface_source) else None
        return self._AbsLoad(htc=load.htc, sink_temperature=sink, heat_flux=source, grid=self.grid)

    def thermal_load(self, res: StaticResult, options=None) -> ABSThermalLoad:
        """ABS heat-transfer boundary data of a flying state (spec §7.8)."""
        opts = options or self.heat_options
        faces = None
        if opts.viscous_poiseuille and opts.spec.has_poiseuille:
            # the Poiseuille heating is evaluated on the Reynolds faces (docs/heat.md)
            faces = self.airbearing.film_faces(Attitude(res.fh, res.pitch, res.roll), res.added_height,
                                               res.pressure)
        return abs_thermal_load(spacing=res.spacing, pressure=res.pressure, air=self.air,
                                disk_temperature=self.disk_temperature, disk_velocity=self.velocity,
                                grid=self.grid, options=opts, faces=faces)

    def _fe_tolerance(self, a: np.ndarray, previous: np.ndarray | None, raw: np.ndarray | None
                      ) -> dict[str, float]:
        """The FE solve's tolerance keyword for the iterate ``a`` after ``previous`` (inexact
        fixed-point iteration): :data:`FE_FORCING` × the change
        :math:`\\max|a - a_{prev}| / \\max|u_{raw}|` of the protrusion between the two relative to
        the last solve's ABS displacement ``raw`` (whose relative accuracy the CG tolerance sets:
        it holds the body's whole expansion, also where the protrusion is small), at most
        :data:`FE_TOLERANCE_MAX` (the first iterate of an equilibrium: that; a repeated iterate:
        0); the body never goes below its own loop tolerances. A body without the keyword solves
        as it always does."""
        if not self._fe_inexact:
            return {}
        if previous is None:
            return {"tolerance": FE_TOLERANCE_MAX}
        change = float(np.max(np.abs(a - previous)))
        scale = 0.0 if raw is None else float(np.max(np.abs(raw)))
        if change == 0.0:   # the iterate repeats: the body's own tolerances
            return {"tolerance": 0.0}
        return {"tolerance": FE_TOLERANCE_MAX if scale == 0.0 else min(FE_TOLERANCE_MAX, FE_FORCING * change / scale)}

    @blas_limited
    def equilibrium(self, power: float, warm: TFCPoint | None = None, heat_options=None,
                    extra_source: np.ndarray | None = None, predict_from: TFCPoint | None = None) -> TFCPoint:
        """Converged coupled equilibrium at heater ``power`` (W), warm-started from ``warm``.

        ``extra_source`` (W/m² on the grid, into the slider) adds to the ABS surface source of
        the heat-transfer model, e.g. the frictional heat of contact (tfc dynamic-touchdown).
        ``predict_from``, a second converged point (another power, same heat model), turns the
        warm start into a linear predictor in power (:func:`_predicted_start`). A warm start
        also carries the last Aitken factor applied there: the loop's contraction changes little
        between nearby powers, so the first relaxed step is then close to the optimal one.

        Raises :class:`~tfc.errors.ConvergenceError` (with the iteration history) when the
        loop does not converge in ``[coupling] max_iterations``.
        """
        c = self.case.coupling
        opts = heat_options or self.heat_options
        wall = {"airbearing": 0.0, "heat": 0.0, "fe": 0.0}
        state: dict[str, Any] = {"att": self._start[0] or self.problem.initial, "p": self._start[1]}
        a0 = warm.protrusion.copy() if warm is not None else np.zeros(self.grid.shape)
        omega0 = c.relaxation_factor
        if warm is not None:
            s = warm.static
            state.update(att=Attitude(s.fh, s.pitch, s.roll), p=s.pressure)
            if predict_from is not None:
                state["att"], a0 = _predicted_start(power, warm, predict_from)
            hist = getattr(warm, "history", None) or []
            if c.relaxation == "aitken" and len(hist) >= 2:  # the last factor applied there
                omega0 = float(hist[-2].get("omega", omega0))
        use_raw = c.protrusion == "raw"
        balance: list[float] = []  # energy audit of every FE solve of this equilibrium

        def g(a):
            t0 = time.perf_counter()
            added = a if np.any(a) else None
            res = self.static(added, self._lifted(state["att"], added, state.get("res")), state["p"])
            t1 = time.perf_counter()
            load = self.thermal_load(res, opts)
            if extra_source is not None:
                load = replace(load, surface_source=np.asarray(load.surface_source) + extra_source)
            t2 = time.perf_counter()
            tol = self._fe_tolerance(a, state.get("a"), getattr(state.get("prot"), "raw", None))
            sol = self.body.solve(power, self._abs_load(load), **tol)
            prot = self.body.protrusion_on(self.grid, sol)
            t3 = time.perf_counter()
            wall["airbearing"] += t1 - t0
            wall["heat"] += t2 - t1
            wall["fe"] += t3 - t2
            state.update(att=Attitude(res.fh, res.pitch, res.roll), p=res.pressure, res=res, load=load,
                         sol=sol, prot=prot, a=a)
            balance.append(float(sol.heat["balance_error"]))
            fh_t = res.poi_fh[0] if res.poi_fh else res.fh
            info = {"fh_nm": fh_t * 1e9, "pitch_urad": res.pitch * 1e6, "min_spacing_nm": res.min_spacing * 1e9,
                    "heat_balance_error": float(sol.heat["balance_error"])}
            return (prot.raw if use_raw else prot.relative), info

        fp = solve_fixed_point(
            g, a0, tolerances={"fh_nm": c.fh_tolerance * 1e9, "pitch_urad": c.pitch_tolerance * 1e6},
            quantities=lambda x, gx, info: {"fh_nm": info["fh_nm"], "pitch_urad": info["pitch_urad"]},
            relaxation=c.relaxation, omega0=omega0, omega_max=1.0, max_iter=c.max_iterations,
            what=f"TFC coupling at {power * 1e3:g} mW", logger=log)  # raises ConvergenceError
        res, sol, prot = state["res"], state["sol"], state["prot"]
        if getattr(c, "spacing_on", "grid") == "surface":
            res = surface_spacings(res, self.problem.slider, sol, prot, relative=not use_raw)
        T_abs = self.body.temperature_on(self.grid, sol)
        flux = self.body.heat_flux_on(self.grid, sol, self._abs_load(state["load"]))
        point = TFCPoint(power=float(power), static=res, protrusion=np.asarray(state["a"], float),
                         protrusion_raw=prot.raw, abs_temperature=T_abs, abs_heat_flux=flux,
                         thermal_load=state["load"], body=sol, iterations=fp.iterations,
                         history=fp.history, wall_s=wall, heat_balance_errors=balance)
        log.log(VERBOSE, "P = %.4g mW: FH(transducer) %.3f nm, min spacing %.3f nm, pitch %.2f urad, "
                 "%d coupling iterations", power * 1e3, point.transducer_fh * 1e9, res.min_spacing * 1e9,
                 res.pitch * 1e6, fp.iterations)
        return point


#: Largest |(P − P_1)/(P_1 − P_2)| of the linear start predictor: farther out it extrapolates
#: the curvature of the protrusion-vs-power curve into the start, so the nearest point alone is used.
PREDICTOR_MAX_RATIO = 1.0


def _predicted_start(power: float, p1: TFCPoint, p2: TFCPoint) -> tuple[Attitude, np.ndarray]:
    """Start attitude and protrusion at ``power`` on the line through two converged points.

    With :math:`s = (P - P_1)/(P_1 - P_2)`, :math:`a_0 = a_1 + s\\,(a_1 - a_2)` and the same for
    (h_TEC, pitch, roll). The protrusion grows almost linearly with the heater power (the air
    bearing's push-back and the gap's cooling bend it slowly), so the start lies a fraction of a
    power step's change from the equilibrium instead of a whole one, and the loop needs fewer
    iterations; the converged equilibrium is the same fixed point to the coupling tolerance (the
    loop stops within it, so the last digits depend on the start: compare runs on one power list). ``|s|`` above :data:`PREDICTOR_MAX_RATIO` (or equal powers) falls back to ``p1``.
    """
    s1, s2 = p1.static, p2.static
    att1 = Attitude(s1.fh, s1.pitch, s1.roll)
    dP = p1.power - p2.power
    s = (power - p1.power) / dP if dP != 0 else np.inf
    if not abs(s) <= PREDICTOR_MAX_RATIO * (1.0 + 1e-9):  # equal steps give s = 1 ± round-off
        return att1, p1.protrusion.copy()
    a0 = p1.protrusion + s * (p1.protrusion - p2.protrusion)
    att = Attitude(s1.fh + s * (s1.fh - s2.fh), s1.pitch + s * (s1.pitch - s2.pitch),
                   s1.roll + s * (s1.roll - s2.roll))
    return att, a0
