"""Dynamic touch-down workflow: a heater-power sweep of partial-contact dynamics on the coupled
protrusion (spec §8.1–§8.4, §9; docs/dynamic_touchdown.md).

For each heater power P of ``powers_mW``

1. the coupled TFC equilibrium (protrusion, attitude, ABS temperature) is reached by power
   continuation (:class:`tfc.coupling.continuation.PowerPath`) on the air-bearing grid of the
   dynamics; the same sweep gives the **static touch-down power** of the case
   (:func:`tfc.workflows.touchdown.run_touchdown`, criterion ``static_criterion``);
2. the protrusion of that equilibrium is frozen on the ABS (spec §8.3) and the partial-contact
   dynamics (:class:`tfc.dynamics.coupled.CoupledSlider`, run through the ``dynamics`` workflow)
   flies over the moving disk track (synthetic spectra or a measured profile,
   ``[dynamic_touchdown.dynamics.disk]``) for ``settle_time_ms + sim_time_ms``; the first
   ``settle_time_ms`` are excluded from every statistic;
3. the per-power observables (:func:`power_observables`) are computed from the time histories.

The powers' dynamic runs are independent and go through the sweep engines (``engine =
"serial" | "process" | "dask"``, :mod:`tfc.workflows.engines`); each writes its own ``dynamics`` run
record below ``<run>/powers/``.

Dynamic touch-down rule (:func:`rise_power`, the experimenters' "rise above the flying
baseline"): for an observable :math:`y(P)` the baseline is the largest value over the
``baseline_powers`` lowest powers, :math:`y_b`; the threshold is

.. math:: y_{th} = \\mathrm{rise\\_factor}\\cdot y_b + y_{floor},

and the dynamic touch-down power is the first power above the baseline powers at which
:math:`y > y_{th}`, refined by linear interpolation of :math:`y` between it and the power below.
Observables: the 3σ modulation of the transducer spacing (``fh-modulation``, floor
``modulation_floor_nm``), the air-bearing-band energy of the slider velocity at the transducer
(``ae``, in dB, floor ``ae_floor_dB`` above its flying *trend*: the least-squares line through the
lowest powers that ran without any contact, extrapolated — over a rough track the flying slider's
band energy grows as it flies lower, so a level baseline fires before contact; values below the noise floor
``ae_noise_floor_mm_s`` read as the floor), the mean contact force (``contact``, floor
``contact_fraction`` × preload, the static contact-onset threshold). ``detect_by`` picks the one
reported as *the* dynamic touch-down power (default ``contact``; ``first``: the smallest of the
three).

The dynamic touch-down is reported beside the static contact-onset powers of the same interface
(:mod:`tfc.workflows.track_onset`): the dynamics' contact law on the flat-disk equilibria, and a
rigid slider over the moving track of the statistics window; ``summary.json`` →
``static_references`` says where the dynamic power lies between them.
"""
from __future__ import annotations

import json
import logging
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from ..config.loader import SectionValues, validate_table
from ..config.schema import Field as F, Section
from ..errors import ConfigError, ConvergenceError, CrashError, Problem
from .base import WORKFLOWS, WorkflowResult

log = logging.getLogger(__name__)

NAME = "dynamic-touchdown"
TABLE = "dynamic_touchdown"

#: keys of the nested ``[dynamic_touchdown.dynamics]`` table this workflow sets itself
OWNED_DYNAMICS_KEYS = {"duration_us": "settle_time_ms + sim_time_ms", "stats_start_us": "settle_time_ms",
                       "protrusion": "the coupled equilibrium at each power"}

DETECTORS = ("fh-modulation", "ae", "contact")

PROTOCOL = Section(TABLE, "Dynamic touch-down protocol (docs/dynamic_touchdown.md); the nested "
                   "`[dynamic_touchdown.dynamics]` table is the `[dynamics]` grammar of `tfc dynamics` "
                   "(grid, dof, step, interface, disk track, suspension) without duration_us, stats_start_us "
                   "and protrusion.", (
    F("powers_mW", "floats", [0.0, 20.0, 40.0, 60.0, 80.0], "Heater powers of the sweep (each gets a coupled "
      "equilibrium and a dynamic run).", min=0.0, max=2000.0),
    F("sim_time_ms", "float", 0.1, "Simulated time of the statistics window of each power.", min=0.0,
      min_exclusive=True, max=100.0),
    F("settle_time_ms", "float", 0.02, "Settling time before the statistics window (excluded).", min=0.0,
      max=100.0),
    F("static_criterion", "choice", "auto", "Static touch-down criterion reported beside the dynamic one: "
      "`auto` (contact-onset with a contact model, else min-spacing), or one of the touchdown workflow's.",
      choices=("auto", "min-spacing", "contact-onset")),
    F("static_search", "bool", True, "Search the static touch-down power (else: the first sweep power past it)."),
    F("tolerance_mW", "float", 0.5, "Power tolerance of the static touch-down search.", min=0.0,
      min_exclusive=True, max=10.0),
    F("contact_fraction", "float", 1e-3, "Contact threshold as a fraction of the preload (static contact-onset "
      "criterion and the floor of the dynamic `contact` detector).", min=0.0, min_exclusive=True, max=1.0),
    F("detect_by", "choice", "contact", "Observable whose rise gives the reported dynamic touch-down power: "
      "`contact` (mean contact force, the dynamic counterpart of the static contact-onset criterion), "
      "`fh-modulation`, `ae`, or `first` (the smallest of the three).", choices=DETECTORS + ("first",)),
    F("baseline_powers", "int", 2, "Lowest powers that define the flying baseline of each observable.",
      min=1, max=50),
    F("rise_factor", "float", 3.0, "Threshold = rise_factor × baseline + floor.", min=1.0, max=1000.0),
    F("modulation_floor_nm", "float", 0.05, "Floor of the transducer-spacing 3σ detector.", min=0.0, max=10.0),
    F("ae_floor_dB", "float", 3.0, "Floor of the AE detector: dB above the flying baseline of the band energy "
      "(its trend with the trend rules, `ae_rule`).", min=0.0, max=100.0),
    F("ae_rule", "choice", "flying-trend", "AE flying baseline: `flying-trend` (least-squares line of the band "
      "energy in dB against the power through the lowest powers whose runs had no contact at all — at least "
      "baseline_powers of them —, extrapolated: over a rough track the flying slider hears more as it flies "
      "lower), `trend` (the line through the baseline powers) or `level` (the largest baseline value, like the "
      "other detectors).", choices=("flying-trend", "trend", "level")),
    F("ae_noise_floor_mm_s", "float", 1e-3, "Noise floor of the AE signal: a band-passed rms velocity below it "
      "reads as this value (a silent slider, e.g. on a smooth disk, never rises above it by round-off).",
      min=0.0, min_exclusive=True, max=1e3),
    F("backoff_fraction", "float", 0.5, "Backoff: the dynamic FH-vs-power slope has fallen below this fraction "
      "of the static equilibria's slope over the same interval.", min=0.0, min_exclusive=True, max=1.0,
      max_exclusive=True),
    F("ae_band_kHz", "floats", [], "AE band [low, high]; empty: from the air-bearing modes of the lowest power "
      "(0.5 × lowest to 1.5 × highest mode frequency).", min=0.0, max=1e5),
    F("refine_powers", "int", 0, "Powers added around the static touch-down power (a refining search): "
      "evenly spaced over ± refine_span_mW about it (0: none).", min=0, max=50),
    F("refine_span_mW", "float", 5.0, "Half-width of the refined power range.", min=0.0, min_exclusive=True,
      max=500.0),
    F("friction_heating", "bool", False, "Item 4: the time-mean frictional heat of each power's run enters the FE "
      "body as an ABS surface source for a second coupled equilibrium and dynamic run at that power (beyond spec "
      "§8.3, which neglects contact heating).", ),
    F("friction_heat_partition", "float", 0.5, "Fraction of the frictional heat μ p U that flows into the slider "
      "(TBC: the rest goes into the moving disk).", min=0.0, max=1.0),
    F("waterfall_powers_mW", "floats", [], "Powers shown in the spectra waterfall (empty: every power).",
      min=0.0, max=2000.0),
    F("engine", "choice", "serial", "Sweep engine of the powers' dynamic runs.",
      choices=("serial", "process", "dask")),
    F("jobs", "int", 0, "Workers of the process/dask engine (0: the core count).", min=0, max=1024),
    F("scheduler", "str", "", "Dask scheduler address (engine = dask; empty: a local cluster)."),
    F("dynamics", "table", {}, "The `[dynamics]` settings of every power's run (see above)."),
))


