"""Heat-model comparison: models × heater powers × ambient temperatures, up to touch-down (spec §7, §12.7).

For every model entry and ambient temperature the powers are reached by power continuation
(:class:`~tfc.coupling.continuation.PowerPath`) and, with ``touchdown = true``, the touch-down
power is searched as in the touch-down workflow (:func:`tfc.workflows.touchdown.run_touchdown`),
so each model has its FH-vs-power curve up to touch-down. A power without a flying equilibrium
is a row with its status (``crash`` / ``no convergence``), never the end of the table.

``comparison.csv`` (one row per model, ambient temperature and power, the touch-down point
included with ``status = touchdown``): transducer FH and its difference to the baseline model at
the same ambient temperature and power (nm and %), minimum spacing, peak protrusion, transducer
and heater (peak body) temperature, ABS film coefficient and heat flux at the transducer, pitch
and roll. ``touchdown.csv``: touch-down power per model and ambient temperature, how the search
ended, and its difference to the baseline (mW and %). ``comparison.png``: the FH curves (marker
and line style per model) and a ΔFH panel. ABS maps are written per model and ambient
temperature at the largest flying protocol power.

A power whose coupled loop does not converge (``on_failure = "record"``, the default) is a row with
status ``failed: no convergence``, the model's touch-down search is skipped (its termination says
why) and the summary's ``termination`` counts the failures; ``on_failure = "error"`` stops the run at
the first one with its error, after writing the rows that converged (``comparison.csv``).
"""
from __future__ import annotations

import logging
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..config.loader import validate_table
from ..config.schema import ON_FAILURE, Field as F, Section
from ..coupling.continuation import PowerPath, PowerUnreachableError
from ..assembly import coupled_loop
from ..errors import ConfigError, ConvergenceError, Problem
from ..heat import HeatOptions
from ..progress import progress
from .base import WORKFLOWS, WorkflowResult
from .cases import workflow_case
from .coupled_outputs import (columns, comparison_extras, efficiency_figure, grid_summary, run_title,
                              warn_unresolved, write_grid_checks)
from .outputs import write_point_fields

if TYPE_CHECKING:  # matplotlib and the coupled loop load when the workflow runs: reading its PROTOCOL stays cheap
    from matplotlib.figure import Figure
    from ..coupling.loop import CoupledTFC

log = logging.getLogger(__name__)

ZERO_C = 273.15

PROTOCOL = Section("compare_heat_models", "Heat-model comparison protocol; `[[compare_heat_models.models]]` "
                   "entries are `name` plus any [heat] keys.", (
    F("powers_mW", "floats", [40.0], "Heater powers.", min=0.0, max=2000.0),
    F("ambient_temperatures_C", "floats", [25.0], "Ambient (drive) temperatures.", min=-273.15, max=400.0),
    F("baseline", "str", "", "Name of the baseline model entry (default: the first)."),
    F("touchdown", "bool", True, "Search the touch-down power of every model and ambient temperature."),
    F("threshold_nm", "float", 0.0, "Touch-down threshold of the minimum spacing.", min=-5.0, max=50.0),
    F("tolerance_mW", "float", 0.5, "Power tolerance of the touch-down search (and of the continuation toward a "
      "power without a flying state).", min=0.0, min_exclusive=True,
      max=10.0),
    F("max_power_mW", "float", 400.0, "Largest power the touch-down search may try.", min=0.0, min_exclusive=True),
    F("models", "table", None, "List of model entries.", nullable=True),
    ON_FAILURE,
))

COLUMNS = ["model", "ambient_C", "power_mW", "status", "fh_transducer_nm", "fh_diff_nm", "fh_rel_diff_percent",
           "min_spacing_nm", "peak_protrusion_nm", "transducer_temperature_C", "heater_temperature_C",
           "htc_transducer_W_m2K", "heat_flux_transducer_W_m2", "pitch_urad", "pitch_diff_urad",
           "pitch_rel_diff_percent", "roll_urad", "roll_diff_urad", "roll_rel_diff_percent",
           "max_abs_temperature_C", "abs_heat_W", "coupling_iterations"]
TOUCHDOWN_COLUMNS = ["model", "ambient_C", "touchdown_power_mW", "termination", "min_spacing_nm",
                     "fh_transducer_nm", "touchdown_diff_mW", "touchdown_rel_diff_percent"]
#: marker and line style per model (cycled), so that curves stay apart in print
STYLES = [("o", "-"), ("s", "--"), ("^", "-."), ("D", ":"), ("v", "-"), ("P", "--"), ("X", "-."), ("*", ":")]


