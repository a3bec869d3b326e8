"""Heater response: transient temperature, protrusion and flying height after a heater power change
(issue 16; docs/heater_response.md).

Protocol ``[heater_response]``:

1. the coupled equilibrium (spec §8.1) at the waveform's reference power — the final power of a
   step, the high power of a pulse train, the mean power of a sine — gives the ABS heat-transfer
   load (film coefficient, sink temperature, viscous source, spec §7.8);
2. the body's transient conduction (:mod:`fem_models.transient`) from the steady state at the
   waveform's initial power under that load (``coupling = "frozen"``), or with the load
   recomputed from the air bearing at every store time (``"quasi-static"``);
3. at every step: transducer (ABS) temperature, heater mean temperature and the transducer
   protrusion (adjoint functionals; the protrusion relative to the ABS node where the final
   steady protrusion has its mapping-window minimum, so it is linear in the temperature and
   equals the coupled loop's relative protrusion at steady state);
4. at the store times (log-spaced, ``store_per_decade``): the whole field, the quasi-static
   elastic solve, the air bearing flown on that protrusion (FH(t), the air bearing being
   µs-fast) and the VTU of the body (``body_<k>.vtu`` + ``body.pvd``);
5. times to 63/90/99 % of the final protrusion change, and for a step up the frequency response
   (gain, phase per mW) with its −3 dB bandwidth (:mod:`fem_models.step_response`); the
   ``sine-sweep`` mode drives sinusoids at ``sine_frequencies_kHz`` and compares their fitted
   gain and phase with the step's transfer function.
"""
from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import numpy as np

from ..config.loader import validate_table
from ..config.schema import Field as F, Section
from ..errors import ConfigError, Problem
from .base import WORKFLOWS, WorkflowResult
from .cases import workflow_case

log = logging.getLogger(__name__)

ZERO_C = 273.15
MODES = ("step-up", "step-down", "pulse-train", "sine-sweep")

PROTOCOL = Section("heater_response", "Heater transient protocol (docs/heater_response.md).", (
    F("mode", "choice", "step-up", "Waveform: a power step up (base → power) or down (power → base), a "
      "pulse train (base ↔ power), or sinusoids about power (sine sweep, with the step for comparison).",
      choices=MODES),
    F("power_mW", "float", 40.0, "Step / pulse high power, and the sine mean power.", min=0.0, max=2000.0,
      min_exclusive=True),
    F("base_power_mW", "float", 0.0, "Power before a step up, after a step down, between pulses.",
      min=0.0, max=2000.0),
    F("t_end_ms", "float", 100.0, "End time of a step / pulse run.", min=0.0, max=1e4, min_exclusive=True),
    F("scheme", "choice", "bdf2", "Time scheme (fem_models.transient).",
      choices=("bdf2", "crank-nicolson", "backward-euler")),
    F("coupling", "choice", "frozen", "ABS heat-transfer load: frozen at the reference equilibrium, or "
      "recomputed from the air bearing at every store time.", choices=("frozen", "quasi-static")),
    F("capacity", "choice", "consistent", "Capacity matrix: Galerkin (more accurate) or row-sum lumped "
      "(monotone at the earliest times).", choices=("consistent", "lumped")),
    F("tolerance", "float", 1e-4, "Relative local error per time step.", min=1e-9, max=0.1),
    F("dt_initial_us", "float", 0.01, "First step and the step after every power jump.", min=1e-6, max=1e3,
      min_exclusive=True),
    F("store_per_decade", "int", 4, "Store times (whole field, FH, VTU) per decade of time.", min=1, max=50),
    F("store_from_us", "float", 1.0, "First store time.", min=1e-3, max=1e6),
    F("pulse_period_ms", "float", 2.0, "Pulse period.", min=0.0, min_exclusive=True),
    F("pulse_width_ms", "float", 0.5, "Pulse length.", min=0.0, min_exclusive=True),
    F("pulse_count", "int", 3, "Number of pulses.", min=1, max=1000),
    F("sine_frequencies_kHz", "floats", [1.0, 10.0], "Sine-sweep frequencies.", min=1e-3, max=1e4),
    F("sine_amplitude_mW", "float", 5.0, "Sine amplitude (<= power_mW).", min=0.0, min_exclusive=True),
    F("sine_periods", "int", 6, "Periods simulated per frequency (the last three are fitted).", min=4, max=200),
    F("steps_per_period", "int", 48, "Time steps per sine period.", min=8, max=2000),
    F("fh_in_loop", "bool", True, "Fly the air bearing on the protrusion at every store time (FH(t))."),
    F("frequencies_per_decade", "int", 20, "Frequency-response points per decade (from the step).",
      min=2, max=200),
))


