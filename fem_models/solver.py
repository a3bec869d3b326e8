"""`SliderBody`: the FE slider body with cached meshes, operators and preconditioners.

Called once per coupling iteration of the TFC loop (spec §8.1 step 4), so the work is split by
what changes:

* once per mesh: the mesh (disk cache, :mod:`fem_models.mesh`), the conduction operators without
  the ABS term, the elastic stiffness ``A``, the thermal coupling ``C``, the constraint set and
  the elastic solver: an AMG hierarchy (Ruge–Stüben on the component blocks, built at first
  use) or, once the body is re-solved (a coupled loop), a sparse Cholesky factorization of ``A``
  (:mod:`fem_models.cholesky`, policy ``elastic_solver``);
* once per ABS load (film coefficient / sink temperature / surface source on the ABSGrid): the
  ABS facet terms, the conduction matrix's AMG hierarchy or Cholesky factor (``thermal_solver``;
  in a coupled loop the hierarchy of an earlier ABS load preconditions CG on the new matrix, and
  is rebuilt only when that CG needs :data:`THERMAL_AMG_STALE` times its own iterations)
  and two temperature solves, for the
  rise :math:`\\theta = T - T_a` from the sinks/sources (``θ_0``) and from a unit heater power
  (``θ_1``), and the two matching elastic solves ``u_0``, ``u_1`` (two triangular solves each
  once ``A`` is factorized);
* per power: nothing — by linearity (spec §7.8 model with constant properties)
  :math:`T = T_a + \\theta_0 + P\\,\\theta_1` and :math:`u = u_0 + P\\,u_1`.

Every solve audits the energy balance (see :mod:`fem_models.conduction`) and warns above 0.5 %.
"""
from __future__ import annotations

import copy
import logging
import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from tfc.errors import ConfigError, Problem
from tfc.geometry.grid import ABSGrid

from .body import BodyModel
from .conduction import ConductionOperators, assemble_conduction
from .cholesky import OperatorSolver, check_method, tensor_nested_dissection
from .elasticity import ElasticOperators, assemble_elasticity, constrained_dofs
from .heater import HeaterElectrics, HeaterSpec, heater_electrics
from .mesh import BodyMesh, build_mesh
from .sampling import AbsLoad, fe_abs_to_grid
from tfc.threads import blas_limited

__all__ = ["SliderBody", "BodySolution", "ProtrusionField", "DEFAULT_WINDOW",
           "BALANCE_WARN", "to_meshio"]

log = logging.getLogger(__name__)

#: CML mapping window (x/L from, x/L to, y/W from, y/W to), spec §7.9 sample.
DEFAULT_WINDOW = (0.75, 1.0, 0.33, 0.67)
#: Heat-balance error above which a warning is logged.
BALANCE_WARN = 5e-3
#: A borrowed conduction AMG hierarchy is rebuilt once its CG needs more than this many times the
#: iterations (plus 2) that it took on its own ABS load.
THERMAL_AMG_STALE = 1.5
ZERO_C = 273.15