def parse_models(entries: Any) -> list[tuple[str, HeatOptions]]:
    """``[[compare_heat_models.models]]`` → [(name, HeatOptions)], every problem at once."""
    if entries is None:
        entries = [{"name": m, "model": m} for m in ("chen", "ju", "zhou")]
    if not isinstance(entries, list) or not entries:
        raise ConfigError([Problem("compare_heat_models.models", "must be a non-empty list of tables", entries)])
    problems, out, names = [], [], set()
    for i, e in enumerate(entries):
        path = f"compare_heat_models.models[{i}]"
        if not isinstance(e, dict):
            problems.append(Problem(path, "must be a table", e))
            continue
        e = dict(e)
        name = e.pop("name", e.get("model", f"model{i}"))
        if name in names:
            problems.append(Problem(f"{path}.name", f"duplicate name {name!r}", name))
        names.add(name)
        try:
            out.append((str(name), HeatOptions.from_dict(e, path=path)))
        except ConfigError as exc:
            problems.extend(exc.problems)
    if problems:
        raise ConfigError(problems)
    return out


def _rel(a: float, b: float) -> float | None:
    return None if b == 0 else 100.0 * (a - b) / abs(b)


def _rel(a: float | None, b: float | None) -> float | None:
    if a is None or b is None or b == 0:
        return None
    return 100.0 * (a - b) / abs(b)


def _diff(a: float | None, b: float | None) -> float | None:
    return None if a is None or b is None else a - b


def point_row(pt, transducer: tuple[float, float]) -> dict[str, Any]:
    """Display-unit row of one converged point: the touch-down CSV row plus the temperatures,
    film coefficient and heat flux at the transducer and the heater (peak body) temperature."""
    g = pt.static.grid
    x, y = transducer
    r = pt.row()
    r.update({
        "transducer_temperature_C": float(g.interpolate(pt.abs_temperature, x, y)) - ZERO_C,
        "heater_temperature_C": float(np.max(pt.body.temperature)) - ZERO_C,
        "htc_transducer_W_m2K": float(g.interpolate(np.broadcast_to(pt.thermal_load.htc, g.shape), x, y)),
        "heat_flux_transducer_W_m2": float(g.interpolate(pt.abs_heat_flux, x, y)),
    })
    return r


def _protocol_touchdown(proto):
    """The touch-down protocol of a comparison (min-spacing criterion, the compare settings)."""
    from .touchdown import PROTOCOL as TD

    return validate_table(TD, {"powers_mW": [P * 1e3 for P in proto.powers], "search": True,
                               "threshold_nm": proto.threshold * 1e9, "tolerance_mW": proto.tolerance * 1e3,
                               "max_power_mW": proto.max_power * 1e3, "on_failure": proto.on_failure})[1]


def run_model(model: CoupledTFC, opts: HeatOptions, proto) -> dict[str, Any]:
    """One model at one ambient temperature: the protocol powers by continuation and, if asked,
    the touch-down search. Returns {"points": {P: TFCPoint}, "failed": {P: status}, "failures":
    [{power_mW, reason, message}], "touchdown": {...} | None, "curve": [TFCPoint...]}: a power past the
    flying branch is a ``crash`` row, one whose loop did not converge a ``failed: no convergence`` row
    (``on_failure = "record"``); with ``on_failure = "error"`` the latter raises, carrying the
    converged points (``converged_points``)."""
    from .touchdown import run_touchdown

    powers = sorted(set(proto.powers))
    failed: dict[float, str] = {}
    failures: list[dict[str, Any]] = []
    td: dict[str, Any] | None = None
    if proto.touchdown:
        try:
            out = run_touchdown(model.case, _protocol_touchdown(proto), model, heat_options=opts)
            pts = {p.power: p for p in out.points}
            failures = list(out.failed)
            if out.touchdown_point is not None or failures:
                td = {"power": out.touchdown_power, "point": out.touchdown_point,
                      "termination": out.search.get("termination")}
        except ConvergenceError as exc:   # no touch-down up to max_power, or a stalled bracket
            if proto.on_failure == "error":
                raise
            log.warning("touch-down search failed: %s", str(exc).splitlines()[0])
            # the protocol powers that converged before the search failed keep their rows
            out, pts = None, {p.power: p for p in getattr(exc, "converged_points", [])}
            td = {"power": None, "point": None, "termination": f"failed: {str(exc).splitlines()[0]}"}
            failures.append({"power_mW": None, "reason": "touch-down search failed", "message": str(exc).splitlines()[0]})
        marked = {round(f["power_mW"], 9): f"failed: {f['reason']}" for f in failures if f["power_mW"] is not None}
        for P in powers:
            if P not in pts:
                failed[P] = marked.get(round(P * 1e3, 9), "crash")
        curve = sorted(pts.values(), key=lambda p: p.power)
    else:
        path = PowerPath(model, opts, min_step=0.5 * proto.tolerance)
        for P in powers:
            try:
                path.solve(P)
            except PowerUnreachableError as exc:
                if exc.reason != "no convergence":   # past the flying branch: a crash row
                    failed[P] = exc.reason
                    continue
                if proto.on_failure == "error":
                    exc.converged_points = sorted(path.points.values(), key=lambda p: p.power)
                    raise
                log.warning("P = %.4g mW failed (recorded, on_failure = \"record\"): %s", P * 1e3,
                            str(exc).splitlines()[0])
                failed[P] = f"failed: {exc.reason}"
                failures.append({"power_mW": P * 1e3, "reason": exc.reason, "message": str(exc).splitlines()[0]})
        pts = dict(path.points)
        curve = path.flying()
    return {"points": {P: pts[P] for P in powers if P in pts}, "failed": failed, "failures": failures,
            "touchdown": td, "curve": curve}