@dataclass
class Plan:
    """Everything validated before any compute: case, protocol (display + SI), the dynamics
    table of every power's run and its parsed setup."""

    case: Any
    case_src: str
    overrides: dict
    display: dict
    proto: SectionValues
    dynamics: dict
    setup: Any
    base_dir: Path
    doc: dict = field(default_factory=dict)


def _case_source(doc: Mapping[str, Any], base_dir: Path) -> str:
    src = doc.get("case")
    if not isinstance(src, str) or not src:
        raise ConfigError([Problem("case", "a case (builtin:NAME or a path) is required", src)])
    if src.startswith("builtin:") or Path(src).is_absolute():
        return src
    return str((base_dir / src).resolve())


def plan(doc: Mapping[str, Any], base_dir: str | Path = ".") -> Plan:
    """Validate a ``dynamic-touchdown`` document completely (the case, the protocol, the nested
    dynamics table, the track file, the interface) and return its :class:`Plan`; raises one
    :class:`~tfc.errors.ConfigError` with every problem. Nothing is solved."""
    from ..assembly import operating_conditions
    from ..config.two_dof import build_track
    from ..config.dynamics import parse_dynamics_table
    from .cases import workflow_case
    from .dynamics import with_friction_moment

    base_dir = Path(base_dir)
    src = _case_source(doc, base_dir)
    case = workflow_case({**doc, "case": src}, base_dir)
    table = doc.get(TABLE, {})
    fdoc = with_friction_moment(doc, table.get("dynamics") if isinstance(table, Mapping) else None, case)
    if fdoc is not doc:     # the friction of the dynamics in the static equilibria too (docs §1)
        doc = fdoc
        case = workflow_case({**doc, "case": src}, base_dir)
    table = doc.get(TABLE, {})
    problems: list[Problem] = []
    try:
        disp, proto = validate_table(PROTOCOL, table)
    except ConfigError as exc:     # reported together with the rules between the keys below
        problems += exc.problems
        disp, proto = None, None
    raw = table if isinstance(table, Mapping) else {}
    sim, settle = raw.get("sim_time_ms", 0.1), raw.get("settle_time_ms", 0.02)
    if all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in (sim, settle)) and sim < settle:
        problems.append(Problem(f"{TABLE}.sim_time_ms", f"is shorter than the settling window settle_time_ms = "
                                f"{settle:g} ms; allowed: sim_time_ms >= settle_time_ms "
                                f"(the statistics need at least as long as the transient they skip)", sim))
    if disp is None:
        raise ConfigError(problems)
    band = disp["ae_band_kHz"]
    if band and (len(band) != 2 or not band[0] < band[1]):
        problems.append(Problem(f"{TABLE}.ae_band_kHz", "must be [low_kHz, high_kHz] with low < high", band))
    if disp["engine"] != "dask" and disp["scheduler"]:
        problems.append(Problem(f"{TABLE}.scheduler", "needs engine = \"dask\"", disp["scheduler"]))
    dyn = json.loads(json.dumps(disp["dynamics"]))   # a deep copy: the display values stay as given
    for key, owner in OWNED_DYNAMICS_KEYS.items():
        if key in dyn:
            problems.append(Problem(f"{TABLE}.dynamics.{key}", f"is set by the workflow ({owner}); remove it",
                                    dyn[key]))
    if problems:
        raise ConfigError(problems)
    grid_kind = case.solver.grid
    if "grid_kind" not in dyn and grid_kind in ("graded", "uniform"):
        dyn["grid_kind"] = grid_kind    # the dynamics flies on the grid of the coupled equilibria
    iface = dyn.get("interface", {})
    if isinstance(iface, Mapping) and "air_shear" not in iface:
        # the air shear acts in the dynamics as in the static balance the runs start from (the
        # static solver's shear moment), so that a flying run starts in its equilibrium
        from ..assembly import static_problem

        dyn["interface"] = {**iface, "air_shear": bool(static_problem(case).shear_moment)}
    step_ns = float(dyn.get("step_ns", 100.0)) if isinstance(dyn.get("step_ns", 100.0), (int, float)) else 100.0
    total_us = (proto.settle_time + proto.sim_time) * 1e6
    # whole steps: the run length is rounded to the step (the statistics window keeps its start)
    n = max(1, round(total_us * 1e3 / step_ns))
    dyn["duration_us"] = n * step_ns * 1e-3
    dyn["stats_start_us"] = proto.settle_time * 1e6
    dyn["protrusion"] = {"source": "none"}
    try:
        setup = parse_dynamics_table(dyn, base_dir, disk_speed=operating_conditions(case).speed)
    except ConfigError as exc:
        raise ConfigError([_nested(p) for p in exc.problems]) from None
    if setup.disk["kind"] in ("synthetic", "track"):
        try:
            build_track(setup.disk)     # reads and checks a measured track now, before any solve
        except ConfigError as exc:
            raise ConfigError([_nested(p) for p in exc.problems]) from None
    _check_interface(setup, case, disp)
    return Plan(case, src, dict(doc.get("overrides") or {}), disp, proto, dyn, setup, base_dir, dict(doc))


