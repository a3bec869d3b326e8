"""Touch-down workflow: heater-power sweep of the coupled TFC loop plus the touch-down search.

Touch-down (spec §8.2) is the smallest heater power at which the minimum spacing between the
mean planes reaches the threshold (0 nm by default, or the glide height). The sweep runs the
powers in increasing order, each reached by power continuation from the nearest converged power
with step halving on a crash (:class:`tfc.coupling.continuation.PowerPath`); the search reuses
the sweep's bracket (a known crash is never solved again), predicts the crossing from the
spacing-vs-power curve of the flying points (inverse quadratic / secant; regula falsi when
flying points lie on both sides) and stops at ``tolerance_mW`` or when the last flying power's
minimum spacing is within 0.05 nm of the threshold and, by the local slope of the spacing, within
``tolerance_mW`` of the crossing (:func:`tfc.coupling.find_touchdown`,
:func:`tfc.coupling.touchdown.value_tolerance`). The
reported power always flies; the summary says how the search ended (``crossing``, ``fold``,
``crash-after-halving``). Powers beyond touch-down have no flying equilibrium without a contact
model (the attitude solve crashes) and are listed, not tabulated.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..config.loader import validate_table
from ..config.schema import ON_FAILURE, Field as F, Section
from ..coupling.continuation import PathValues, PowerPath, PowerUnreachableError
from ..assembly import coupled_loop
from ..coupling.touchdown import find_touchdown, predict_crossing, value_tolerance
from ..errors import ConfigError, ConvergenceError, Problem
from ..progress import progress
from .base import WORKFLOWS, WorkflowResult
from .cases import workflow_case
from ..coupling.resolution import GridCheck
from .coupled_outputs import (columns, efficiency_figure, metric_row, metric_rows, run_title,
                              touchdown_grid_check, write_grid_checks)
from .outputs import write_point_fields, plot_touchdown_curve

if TYPE_CHECKING:  # the coupled loop (air bearing, sparse solvers) loads when the workflow runs:
    from ..coupling.loop import CoupledTFC, TFCPoint  # reading the PROTOCOL (tfc check) stays cheap

log = logging.getLogger(__name__)

#: The search stops when the last flying power's minimum spacing is this close to the threshold (m),
#: or closer where the spacing falls so slowly that this would be more than the power tolerance.
SPACING_TOLERANCE = 0.05e-9

PROTOCOL = Section("touchdown", "Touch-down protocol (spec §8.2).", (
    F("powers_mW", "floats", [0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0, 100.0],
      "Heater powers of the sweep.", min=0.0, max=2000.0),
    F("search", "bool", True, "Search the touch-down power after the sweep."),
    F("criterion", "choice", "min-spacing", "`min-spacing`: minimum spacing on the mean planes reaches "
      "threshold_nm; `glide-height`: it reaches glide_height_nm; `contact-onset`: the asperity contact force "
      "exceeds contact_fraction × preload (needs an [interface] contact model, spec §6.6).",
      choices=("min-spacing", "glide-height", "contact-onset")),
    F("contact_fraction", "float", 1e-3, "Contact-onset threshold as a fraction of the preload.", min=0.0,
      min_exclusive=True, max=1.0),
    F("threshold_nm", "float", 0.0, "Touch-down threshold of the minimum spacing (min-spacing criterion).",
      min=-5.0, max=50.0),
    F("glide_height_nm", "float", None, "Glide height (glide-height criterion).", min=0.0, max=50.0,
      nullable=True),
    F("tolerance_mW", "float", 0.1, "Power tolerance of the search.", min=0.0, min_exclusive=True, max=10.0),
    F("max_power_mW", "float", 400.0, "Largest power the search may try.", min=0.0, min_exclusive=True),
    ON_FAILURE,
))


@dataclass
class TouchdownOutcome:
    """Sweep points, the touch-down point and power (SI), with display-unit summaries."""

    points: list[TFCPoint]
    contact_powers: list[float]
    touchdown_power: float | None
    touchdown_point: TFCPoint | None
    threshold: float
    search: dict = field(default_factory=dict)
    #: sweep powers whose coupled loop did not converge (``on_failure = "record"``): power_mW, reason, message
    failed: list = field(default_factory=list)

    def rows(self) -> list[dict[str, float]]:
        """One row per sweep point: the loop's columns plus where the minimum spacing is."""
        return [{**p.row(), **min_spacing_location(p)} for p in sorted(self.points, key=lambda p: p.power)]

    def efficiency_nm_per_mW(self) -> float | None:
        """Actuation efficiency: −d(transducer FH)/dP, least squares over the flying sweep points."""
        pts = [p for p in self.points if p.static.min_spacing > self.threshold]
        if len(pts) < 2:
            return None
        P = np.array([p.power * 1e3 for p in pts])
        fh = np.array([p.transducer_fh * 1e9 for p in pts])
        if np.ptp(P) <= 0:
            return None
        return float(-np.polyfit(P, fh, 1)[0])