def run_compare_workflow(doc: dict, *, base_dir: Path = Path("."), out_root=None) -> WorkflowResult:
    from .base import run_record

    table = dict(doc.get("compare_heat_models", {}))
    disp, proto = validate_table(PROTOCOL, {k: v for k, v in table.items() if k != "models"})
    models = parse_models(table.get("models"))
    baseline = proto.baseline or models[0][0]
    if baseline not in [n for n, _ in models]:
        raise ConfigError([Problem("compare_heat_models.baseline", f"{baseline!r} is not a model entry; allowed: "
                                   f"{', '.join(n for n, _ in models)}", baseline)])
    cases = {T: workflow_case({**doc, "overrides": {**(doc.get("overrides") or {}), "air.temperature_C": T - 273.15}},
                              Path(base_dir)) for T in proto.ambient_temperatures}
    first = next(iter(cases.values()))
    config = {"workflow": "compare-heat-models", "case": first.resolved(),
              "compare_heat_models": {**disp, "baseline": baseline,
                                      "models": [{"name": n, **o.resolved()} for n, o in models]}}
    runs: dict[tuple[str, float], dict[str, Any]] = {}
    models_by_T: dict[float, CoupledTFC] = {}
    tr = first.slider.transducer
    with run_record("compare-heat-models", config, out_root, base_dir=first.base_dir) as rec:
        with progress("heat-model comparison", total=len(models) * len(cases), logger=log) as bar:
            for T, case in cases.items():
                with rec.stage("setup"):
                    model = models_by_T[T] = coupled_loop(case)
                for name, opts in models:
                    with rec.stage("solve"):
                        try:
                            r = runs[(name, T)] = run_model(model, opts, proto)
                        except (ConvergenceError, PowerUnreachableError) as exc:   # on_failure = "error"
                            done = converged_rows(runs, (tr.x, tr.y))
                            done += [{"model": name, "ambient_C": T - ZERO_C, "status": "ok", **point_row(p, (tr.x, tr.y))}
                                     for p in getattr(exc, "converged_points", [])]
                            cols = columns(done, COLUMNS)
                            rec.write_csv("comparison.csv", cols, [[row.get(c) for c in cols] for row in done])
                            log.error("%s at %g C failed (on_failure = \"error\"); the %d converged rows are in "
                                      "comparison.csv", name, T - ZERO_C, len(done))
                            raise
                    td = r["touchdown"]
                    shown = "" if not td or td["power"] is None else f", touch-down {td['power'] * 1e3:.2f} mW"
                    bar.step(f"{name} {T - ZERO_C:g} C: {len(r['points'])} powers{shown}")
        rows, td_rows = comparison_rows(runs, models, cases, proto, baseline, (tr.x, tr.y))
        # point and curve metrics and grid checks of the protocol powers each model reached
        protocol = set(proto.powers)
        results = {(name, T, P): pt for (name, T), r in runs.items() for P, pt in r["points"].items()
                   if P in protocol}
        extras, estimates = comparison_extras(models_by_T, results, dict(models), baseline)
        by_key = {(n, round(T - ZERO_C, 9), round(P * 1e3, 9)): v for (n, T, P), v in extras.items()}
        for row in rows:
            if row.get("status") == "ok":
                extra = by_key.get((row["model"], round(row["ambient_C"], 9), round(row["power_mW"], 9)), {})
                row.update({k: v for k, v in extra.items() if row.get(k) is None})
        with rec.stage("write"):
            cols = columns(rows, COLUMNS)
            rec.write_csv("comparison.csv", cols, [[row.get(c) for c in cols] for row in rows])
            rec.write_csv("touchdown.csv", TOUCHDOWN_COLUMNS, [[row.get(c) for c in TOUCHDOWN_COLUMNS]
                                                              for row in td_rows])
            write_grid_checks(rec, estimates)
            warn_unresolved(rows)
            rec.write_text("comparison.md", markdown_table(rows, td_rows))
            outputs = first.outputs
            for (name, T), r in runs.items():
                if r["points"]:
                    P = max(r["points"])
                    write_point_fields(rec, r["points"][P], f"{name}_{T - ZERO_C:g}C_{P * 1e3:g}mW",
                                       vtu=outputs.vtu, png=outputs.png, model=models_by_T[T], heat=name)
            curves = {(name, T): [point_row(p, (tr.x, tr.y)) for p in r["curve"]] for (name, T), r in runs.items()}
            if outputs.png:
                fig = plot_comparison(curves, [n for n, _ in models], baseline)
                fig.suptitle(run_title(model, heat=""), fontsize=10)
                fig.tight_layout(rect=(0.0, 0.0, 1.0, 0.97))   # room for the suptitle above the panels' titles
                rec.save_figure("comparison.png", fig)
                ok_rows = [r for r in rows if r.get("status") == "ok"]
                if len(protocol) > 2:   # two powers give one secant, not a curve
                    eff = {f"{n} {T:g} °C": sorted((r for r in ok_rows if r["model"] == n and r["ambient_C"] == T),
                                                   key=lambda r: r["power_mW"])
                           for n in dict.fromkeys(r["model"] for r in ok_rows)
                           for T in dict.fromkeys(r["ambient_C"] for r in ok_rows)}
                    rec.save_figure("efficiency.png", efficiency_figure(eff, run_title(model, heat="")))
            failed = [{"model": name, "ambient_C": T - ZERO_C, **f} for (name, T), r in runs.items()
                      for f in r["failures"]]
            summary = {"baseline": baseline, "termination": termination(failed), "failed": failed,
                       **grid_summary(rows), "rows": rows, "touchdown": td_rows,
                       "settings": config["compare_heat_models"]}
            rec.write_json("summary.json", summary)
    return WorkflowResult(rec.path, summary)