def _nested(p: Problem) -> Problem:
    """A ``dynamics.*`` problem of the nested table, named by its path in this workflow."""
    from dataclasses import replace

    path = p.path if not p.path.startswith("dynamics") else f"{TABLE}.{p.path}"
    return replace(p, path=path)


def _check_interface(setup, case, disp) -> None:
    """Touch-down is contact: the dynamics needs an interface model with a contact law."""
    spec = setup.interface
    path = f"{TABLE}.dynamics.interface"
    if spec is None:
        raise ConfigError([Problem(f"{path}.enabled", "the dynamic touch-down needs the interface (contact, "
                                   "adhesion, friction): at touch-down the slider touches the track; allowed: true",
                                   False)])
    if spec.get("source") == "case":
        ip = case.interface
        if ip is None or getattr(ip, "contact_model", "none") == "none":
            raise ConfigError([Problem("interface.contact_model", "the dynamic touch-down with "
                                       f"{path}.source = \"case\" needs a contact model in the case's [interface] "
                                       "(e.g. \"gw\")", getattr(ip, "contact_model", None))])
    elif spec.get("asperity_model") == "none" and not spec.get("elastic"):
        raise ConfigError([Problem(f"{path}.asperity_model", "no contact law: with asperity_model = \"none\" "
                                   "elastic must be true", "none")])
    if disp["static_criterion"] == "contact-onset":
        from ..airbearing.setup import interface_active
        from ..assembly import static_problem

        if not interface_active(static_problem(case).interface):
            raise ConfigError([Problem(f"{TABLE}.static_criterion", "contact-onset needs an [interface] "
                                       "contact_model other than \"none\" in the case", "contact-onset")])


def validate_protocol_table(doc: Mapping[str, Any], base_dir: str | Path = ".") -> dict[str, Any]:
    """``tfc check``: the resolved protocol (display values) or a ConfigError."""
    p = plan(doc, base_dir)
    return {**p.display, "dynamics": p.setup.resolved}


# ---- observables ------------------------------------------------------------------------------

def read_history(run_dir: str | Path) -> tuple[dict[str, np.ndarray], dict]:
    """The SI time histories (``history.npz`` keys without their unit suffix) and ``summary.json``
    of one power's ``dynamics`` run record."""
    run_dir = Path(run_dir)
    with np.load(run_dir / "history.npz") as z:
        hist = {k.rsplit("_", 1)[0]: np.asarray(z[k]) for k in z.files}
    summary = json.loads((run_dir / "summary.json").read_text())
    return hist, summary


def ae_band(modes: Sequence[Mapping[str, Any]], given_kHz: Sequence[float] = ()) -> tuple[float, float] | None:
    """The AE band (Hz): ``given_kHz`` or 0.5 × the lowest to 1.5 × the highest air-bearing mode."""
    if given_kHz:
        return float(given_kHz[0]) * 1e3, float(given_kHz[1]) * 1e3
    f = [float(m["frequency_kHz"]) * 1e3 for m in modes or () if m.get("frequency_kHz")]
    if not f:
        return None
    return 0.5 * min(f), 1.5 * max(f)


def band_passed(x: np.ndarray, fs: float, band: tuple[float, float]) -> np.ndarray:
    """``x`` (mean removed) band-passed to ``band`` (Hz) by an ideal FFT filter (zero phase)."""
    X = np.fft.rfft(x - np.mean(x))
    f = np.fft.rfftfreq(x.size, 1.0 / fs)
    X[(f < band[0]) | (f > band[1])] = 0.0
    return np.fft.irfft(X, n=x.size)


