"""Ambient-temperature sweep: what a drive sees when its interior warms up (spec §7.7, §7.9, §13).

The slider is stress-free at its manufacturing temperature (``[body] reference_temperature_C``,
25 °C by default), while the drive's ambient (``[air] temperature_C``, also the disk temperature
unless ``[disk] temperature_C`` is set) changes. A body that sits at an ambient T_a ≠ T_ref carries
the thermal strain α (T − T_ref) even with the heater off: the layered trailing edge (overcoat,
metal structures with their larger α) protrudes differentially — ambient thermal pole-tip
protrusion — on top of the heater's protrusion and of the change of the air's properties.

For every ambient temperature T and heater power P the change of a quantity Q (transducer FH,
minimum spacing, transducer protrusion) from its value at the reference ambient T₀ = T_ref with
the heater off is split into three parts by three coupled equilibria (each a converged
air-bearing ⇄ heat-transfer ⇄ FE solution, :class:`tfc.coupling.CoupledTFC`):

* ``A(T)``: air (and disk) at T, body stress-free at T (reference temperature = T), 0 mW — only
  the air properties (viscosity, mean free path, conductivity) differ from T₀;
* ``B(T)``: the same with the body's true reference temperature T_ref, 0 mW — adds the ambient
  expansion of the body;
* ``C(T, P)``: B with the heater at P.

Parts: ``air = Q_A(T) − Q_A(T₀)``, ``ambient_expansion = Q_B(T) − Q_A(T)``,
``heater = Q_C(T, P) − Q_B(T)``; they sum to ``Q_C(T, P) − Q_A(T₀)`` exactly (sequential
attribution; the order air → expansion → heater is the order in which a drive warms up and then
fires the heater). The body is set up once and shared by all temperatures
(:meth:`fem_models.SliderBody.with_temperatures`).

Outputs: ``ambient_sweep.csv`` (one row per T and P, display units), ``summary.json``,
``ambient_sweep.png`` (FH and its parts, transducer protrusion and heater temperature vs
ambient), and the fields of every heater-on point at the largest power.

A point without a coupled equilibrium (``on_failure = "record"``, the default) is a row with status
``failed: <reason>`` (the higher powers of its temperature, which fly lower still, ``skipped``) and the
summary's ``termination`` says so; ``on_failure = "error"`` stops the run at it with its error, after
writing the rows that converged.
"""
from __future__ import annotations

import logging
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..config.loader import validate_table
from ..config.schema import ON_FAILURE, Field as F, Section
from ..coupling.continuation import PowerPath
from ..assembly import coupled_loop, fe_body
from ..errors import ConvergenceError, CrashError
from ..progress import progress
from .base import WORKFLOWS, WorkflowResult
from .cases import workflow_case
from .outputs import write_point_fields

if TYPE_CHECKING:  # matplotlib and the coupled loop load when the workflow runs: reading its PROTOCOL stays cheap
    from matplotlib.figure import Figure
    from ..coupling.loop import TFCPoint

log = logging.getLogger(__name__)

ZERO_C = 273.15

PROTOCOL = Section("ambient_sweep", "Ambient-temperature sweep protocol (the drive's ambient; the body "
                   "stays stress-free at [body] reference_temperature_C).", (
    F("ambient_temperatures_C", "floats", [0.0, 25.0, 50.0, 75.0], "Ambient (drive interior) temperatures.",
      min=-273.15, min_exclusive=True, max=400.0),
    F("powers_mW", "floats", [0.0, 50.0], "Heater powers (0 mW is always included).", min=0.0, max=2000.0),
    ON_FAILURE,
))

#: The quantities split into parts, and how they are read from a coupled equilibrium.
PARTS = ("fh_transducer_nm", "min_spacing_nm", "transducer_protrusion_nm")
PART_NAMES = ("air", "ambient_expansion", "heater")