def converged_rows(runs: dict, transducer) -> list[dict[str, Any]]:
    """The converged points of the finished model runs (what a run stopped by ``on_failure =
    "error"`` keeps)."""
    return [{"model": name, "ambient_C": T - ZERO_C, "status": "ok", **point_row(pt, transducer)}
            for (name, T), r in runs.items() for pt in r["curve"]]


def termination(failed: list[dict]) -> str:
    """How the comparison ended: ``complete``, or how many powers failed (``on_failure = "record"``)."""
    if not failed:
        return "complete"
    f = failed[0]
    at = "" if f["power_mW"] is None else f" at {f['power_mW']:g} mW"
    return (f"{len(failed)} failure(s), recorded (on_failure = \"record\"); first: {f['model']} "
            f"{f['ambient_C']:g} C: {f['reason']}{at}")


def comparison_rows(runs, models, cases, proto, baseline: str, transducer):
    """The comparison table (every protocol power, crashed ones included, and each touch-down
    point) and the touch-down table, differences against the baseline model."""
    rows: list[dict[str, Any]] = []
    td_rows: list[dict[str, Any]] = []
    for T in cases:
        base = runs[(baseline, T)]
        base_rows = {P: point_row(pt, transducer) for P, pt in base["points"].items()}
        base_td = base["touchdown"]
        for name, _ in models:
            r = runs[(name, T)]
            for P in sorted(set(proto.powers)):
                row: dict[str, Any] = dict.fromkeys(COLUMNS)
                if P in r["points"]:
                    row.update(model=name, ambient_C=T - ZERO_C, status="ok", **point_row(r["points"][P], transducer))
                else:
                    row.update(model=name, ambient_C=T - ZERO_C, power_mW=P * 1e3, status=r["failed"].get(P, "crash"))
                b = base_rows.get(P, {})
                for k, unit in (("fh", "nm"), ("pitch", "urad"), ("roll", "urad")):
                    col = "fh_transducer_nm" if k == "fh" else f"{k}_{unit}"
                    row[f"{k}_diff_{unit}"] = _diff(row.get(col), b.get(col))
                    row[f"{k}_rel_diff_percent"] = _rel(row.get(col), b.get(col))
                rows.append(row)
            td = r["touchdown"]
            if td is None:
                continue
            tdrow = {"model": name, "ambient_C": T - ZERO_C, "termination": td["termination"],
                     "touchdown_power_mW": None if td["power"] is None else td["power"] * 1e3}
            if td["point"] is not None:
                pr = point_row(td["point"], transducer)
                rows.append({**dict.fromkeys(COLUMNS), "model": name, "ambient_C": T - ZERO_C, "status": "touchdown",
                             **pr})
                tdrow.update(min_spacing_nm=pr["min_spacing_nm"], fh_transducer_nm=pr["fh_transducer_nm"])
            bP = None if not base_td or base_td["power"] is None else base_td["power"] * 1e3
            tdrow["touchdown_diff_mW"] = _diff(tdrow["touchdown_power_mW"], bP)
            tdrow["touchdown_rel_diff_percent"] = _rel(tdrow["touchdown_power_mW"], bP)
            td_rows.append(tdrow)
    return rows, td_rows