def power_observables(hist: Mapping[str, np.ndarray], summary: Mapping[str, Any], *, settle: float,
                      disk_speed: float, band: tuple[float, float] | None,
                      static: Mapping[str, float]) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The observables of one power over the statistics window ``t >= settle`` (display units).

    * transducer spacing and minimum spacing: mean, 3σ (spec §9.7), minimum; the drift of the
      mean transducer spacing from the static equilibrium;
    * pitch and roll: mean and 3σ (the modulation);
    * contact force mean and peak, the fraction of the time in contact (contact force > 0);
    * friction force magnitude :math:`|F_f| = |(F_{fx}, F_{fy})|` mean and peak; adhesion force mean;
    * frictional heat power :math:`q = \\sum_{nodes} \\mu p_c |U| A` (W; the run's ``friction_heat``
      history; without it :math:`|F_f|\\,U` with U the disk speed at the slider centre);
    * AE: the slider's vertical velocity at the transducer, :math:`\\dot u_t` with
      :math:`u_t = h_t + z_{d,t}` (spacing + disk height there), band-passed to the air-bearing
      band; its mean square (``ae_band_energy_dB`` re 1 (mm/s)²) and its Welch spectrum;
    * the air-bearing mode damping ratios of the run (its film-mode analysis at this power).
    """
    from ..dynamics.spectra import series_statistics, welch_spectrum

    t = np.asarray(hist["t"], float)
    sel = t >= settle - 1e-15
    row: dict[str, Any] = {}

    def stat(key, unit, f):
        s = series_statistics(t, hist[key], settle - 1e-15)
        return s["mean"] * f, s["three_sigma"] * f, s["min"] * f, s["max"] * f

    m, s3, lo, _ = stat("fh_transducer", "nm", 1e9)
    row.update(fh_transducer_mean_nm=m, fh_transducer_3sigma_nm=s3, fh_transducer_min_nm=lo)
    # drift: how far the run's transducer spacing departs from the static equilibrium it started in
    # (on a smooth disk far from contact the run must stay there; on a rough track this is the
    # largest excursion, the mean shift is fh_mean_minus_static_nm)
    row["fh_drift_nm"] = float(np.max(np.abs(hist["fh_transducer"][sel] * 1e9 - static["fh_transducer_nm"])))
    row["fh_mean_minus_static_nm"] = m - static["fh_transducer_nm"]
    m, s3, lo, _ = stat("min_spacing", "nm", 1e9)
    row.update(min_spacing_mean_nm=m, min_spacing_3sigma_nm=s3, min_spacing_min_nm=lo)
    for key in ("pitch", "roll"):
        m, s3, _, _ = stat(key, "urad", 1e6)
        row[f"{key}_mean_urad"], row[f"{key}_3sigma_urad"] = m, s3
    fc = np.asarray(hist["contact_force"], float)[sel]
    row["contact_force_mean_mN"] = float(np.mean(fc)) * 1e3
    row["contact_force_peak_mN"] = float(np.max(fc)) * 1e3
    row["contact_time_fraction"] = float(np.mean(fc > 0.0))
    ff = np.hypot(hist["friction_x"], hist["friction_y"])[sel]
    row["friction_force_mean_mN"] = float(np.mean(ff)) * 1e3
    row["friction_force_peak_mN"] = float(np.max(ff)) * 1e3
    row["adhesion_force_mean_mN"] = float(np.mean(np.asarray(hist["adhesion_force"], float)[sel])) * 1e3
    # the run's own q = Σ μ p_c |U| A (history "friction_heat"), else |F_f| U at the slider centre
    qf = np.asarray(hist["friction_heat"], float)[sel] if "friction_heat" in hist else ff * disk_speed
    row["friction_heat_mean_mW"] = float(np.mean(qf)) * 1e3
    row["friction_heat_peak_mW"] = float(np.max(qf)) * 1e3
    # AE: the slider's vertical motion at the transducer (the disk's own motion removed)
    u = np.asarray(hist["fh_transducer"], float) + np.asarray(hist.get("disk_height_transducer", 0.0), float)
    ts = t[sel]
    spectra: dict[str, np.ndarray] = {}
    row["ae_band_low_kHz"] = row["ae_band_high_kHz"] = None
    row["ae_band_energy_dB"] = row["ae_rms_velocity_mm_s"] = None
    if ts.size >= 16 and band is not None:
        dt = float(np.median(np.diff(ts)))
        vel = np.gradient(u[sel], ts)
        fs = 1.0 / dt
        hi = min(band[1], 0.5 * fs)
        bp = band_passed(vel, fs, (band[0], hi))
        ms = float(np.mean(bp ** 2))
        row["ae_band_low_kHz"], row["ae_band_high_kHz"] = band[0] * 1e-3, hi * 1e-3
        row["ae_rms_velocity_mm_s"] = math.sqrt(ms) * 1e3
        row["ae_band_energy_dB"] = 10.0 * math.log10(max(ms / 1e-6, 1e-300))
        sp = welch_spectrum(vel, fs)
        spectra = {"f_Hz": sp.f, "velocity_psd_dB_re_mm2_s2_Hz": sp.db(1e-6)}
    if "work_air" in hist:          # the run's energy audit (tfc.dynamics.energy) over the window
        from ..dynamics.energy import energy_balance

        e = energy_balance(hist, settle)
        row.update({f"energy_{k}": v for k, v in e.items() if k.endswith("_pJ")})
        row["energy_relative_residual"] = e["relative_residual"]
    modes = (summary.get("air_bearing_modes") or {}).get("modes") or []
    z = [float(mm["damping_ratio"]) for mm in modes]
    row["mode_frequencies_kHz"] = [float(mm["frequency_kHz"]) for mm in modes]
    row["mode_damping_ratios"] = z
    row["min_damping_ratio"] = min(z) if z else None
    row["unstable_modes"] = int(sum(1 for x in z if x < 0.0))
    return row, spectra


# ---- dynamic touch-down detection ------------------------------------------------------------

def rise_power(powers: Sequence[float], values: Sequence[float | None], *, baseline_powers: int,
               factor: float, floor: float, trend: bool = False) -> dict[str, Any]:
    """The power at which ``values`` rises above its flying baseline (module doc).

    ``baseline = max(values[:baseline_powers])`` (sorted by power) and ``threshold = factor ·
    baseline + floor``; with ``trend`` the baseline is instead the least-squares line
    :math:`y_b(P) = a + bP` through the baseline powers (flat for one), extrapolated, and the
    threshold :math:`y_b(P) + floor` follows it (``factor`` unused). The detected power is the first
    power after the baseline powers with ``value > threshold``, the excess ``value − threshold``
    linearly interpolated to zero between it and the power below. Powers without a value (failed
    runs) are skipped. Returns ``{"power_mW", "threshold", "baseline", "first_above_mW"}`` (with
    ``trend`` also ``"trend_per_mW"``, the slope b; ``baseline``/``threshold`` are then their values
    at the detected power, or at the last power when nothing rises); ``power_mW = None`` when
    nothing rises, or when there are no more powers than baseline ones.
    """
    pts = sorted((float(P), float(v)) for P, v in zip(powers, values) if v is not None and math.isfinite(v))
    out: dict[str, Any] = {"power_mW": None, "threshold": None, "baseline": None, "first_above_mW": None}
    if len(pts) <= baseline_powers:
        return out
    P = np.array([p for p, _ in pts])
    v = np.array([y for _, y in pts])
    Pb, vb = P[:baseline_powers], v[:baseline_powers]
    if trend:
        b = float(np.polyfit(Pb, vb, 1)[0]) if baseline_powers > 1 and np.ptp(Pb) > 0 else 0.0
        a = float(np.mean(vb) - b * np.mean(Pb))
        out["trend_per_mW"] = b
        base = a + b * P
        th = base + floor
    else:
        base = np.full(P.shape, float(np.max(vb)))
        th = factor * base + floor
    excess = v - th
    k = P.size - 1
    for i in range(baseline_powers, P.size):
        if excess[i] > 0.0:
            e0 = excess[i - 1]
            w = -e0 / (excess[i] - e0) if e0 <= 0.0 else 0.0
            out["power_mW"] = float(P[i - 1] + min(max(w, 0.0), 1.0) * (P[i] - P[i - 1]))
            out["first_above_mW"] = float(P[i])
            k = i
            break
    if trend and out["power_mW"] is not None:   # the baseline and threshold where the excess crosses zero
        out["baseline"] = a + b * out["power_mW"]
        out["threshold"] = out["baseline"] + floor
    else:
        out["baseline"], out["threshold"] = float(base[k]), float(th[k])
    return out


def detect_touchdown(rows: Sequence[Mapping[str, Any]], display: Mapping[str, Any], preload: float
                     ) -> dict[str, Any]:
    """Each detector's rise (:func:`rise_power`) and the reported dynamic touch-down power."""
    P = [r["power_mW"] for r in rows]
    n, k = int(display["baseline_powers"]), float(display["rise_factor"])
    out: dict[str, Any] = {}
    out["fh-modulation"] = rise_power(P, [r.get("fh_transducer_3sigma_nm") for r in rows], baseline_powers=n,
                                      factor=k, floor=float(display["modulation_floor_nm"]))
    # the AE energy in dB: the rise is ae_floor_dB above the flying baseline (a factor on dB has no
    # meaning), by default its trend: over a rough track the flying slider's band energy grows as
    # the film stiffens at lower spacing, without contact (docs/dynamic_touchdown.md §4)
    rule = display.get("ae_rule", "flying-trend")
    out["ae"] = rise_power(P, ae_levels(rows, display), baseline_powers=max(n, flying_powers(rows)) if rule ==
                           "flying-trend" else n, factor=1.0, floor=float(display["ae_floor_dB"]), trend=rule != "level")
    out["contact"] = rise_power(P, [r.get("contact_force_mean_mN") for r in rows], baseline_powers=n, factor=k,
                                floor=float(display["contact_fraction"]) * preload * 1e3)
    by = display["detect_by"]
    found = {d: out[d]["power_mW"] for d in DETECTORS if out[d]["power_mW"] is not None}
    if by == "first":
        name = min(found, key=found.get) if found else None
    else:
        name = by if by in found else None
    out["reported_by"] = name
    out["dynamic_touchdown_power_mW"] = found.get(name) if name else None
    return out