@dataclass(frozen=True, eq=False)
class BodySolution:
    """Result of :meth:`SliderBody.solve` (SI).

    Attributes
    ----------
    power : float
        Heater power, W.
    temperature : ndarray (nnodes,)
        Nodal temperature, K.
    displacement : ndarray (nnodes, 3)
        Nodal displacement, m (for ``free``: with the rigid motion projected out).
    abs_protrusion : ndarray (nx_fe, ny_fe)
        −u_z on the ABS node planes (positive toward the disk), m.
    abs_temperature : ndarray (nx_fe, ny_fe)
    heat : dict
        ``heater_W``, ``abs_source_W``, ``loss_abs_W``, ``loss_back_W``, ``loss_sides_W``,
        ``balance_error`` (|in − out| / in).
    heater : dict
        Heater mean/peak temperature, resistance, ΔR/R, voltage, current
        (:meth:`fem_models.heater.HeaterElectrics.report`).
    """

    power: float
    temperature: np.ndarray
    displacement: np.ndarray
    abs_protrusion: np.ndarray
    abs_temperature: np.ndarray
    heat: dict
    body_mesh: BodyMesh
    constraint: str
    ambient_temperature: float
    reference_temperature: float
    dofs: int
    thermal_dofs: int
    wall_s: float
    timings: dict = field(default_factory=dict)
    iterations: dict = field(default_factory=dict)
    window: tuple = DEFAULT_WINDOW
    heater: dict = field(default_factory=dict)

    @property
    def region_id(self) -> np.ndarray:
        """Per-element region index into ``body_mesh.region_names``."""
        return self.body_mesh.region_id

    @property
    def material_names(self) -> tuple[str, ...]:
        """Distinct materials of the body, in region order."""
        return tuple(dict.fromkeys(self.body_mesh.region_materials))

    @property
    def material_id(self) -> np.ndarray:
        """Per-element index into :attr:`material_names`."""
        return self.body_mesh.material_id(self.material_names)

    def window_mask(self, window: tuple | None = None) -> np.ndarray:
        """Boolean (nx_fe, ny_fe) mask of the ABS nodes in the mapping window."""
        w = window or self.window
        bm = self.body_mesh
        L, W = bm.x[-1], bm.y[-1]
        mx = (bm.x >= w[0] * L - 1e-12 * L) & (bm.x <= w[1] * L + 1e-12 * L)
        my = (bm.y >= w[2] * W - 1e-12 * W) & (bm.y <= w[3] * W + 1e-12 * W)
        return mx[:, None] & my[None, :]

    def relative_protrusion(self, window: tuple | None = None) -> np.ndarray:
        """ABS protrusion minus its minimum over the mapping window (CML convention, spec §7.9)."""
        m = self.window_mask(window)
        return self.abs_protrusion - self.abs_protrusion[m].min()

    def summary(self) -> dict[str, Any]:
        rel = self.relative_protrusion()
        bm = self.body_mesh
        i, j = np.unravel_index(int(np.argmax(rel)), rel.shape)
        return {
            "power_mW": self.power * 1e3,
            "constraint": self.constraint,
            "peak_protrusion_nm": float(rel.max() * 1e9),
            "peak_protrusion_x_mm": float(bm.x[i] * 1e3),
            "peak_protrusion_y_mm": float(bm.y[j] * 1e3),
            "peak_raw_protrusion_nm": float(self.abs_protrusion.max() * 1e9),
            "protrusion_per_mW_nm_mW": float(rel.max() * 1e9 / (self.power * 1e3)) if self.power > 0 else 0.0,
            "peak_temperature_rise_K": float(self.temperature.max() - self.ambient_temperature),
            "peak_abs_temperature_rise_K": float(self.abs_temperature.max() - self.ambient_temperature),
            "ambient_temperature_C": self.ambient_temperature - ZERO_C,
            "reference_temperature_C": self.reference_temperature - ZERO_C,
            "heater_power_W": self.heat["heater_W"],
            **self.heater,
            "abs_source_W": self.heat["abs_source_W"],
            "heat_loss_abs_W": self.heat["loss_abs_W"],
            "heat_loss_back_W": self.heat["loss_back_W"],
            "heat_loss_sides_W": self.heat["loss_sides_W"],
            "heat_balance_error": self.heat["balance_error"],
            "dofs": int(self.dofs),
            "thermal_dofs": int(self.thermal_dofs),
            "elements": int(bm.mesh.nelements),
            "wall_s": float(self.wall_s),
            "mapping_window_fractions": list(self.window),
        }


@dataclass(frozen=True, eq=False)
class ProtrusionField:
    """Protrusion sampled on an ABSGrid (m, positive toward the disk)."""

    grid: ABSGrid
    raw: np.ndarray
    relative: np.ndarray
    window: tuple
    window_min: float

    def summary(self) -> dict[str, Any]:
        return {"grid": self.grid.describe(), "peak_protrusion_nm": float(self.relative.max() * 1e9),
                "window_min_nm": float(self.window_min * 1e9),
                "mapping_window_fractions": list(self.window)}


@dataclass(eq=False)
class _AbsState:
    key: str
    M_abs: Any
    f_robin: np.ndarray  # ∫ h (T_d − T_a) v
    f_src: np.ndarray    # ∫ q v
    therm: Any           # the conduction operator's solver (OperatorSolver)
    iterations: dict
    timings: dict
    # the linear split T − T_a = θ_0 + P θ_1, u = u_0 + P u_1 (None until computed)
    theta0: np.ndarray | None = None
    theta1: np.ndarray | None = None
    u0: np.ndarray | None = None
    u1: np.ndarray | None = None
    #: (θ, u) at single powers, solved without the split (coupled loop on AMG-PCG)
    at_power: dict = field(default_factory=dict)
    #: the conduction AMG-PCG runs on the hierarchy of an earlier ABS load
    borrowed_amg: bool = False

    @property
    def split(self) -> bool:
        return self.u1 is not None