def parse_protocol(table) -> tuple[dict[str, Any], Any]:
    """Validated display values and SI values of ``[heater_response]`` (ConfigError on bad input)."""
    disp, pr = validate_table(PROTOCOL, table)
    p: list[Problem] = []
    if pr.sine_amplitude > pr.power:
        p.append(Problem("heater_response.sine_amplitude_mW", f"must be <= power_mW = {pr.power * 1e3:g} mW "
                         "(the power stays >= 0)", disp["sine_amplitude_mW"]))
    if pr.pulse_width >= pr.pulse_period:
        p.append(Problem("heater_response.pulse_width_ms", f"must be < pulse_period_ms = {disp['pulse_period_ms']:g}",
                         disp["pulse_width_ms"]))
    if disp["mode"] != "sine-sweep" and pr.base_power >= pr.power:
        p.append(Problem("heater_response.base_power_mW", f"must be below power_mW = {disp['power_mW']:g} mW",
                         disp["base_power_mW"]))
    if pr.store_from >= pr.t_end:
        p.append(Problem("heater_response.store_from_us", "must be before t_end_ms", disp["store_from_us"]))
    if p:
        raise ConfigError(p)
    return disp, pr


def store_times(t0: float, t1: float, per_decade: int) -> tuple[float, ...]:
    """Log-spaced store times from ``t0`` to ``t1`` (s), ``per_decade`` per decade."""
    n = max(2, int(np.ceil(np.log10(t1 / t0) * per_decade)) + 1)
    return tuple(float(v) for v in np.geomspace(t0, t1, n))


class _Response:
    """The transient machinery of one case: coupled reference state, body transient, probes."""

    def __init__(self, model, point, pr) -> None:
        from fem_models.transient import BodyTransient

        self.model, self.point, self.pr = model, point, pr
        body = model.body
        self.body = body
        self.tr = BodyTransient(body, model._abs_load(point.thermal_load), capacity=pr.capacity)
        x, y = model.case.slider.transducer.x, model.case.slider.transducer.y
        self.g_tr, self.p0_tr = self.tr.protrusion_probe(x, y)
        # reference node: the window minimum of the reference equilibrium's FE protrusion
        sol = point.body
        rel = sol.abs_protrusion.copy()
        rel[~sol.window_mask()] = np.inf
        i, j = np.unravel_index(int(np.argmin(rel)), rel.shape)
        bm = body.bm
        self.g_ref, self.p0_ref = self.tr.protrusion_probe(bm.x[i], bm.y[j])
        self.probes = {"transducer_rise": self.tr.temperature_probe(x, y),
                       "heater_rise": self.tr.heater_weights, "protrusion": self.g_tr - self.g_ref}
        self.p_offset = self.p0_tr - self.p0_ref

    def protrusion(self, theta_or_values) -> np.ndarray:
        return np.asarray(theta_or_values) + self.p_offset

    def steady(self, power: float) -> np.ndarray:
        return self.tr.steady(power)

    def control(self, t_end: float, stores=()):
        from fem_models.transient import StepControl

        pr = self.pr
        return StepControl(t_end=t_end, dt_initial=pr.dt_initial, tolerance=pr.tolerance, store_times=stores)


def _added_height(model, body_sol) -> np.ndarray:
    """The FE protrusion of ``body_sol`` on the air-bearing grid as the coupled loop maps it
    (``[coupling] protrusion``: raw or minus its mapping-window minimum, spec §7.9)."""
    prot = model.body.protrusion_on(model.grid, body_sol)
    return prot.raw if model.case.coupling.protrusion == "raw" else prot.relative


def _fly(model, added: np.ndarray, prev):
    """Static flying state on the protrusion ``added``, started from the previous state."""
    from ..airbearing.conditions import Attitude

    init = Attitude(prev.fh, prev.pitch, prev.roll) if prev is not None else None
    return model.static(added, model._lifted(init or model.problem.initial, added, prev),
                        prev.pressure if prev is not None else None)