def flying_powers(rows: Sequence[Mapping[str, Any]]) -> int:
    """How many of the lowest powers (by power) ran without any contact (``contact_time_fraction``
    and ``contact_force_mean_mN`` zero): the flying part of the curve that the ``flying-trend`` AE
    baseline is fitted to."""
    n = 0
    for r in sorted(rows, key=lambda r: r["power_mW"]):
        if (r.get("contact_time_fraction") or 0.0) > 0.0 or (r.get("contact_force_mean_mN") or 0.0) > 0.0:
            break
        n += 1
    return n


def ae_levels(rows: Sequence[Mapping[str, Any]], display: Mapping[str, Any]) -> list[float | None]:
    """The AE band energies (dB re 1 (mm/s)²) of ``rows``, each at least the noise floor
    :math:`20\\log_{10}(v_{noise}/(1\\,\\mathrm{mm/s}))` (``ae_noise_floor_mm_s``): a slider at rest
    (round-off velocities) reads as the floor, so its dB differences cannot fire the detector."""
    floor = 20.0 * math.log10(float(display.get("ae_noise_floor_mm_s", 1e-3)))
    return [None if r.get("ae_band_energy_dB") is None else max(float(r["ae_band_energy_dB"]), floor) for r in rows]


def baseline_warnings(rows: Sequence[Mapping[str, Any]], display: Mapping[str, Any]) -> list[str]:
    """Say when the flying baseline is not flying: a baseline power already in contact makes every
    rise threshold too high (add lower powers or lower ``baseline_powers``)."""
    n = int(display["baseline_powers"])
    base = sorted(rows, key=lambda r: r["power_mW"])[:n]
    touched = [r["power_mW"] for r in base if (r.get("contact_time_fraction") or 0.0) > 0.0]
    out = []
    if touched:
        out.append(f"baseline powers {touched} mW are already in contact: the flying baseline of the dynamic "
                   f"touch-down rule is not flying; add lower powers or lower baseline_powers")
    if len(rows) <= n:
        out.append(f"{len(rows)} powers ran but baseline_powers = {n}: no power is left to detect a rise")
    return out


def fh_slopes(rows: Sequence[Mapping[str, Any]], key: str) -> list[float | None]:
    """Slope of ``key`` vs power between neighbouring powers (nm/mW), one per row (None first):
    the "backoff" is where it flattens (the slider is pushed back by contact)."""
    out: list[float | None] = [None]
    for a, b in zip(rows[:-1], rows[1:]):
        ya, yb = a.get(key), b.get(key)
        out.append(None if ya is None or yb is None or b["power_mW"] == a["power_mW"]
                   else (yb - ya) / (b["power_mW"] - a["power_mW"]))
    return out


def backoff_power(rows: Sequence[Mapping[str, Any]], fraction: float) -> dict[str, Any]:
    """The "backoff" of the FH-vs-power curve: the first interval between neighbouring powers in
    which the dynamic mean transducer FH falls by less than ``fraction`` × the static
    equilibria's fall (``fh_transducer_mean_nm`` against ``static_fh_transducer_nm``): the
    slider is pushed back by contact more than the statics predicts. Reported at the interval's
    lower power (the last one still on the static slope). Returns ``{"power_mW",
    "slope_nm_per_mW", "static_slope_nm_per_mW", "slope_ratio"}`` (None where nothing backs off)."""
    out: dict[str, Any] = {"power_mW": None, "slope_nm_per_mW": None, "static_slope_nm_per_mW": None,
                           "slope_ratio": None}
    dyn, sta = fh_slopes(rows, "fh_transducer_mean_nm"), fh_slopes(rows, "static_fh_transducer_nm")
    for a, sd, ss in zip(rows[:-1], dyn[1:], sta[1:]):
        if sd is None or ss is None or not ss < 0.0:
            continue
        if sd / ss < fraction:
            out.update(power_mW=a["power_mW"], slope_nm_per_mW=sd, static_slope_nm_per_mW=ss, slope_ratio=sd / ss)
            break
    return out


# ---- the runner --------------------------------------------------------------------------------