COLUMNS = (["ambient_C", "power_mW", "fh_transducer_nm", "min_spacing_nm", "pitch_urad", "roll_urad",
            "transducer_protrusion_nm", "peak_protrusion_nm", "max_abs_temperature_C", "heater_mean_temperature_C",
            "heater_peak_temperature_C", "heater_resistance_change_percent"]
           + [f"{q[:-3]}_{p}_nm" for q in PARTS for p in PART_NAMES] + ["status"])


def _transducer_value(point: TFCPoint, field: np.ndarray, xy: tuple[float, float]) -> float:
    """Bilinear value of a grid field at the transducer position."""
    from scipy.interpolate import RegularGridInterpolator

    g = point.static.grid
    return float(RegularGridInterpolator((g.x, g.y), field)(np.array([xy]))[0])


def quantities(point: TFCPoint, transducer_xy: tuple[float, float]) -> dict[str, float]:
    """Display-unit quantities of one coupled equilibrium (the CSV row without the parts)."""
    s = point.static
    h = point.body.heater or {}
    return {
        "fh_transducer_nm": point.transducer_fh * 1e9, "min_spacing_nm": s.min_spacing * 1e9,
        "pitch_urad": s.pitch * 1e6, "roll_urad": s.roll * 1e6,
        "transducer_protrusion_nm": _transducer_value(point, point.protrusion, transducer_xy) * 1e9,
        "peak_protrusion_nm": float(point.protrusion.max()) * 1e9,
        "max_abs_temperature_C": float(point.abs_temperature.max()) - ZERO_C,
        "heater_mean_temperature_C": h.get("heater_mean_temperature_C"),
        "heater_peak_temperature_C": h.get("heater_peak_temperature_C"),
        "heater_resistance_change_percent": h.get("heater_resistance_change_percent"),
    }


def split_parts(qa0: dict, qa: dict, qb: dict, qc: dict) -> dict[str, float]:
    """The three parts of every quantity in :data:`PARTS` (see the module docstring)."""
    out = {}
    for q in PARTS:
        base = q[:-3]
        out[f"{base}_air_nm"] = qa[q] - qa0[q]
        out[f"{base}_ambient_expansion_nm"] = qb[q] - qa[q]
        out[f"{base}_heater_nm"] = qc[q] - qb[q]
    return out