def run_heater_response(doc: dict, *, base_dir: Path = Path("."), out_root=None) -> WorkflowResult:
    from fem_models.waveforms import PowerStep, PulseTrain, Sinusoid

    from ..coupling.continuation import PowerPath
    from ..assembly import coupled_loop
    from .base import run_record

    case = workflow_case(doc, Path(base_dir))
    disp, pr = parse_protocol(doc.get("heater_response", {}))
    config = {"workflow": "heater-response", "case": case.resolved(), "heater_response": disp}
    mode = disp["mode"]
    with run_record("heater-response", config, out_root, base_dir=case.base_dir) as rec:
        with rec.stage("setup"):
            model = coupled_loop(case)
        path = PowerPath(model)
        if mode == "step-up":
            wave, P_ref = PowerStep(pr.base_power, pr.power), pr.power
        elif mode == "step-down":
            wave, P_ref = PowerStep(pr.power, pr.base_power), pr.base_power
        elif mode == "pulse-train":
            wave = PulseTrain(pr.base_power, pr.power, pr.pulse_period, pr.pulse_width, pr.pulse_count)
            P_ref = pr.power
        else:  # the sweep's step: from the sine's lower power to its mean (the linearization point)
            wave, P_ref = PowerStep(pr.power - pr.sine_amplitude, pr.power), pr.power
        with rec.stage("solve"):
            point = path.solve(P_ref)
            resp = _Response(model, point, pr)
        t_end = pr.t_end
        # log-spaced store times after t = 0 and after every power jump (each pulse edge)
        starts = sorted({0.0} | {b for b in wave.breakpoints if 0.0 < b < t_end})
        stores = set(starts[1:])
        for s0, s1 in zip(starts, starts[1:] + [t_end]):
            if s1 - s0 > pr.store_from:
                stores |= {s0 + d for d in store_times(pr.store_from, s1 - s0, pr.store_per_decade)}
        stores = tuple(sorted(stores))
        fly_state: dict[str, Any] = {"prev": point.static, "rows": [], "fields": {}, "u": [], "series": []}

        def at_store(t, theta):
            P = float(wave.power(t)) if t > 0 else wave.initial_power()
            sol = resp.tr.solution(theta, P, x0=fly_state["u"][-4:])   # recycled elastic guesses
            fly_state["u"].append(sol.displacement.ravel())
            row = {"time_ms": t * 1e3, "power_mW": P * 1e3,
                   "transducer_temperature_C": float(theta @ resp.probes["transducer_rise"])
                   + model.body.ambient_temperature - ZERO_C,
                   "protrusion_nm": float(resp.protrusion(theta @ resp.probes["protrusion"])) * 1e9}
            new_load = None
            added = _added_height(model, sol)
            fly_state["series"].append(added)
            if pr.fh_in_loop or pr.coupling == "quasi-static":
                res = _fly(model, added, fly_state["prev"])
                fly_state["prev"] = res
                row.update({"fh_transducer_nm": (res.poi_fh[0] if res.poi_fh else res.fh) * 1e9,
                            "min_spacing_nm": res.min_spacing * 1e9, "pitch_urad": res.pitch * 1e6,
                            "peak_protrusion_nm": float(added.max()) * 1e9})
                if pr.coupling == "quasi-static":
                    new_load = model._abs_load(model.thermal_load(res))
            fly_state["rows"].append(row)
            fly_state["fields"][t] = sol
            return new_load

        with rec.stage("solve"):
            theta0 = resp.steady(wave.initial_power())
            at_store(0.0, theta0)
            res = resp.tr.run(wave, resp.control(t_end, stores), pr.scheme, theta0=theta0, probes=resp.probes,
                              update=at_store)
            if t_end not in fly_state["fields"]:
                at_store(t_end, res.final)
        # histories
        T_a = model.body.ambient_temperature
        prot_t = resp.protrusion(res.probes["protrusion"])
        hist_cols = ["time_ms", "power_mW", "transducer_temperature_C", "heater_temperature_C", "protrusion_nm",
                     "step_balance_error", "cumulative_balance_error"]
        hist = np.column_stack([res.time * 1e3, res.power * 1e3, res.probes["transducer_rise"] + T_a - ZERO_C,
                                res.probes["heater_rise"] + T_a - ZERO_C, prot_t * 1e9,
                                res.energy["balance_error"], res.energy["cumulative_error"]])
        rec.write_csv("history.csv", hist_cols, hist)
        rows = fly_state["rows"]
        rec.write_csv("stored_times.csv", list(rows[0]), [[r[k] for k in rows[0]] for r in rows])
        # the ABS shape input of `tfc dynamics` (tfc.dynamics.protrusion_series.ProtrusionSeries)
        rec.write_npz("protrusion_series.npz", time_s=np.array([r["time_ms"] * 1e-3 for r in rows]),
                      grid_x_m=np.asarray(model.grid.x), grid_y_m=np.asarray(model.grid.y),
                      protrusion_m=np.stack(fly_state["series"]),
                      power_W=np.array([r["power_mW"] * 1e-3 for r in rows]))
        # settle times and frequency response
        from fem_models.step_response import bandwidth_3db, settle_times, step_frequency_response

        P_final = float(wave.power(t_end))
        y_fin = float(resp.protrusion(resp.steady(P_final) @ resp.probes["protrusion"]))
        headline: dict[str, Any] = {"mode": mode, "scheme": pr.scheme, "coupling": pr.coupling,
                                    "thermal_dofs": int(model.body.cond.n), "elastic_dofs": int(model.body.dofs),
                                    "reference_power_mW": P_ref * 1e3, "steps": res.steps,
                                    "max_step_balance_error": float(np.max(res.energy["balance_error"])),
                                    "transient_wall_s": res.wall_s}
        fr = None
        if mode != "pulse-train":
            st = settle_times(res.time, prot_t, y_fin)
            for f, v in st.items():
                headline[f"t{int(round(100 * f))}_ms"] = None if v is None else v * 1e3
            headline["final_protrusion_nm"] = y_fin * 1e9
            headline["initial_protrusion_nm"] = float(prot_t[0]) * 1e9
            if pr.coupling == "frozen" and mode in ("step-up", "sine-sweep"):
                dP = P_final - wave.initial_power()
                # up to 100 kHz: above, the early steps no longer resolve a period
                f_lo = max(1.0, 0.1 / t_end)
                freqs = np.geomspace(f_lo, 1e5, int(np.ceil(np.log10(1e5 / f_lo) * pr.frequencies_per_decade)) + 1)
                G = step_frequency_response(res.time, prot_t, y_fin, dP * 1e3, freqs) * 1e9   # nm/mW
                g0 = (y_fin - prot_t[0]) * 1e9 / (dP * 1e3)
                bw = bandwidth_3db(freqs, G, g0)
                headline["dc_gain_nm_per_mW"] = g0
                headline["bandwidth_3db_kHz"] = None if bw is None else bw * 1e-3
                fr = {"f_Hz": freqs, "G": G}
                rec.write_csv("frequency_response.csv", ["f_kHz", "gain_nm_per_mW", "phase_deg"],
                              np.column_stack([freqs * 1e-3, np.abs(G), np.degrees(np.angle(G))]))
        sine_rows = []
        if mode == "sine-sweep":
            from fem_models.step_response import fit_sine

            theta_mean = resp.steady(pr.power)
            for fk in disp["sine_frequencies_kHz"]:
                f = fk * 1e3
                sw = Sinusoid(pr.power, pr.sine_amplitude, f, pr.steps_per_period)
                with rec.stage("solve"):
                    rs = resp.tr.run(sw, resp.control(pr.sine_periods / f), pr.scheme, theta0=theta_mean,
                                     probes={"protrusion": resp.probes["protrusion"]})
                keep = rs.time >= (pr.sine_periods - 3) / f
                amp, ph, _ = fit_sine(rs.time[keep], rs.probes["protrusion"][keep], f)
                gain = amp * 1e9 / (pr.sine_amplitude * 1e3)
                G_step = step_frequency_response(res.time, prot_t, y_fin,
                                                 (P_final - wave.initial_power()) * 1e3, [f])[0] * 1e9
                sine_rows.append({"f_kHz": fk, "gain_nm_per_mW": gain, "phase_deg": float(np.degrees(ph)),
                                  "step_gain_nm_per_mW": float(abs(G_step)),
                                  "step_phase_deg": float(np.degrees(np.angle(G_step))),
                                  "gain_difference_percent": float(100 * (gain / abs(G_step) - 1)),
                                  "steps": rs.steps})
            rec.write_csv("sine_sweep.csv", list(sine_rows[0]), [[r[k] for k in sine_rows[0]] for r in sine_rows])
            headline["sine_sweep"] = sine_rows
            headline["max_sine_step_gain_difference_percent"] = float(max(abs(r["gain_difference_percent"])
                                                                          for r in sine_rows))
        with rec.stage("write"):
            if case.outputs.vtu:
                _write_vtu_series(rec, fly_state["fields"])
            if case.outputs.png:
                from ..io.plot_heater_response import frequency_response_figure, response_figure

                rec.save_figure("response.png", response_figure(hist, rows, headline))
                if fr is not None:
                    rec.save_figure("frequency_response.png", frequency_response_figure(fr["f_Hz"], fr["G"],
                                                                                       sine_rows, headline))
        headline["transient"] = res.summary()
        rec.write_json("summary.json", {**headline, "stored": rows, "settings": {"heater_response": disp,
                                                                               **model.grid_info()}})
    return WorkflowResult(rec.path, headline)


def _write_vtu_series(rec, fields: dict) -> None:
    """``body_<k>.vtu`` per store time and the ParaView collection ``body.pvd`` (time in s)."""
    import meshio

    from fem_models import to_meshio

    entries = []
    for k, t in enumerate(sorted(fields)):
        name = f"vtu/body_{k:03d}.vtu"
        with rec.atomic_path(name) as tmp:
            meshio.write(str(tmp), to_meshio(fields[t]), file_format="vtu")
        entries.append(f'    <DataSet timestep="{t:.9g}" group="" part="0" file="{name[4:]}"/>')
    rec.write_text("vtu/body.pvd", '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n'
                   "  <Collection>\n" + "\n".join(entries) + "\n  </Collection>\n</VTKFile>\n")


# summary and citation: tfc.workflows.builtin.BUILTIN_WORKFLOWS (listed without importing this module)
WORKFLOWS.add("heater-response", run_heater_response)
