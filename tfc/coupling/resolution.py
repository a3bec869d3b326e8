"""Grid-convergence estimates of coupled TFC results (resolution honesty).

Every reported coupled equilibrium can carry an estimate of its discretization error, from
companion solves on coarser discretizations at the same power and heat model:

* **air bearing**: the Reynolds grid coarsened by the ratio ``r`` (``n_c = (n − 1)/r + 1`` nodes
  per direction; the graded grids of :mod:`tfc.airbearing.gridgen` are then nested), the FE body
  shared;
* **body**: the FE mesh with every element size multiplied by ``r`` (``mesh_resolution / r``;
  by ``√r`` where that breaks the mesh's element-aspect limit), the air-bearing grid shared; its
  effective ratio is ``(dofs_fine / dofs_coarse)^{1/3}``.

For a quantity ``q`` computed on the fine (``q_f``) and the coarse (``q_c``) discretization with an
error ``C hᵖ``, Richardson's estimate of the fine result's error is

.. math:: e_f = \\frac{|q_f - q_c|}{r^p - 1}, \\qquad q_\\infty \\approx q_f + \\frac{q_f - q_c}{r^p - 1}

(L. F. Richardson, Phil. Trans. R. Soc. A 210:307, 1911; P. J. Roache, *Verification and
Validation in Computational Science and Engineering*, 1998, §5). The two contributions are
added. The order ``p`` is not observable from two grids; the default ``p = 1`` is the
conservative choice: the recess steps at the rail edges make the pressure field of the
generalized Reynolds equation first order near them, and the femto-tfc grid study (transducer
FH at 20 mW on 49², 97², 193²) shows an apparent order between 0.5 and 1.8 depending on the grid
family. The FE body's trilinear hexahedra converge at order 2 where the heater and the layers are resolved
(femto-tfc at 60 mW, mesh_resolution 0.5 / 0.707 / 1.0 at 97²: minimum spacing 1.215 / 1.150 /
1.118 nm, successive differences 0.065 and 0.032 nm, observed order 2.0; transducer FH 2.4; the
peak protrusion, a maximum over nodes, 0.6; measured on the body before its metal structures), so
``grid_check_order_body`` may say so for that companion — where it has been observed on that body.

With ``levels = 3`` (``[coupling] grid_check_levels``) each companion gets a middle one,
coarsened by ``s = √r`` (air bearing ``n_m = round((n − 1)/s) + 1``, FE mesh ``mesh_resolution / s``),
and the order is *observed* instead of assumed (Roache 1998, §5.4): from ``ε_f = q_m − q_f`` and
``ε_c = q_c − q_m``, ``R = ε_c/ε_f``, ``p_obs = ln R / ln s`` and

.. math:: e_f = \\frac{|ε_f|}{s^{p} - 1}, \\qquad p = \\min(p_{obs}, p_{assumed}),

which is ``|ε_f|/(R − 1)`` (no ratio needed) where the sequence converges no faster than assumed;
the assumed order caps it, so an observation can only make the estimate more conservative. A
sequence that does not converge monotonically (``R ≤ 1`` or ``ε_f``, ``ε_c`` of opposite sign) has
no observed order: its estimate is half the range of the three results (the uncertainty of an
oscillating sequence, F. Stern et al., J. Fluids Eng. 123:793, 2001, §"Verification"), never
less than the two-level estimate at the assumed order from the coarse level, and says so.
Why it matters (the quick start, femto-tfc at 193² and 47.7 mW, docs/tfc_loop.md "Grid
check"): its FE mesh at resolution 0.5 / 0.707 / 1.0 converges at an observed order of 1.33 in
the minimum spacing (0.080 nm, where order 2 with the DOF-count ratio said 0.063 nm), and the
air bearing at 97² / 137² / 193² oscillates (0.052 nm, where the nested 97² alone said 0.031 nm).

The error of a *difference* between two results on the same discretization (heat model
A minus baseline B) is estimated the same way from the differences, ``|Δ_f − Δ_c| / (r^p − 1)``:
most of the discretization error cancels in it.

Companion solves start from the fine equilibrium (its attitude, its protrusion and pressure
interpolated onto the coarse grid), so they need no power continuation of their own; each
converges to the equilibrium a cold start on its discretization reaches, within the coupling
tolerance (``tests/coupling/test_companions.py``). They still take several coupling iterations
(the quick start's four at touch-down: 5, 4, 5, 5, recorded as ``coupling_iterations``): a
companion's fixed point lies a discretization error (0.03–0.17 nm of minimum spacing) from the
fine one, ten times the loop's 0.01 nm tolerance. Starting their relaxation with the fine loop's
last Aitken factor instead of the configured first one takes them there in 3–4, but the
FH-change criterion then stops them up to 0.007 nm from their fixed points instead of ≤ 2.2e-4 nm
(measured against solves to 1/100 of the tolerance), and the three-level estimate amplifies
that: the quick start's ±3.83 mW became ±2.80 mW; so the factor starts at its configured value.
A companion that crashes or does not converge is reported as such and never fails the run.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass, replace
from functools import partial
from typing import Any, Mapping, Sequence

import numpy as np

from ..errors import ConfigError, ConvergenceError, CrashError, Problem
from .companions import run_independent

log = logging.getLogger(__name__)

#: Quantities (display units) every estimate covers.
QUANTITIES = ("fh_transducer_nm", "min_spacing_nm", "peak_protrusion_nm", "pitch_urad")
MODES = ("both", "air-bearing", "body", "off")
LEVELS = (2, 3)


def richardson_error(fine: float, coarse: float, ratio: float, order: float) -> float:
    """``|fine − coarse| / (ratio^order − 1)`` (see module docstring)."""
    if not (ratio > 1.0 and order > 0.0):
        raise ValueError(f"need ratio > 1 and order > 0, got ratio={ratio!r}, order={order!r}")
    return abs(float(fine) - float(coarse)) / (ratio ** order - 1.0)


def observed_richardson(fine: float, mid: float, coarse: float, step: float, order: float
                        ) -> tuple[float, float | None]:
    """Three-level Richardson estimate (see module docstring): ``(error of fine, observed order)``.

    ``step`` is the coarsening ratio between successive levels (``√r``), ``order`` the assumed
    order that caps the observed one. Where the sequence does not converge monotonically the
    observed order is ``None`` and the error half the range of the three, at least the two-level
    estimate at ``order`` from ``coarse``.
    """
    if not (step > 1.0 and order > 0.0):
        raise ValueError(f"need step > 1 and order > 0, got step={step!r}, order={order!r}")
    e_f, e_c = float(mid) - float(fine), float(coarse) - float(mid)
    if e_f == 0.0 and e_c == 0.0:
        return 0.0, None
    if e_f * e_c > 0.0 and abs(e_c) > abs(e_f):
        p_obs = math.log(e_c / e_f) / math.log(step)
        return abs(e_f) / (step ** min(p_obs, order) - 1.0), p_obs
    spread = 0.5 * (max(fine, mid, coarse) - min(fine, mid, coarse))
    return max(spread, richardson_error(fine, coarse, step * step, order)), None


def coarse_grid_size(n: int, ratio: int) -> int:
    """Nodes per direction of the companion grid: ``(n − 1) // ratio + 1`` (at least 9)."""
    return max(9, (int(n) - 1) // int(ratio) + 1)


def quantities(point) -> dict[str, float]:
    """The :data:`QUANTITIES` of a coupled equilibrium."""
    s = point.static
    return {"fh_transducer_nm": point.transducer_fh * 1e9, "min_spacing_nm": s.min_spacing * 1e9,
            "peak_protrusion_nm": float(np.max(point.protrusion)) * 1e9, "pitch_urad": s.pitch * 1e6}


class _MeshCompanion:
    """An FE-mesh companion (the loop on a coarser FE body, the fine air-bearing grid) whose body is
    assembled where it is first solved: inside the worker process of the first estimate, side by
    side with the other companions instead of before them (the quick start's two coarse bodies,
    1.7 CPU s of assembly), and here, once, before a later estimate forks its workers (which then
    inherit it). The mesh is built (or read from its cache) at once: it checks the element
    aspect limit and gives the DOF count the estimate's ratios need."""

    def __init__(self, model, body_model):
        from fem_models.mesh import build_mesh

        self.model, self.body_model = model, body_model
        self.dofs = 3 * int(build_mesh(body_model).mesh.p.shape[1])   # raises ConfigError like the body
        self.grid = model.grid
        self._built = None

    def build(self):
        """The companion :class:`~tfc.coupling.loop.CoupledTFC` (assembled at the first call)."""
        if self._built is None:
            from fem_models import SliderBody

            fine = self.model.body
            body = SliderBody(self.body_model, ambient_temperature=fine.ambient_temperature,
                              reference_temperature=fine.reference_temperature,
                              constraint=self.model.case.coupling.constraint, window=fine.window)
            self._built = self.model.companion(grid=(self.model.grid.nx, self.model.grid.ny), body=body)
        return self._built

    def detached(self):
        return self.build().detached()


def _dofs(comp) -> int:
    return int(comp.dofs if isinstance(comp, _MeshCompanion) else comp.body.dofs)


@dataclass
class _Warm:
    """A fine equilibrium seen on a coarser grid: what :meth:`CoupledTFC.equilibrium` needs
    of a warm start (its static attitude and pressure, and its protrusion; no loop history, so
    the companion's relaxation starts at the configured factor: module docstring)."""

    static: Any
    protrusion: np.ndarray


def _on_grid(point, grid) -> _Warm:
    g = point.static.grid
    if g.shape == grid.shape and np.array_equal(g.x, grid.x) and np.array_equal(g.y, grid.y):
        return _Warm(point.static, point.protrusion)
    X, Y = grid.mesh()
    s = point.static
    static = replace(s, pressure=g.interpolate(s.pressure, X, Y)) if hasattr(s, "__dataclass_fields__") else s
    return _Warm(static, g.interpolate(point.protrusion, X, Y))


class GridCheck:
    """Companion models of a :class:`~tfc.coupling.loop.CoupledTFC` and the estimates they give.

    Parameters
    ----------
    model : CoupledTFC
        The model whose results are checked.
    mode : {"both", "air-bearing", "body", "off"}
        Which discretizations are coarsened (``[coupling] grid_check``).
    ratio : int
        Coarsening ratio ``r`` (``[coupling] grid_check_ratio``).
    order : float
        Assumed order ``p`` (``[coupling] grid_check_order``).
    order_body : float, optional
        Order assumed for the FE-body companion (``[coupling] grid_check_order_body``; default
        ``order``).
    levels : {2, 3}
        Discretizations per component (``[coupling] grid_check_levels``): 3 adds a middle
        companion coarsened by √r and observes the order (module docstring).
    jobs : int, optional
        Processes that solve the companions of one estimate side by side
        (:func:`tfc.coupling.companions.run_independent`; default: the cores this process may
        use; 1: one after another here). The numbers do not depend on it.
    """

    def __init__(self, model, mode: str = "both", ratio: int = 2, order: float = 1.0,
                 order_body: float | None = None, levels: int = 2, jobs: int | None = None):
        if mode not in MODES:
            raise ConfigError([Problem("coupling.grid_check", f"allowed: {', '.join(MODES)}", mode)])
        if levels not in LEVELS:
            raise ConfigError([Problem("coupling.grid_check_levels", "allowed: 2, 3", levels)])
        self.model, self.mode, self.ratio, self.order = model, mode, int(ratio), float(order)
        self.levels = int(levels)
        self.jobs = jobs
        self.orders = {"air_bearing": self.order, "body": self.order if order_body is None else float(order_body)}
        self.companions: dict[str, Any] = {}
        self.middles: dict[str, Any] = {}       # levels = 3: the companion between fine and coarse
        self.steps: dict[str, float] = {}       # ... and the nominal ratio of each of its two steps
        self.ratios: dict[str, float] = {}
        self._estimates = 0
        if mode in ("both", "air-bearing"):
            nx, ny = model.grid.nx, model.grid.ny
            g = (coarse_grid_size(nx, ratio), coarse_grid_size(ny, ratio))
            self.companions["air_bearing"] = model.companion(grid=g, body=model.body)
            self.ratios["air_bearing"] = (nx - 1) / (g[0] - 1)
            m = tuple(int(round((n - 1) / math.sqrt(self.ratios["air_bearing"]))) + 1 for n in (nx, ny))
            if self.levels == 3 and g[0] < m[0] < nx and g[1] < m[1] < ny:
                self.middles["air_bearing"] = model.companion(grid=m, body=model.body)
                self.steps["air_bearing"] = math.sqrt(self.ratios["air_bearing"])
        self.unavailable: dict[str, str] = {}
        if mode in ("both", "body"):
            try:
                body, factor = self._coarse_body()
            except ConfigError as exc:   # e.g. the coarse mesh breaks the element aspect limit
                self.unavailable["body"] = str(exc).splitlines()[-1].split(";")[0].strip(" -")
                log.warning("grid check: no coarse FE companion (%s)", self.unavailable["body"])
            else:
                r = (model.body.dofs / body.dofs) ** (1.0 / 3.0)
                if r > 1.0:   # else the mesh cannot get coarser: no estimate from it
                    self.companions["body"] = body
                    self.ratios["body"] = r
                    try:
                        mid = self._coarse_body((math.sqrt(factor),))[0] if self.levels == 3 else None
                    except ConfigError as exc:   # no middle mesh: the two-level estimate stands
                        mid = None
                        log.warning("grid check: no middle FE companion (%s)", str(exc).splitlines()[-1])
                    if mid is not None and body.dofs < mid.dofs < model.body.dofs:
                        self.middles["body"] = mid
                        self.steps["body"] = math.sqrt(factor)
                else:
                    self.unavailable["body"] = "the FE mesh does not get coarser"

    @classmethod
    def from_case(cls, model) -> "GridCheck | None":
        """The check ``[coupling]`` of the model's case asks for (``None`` when ``off``)."""
        c = model.case.coupling
        if c.grid_check == "off":
            return None
        return cls(model, c.grid_check, c.grid_check_ratio, c.grid_check_order,
                   getattr(c, "grid_check_order_body", None), getattr(c, "grid_check_levels", 2))

    def _coarse_body(self, factors=None) -> tuple[_MeshCompanion, float]:
        """``(companion, factor)``: the loop on the FE body with element sizes × the first of
        ``factors`` (default r, then √r where × r breaks the mesh's element aspect limit) that
        makes a valid mesh (the two-level effective ratio is measured from the DOF counts either
        way); its body is assembled at its first solve (:class:`_MeshCompanion`)."""
        bm = self.model.body.body
        err = None
        for factor in factors or (self.ratio, self.ratio ** 0.5):
            try:
                return _MeshCompanion(self.model, bm.with_resolution(bm.mesh.resolution / factor)), factor
            except ConfigError as exc:
                err = exc
        raise err

    def describe(self) -> dict[str, Any]:
        out: dict[str, Any] = {"mode": self.mode, "ratio": self.ratio, "order": self.order, "levels": self.levels}
        if self.orders["body"] != self.order:
            out["order_body"] = self.orders["body"]
        if "air_bearing" in self.companions:
            out["air_bearing_grid"] = self.companions["air_bearing"].grid.describe()
        if "air_bearing" in self.middles:
            out["air_bearing_middle_grid"] = self.middles["air_bearing"].grid.describe()
        if "body" in self.companions:
            out["body_dofs"] = _dofs(self.companions["body"])
        if "body" in self.middles:
            out["body_middle_dofs"] = _dofs(self.middles["body"])
        out["effective_ratios"] = dict(self.ratios)
        out.update({f"{k}_unavailable": v for k, v in self.unavailable.items()})
        return out

    def estimate(self, point, heat_options=None, meanwhile=None) -> dict[str, Any]:
        """Grid-error estimate of one equilibrium (display units); ``meanwhile``, other work of
        the caller run while the companions solve (:func:`~tfc.coupling.companions.run_independent`).

        Returns ``{"fine": {...}, "<component>": {"discretization", "ratio", "coarse": {...},
        "error": {...}, "coupling_iterations": {"coarse": n[, "middle": m]}} (or
        ``"failed"``/``"unavailable"``: reason), "error_<q>": the sum over the components (None
        if a companion failed)}``.
        """
        fine = quantities(point)
        out: dict[str, Any] = {"power_mW": point.power * 1e3, "order": self.order, "fine": fine}
        total = {q: 0.0 for q in QUANTITIES}
        complete = bool(self.companions)

        def label(name, comp):
            return comp.grid.describe() if name == "air_bearing" else f"{_dofs(comp)} FE dofs"

        def solve(name, comp):
            """``(quantities, coupling iterations)`` of the companion at the point's power (its
            failure message where it crashes or does not converge)."""
            try:
                # each solve on its own copy of the companion's solver caches (detached here, in
                # the process that solves it, where an FE-mesh companion's body is assembled)
                pt = comp.detached().equilibrium(point.power, _on_grid(point, comp.grid), heat_options=heat_options)
            except (CrashError, ConvergenceError) as exc:
                log.warning("grid check (%s, %s) at %.4g mW failed: %s", name, label(name, comp),
                            point.power * 1e3, exc)
                return str(exc).splitlines()[0]
            log.info("grid check (%s, %s) at %.4g mW: %d coupling iterations", name, label(name, comp),
                     point.power * 1e3, pt.iterations)
            return quantities(pt), pt.iterations

        # the companions' solves are independent (each on its own copy of the solver caches):
        # they run side by side on the local cores, with the same numbers as one after another
        runs = [(name, comp) for name, c in self.companions.items()
                for comp in (c, self.middles.get(name)) if comp is not None]
        if self._estimates:   # a later estimate: the FE-mesh companions assembled here, once, for all
            for _, comp in runs:
                if isinstance(comp, _MeshCompanion):
                    comp.build()
        self._estimates += 1
        solved = dict(zip(((name, id(comp)) for name, comp in runs),
                          run_independent([partial(solve, name, comp) for name, comp in runs],
                                          self.jobs, meanwhile)))

        for name, comp in self.companions.items():
            r, p = self.ratios[name], self.orders[name]
            coarse = solved[name, id(comp)]
            if isinstance(coarse, str):
                out[name] = {"discretization": label(name, comp), "ratio": r, "failed": coarse}
                complete = False
                continue
            coarse, its = coarse
            err = {q: richardson_error(fine[q], coarse[q], r, p) for q in QUANTITIES}
            entry = {"discretization": label(name, comp), "ratio": r, "order": p, "coarse": coarse, "error": err,
                     "coupling_iterations": {"coarse": its}}
            mid_comp = self.middles.get(name)
            mid = None if mid_comp is None else solved[name, id(mid_comp)]
            if isinstance(mid, tuple):
                mid, entry["coupling_iterations"]["middle"] = mid
            if isinstance(mid, dict):   # three levels: the observed order replaces the assumed one
                s = self.steps[name]
                obs = {q: observed_richardson(fine[q], mid[q], coarse[q], s, p) for q in QUANTITIES}
                err = {q: obs[q][0] for q in QUANTITIES}
                entry.update(error=err, middle=mid, middle_discretization=label(name, mid_comp), step=s,
                             observed_order={q: obs[q][1] for q in QUANTITIES},
                             orders={q: p if obs[q][1] is None else min(obs[q][1], p) for q in QUANTITIES})
            elif mid is not None:
                entry["middle_failed"] = mid   # the two-level estimate at the assumed order stands
            out[name] = entry
            for q in QUANTITIES:
                total[q] += err[q]
        for name, reason in self.unavailable.items():   # said, so a partial estimate reads as one
            out[name] = {"discretization": None, "unavailable": reason}
        for q in QUANTITIES:
            out[f"error_{q}"] = total[q] if complete else None
        return out


def difference_error(a: Mapping[str, Any], b: Mapping[str, Any], quantity: str = "fh_transducer_nm"
                     ) -> float | None:
    """Richardson estimate of the error of ``q(a) − q(b)`` from two :meth:`GridCheck.estimate`
    results on the same discretizations (``None`` when a companion is missing)."""
    total, any_ = 0.0, False
    for name in ("air_bearing", "body"):
        ca, cb = a.get(name), b.get(name)
        if (ca is None or "unavailable" in ca) and (cb is None or "unavailable" in cb):
            continue
        if ca is None or cb is None or "coarse" not in ca or "coarse" not in cb:
            return None
        d_f = a["fine"][quantity] - b["fine"][quantity]
        d_c = ca["coarse"][quantity] - cb["coarse"][quantity]
        if "middle" in ca and "middle" in cb:   # three levels: the difference's own observed order
            d_m = ca["middle"][quantity] - cb["middle"][quantity]
            total += observed_richardson(d_f, d_m, d_c, ca["step"], ca.get("order", a["order"]))[0]
        else:
            total += richardson_error(d_f, d_c, ca["ratio"], ca.get("order", a["order"]))
        any_ = True
    return total if any_ else None


def summary_line(est: Mapping[str, Any], quantity: str = "fh_transducer_nm") -> str:
    """One line for stdout/logs: ``grid error of FH at the transducer ≈ 0.10 nm (air bearing 97x97→49x49 …)``."""
    parts = []
    for name in ("air_bearing", "body"):
        c = est.get(name)
        if c is None:
            continue
        if "unavailable" in c:
            parts.append(f"{name.replace('_', ' ')}: no companion ({c['unavailable']})")
        elif "failed" in c:
            parts.append(f"{name.replace('_', ' ')} {c['discretization']}: failed")
        else:
            obs = (c.get("observed_order") or {}).get(quantity, False)
            how = "" if obs is False else (" (not monotone)" if obs is None
                                          else f" (via {c['middle_discretization']}, observed order {obs:.2g})")
            parts.append(f"{name.replace('_', ' ')} {c['discretization']}{how}: {c['error'][quantity]:.3g}")
    total = est.get(f"error_{quantity}")
    shown = "unknown" if total is None else f"{total:.3g}"
    return f"{est['power_mW']:g} mW: grid error of {quantity} ≈ {shown} ({'; '.join(parts)})"


def estimates_table(estimates: Sequence[Mapping[str, Any]]) -> tuple[list[str], list[list[Any]]]:
    """CSV header and rows of a list of estimates (one row per estimate)."""
    cols = ["power_mW"] + [f"fine_{q}" for q in QUANTITIES] + [f"error_{q}" for q in QUANTITIES]
    comps = [n for n in ("air_bearing", "body") if any(n in e for e in estimates)]
    mids = [n for n in comps if any("middle" in (e.get(n) or {}) for e in estimates)]
    for n in comps:
        cols += [f"{n}_discretization", f"{n}_ratio"] + [f"{n}_coarse_{q}" for q in QUANTITIES]
        if n in mids:
            cols += [f"{n}_middle_discretization"] + [f"{n}_middle_{q}" for q in QUANTITIES]
            cols += [f"{n}_observed_order_{q}" for q in QUANTITIES]
    rows = []
    for e in estimates:
        row = [e["power_mW"]] + [e["fine"][q] for q in QUANTITIES] + [e.get(f"error_{q}") for q in QUANTITIES]
        for n in comps:
            c = e.get(n) or {}
            row += [c.get("discretization"), c.get("ratio")]
            row += [(c.get("coarse") or {}).get(q) for q in QUANTITIES]
            if n in mids:
                row += [c.get("middle_discretization")] + [(c.get("middle") or {}).get(q) for q in QUANTITIES]
                row += [(c.get("observed_order") or {}).get(q) for q in QUANTITIES]
        rows.append(row)
    return cols, rows