class SliderBody:
    """FE slider body: mesh, operators and solver caches for repeated solves.

    Parameters
    ----------
    body : BodyModel
    ambient_temperature : float
        Drive-interior air temperature T_a, K (sink of the back and side faces).
    reference_temperature : float
        Stress-free temperature T_ref, K (default 25 °C).
    constraint : {"back-fixed", "back-roller", "back-clamped", "free"}
        Structural constraint (spec §7.9, see :mod:`fem_models.elasticity`).
    free_points : three (x, y, z), optional
        3-2-1 points of the free body.
    window : tuple
        Default mapping window (fractions of length/width).
    cache, cache_dir :
        Mesh cache (see :func:`fem_models.mesh.build_mesh`).
    tol : float
        Relative residual tolerance of the conduction PCG solves (sets the heat-balance error).
    elastic_tol : float, optional
        Relative residual tolerance of the elastic PCG solves (default ``max(tol, 1e-9)``).
    loop_tol, loop_elastic_tol : float
        The same tolerances once a coupled loop announces itself (:meth:`expect_resolves`); never
        tighter than ``tol`` / ``elastic_tol``. Each solve starts from the Galerkin projection on
        the earlier solutions, so the looser tolerance removes most of a re-solve's iterations;
        the femto-tfc body at 1e-8 / 1e-6 instead of 1e-10 / 1e-9 moves the displacement by
        4e-6 of its maximum (2e-5 nm of protrusion, far below a coupling tolerance of 0.01 nm
        FH) and keeps the heat-balance error below 1e-8 (benchmarks/fem_body.py, docs/fem.md).
    heater : HeaterSpec, optional
        Electric stage of the heater (:mod:`fem_models.heater`): source ``uniform`` (P/V, the
        default) or ``joule`` (σ|∇φ|²), resistance or resistivity, TCR, lead contact.
    elastic_solver, thermal_solver : {"auto", "amg", "direct"}
        Linear solvers (:mod:`fem_models.cholesky`): ``amg`` AMG-preconditioned CG; ``direct`` a
        sparse Cholesky factorization (optional ``scikit-sparse`` or ``cvxopt``; AMG-PCG without); ``auto``
        AMG-PCG for the first ABS load, then, once the body is re-solved with a new ABS load or
        :meth:`expect_resolves` announces a loop, the elastic operator factorized once (both
        fields by two triangular solves) and each new conduction matrix solved by CG
        preconditioned with the factor of an earlier one (refactorized when that CG needs more
        than :attr:`fem_models.cholesky.OperatorSolver.stale_iterations` iterations).

    Examples
    --------
    >>> body = SliderBody(BODY_MODELS.get("femto-tfc")())            # doctest: +SKIP
    >>> sol = body.solve(0.05, AbsLoad(htc=1e5))                     # doctest: +SKIP
    >>> prot = body.protrusion_on(ABSGrid.uniform(0.85e-3, 0.7e-3, 201, 201), sol)  # doctest: +SKIP
    """

    #: earlier displacements / temperature rises whose span gives a solve's Galerkin guess: on the
    #: quick start's main body (29 coupled solves, AMG-PCG) 6 / 4 took 159 elastic and 265
    #: conduction CG iterations, 10 / 8 136 / 234, 10 / 12 (these) 137 / 205, 24 / 16 no fewer
    elastic_basis = 10
    thermal_basis = 12

    def __init__(self, body: BodyModel, *, ambient_temperature: float = 298.15,
                 reference_temperature: float = 298.15, constraint: str = "back-fixed",
                 free_points=None, window: tuple = DEFAULT_WINDOW, cache: bool = True,
                 cache_dir=None, tol: float = 1e-10, elastic_tol: float | None = None,
                 heater: HeaterSpec | None = None, elastic_solver: str = "auto",
                 thermal_solver: str = "auto", loop_tol: float = 1e-8,
                 loop_elastic_tol: float = 1e-6) -> None:
        problems = []
        for name, v in (("ambient_temperature", ambient_temperature),
                        ("reference_temperature", reference_temperature)):
            if not (np.isfinite(v) and v > 0):
                problems.append(Problem(f"body.{name}", "must be a finite temperature > 0 K", v))
        if not (len(window) == 4 and 0 <= window[0] < window[1] <= 1 and 0 <= window[2] < window[3] <= 1):
            problems.append(Problem("body.window", "mapping window must be fractions "
                                    "0 <= x0 < x1 <= 1, 0 <= y0 < y1 <= 1", window))
        if problems:
            raise ConfigError(problems)
        self.elastic_solver = check_method("body.elastic_solver", elastic_solver)
        self.thermal_solver = check_method("body.thermal_solver", thermal_solver)
        self._resolving = self._had_state = False
        self._thermal: OperatorSolver | None = None  # kept across ABS loads when factorized
        self._nd_order: np.ndarray | None = None
        self._theta_history: list[np.ndarray] = []  # recycling basis of the conduction solves
        #: (solver whose AMG hierarchy the coupled loop's conduction solves borrow, the most CG
        #: iterations a solve on it took while it was fresh)
        self._thermal_amg: tuple[OperatorSolver, int | None] | None = None
        t0 = time.perf_counter()
        self.body = body
        self.ambient_temperature = float(ambient_temperature)
        self.reference_temperature = float(reference_temperature)
        self.window = tuple(float(w) for w in window)
        self.tol = float(tol)
        self.elastic_tol = float(elastic_tol) if elastic_tol is not None else max(self.tol, 1e-9)
        self.loop_tol = max(float(loop_tol), self.tol)
        self.loop_elastic_tol = max(float(loop_elastic_tol), self.elastic_tol)
        self._coupled = False  # a coupled loop announced itself: solves at the loop tolerances
        self.timings: dict[str, float] = {}
        self.bm = build_mesh(body, cache=cache, cache_dir=cache_dir)
        self.timings["mesh_s"] = time.perf_counter() - t0

        t1 = time.perf_counter()
        mats = [body.materials[m] for m in self.bm.region_materials]
        rid = self.bm.region_id
        k = np.array([m.conductivity for m in mats])[rid]
        lam = np.array([m.lame[0] for m in mats])[rid]
        mu = np.array([m.lame[1] for m in mats])[rid]
        beta = np.array([m.thermal_modulus for m in mats])[rid]
        heater_elems = np.nonzero(rid == self.bm.region_names.index(body.heater))[0]
        self.cond: ConductionOperators = assemble_conduction(self.bm, k, heater_elems)
        self.electrics = self._electric_stage(heater or HeaterSpec(), heater_elems.size)
        if self.electrics is not None and self.electrics.spec.source == "joule":
            self.cond = replace(self.cond, heater=self.electrics.joule_load)
        self.K_fixed = self.cond.fixed_matrix(body.h_back, body.h_sides)
        self.K_fixed_lumped = (self.cond.K_lumped + (self.K_fixed - self.cond.K_vol)).tocsr()
        self.timings["assemble_conduction_s"] = time.perf_counter() - t1
        t2 = time.perf_counter()
        self.elast: ElasticOperators = assemble_elasticity(self.bm, lam, mu, beta)
        self.bm.assembler.release()   # its assembly caches, not needed by the solves
        self.timings["assemble_elasticity_s"] = time.perf_counter() - t2
        self._constraint = None
        self._free_points = free_points
        self.set_constraint(constraint, free_points)
        self._state: _AbsState | None = None
        log.info("SliderBody %s: %d thermal + %d elastic dofs, setup %.2f s", body.name,
                 self.cond.n, self.elast.n, time.perf_counter() - t0)

    def _electric_stage(self, spec: HeaterSpec, n_heater_elements: int) -> HeaterElectrics | None:
        """The heater's potential problem; None (uniform source only) when a later region
        cuts into the heater box, so that the heater is not one box of elements."""
        box = self.body.heater_box
        try:
            el = heater_electrics(self.bm, box, spec)
        except ValueError:
            el = None
        if el is not None and el.geometry["electric_elements"] == n_heater_elements:
            return el
        if spec.source == "joule":
            raise ConfigError([Problem("body.heater_source", "the Joule source needs the heater region "
                                       "to be one whole box of the mesh (no later region overlapping it)",
                                       spec.source)])
        log.warning("heater region %r is not one whole box: no electric stage", box.name)
        return None

    def with_temperatures(self, ambient_temperature: float | None = None,
                          reference_temperature: float | None = None) -> "SliderBody":
        """The same body (mesh, operators, preconditioners shared, nothing reassembled) at another
        ambient and/or stress-free reference temperature, K."""
        new = copy.copy(self)
        for name, v in (("ambient_temperature", ambient_temperature),
                        ("reference_temperature", reference_temperature)):
            if v is None:
                continue
            if not (np.isfinite(v) and v > 0):
                raise ConfigError([Problem(f"body.{name}", "must be a finite temperature > 0 K", v)])
            setattr(new, name, float(v))
        new._state = None
        new._u_history = []
        new._Au_history = []
        new._theta_history = []
        new._had_state = False
        return new

    def detached(self) -> "SliderBody":
        """The same body whose solves from now on leave this one's solver state alone.

        Mesh, operators, factors and multigrid hierarchies are shared (solves only read them);
        what a solve updates — the cached ABS state, the recycling bases of the Galerkin
        guesses, the solvers' histories and stale-factor flags — is copied, so the copy starts
        where this body is now and the two go on independently (the grid-check companions of
        one result, :meth:`tfc.coupling.loop.CoupledTFC.detached`).
        """
        new = copy.copy(self)
        new._u_history = list(self._u_history)
        new._Au_history = list(self._Au_history)
        new._theta_history = list(self._theta_history)
        new._elastic_solver = self._elastic_solver.detached()
        new._thermal = None if self._thermal is None else self._thermal.detached()
        if self._state is not None:
            st = self._state
            therm = new._thermal if st.therm is self._thermal else st.therm.detached()
            new._state = replace(st, therm=therm, iterations=dict(st.iterations), timings=dict(st.timings),
                                 at_power=dict(st.at_power))
        return new

    # ------------------------------------------------------------------------------------
    @property
    def constraint(self) -> str:
        return self._constraint

    def set_constraint(self, constraint: str, free_points=None) -> None:
        """(Re)build the elastic constraint set and its solver (factorized or AMG at first use)."""
        t = time.perf_counter()
        fixed = constrained_dofs(constraint, self.bm, free_points)
        self._elastic_solver = OperatorSolver(self.elast.A, fixed, P=self.elast.A_lumped, ncomp=3,
                                              tol=self._elastic_tolerance, order=self._node_order,
                                              method=self.elastic_solver, name="elastic operator",
                                              coarse_modes=self.elast.R)
        if self._resolving:
            self._elastic_solver.expect_resolves()
        self._constraint = constraint
        self._free_points = free_points
        self._state = None
        self._u_history: list[np.ndarray] = []
        self._Au_history: list[np.ndarray | None] = []  # A (u·keep) of each, where known
        if constraint == "free":
            R = self.elast.R
            MR = np.empty_like(R)
            for c in range(3):  # vector mass = scalar mass ⊗ I3
                MR[c::3] = self.cond.M_vol @ R[c::3]
            self._rigid_proj = (self.elast.R, MR, np.linalg.inv(self.elast.R.T @ MR))
        self.timings["elastic_constraint_s"] = time.perf_counter() - t

    @property
    def _node_order(self) -> np.ndarray:
        """Nested-dissection elimination order of the mesh nodes (for the Cholesky factors)."""
        if self._nd_order is None:
            self._nd_order = tensor_nested_dissection(self.bm.node_id)
        return self._nd_order

    def expect_resolves(self, coupled: bool = True) -> None:
        """Announce that the body will be solved for many ABS loads: with the ``auto`` solvers
        the elastic operator is factorized at the next solve, and every conduction matrix too,
        instead of after the first ABS load. ``coupled`` (a coupled loop's iterations, converged
        by the loop's own tolerances): the solves from now on run at ``loop_tol`` and
        ``loop_elastic_tol``."""
        self._resolving = True
        if coupled:
            self._coupled = True
            self._elastic_solver.set_tolerance(self._elastic_tolerance)
        self._elastic_solver.expect_resolves()

    @property
    def _thermal_tolerance(self) -> float:
        return self.loop_tol if self._coupled else self.tol

    @property
    def _elastic_tolerance(self) -> float:
        return self.loop_elastic_tol if self._coupled else self.elastic_tol

    @property
    def dofs(self) -> int:
        return int(self.elast.n)

    @staticmethod
    def _galerkin_guess(A, b: np.ndarray, basis: list[np.ndarray],
                        products: list[np.ndarray | None] | None = None) -> np.ndarray | None:
        """A-orthogonal projection of the solution onto span(previous solutions):
        x0 = U (UᵀAU)⁻¹ Uᵀ b (subspace recycling; the coupling loop changes the ABS field only
        a little between iterations, so this removes most of the initial error). ``products``,
        where given, holds A u of each basis vector (None: computed here)."""
        pairs = [(u, None if products is None else products[i]) for i, u in enumerate(basis)
                 if u is not None and np.any(u)]
        if not pairs:
            return None
        U = np.stack([u for u, _ in pairs], axis=1)
        if all(au is not None for _, au in pairs):
            AU = np.stack([au for _, au in pairs], axis=1)
        else:
            AU = A @ U
        G = U.T @ AU
        try:
            c = np.linalg.lstsq(G, U.T @ b, rcond=1e-12)[0]
        except np.linalg.LinAlgError:
            return None
        return U @ c

    def _elastic(self, theta: np.ndarray, uniform: float, x0=None, products=None) -> np.ndarray:
        """Displacement for the temperature field T − T_ref = theta + uniform (a (n, k) theta:
        k fields at once); ``x0`` a list: the Galerkin guess on those displacements (``products``
        their known A u). Sets ``_last_product``, A u·keep of the result where the AMG solve
        gave it (not for the free body, whose rigid projection changes u)."""
        b = self.elast.C @ (theta + uniform)
        es = self._elastic_solver
        if isinstance(x0, list):
            keep = es._keep
            x0 = None if es.factorize() else self._galerkin_guess(es.Am, b * keep, [v * keep for v in x0],
                                                                   products)
        u = es.solve(b, x0)
        self._last_product = es.last_product
        if self._constraint == "free":
            R, MR, G = self._rigid_proj
            u = u - R @ (G @ (MR.T @ u))
            self._last_product = None
        return u

    def _prepare(self, abs_load: AbsLoad) -> _AbsState:
        """ABS terms and the conduction solver of an ABS load (cached while the load is the same);
        the fields are solved by :meth:`_fields`."""
        key = abs_load.key(self.ambient_temperature)
        if self._state is not None and self._state.key == key:
            return self._state
        tm: dict[str, float] = {}
        t = time.perf_counter()
        xq, yq = self.cond.abs_points
        h_q, td_q, q_q = abs_load.at(xq, yq, self.ambient_temperature)
        M_abs, f_r, f_s = self.cond.abs_terms(h_q, td_q - self.ambient_temperature, q_q)
        K = (self.K_fixed + M_abs).tocsr()
        tm["abs_assembly_s"] = time.perf_counter() - t
        if self.body.h_back <= 0 and self.body.h_sides <= 0 and float(np.max(h_q)) <= 0:
            raise ConfigError([Problem("abs_load.htc", "no heat path to a sink: the ABS, back and "
                                       "side coefficients are all zero (no steady state)", 0.0)])
        if self._had_state:
            self.expect_resolves(coupled=False)  # a second ABS load: the body is being re-solved
        self._had_state = True
        t = time.perf_counter()
        direct = self.thermal_solver == "direct" or (self.thermal_solver == "auto" and self._resolving)
        P_lumped = (self.K_fixed_lumped + M_abs).tocsr()
        therm = self._thermal if direct else None
        if therm is None:
            therm = OperatorSolver(K, np.zeros(0, dtype=int), P=P_lumped, ncomp=1, tol=self._thermal_tolerance,
                                   order=self._node_order, method="direct" if direct else "amg",
                                   name="conduction operator")
        else:  # the factor of an earlier ABS load preconditions CG on this one (refactorized when poor)
            therm.refresh(K, P_lumped)
            therm.set_tolerance(self._thermal_tolerance)
        borrowed = False
        if therm.factorize():
            self._thermal = therm
            tm["thermal_refresh_s" if therm.stale else "thermal_factor_s"] = time.perf_counter() - t
        elif self._resolving and self._thermal_amg is not None:
            # a coupled loop: the hierarchy of an earlier ABS load preconditions this one
            therm.borrow_amg(self._thermal_amg[0])
            borrowed = True
            tm["thermal_amg_reuse_s"] = time.perf_counter() - t
        else:
            therm.amg()
            self._thermal_amg = (therm, None)
            tm["thermal_amg_setup_s"] = time.perf_counter() - t
        st = _AbsState(key, M_abs, f_r, f_s, therm, {}, tm, borrowed_amg=borrowed)
        self._state = st
        return st

    def _thermal_solve(self, st: _AbsState, rhs: list[np.ndarray], audit_staleness: bool = True
                       ) -> tuple[list[np.ndarray], int]:
        """Temperature rises for the right-hand sides ``rhs`` on the ABS load of ``st``, each from
        its Galerkin guess on the earlier solutions; returns them and the most CG iterations.
        ``audit_staleness`` False (a solve to a looser tolerance): its iteration count does not
        judge the borrowed AMG hierarchy (:data:`THERMAL_AMG_STALE`)."""
        therm, basis, its = st.therm, list(self._theta_history), 0
        if therm.factorized:
            x0 = None
            if basis and therm.stale:
                x0 = np.stack([self._galerkin_guess(therm.Am, r, basis) for r in rhs], axis=1)
            out = list(therm.solve(np.stack(rhs, axis=1), x0).T)
            its = therm.iterations
        else:
            out = []
            for r in rhs:
                out.append(therm.solve(r, self._galerkin_guess(therm.Am, r, basis + out)))
                its = max(its, therm.iterations)
        self._theta_history = (basis + out)[-self.thermal_basis:]  # recycling basis for the next ABS field
        if self._thermal_amg is not None and not therm.factorized and audit_staleness:
            owner, fresh = self._thermal_amg
            if not st.borrowed_amg:
                self._thermal_amg = (owner, max(its, fresh or 0))
            elif its > THERMAL_AMG_STALE * (fresh or its) + 2:
                self._thermal_amg = None  # the ABS field has moved on: a new hierarchy next time
        return out, its

    def _elastic_solve(self, thetas: list[np.ndarray], uniform: list[float]) -> tuple[list[np.ndarray], int]:
        """Displacements for the temperature fields ``thetas[k] + uniform[k]`` (relative to the
        stress-free temperature): two triangular solves once the operator is factorized, else
        AMG-PCG from the Galerkin guess on the earlier displacements."""
        es = self._elastic_solver
        hist, prods = list(self._u_history), list(self._Au_history)
        if es.factorize():
            out = list(self._elastic(np.stack([th + c for th, c in zip(thetas, uniform)], axis=1), 0.0).T)
            prods += [None] * len(out)
            its = 0
        else:
            out, its = [], 0
            for th, c in zip(thetas, uniform):
                out.append(self._elastic(th, c, hist + out, prods))
                prods.append(self._last_product)
                its = max(its, es.iterations)
        self._u_history = (hist + out)[-self.elastic_basis:]  # recycling basis for the next ABS field
        self._Au_history = prods[-len(self._u_history):]
        return out, its

    def _fields(self, st: _AbsState, power: float, split: bool = False,
                tolerance: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Temperature rise θ and displacement u (flat) at heater ``power`` on the ABS load of ``st``.

        By linearity θ = θ_0 + P θ_1 and u = u_0 + P u_1 (spec §7.8): the split costs two
        solves of each field and makes every further power free. A coupled loop on AMG-PCG
        (:meth:`expect_resolves`, elastic operator not factorized) asks for one power per ABS
        load: there the field at that power alone is solved, half the work, to ``tolerance``
        where that is looser than the body's (:meth:`solve`; such a field is not cached); a
        second power on the same ABS load then computes the split.
        """
        if not st.split and power in st.at_power:
            return st.at_power[power]
        uni = self.ambient_temperature - self.reference_temperature
        es = self._elastic_solver
        had_factor = es.factorized
        one = not split and self._resolving and not st.at_power and not (had_factor or es.factorize())
        tm, t = st.timings, time.perf_counter()
        if not st.split:
            f0 = st.f_robin + st.f_src
            if one:
                loose = tolerance is not None and (tolerance > self._thermal_tolerance
                                                   or tolerance > self._elastic_tolerance)
                if loose:
                    st.therm.set_tolerance(max(tolerance, self._thermal_tolerance))
                    es.set_tolerance(max(tolerance, self._elastic_tolerance))
                try:
                    (theta,), it = self._thermal_solve(st, [f0 + power * self.cond.heater], audit_staleness=not loose)
                    tm["thermal_solve_s"] = time.perf_counter() - t
                    t = time.perf_counter()
                    (u,), e = self._elastic_solve([theta], [uni])
                finally:
                    if loose:
                        st.therm.set_tolerance(self._thermal_tolerance)
                        es.set_tolerance(self._elastic_tolerance)
                tm["elastic_solve_s"] = time.perf_counter() - t
                st.iterations.update({"thermal_power": it, "elastic_power": e})
                if not loose:
                    st.at_power[power] = (theta, u)
                log.debug("ABS state %s at %.6g W: %s, iterations %s", st.key[:8], power, tm, st.iterations)
                return theta, u
            (st.theta0, st.theta1), it = self._thermal_solve(st, [f0, self.cond.heater])
            tm["thermal_solve_s"] = time.perf_counter() - t
            t = time.perf_counter()
            (st.u0, st.u1), e = self._elastic_solve([st.theta0, st.theta1], [uni, 0.0])
            if es.factorized and not had_factor:
                tm["elastic_factor_s"] = es.timings["factor_s"]
            tm["elastic_solve_s"] = time.perf_counter() - t
            st.iterations.update({"thermal_sink": it, "thermal_unit": it, "elastic_sink": e, "elastic_unit": e})
            log.debug("ABS state %s: %s, iterations %s", st.key[:8], tm, st.iterations)
        return st.theta0 + power * st.theta1, st.u0 + power * st.u1

    @blas_limited
    def solve(self, power: float, abs_load: AbsLoad | None = None, *,
              tolerance: float | None = None) -> BodySolution:
        """Temperature and displacement for heater ``power`` (W) and an ABS load.

        Parameters
        ----------
        power : float
            Heater power, W (>= 0).
        abs_load : AbsLoad, optional
            Default: no ABS cooling (h = 0) — only the back and side faces cool the body.
        tolerance : float, optional
            A looser relative residual tolerance for this solve's CG iterations (never tighter
            than the body's own): for an iteration that corrects the fields anyway, a coupled
            loop far from its fixed point (:meth:`tfc.coupling.loop.CoupledTFC.equilibrium`).
            It acts on the coupled loop's AMG-PCG solves of one power (not on the cached split
            fields nor on a factorized operator, whose solves are exact anyway).
        """
        if not (np.isfinite(power) and power >= 0):
            raise ConfigError([Problem("power", "heater power must be finite and >= 0 W", power)])
        t0 = time.perf_counter()
        abs_load = abs_load if abs_load is not None else AbsLoad(htc=0.0)
        st = self._prepare(abs_load)
        P = float(power)
        theta, u = self._fields(st, P, tolerance=tolerance)
        T = self.ambient_temperature + theta
        u = u.reshape(-1, 3)
        heat = self._audit(theta, P, st)
        bm = self.bm
        an = bm.abs_nodes
        sol = BodySolution(
            power=P, temperature=T, displacement=u, abs_protrusion=-u[an, 2], abs_temperature=T[an],
            heat=heat, body_mesh=bm, constraint=self._constraint,
            ambient_temperature=self.ambient_temperature, reference_temperature=self.reference_temperature,
            dofs=self.dofs, thermal_dofs=int(self.cond.n), wall_s=time.perf_counter() - t0,
            timings=dict(st.timings), iterations=dict(st.iterations), window=self.window,
            heater={} if self.electrics is None else self.electrics.report(
                T, P, self.reference_temperature, self.ambient_temperature))
        return sol

    def power_for_voltage(self, voltage: float, abs_load: AbsLoad | None = None) -> float:
        """Heater power (W) that a lead ``voltage`` (V) dissipates, with the resistance at the
        heater's own temperature (:meth:`fem_models.heater.HeaterElectrics.power_at_voltage`;
        two power evaluations on the cached ABS state, no new solve)."""
        if self.electrics is None:
            raise ConfigError([Problem("--voltage-V", "the heater has no electric stage", voltage)])
        if not (np.isfinite(voltage) and voltage >= 0):
            raise ConfigError([Problem("--voltage-V", "must be finite and >= 0 V", voltage)])
        st = self._prepare(abs_load if abs_load is not None else AbsLoad(htc=0.0))
        self._fields(st, 0.0, split=True)
        w = self.electrics.joule_load
        t0 = self.ambient_temperature + float(w @ st.theta0)
        return self.electrics.power_at_voltage(voltage, t0, float(w @ st.theta1), self.reference_temperature)

    def _audit(self, theta: np.ndarray, P: float, st: _AbsState) -> dict[str, float]:
        """Energy audit: heater power + ABS source vs ∫ h (T − T∞) over all faces.

        The boundary integrals use the assembly quadrature, so the balance holds to the solver
        tolerance. The error is |in − out| divided by the gross heat flow (the larger of the
        total source and the sum of the absolute nodal boundary fluxes), so it stays
        meaningful when heating and cooling regions of the ABS cancel.
        """
        b = self.body
        c = self.cond
        q_back = b.h_back * (c.face_mass["back"] @ theta)
        q_sides = b.h_sides * (c.face_mass["sides"] @ theta)
        q_abs = st.M_abs @ theta - st.f_robin
        loss_back, loss_sides, loss_abs = float(q_back.sum()), float(q_sides.sum()), float(q_abs.sum())
        src = float(st.f_src.sum())
        heater = float(P * c.heater.sum())
        total_in = heater + src
        total_out = loss_back + loss_sides + loss_abs
        gross = float(np.abs(q_back).sum() + np.abs(q_sides).sum() + np.abs(q_abs).sum())
        scale = max(abs(heater) + float(np.abs(st.f_src).sum()), gross)
        err = abs(total_in - total_out) / scale if scale > 0 else 0.0
        if err > BALANCE_WARN:
            log.warning("heat balance error %.3g %% (in %.6g W, out %.6g W)", 100 * err, total_in, total_out)
        return {"heater_W": heater, "abs_source_W": src, "loss_abs_W": loss_abs,
                "loss_back_W": loss_back, "loss_sides_W": loss_sides, "balance_error": float(err)}

    # ------------------------------------------------------------------------------------
    def protrusion_on(self, grid: ABSGrid, solution: BodySolution, window: tuple | None = None
                      ) -> ProtrusionField:
        """Protrusion at the grid nodes: raw (−u_z) and minus its minimum over the window.

        The window minimum is taken over the grid nodes inside the window (as the air bearing
        sees it); ``window`` is (x/L from, to, y/W from, to), default the body's.
        """
        w = tuple(window) if window is not None else self.window
        bm = solution.body_mesh
        raw = fe_abs_to_grid(bm.x, bm.y, solution.abs_protrusion, grid)
        L, W = bm.x[-1], bm.y[-1]
        mx = (grid.x >= w[0] * L - 1e-12 * L) & (grid.x <= w[1] * L + 1e-12 * L)
        my = (grid.y >= w[2] * W - 1e-12 * W) & (grid.y <= w[3] * W + 1e-12 * W)
        if not mx.any() or not my.any():
            raise ConfigError([Problem("body.window", "mapping window holds no grid node", w)])
        wmin = float(raw[np.ix_(mx, my)].min())
        return ProtrusionField(grid, raw, raw - wmin, w, wmin)

    def temperature_on(self, grid: ABSGrid, solution: BodySolution) -> np.ndarray:
        """ABS temperature at the grid nodes, K."""
        bm = solution.body_mesh
        return fe_abs_to_grid(bm.x, bm.y, solution.abs_temperature, grid)

    def heat_flux_on(self, grid: ABSGrid, solution: BodySolution, abs_load: AbsLoad | None) -> np.ndarray:
        """Heat flux leaving the slider through the ABS, q = h (T − T_d) − q_src, W/m²."""
        abs_load = abs_load if abs_load is not None else AbsLoad(htc=0.0)
        X, Y = grid.mesh()
        h, td, q = abs_load.at(X, Y, self.ambient_temperature)
        T = self.temperature_on(grid, solution)
        return h * (T - td) - (0.0 if q is None else q)


def to_meshio(solution: BodySolution):
    """meshio.Mesh with point data ``temperature_K``, ``temperature_rise_K``, ``displacement_m``
    and cell data ``region_id`` (index into ``body_mesh.region_names``) and ``material_id``
    (index into ``solution.material_names``)."""
    m = solution.body_mesh.to_meshio()
    m.cell_data["material_id"] = [solution.material_id.astype(np.int32)]
    m.point_data["temperature_K"] = solution.temperature
    m.point_data["temperature_rise_K"] = solution.temperature - solution.ambient_temperature
    m.point_data["displacement_m"] = solution.displacement
    return m