def run_ambient_sweep_workflow(doc: dict, *, base_dir: Path = Path("."), out_root=None) -> WorkflowResult:
    """Workflow runner (``workflow = "ambient-sweep"``)."""
    from .base import run_record

    disp, proto = validate_table(PROTOCOL, doc.get("ambient_sweep", {}))
    overrides = dict(doc.get("overrides") or {})
    base_case = workflow_case(doc, Path(base_dir))
    t_ref = float(base_case.body.reference_temperature)
    temps = sorted(set(proto.ambient_temperatures))
    powers = sorted(set(proto.powers) | {0.0})
    cases = {T: workflow_case({**doc, "overrides": {**overrides, "air.temperature_C": T - ZERO_C}}, Path(base_dir))
             for T in sorted(set(temps) | {t_ref})}
    tr = base_case.slider.transducer
    xy = (float(tr.x), float(tr.y))
    config = {"workflow": "ambient-sweep", "case": base_case.resolved(), "ambient_sweep": disp,
              "decomposition": "air = A(T) - A(T_ref); ambient_expansion = B(T) - A(T); heater = C(T,P) - B(T)"}
    points: dict[tuple[str, float, float], TFCPoint] = {}
    failed: list[dict[str, Any]] = []

    def fail(stage: str, T: float, P: float, exc: Exception) -> None:
        """A point without an equilibrium: recorded (``on_failure = "record"``), or the run stops
        here with the error after writing the rows that converged (``"error"``)."""
        reason = getattr(exc, "reason", None) or ("crash" if isinstance(exc, CrashError) else "no convergence")
        failed.append({"ambient_C": T - ZERO_C, "power_mW": P * 1e3, "body": "stress-free" if stage == "A" else "reference",
                       "reason": reason, "message": str(exc).splitlines()[0]})
        if proto.on_failure == "error":
            rows = table_rows(points, failed, temps, powers, t_ref, xy)
            rec.write_csv("ambient_sweep.csv", COLUMNS, [[r.get(k) for k in COLUMNS] for r in rows])
            log.error("%g C, %g mW: %s (on_failure = \"error\": the converged rows are in ambient_sweep.csv)",
                      T - ZERO_C, P * 1e3, reason)
            raise exc
        log.error("%g C, %g mW%s: %s (recorded, on_failure = \"record\")", T - ZERO_C, P * 1e3,
                  ", body stress-free" if stage == "A" else "", str(exc).splitlines()[0])
    n_total = len(cases) + len(temps) * len(powers)
    with run_record("ambient-sweep", config, out_root) as rec:
        with rec.stage("setup"):
            body0 = fe_body(base_case)
        with progress("ambient sweep", total=n_total, logger=log) as bar:
            for T, case in cases.items():
                with rec.stage("setup"):
                    stress_free = coupled_loop(case, body=body0.with_temperatures(T, reference_temperature=T))
                try:
                    with rec.stage("solve"):
                        points[("A", T, 0.0)] = stress_free.equilibrium(0.0)
                    bar.step(f"{T - ZERO_C:g} C, body stress-free: FH "
                             f"{points[('A', T, 0.0)].transducer_fh * 1e9:.3f} nm")
                except (ConvergenceError, CrashError) as exc:
                    fail("A", T, 0.0, exc)
                    bar.step(f"{T - ZERO_C:g} C: failed")
                if T not in temps:
                    continue
                with rec.stage("setup"):
                    model = coupled_loop(case, body=body0.with_temperatures(T, reference_temperature=t_ref))
                # by power continuation: a heater power whose protrusion exceeds the unheated
                # clearance does not converge in one step from the heater-off flight
                path = PowerPath(model)
                for P in powers:
                    try:
                        with rec.stage("solve"):
                            warm = points[("C", T, P)] = path.solve(P)
                        bar.step(f"{T - ZERO_C:g} C, {P * 1e3:g} mW: FH {warm.transducer_fh * 1e9:.3f} nm")
                    except (ConvergenceError, CrashError) as exc:
                        fail("C", T, P, exc)
                        bar.step(f"{T - ZERO_C:g} C, {P * 1e3:g} mW: failed")
                        break  # higher powers fly lower still: keep what converged
        rows = table_rows(points, failed, temps, powers, t_ref, xy)
        with rec.stage("write"):
            rec.write_csv("ambient_sweep.csv", COLUMNS, [[r.get(k) for k in COLUMNS] for r in rows])
            Pmax = max(powers)
            for T in temps:
                pt = points.get(("C", T, Pmax))
                if pt is not None and Pmax > 0:
                    write_point_fields(rec, pt, f"ambient_{T - ZERO_C:g}C_{Pmax * 1e3:g}mW",
                                       vtu=base_case.outputs.vtu, png=base_case.outputs.png)
            if base_case.outputs.png:
                rec.save_figure("ambient_sweep.png", plot_ambient_sweep(rows))
            summary = {"reference_temperature_C": t_ref - ZERO_C, "termination": termination(failed),
                       "failed": failed, "rows": rows, "settings": disp,
                       "constraint": base_case.coupling.constraint, "fe_dofs": body0.dofs}
            rec.write_json("summary.json", summary)
    return WorkflowResult(rec.path, summary)