#: Columns the touch-down table adds to the loop's (:data:`ROW_COLUMNS`): the minimum-spacing
#: location, so a user sees at once when something other than the transducer touches.
LOCATION_COLUMNS = ("min_spacing_x_mm", "min_spacing_y_mm", "transducer_minus_min_spacing_nm")


def min_spacing_location(pt: TFCPoint) -> dict[str, float]:
    """Where the minimum spacing of ``pt`` is (ABS coordinates, mm) and how far the transducer
    spacing lies above it (nm; 0 when the transducer is the closest point)."""
    s = pt.static
    return {"min_spacing_x_mm": s.min_spacing_x * 1e3, "min_spacing_y_mm": s.min_spacing_y * 1e3,
            "transducer_minus_min_spacing_nm": (pt.transducer_fh - s.min_spacing) * 1e9}


def first_upper_guess(known, lo: float, threshold: float, max_power: float) -> float:
    """Upper end of the first search bracket when the sweep ended above the threshold: 25 %
    beyond the crossing the sweep's last flying points predict (secant / inverse quadratic of
    power vs spacing), so that the first search step neither crashes far beyond the branch end
    nor stops short of it; 1.5 × ``lo`` when the points do not predict one."""
    pts = sorted((P, v - threshold) for P, v in known.items() if v is not None and v > threshold)
    c = predict_crossing(pts)
    if c is None or not c > lo:
        return min(max_power, max(lo * 1.5, lo + 0.01))
    return min(max_power, lo + 1.25 * (c - lo))