def _static_protocol(p: Plan, contact_aware: bool) -> SectionValues:
    from .touchdown import PROTOCOL as TD

    crit = p.display["static_criterion"]
    if crit == "auto":
        crit = "contact-onset" if contact_aware else "min-spacing"
    powers = sorted(set(p.display["powers_mW"]))
    _, proto = validate_table(TD, {"powers_mW": powers, "search": p.display["static_search"],
                                   "criterion": crit, "contact_fraction": p.display["contact_fraction"],
                                   "tolerance_mW": p.display["tolerance_mW"],
                                   "max_power_mW": max(400.0, 2.0 * max(powers))})
    return proto


def refined_powers(static_touchdown: float | None, proto: SectionValues) -> list[float]:
    """``refine_powers`` powers (W) evenly spaced over ``static ± refine_span`` (none below 0 W),
    rounded to 1 µW so that a record names them exactly; empty without a static touch-down power."""
    n = int(proto.refine_powers or 0)
    if n <= 0 or static_touchdown is None:
        return []
    lo = max(0.0, static_touchdown - proto.refine_span)
    hi = static_touchdown + proto.refine_span
    pts = np.linspace(lo, hi, n) if n > 1 else np.array([static_touchdown])
    return sorted({round(float(P), 6) for P in pts})


def power_doc(p: Plan, npz: Path) -> dict[str, Any]:
    """The ``dynamics`` workflow document of one power: the protrusion of its equilibrium (NPZ)."""
    dyn = json.loads(json.dumps(p.dynamics))
    dyn["protrusion"] = {"source": "npz", "npz_file": str(npz)}
    doc = {"workflow": "dynamics", "case": p.case_src, "dynamics": dyn}
    if p.overrides:
        doc["overrides"] = dict(p.overrides)
    return doc


def run_dynamic_touchdown_workflow(doc: dict, *, base_dir: Path = Path("."), out_root=None) -> WorkflowResult:
    """Workflow runner (``workflow = "dynamic-touchdown"``): writes a run record, returns the headline."""
    from ..coupling.continuation import PowerPath, PowerUnreachableError
    from ..assembly import coupled_loop
    from .base import run_record
    from .touchdown import run_touchdown

    p = plan(doc, base_dir)
    config = {"workflow": NAME, "case": p.case.resolved(), TABLE: {**p.display, "dynamics": p.setup.resolved}}
    with run_record(NAME, config, out_root, base_dir=p.case.base_dir) as rec:
        with rec.stage("setup"):
            model = coupled_loop(p.case, grid=(p.setup.grid_nx, p.setup.grid_ny))
        with rec.stage("static"):
            td_proto = _static_protocol(p, model.contact_aware)
            static = run_touchdown(p.case, td_proto, model)
            path = PowerPath(model, min_step=0.5 * td_proto.tolerance)
            path.points.update({pt.power: pt for pt in static.points})
            points, failed = {}, {}
            powers = sorted(set(p.proto.powers) | set(refined_powers(static.touchdown_power, p.proto)))
            for P in powers:
                try:
                    points[P] = path.solve(P)
                except PowerUnreachableError as exc:   # the other powers go on
                    failed[P] = str(exc).splitlines()[0]
                    log.warning("P = %g mW: no coupled equilibrium (%s); no dynamic run", P * 1e3, exc)
        with rec.stage("static references"):
            refs = _static_references(p, model, path, points)
        with rec.stage("dynamics"):
            outcomes = _dynamic_runs(rec, p, points, "")
        heating: dict[float, dict] = {}
        if p.display["friction_heating"]:
            with rec.stage("friction heating"):
                heating = _friction_heating(rec, p, model, points, outcomes)
        with rec.stage("write"):
            headline = _write_outputs(rec, p, model, static, points, failed, outcomes, heating, refs)
    return WorkflowResult(rec.path, headline)


def _static_references(p: Plan, model, path, points: Mapping[float, Any]) -> dict[str, Any]:
    """The static contact-onset powers of the dynamics' own interface law, on the flat disk and
    under the moving track over the statistics window (:mod:`tfc.workflows.track_onset`), searched
    on the coupled equilibria of ``path``, and both forces at every sweep equilibrium."""
    from .track_onset import onset_power, onset_reference, reference_rows

    ref = onset_reference(p.setup, p.case, model)
    f_on = float(p.display["contact_fraction"]) * model.suspension.preload
    opts = {"tol": float(p.proto.tolerance), "max_power": max(0.4, 2.0 * max(p.proto.powers)),
            "search": bool(p.display["static_search"])}
    flat = onset_power(path, lambda pt: ref.flat_force(pt.static.spacing), f_on,
                       what="static onset, flat disk (dynamics' law)", **opts)
    track = None
    if ref.heights is not None:
        track = onset_power(path, lambda pt: ref.track_force(pt.static.spacing), f_on,
                            what="static onset under the track (dynamics' law)", **opts)
    return {"flat": flat, "track": track, "rows": reference_rows(points, ref), "threshold_mN": f_on * 1e3,
            "window_samples": ref.samples}


def longest_first(min_spacings: Mapping[float, float | None]) -> list[float]:
    """The powers of ``min_spacings`` (power → the equilibrium's static minimum spacing, m; None
    where unknown) in the order their dynamic runs go to the engine: the expected slowest first
    (longest-processing-time order), so that the workers finish together.

    A run in contact costs about twice a flying one at the same grid and simulated time (11.6
    against 20+ coupled steps/s at 128², docs/dynamic_touchdown.md §9), and the contact grows as
    the equilibrium's minimum spacing falls; so the equilibria go closest to the disk first
    (spacing ascending; the higher power first where equal or unknown). In power order the slow
    runs come last and an uneven split of them leaves a worker idle; in this order the idle tail
    is at most about one flying run. The order changes no number: each run is its own process
    and the rows are reported in power order."""
    def spacing(P: float) -> float:
        h = min_spacings[P]
        return float(h) if h is not None and np.isfinite(h) else math.inf
    return sorted(min_spacings, key=lambda P: (spacing(P), -P))