def _cell(v) -> str:
    if v is None:
        return "—"
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def markdown_table(rows: list[dict], td_rows: list[dict] | None = None) -> str:
    """The comparison as Markdown tables (the paper table: FH, ΔFH nm and %, spacing, protrusion,
    temperatures, film coefficient and heat flux at the transducer; touch-down per model)."""
    cols = ["model", "ambient_C", "power_mW", "status", "fh_transducer_nm", "fh_diff_nm", "fh_rel_diff_percent",
            "min_spacing_nm", "peak_protrusion_nm", "transducer_temperature_C", "heater_temperature_C",
            "htc_transducer_W_m2K", "heat_flux_transducer_W_m2"]
    out = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    out += ["| " + " | ".join(_cell(r.get(c)) for c in cols) + " |" for r in rows]
    if td_rows:
        out += ["", "| " + " | ".join(TOUCHDOWN_COLUMNS) + " |", "|" + "---|" * len(TOUCHDOWN_COLUMNS)]
        out += ["| " + " | ".join(_cell(r.get(c)) for c in TOUCHDOWN_COLUMNS) + " |" for r in td_rows]
    return "\n".join(out) + "\n"


def plot_comparison(curves: dict[tuple[str, float], list[dict]], names: list[str], baseline: str) -> Figure:
    """Transducer FH vs power per model (top) and ΔFH to the baseline (bottom), one column per
    ambient temperature; marker and line style per model."""
    temps = sorted({T for _, T in curves})
    from matplotlib.figure import Figure

    fig = Figure(figsize=(5.2 * len(temps), 7.0))
    for k, T in enumerate(temps):
        ax = fig.add_subplot(2, len(temps), k + 1)
        dax = fig.add_subplot(2, len(temps), len(temps) + k + 1, sharex=ax)
        base = curves.get((baseline, T), [])
        bP = np.array([r["power_mW"] for r in base])
        bF = np.array([r["fh_transducer_nm"] for r in base])
        for n, name in enumerate(names):
            sel = curves.get((name, T), [])
            if not sel:
                continue
            marker, ls = STYLES[n % len(STYLES)]
            P = np.array([r["power_mW"] for r in sel])
            fh = np.array([r["fh_transducer_nm"] for r in sel])
            ax.plot(P, fh, marker=marker, ls=ls, ms=4, label=name)
            if bP.size >= 2:
                inside = (P >= bP.min()) & (P <= bP.max())
                dax.plot(P[inside], fh[inside] - np.interp(P[inside], bP, bF), marker=marker, ls=ls, ms=4, label=name)
        ax.set_title(f"ambient {T - ZERO_C:g} °C")
        ax.set_ylabel("transducer FH (nm)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
        dax.axhline(0.0, color="0.5", lw=0.8)
        dax.set_xlabel("heater power (mW)")
        dax.set_ylabel(f"ΔFH vs {baseline} (nm)")
        dax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


# summary and citation: tfc.workflows.builtin.BUILTIN_WORKFLOWS (listed without importing this module)
WORKFLOWS.add("compare-heat-models", run_compare_workflow)