def run_touchdown(case, protocol, model: CoupledTFC | None = None, heat_options=None) -> TouchdownOutcome:
    """Power sweep and touch-down search on ``case`` (``protocol``: SI values of [touchdown]).

    Every power is reached by continuation from the nearest converged one
    (:class:`~tfc.coupling.continuation.PowerPath`, step halving on a crash); the search reuses
    the sweep's points and its crash, predicts the crossing from the flying points and reports
    a flying power with its termination (:func:`~tfc.coupling.touchdown.find_touchdown`).
    ``heat_options`` replaces the case's heat model (model comparisons)."""
    model = model or coupled_loop(case)
    threshold = protocol.glide_height if protocol.criterion == "glide-height" else protocol.threshold
    if threshold is None:
        raise ConfigError([Problem("touchdown.glide_height_nm", "is required with criterion = \"glide-height\"")])
    onset = protocol.criterion == "contact-onset"
    if onset and not model.contact_aware:
        raise ConfigError([Problem("touchdown.criterion", "contact-onset needs an [interface] contact_model "
                                   "other than \"none\"", protocol.criterion)])
    if onset:
        from ..airbearing import contact_force_threshold

        f_onset = contact_force_threshold(model.suspension.preload, protocol.contact_fraction)
        threshold = 0.0

    def measure(pt: TFCPoint) -> float:
        """The decreasing quantity whose crossing of ``threshold`` is touch-down."""
        if onset:
            return f_onset - float(pt.static.contact_force)
        return pt.static.min_spacing
    path = PowerPath(model, heat_options, min_step=0.5 * protocol.tolerance)
    try:
        contact: list[float] = []
        value_tol = None if onset else SPACING_TOLERANCE

        powers = sorted(set(protocol.powers))
        failed: list[dict[str, Any]] = []
        with progress("touch-down sweep", total=len(powers), logger=log) as bar:
            for P in powers:
                try:
                    pt = path.solve(P)
                except PowerUnreachableError as exc:
                    if exc.reason == "no convergence":   # a failed solve, not the end of flying
                        if getattr(protocol, "on_failure", "record") == "error":
                            raise
                        log.warning("P = %.4g mW failed (recorded, on_failure = \"record\"): %s",
                                    P * 1e3, str(exc).splitlines()[0])
                        failed.append({"power_mW": P * 1e3, "reason": exc.reason,
                                       "message": str(exc).splitlines()[0]})
                        bar.step(f"{P * 1e3:g} mW: failed ({exc.reason})")
                        continue
                    log.info("P = %.4g mW: no flying equilibrium (%s)", P * 1e3, exc)
                    contact.append(P)
                    bar.step(f"{P * 1e3:g} mW: no flying equilibrium")
                    break
                bar.step(f"{P * 1e3:g} mW: FH {pt.transducer_fh * 1e9:.3f} nm, min {pt.static.min_spacing * 1e9:.3f} nm")
                if measure(pt) <= threshold:
                    contact.append(P)
                    break
        contact += [P for P in powers if contact and P > contact[0]]

        td_power = td_point = None
        search: dict[str, Any] = {}
        if failed:   # a search over a curve with holes would report a power that is not touch-down
            search = {"termination": f"no-convergence at {failed[0]['power_mW']:g} mW (search skipped)",
                      "coupled_solves": path.solves, "failures": [fl.summary() for fl in path.failures.values()]}
            log.warning("touch-down search skipped: the coupled loop did not converge at %s mW",
                        ", ".join(f"{f['power_mW']:g}" for f in failed))
        elif protocol.search:
            known = PathValues(path, measure)
            flying = [P for P, v in known.items() if v is not None and v > threshold]
            lo = max(flying) if flying else 0.0
            past = [P for P, v in known.items() if P > lo and (v is None or v <= threshold)]
            hi = min(past) if past else first_upper_guess(known, lo, threshold, protocol.max_power)

            def f(P: float) -> float:
                return measure(path.solve(P))   # from the nearest converged power, halving on a crash

            # find_touchdown reports each evaluation (its own progress task): one line per search step
            res = find_touchdown(f, lo, hi, threshold=threshold, tol=protocol.tolerance,
                                 value_tol=value_tol, max_power=protocol.max_power, logger=log, known=known)
            # the last flying power before the threshold (the bracket's low end) when its spacing is
            # within the value tolerance (or, with no value tolerance, the bracket within the power
            # tolerance); else the evaluated power the search chose (always flying, never a crash),
            # so that the reported minimum spacing is never more than value_tol above the threshold
            # where a flying point at or below it exists
            a, b = res.bracket
            fa = known.get(a)
            vt = value_tolerance(value_tol, protocol.tolerance, a, known)
            close = fa is not None and vt is not None and fa - threshold <= vt
            narrow = value_tol is None and b - a <= protocol.tolerance * (1 + 1e-9)
            td_power = a if (close or narrow) else res.power
            td_point = path.points[td_power]
            search = {k: v for k, v in res.summary().items()
                      if k in ("touchdown_estimate_mW", "bracket_low_mW", "bracket_high_mW", "evaluations",
                               "iterations", "termination")}
            search["coupled_solves"] = path.solves
            search["failures"] = [fl.summary() for fl in path.failures.values()]
            stalled = sorted(fl.power for fl in path.failures.values()
                             if fl.reason == "no convergence" and fl.power <= b * (1 + 1e-12))
            if stalled:   # the bracket closed on a solve that did not converge, not on touch-down
                search["termination"] = f"no-convergence at {stalled[0] * 1e3:.4g} mW"
                failed.append({"power_mW": stalled[0] * 1e3, "reason": "no convergence",
                               "message": path.failures[stalled[0]].message})
                log.warning("touch-down search: the coupled loop did not converge at %.4g mW; the power "
                            "reported is the last converged one below it", stalled[0] * 1e3)
                if getattr(protocol, "on_failure", "record") == "error":
                    raise PowerUnreachableError(f"touch-down search: {path.failures[stalled[0]].message}",
                                                power=stalled[0], failed_power=stalled[0], reached=a,
                                                reason="no convergence")
            log.info("touch-down: %.4f mW, min spacing %.4f nm (threshold %.4f nm), termination %s",
                     td_power * 1e3, td_point.static.min_spacing * 1e9, threshold * 1e9, res.termination)
            if res.termination != "crossing":
                log.warning("touch-down search ended by %s at %.4f mW: the minimum spacing there is %.4f nm, "
                            "above the threshold %.4f nm", res.termination, td_power * 1e3,
                            td_point.static.min_spacing * 1e9, threshold * 1e9)
    except (KeyboardInterrupt, PowerUnreachableError, ConvergenceError) as exc:
        # Ctrl-C / SIGTERM, a failure with on_failure = "error", or a search that found no touch-down
        # below max_power: the caller keeps the powers that converged before it
        exc.converged_points = sorted(path.points.values(), key=lambda p: p.power)
        raise
    points = path.points
    return TouchdownOutcome(points=list(points.values()), contact_powers=sorted(set(contact)),
                            touchdown_power=td_power, touchdown_point=td_point, threshold=threshold,
                            search=search, failed=failed)