def _dynamic_runs(rec, p: Plan, points: Mapping[float, Any], tag: str) -> dict[float, dict]:
    """One dynamic run per equilibrium of ``points`` through the sweep engine of the protocol,
    submitted slowest first (:func:`longest_first`); returns the engine outcomes by power
    (``status``, ``run_dir``, ``error``)."""
    from ..io.records import config_hash
    from ..progress import progress
    from .engines import make_engine
    from .worker import make_task
    from .outputs import point_arrays

    tasks, by_id = [], {}
    for P in longest_first({P: pt.static.min_spacing for P, pt in points.items()}):
        pt = points[P]
        npz = rec.write_npz(f"equilibria/equilibrium_{P * 1e3:08.3f}mW{tag}.npz", **point_arrays(pt))
        d = power_doc(p, npz.resolve())
        cid = f"{P * 1e3:g}mW{tag}"
        by_id[cid] = P
        tasks.append(make_task(cid, config_hash(d), d, p.base_dir, rec.path / "powers", None, ()))
    d = p.display
    engine = make_engine(d["engine"], jobs=d["jobs"] or None,
                         scheduler=(d["scheduler"] or None) if d["engine"] == "dask" else None)
    outcomes: dict[float, dict] = {}
    with progress(f"dynamic runs{tag.replace('_', ' ')}", total=len(tasks), logger=log) as bar:
        def on_result(out):
            outcomes[by_id[out["case_id"]]] = out
            bar.step(f"{out['case_id']}: {out['status']}")
        engine.run(tasks, on_result)
    return outcomes


def _friction_heating(rec, p: Plan, model, points: dict, outcomes: Mapping[float, dict]) -> dict[float, dict]:
    """Item 4: the time-mean frictional heat flux of each power's run (``final_fields.npz``), times
    ``friction_heat_partition``, enters the FE body as an ABS surface source for a new coupled
    equilibrium at that power (warm-started from the first), and the dynamics runs again from it.
    ``points`` is updated in place with the heated equilibria; returns, per heated power, the
    first run's outcome, the unheated point and the heat into the slider."""
    part = float(p.display["friction_heat_partition"])
    heated: dict[float, Any] = {}
    info: dict[float, dict] = {}
    for P in sorted(outcomes):
        out = outcomes[P]
        if out.get("status") != "ok":
            continue
        with np.load(Path(out["run_dir"]) / "final_fields.npz") as z:
            q = part * np.asarray(z["friction_heat_flux_W_m2"], float)
        watts = float(np.sum(q * model.grid.cv_area))
        if not watts > 0.0:
            continue
        try:
            pt2 = model.equilibrium(P, warm=points[P], extra_source=q)
        except (ConvergenceError, CrashError) as exc:   # the unheated result stays, the others go on
            log.warning("P = %g mW: no coupled equilibrium with the frictional heat (%s); the unheated run is "
                        "reported", P * 1e3, exc)
            continue
        info[P] = {"first_run": out, "unheated": points[P], "heat_W": watts}
        heated[P] = pt2
        log.info("P = %g mW: %.4g mW frictional heat into the slider: peak protrusion %+.4f nm, transducer FH "
                 "%+.4f nm", P * 1e3, watts * 1e3, (pt2.protrusion.max() - points[P].protrusion.max()) * 1e9,
                 (pt2.transducer_fh - points[P].transducer_fh) * 1e9)
    if heated:
        second = _dynamic_runs(rec, p, heated, "_heated")
        for P, out in second.items():
            info[P]["outcome"] = out
            points[P] = heated[P]
    return info