def table_rows(points: dict, failed: list[dict], temps, powers, t_ref: float,
               xy: tuple[float, float]) -> list[dict[str, Any]]:
    """One row per ambient temperature and power (display units): the quantities and their parts
    where the three equilibria converged, else the status of the point (``failed: <reason>``,
    ``skipped`` past a failed power of the same temperature, or ``not run`` after the run stopped)."""
    why = {(round(f["ambient_C"], 9), round(f["power_mW"], 9)): f"failed: {f['reason']}"
           for f in failed if f["body"] == "reference"}
    a0 = points.get(("A", t_ref, 0.0))
    rows: list[dict[str, Any]] = []
    for T in temps:
        stopped = False
        for P in powers:
            c, b, a = points.get(("C", T, P)), points.get(("C", T, 0.0)), points.get(("A", T, 0.0))
            row: dict[str, Any] = {"ambient_C": T - ZERO_C, "power_mW": P * 1e3}
            if c is None:
                status = why.get((round(T - ZERO_C, 9), round(P * 1e3, 9)))
                rows.append({**row, "status": status or ("skipped (a lower power failed)" if stopped else "not run")})
                stopped = stopped or status is not None
                continue
            row.update(quantities(c, xy))
            if a is not None and b is not None and a0 is not None:
                row.update(split_parts(quantities(a0, xy), quantities(a, xy), quantities(b, xy), row))
                row["status"] = "ok"
            else:
                row["status"] = "parts unavailable (a reference equilibrium failed)"
            rows.append(row)
    return rows


def termination(failed: list[dict]) -> str:
    """How the sweep ended: ``complete``, or how many points failed (``on_failure = "record"``)."""
    if not failed:
        return "complete"
    first = failed[0]
    return (f"{len(failed)} point(s) failed, recorded (on_failure = \"record\"); first: {first['reason']} at "
            f"{first['ambient_C']:g} C, {first['power_mW']:g} mW")


def plot_ambient_sweep(rows: list[dict]) -> Figure:
    """Transducer FH, its parts, the transducer protrusion and the heater temperature vs ambient."""
    ok = [r for r in rows if r.get("status") == "ok"]
    powers = sorted({r["power_mW"] for r in ok})
    from matplotlib.figure import Figure

    fig = Figure(figsize=(18.0, 4.2))
    axes = [fig.add_subplot(1, 4, k + 1) for k in range(4)]

    def series(P, key):
        sel = sorted((r for r in ok if r["power_mW"] == P), key=lambda r: r["ambient_C"])
        return [r["ambient_C"] for r in sel], [r[key] for r in sel]
    for k, P in enumerate(powers):
        color = f"C{k}"
        axes[0].plot(*series(P, "fh_transducer_nm"), "o-", color=color, label=f"{P:g} mW")
        if P > 0:
            axes[1].plot(*series(P, "fh_transducer_heater_nm"), "-.", marker=".", color=color,
                         label=f"heater, {P:g} mW")
        axes[2].plot(*series(P, "transducer_protrusion_nm"), "o-", color=color, label=f"{P:g} mW")
        axes[3].plot(*series(P, "heater_mean_temperature_C"), "o-", color=color, label=f"{P:g} mW")
    if powers:  # the air and ambient-expansion parts do not depend on the power
        axes[1].plot(*series(powers[0], "fh_transducer_air_nm"), "--", marker=".", color="k", label="air properties")
        axes[1].plot(*series(powers[0], "fh_transducer_ambient_expansion_nm"), ":", marker=".", color="k",
                     label="ambient expansion")
    axes[1].axhline(0.0, color="0.5", lw=0.8)
    labels = (("transducer FH (nm)", "transducer FH"),
              ("part of the FH change (nm)", "FH change from the reference ambient, by part"),
              ("transducer protrusion (nm)", "protrusion at the transducer (− window min)"),
              ("heater mean temperature (°C)", "heater film"))
    for ax, (ylabel, title) in zip(axes, labels):
        ax.set_xlabel("ambient temperature (°C)")
        ax.set_ylabel(ylabel)
        ax.set_title(title, fontsize=10)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


# summary and citation: tfc.workflows.builtin.BUILTIN_WORKFLOWS (listed without importing this module)
WORKFLOWS.add("ambient-sweep", run_ambient_sweep_workflow)