def run_touchdown_workflow(doc: dict, *, base_dir: Path = Path("."), out_root=None) -> WorkflowResult:
    """Workflow runner (``workflow = "touchdown"``): writes a run record, returns the headline."""
    from .base import run_record

    case = workflow_case(doc, Path(base_dir))
    disp, proto = validate_table(PROTOCOL, doc.get("touchdown", {}))
    config = {"workflow": "touchdown", "case": case.resolved(), "touchdown": disp}
    with run_record("touchdown", config, out_root, base_dir=case.base_dir) as rec:
        with rec.stage("setup"):
            model = coupled_loop(case)
        with rec.stage("solve"):
            try:
                out = run_touchdown(case, proto, model)
            except (KeyboardInterrupt, PowerUnreachableError) as exc:
                # keep what converged; the record ends "interrupted" (or "failed": on_failure = "error")
                done = getattr(exc, "converged_points", [])
                if done:
                    rows = metric_rows(model, done)
                    cols = columns(rows)
                    rec.write_csv("touchdown.csv", cols, [[r.get(c) for c in cols] for r in rows])
                    log.warning("%s: the %d converged powers are in touchdown.csv",
                                "interrupted" if isinstance(exc, KeyboardInterrupt) else "failed", len(done))
                raise
        with rec.stage("write"):
            rows = metric_rows(model, out.points)
            cols = columns(rows)
            table = rows
            if out.failed:   # the failed powers are marked in the table (on_failure = "record")
                table = sorted([{**r, "status": "converged"} for r in rows]
                               + [{"power_mW": f["power_mW"], "status": f"failed: {f['reason']}"} for f in out.failed],
                               key=lambda r: r["power_mW"])
                cols = cols + ["status"]
            rec.write_csv("touchdown.csv", cols, [[r.get(c) for c in cols] for r in table])
            td = out.touchdown_point

            def figures():   # written while the grid check's companions solve on the other cores
                if case.outputs.png:
                    title = run_title(model)
                    fig = plot_touchdown_curve(out)
                    fig.axes[0].set_title(title, fontsize=10)
                    rec.save_figure("touchdown.png", fig)
                    rec.save_figure("efficiency.png", efficiency_figure({"": rows}, title))
                if td is not None:
                    write_point_fields(rec, td, "touchdown", vtu=case.outputs.vtu, png=case.outputs.png,
                                       model=model)

            grid = touchdown_grid_check(GridCheck.from_case(model), out, rows, proto.tolerance * 1e3,
                                        meanwhile=figures)
            write_grid_checks(rec, [grid] if grid else [])
            eff = out.efficiency_nm_per_mW()
            loc = min_spacing_location(td) if td is not None else dict.fromkeys(LOCATION_COLUMNS)
            summary = {
                "touchdown_power_mW": None if out.touchdown_power is None else out.touchdown_power * 1e3,
                "touchdown_min_spacing_nm": None if td is None else td.static.min_spacing * 1e9,
                "touchdown_fh_transducer_nm": None if td is None else td.transducer_fh * 1e9,
                **{f"touchdown_{k}": v for k, v in loc.items()},
                "termination": out.search.get("termination"),
                "actuation_efficiency_nm_per_mW": eff,
                "threshold_nm": out.threshold * 1e9,
                "contact_powers_mW": [P * 1e3 for P in out.contact_powers],
                "failed_powers": out.failed,
                "search": out.search,
                "touchdown_metrics": None if td is None else metric_row(model, td),
                "grid_error_fh_transducer_nm": None if grid is None else grid["error_fh_transducer_nm"],
                "touchdown_power_grid_error_mW": None if grid is None else grid["touchdown_power_error_mW"],
                "grid_check": grid,
                "rows": rows,
                "settings": {"touchdown": disp, "coupling": case.resolved()["coupling"],
                             "heat": case.resolved()["heat"], **model.grid_info(),
                             "air": model.air.summary(),
                             "fe_dofs": model.body.dofs, "case": case.name},
            }
            rec.write_json("summary.json", summary)
    head = {k: summary[k] for k in ("touchdown_power_mW", "touchdown_fh_transducer_nm", "touchdown_min_spacing_nm", "termination",
                                    "touchdown_min_spacing_x_mm", "touchdown_min_spacing_y_mm",
                                    "touchdown_transducer_minus_min_spacing_nm",
                                    "actuation_efficiency_nm_per_mW", "threshold_nm",
                                    "grid_error_fh_transducer_nm", "touchdown_power_grid_error_mW",
                                    "contact_powers_mW", "failed_powers", "rows", "settings")}
    return WorkflowResult(rec.path, head)


# summary and citation: tfc.workflows.builtin.BUILTIN_WORKFLOWS (listed without importing this module)
WORKFLOWS.add("touchdown", run_touchdown_workflow)