def _write_outputs(rec, p: Plan, model, static, points, failed, outcomes, heating=None, refs=None) -> dict:
    from ..assembly import operating_conditions

    speed = operating_conditions(p.case).speed
    rows, spectra, runs = [], {}, {}
    band = None
    for P in sorted(points):
        pt = points[P]
        st = {"fh_transducer_nm": pt.transducer_fh * 1e9, "min_spacing_nm": pt.static.min_spacing * 1e9,
              "contact_force_mN": float(getattr(pt.static, "contact_force", 0.0) or 0.0) * 1e3}
        row: dict[str, Any] = {"power_mW": P * 1e3, "static_fh_transducer_nm": st["fh_transducer_nm"],
                               "static_min_spacing_nm": st["min_spacing_nm"],
                               "static_contact_force_mN": st["contact_force_mN"],
                               "peak_protrusion_nm": float(pt.protrusion.max()) * 1e9,
                               **((refs or {}).get("rows") or {}).get(P, {})}
        out = outcomes.get(P)
        heat = (heating or {}).get(P)
        if heat is not None and "outcome" in heat:
            # the run from the equilibrium with the frictional heat in the body replaces the first
            u = heat["unheated"]
            out = heat["outcome"]
            row.update({"friction_heat_into_slider_mW": heat["heat_W"] * 1e3,
                        "friction_heating_extra_protrusion_nm": float(pt.protrusion.max() - u.protrusion.max()) * 1e9,
                        "friction_heating_fh_change_nm": (pt.transducer_fh - u.transducer_fh) * 1e9})
        if out is None or out["status"] != "ok":
            row["status"] = "failed"
            row["error"] = None if out is None else out.get("error")
            rows.append(row)
            continue
        hist, summ = read_history(out["run_dir"])
        if band is None:
            band = ae_band((summ.get("air_bearing_modes") or {}).get("modes") or [], p.display["ae_band_kHz"])
        obs, sp = power_observables(hist, summ, settle=p.setup.stats_start, disk_speed=speed, band=band, static=st)
        row.update(obs)
        if heat is not None and "outcome" in heat:
            u = heat["unheated"]
            h1, s1 = read_history(heat["first_run"]["run_dir"])
            o1, _ = power_observables(h1, s1, settle=p.setup.stats_start, disk_speed=speed, band=band,
                                      static={"fh_transducer_nm": u.transducer_fh * 1e9})
            row["fh_transducer_mean_unheated_nm"] = o1["fh_transducer_mean_nm"]
            row["contact_force_mean_unheated_mN"] = o1["contact_force_mean_mN"]
        row["status"] = "ok"
        row["steps_per_s"] = summ["run"]["steps_per_s"]
        rows.append(row)
        runs[f"{P * 1e3:g}"] = out["run_dir"]
        if sp:
            spectra[P] = sp
        for f, z in zip(obs["mode_frequencies_kHz"], obs["mode_damping_ratios"]):
            if z < 0.0:
                log.warning("P = %g mW: air-bearing mode at %.1f kHz is unstable (damping ratio %.4f)",
                            P * 1e3, f, z)
    for P, msg in failed.items():
        rows.append({"power_mW": P * 1e3, "status": "no equilibrium", "error": msg})
    rows.sort(key=lambda r: r["power_mW"])
    ok = [r for r in rows if r.get("status") == "ok"]
    for r, s in zip(ok, fh_slopes(ok, "fh_transducer_mean_nm")):
        r["fh_slope_nm_per_mW"] = s
    det = detect_touchdown(ok, p.display, model.suspension.preload)
    back = backoff_power(ok, float(p.display["backoff_fraction"]))
    cols = _columns(rows)
    rec.write_csv("observables.csv", cols, [[_cell(r.get(c)) for c in cols] for r in rows])
    if spectra:
        Ps = sorted(spectra)
        rec.write_npz("spectra.npz", power_W=np.array(Ps), f_Hz=spectra[Ps[0]]["f_Hz"],
                      velocity_psd_dB_re_mm2_s2_Hz=np.array([spectra[P]["velocity_psd_dB_re_mm2_s2_Hz"] for P in Ps]))
    td, td_from = static.touchdown_power, "search"
    if td is None and static.contact_powers:     # static_search = false: the first sweep power past it
        td, td_from = static.contact_powers[0], "sweep"
    warnings = baseline_warnings(ok, p.display)
    for w in warnings:
        log.warning("%s", w)
    summary = {
        "static_touchdown_power_mW": None if td is None else td * 1e3,
        "static_touchdown_from": None if td is None else td_from,
        # the crossing the static search interpolates in its final bracket (the reported static power
        # is that bracket's last flying power): with one contact law it is the flat-disk onset (§4.1)
        "static_touchdown_estimate_mW": static.search.get("touchdown_estimate_mW"),
        "warnings": warnings,
        "static_criterion": static_criterion_name(p, model),
        "static_termination": static.search.get("termination"),
        "dynamic_touchdown_power_mW": det["dynamic_touchdown_power_mW"],
        "dynamic_touchdown_reported_by": det["reported_by"],
        "backoff": back,
        "static_references": _references_summary(refs, det["dynamic_touchdown_power_mW"], p),
        "detectors": {k: det[k] for k in DETECTORS},
        "rule": {k: p.display[k] for k in ("detect_by", "baseline_powers", "rise_factor", "modulation_floor_nm",
                                           "ae_floor_dB", "ae_rule", "ae_noise_floor_mm_s", "contact_fraction")},
        "ae_band_kHz": None if band is None else [band[0] * 1e-3, band[1] * 1e-3],
        "settle_time_ms": p.display["settle_time_ms"], "sim_time_ms": p.display["sim_time_ms"],
        "max_fh_drift_nm": max((r["fh_drift_nm"] for r in ok), default=None),
        "energy_balance": {f"{r['power_mW']:g} mW": {k[len("energy_"):]: r[k] for k in r if k.startswith("energy_")}
                           for r in ok if "energy_relative_residual" in r},
        "max_energy_relative_residual": max((r["energy_relative_residual"] for r in ok
                                             if "energy_relative_residual" in r), default=None),
        "unstable_mode_powers_mW": [r["power_mW"] for r in ok if r.get("unstable_modes")],
        "failed_powers_mW": [r["power_mW"] for r in rows if r.get("status") != "ok"],
        "friction_heating": {f"{r['power_mW']:g} mW": {k: r[k] for k in r if k.startswith("friction_heat")
                                                       or k.endswith("_unheated_mN") or k.endswith("_unheated_nm")}
                             for r in rows if "friction_heating_extra_protrusion_nm" in r} or None,
        "rows": rows, "power_runs": runs,
        "settings": {TABLE: p.display, "dynamics": p.setup.resolved, **model.grid_info(),
                     "fe_dofs": model.body.dofs, "case": p.case.name, "disk_speed_m_s": speed},
    }
    rec.write_json("summary.json", summary)
    if p.case.outputs.png and ok:
        from ..io.plot_dynamic_touchdown import observables_figure, waterfall_figure

        rec.save_figure("observables.png", observables_figure(ok, summary))
        if spectra:
            want = p.display["waterfall_powers_mW"]
            Ps = [P for P in sorted(spectra) if not want or any(abs(P * 1e3 - w) < 1e-9 for w in want)]
            rec.save_figure("waterfall.png", waterfall_figure({P * 1e3: spectra[P] for P in Ps}, band))
    head = {k: summary[k] for k in ("static_touchdown_power_mW", "dynamic_touchdown_power_mW",
                                    "dynamic_touchdown_reported_by", "static_criterion", "static_references",
                                    "max_fh_drift_nm",
                                    "max_energy_relative_residual", "failed_powers_mW", "warnings", "rows")}
    return head


def _references_summary(refs: Mapping[str, Any] | None, dynamic_mW: float | None, p: Plan) -> dict | None:
    """``summary.json`` → ``static_references``: what the dynamic touch-down is compared against
    (the static onsets of the dynamics' interface law, flat and under the track) and where it lies."""
    if not refs:
        return None
    from .track_onset import bounds_relation

    flat, track = refs["flat"], refs["track"]
    return {"criterion": "contact force of the dynamics' interface law (elastic + asperity) > contact_fraction "
                         "x preload on the coupled equilibria; track: time mean of a rigid slider over the "
                         "track of the statistics window (docs/dynamic_touchdown.md §4.1)",
            "threshold_mN": refs["threshold_mN"], "window_samples": refs["window_samples"],
            "flat_disk_onset_mW": flat["power_mW"], "flat_disk": flat,
            "track_onset_mW": None if track is None else track["power_mW"], "track": track,
            "dynamic_touchdown_power_mW": dynamic_mW,
            "relation": bounds_relation(dynamic_mW, None if track is None else track["power_mW"], flat["power_mW"],
                                        tol_mW=float(p.display["tolerance_mW"]))}


def static_criterion_name(p: Plan, model) -> str:
    c = p.display["static_criterion"]
    return ("contact-onset" if model.contact_aware else "min-spacing") if c == "auto" else c


def _columns(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    cols: list[str] = []
    for r in rows:
        for k, v in r.items():
            if k not in cols and not isinstance(v, (list, dict)):
                cols.append(k)
    return cols


def _cell(v):
    return "" if v is None else v


# summary and citation: tfc.workflows.builtin.BUILTIN_WORKFLOWS (listed without importing this module)
WORKFLOWS.add(NAME, run_dynamic_touchdown_workflow)
