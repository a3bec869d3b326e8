"""``tfc dynamics WF.toml``: partial-contact slider dynamics fed by protrusion profiles (spec §8.4, §9).

Steps (spec §8.4): the protrusion of the ``[dynamics.protrusion]`` source (none, an NPZ from
``tfc export-protrusion``, or a heater power through the static coupled loop
:class:`tfc.coupling.loop.CoupledTFC`) is frozen on the ABS (spec §8.3); the static flying attitude
with it on a flat disk is the initial state; then the coupled 3-DOF (or 6-DOF) run
(:class:`tfc.dynamics.coupled.CoupledSlider`) flies over the (moving) disk track with contact,
adhesion, friction and air shear. The run record (kind ``dynamics``) holds ``history.csv`` /
``history.npz`` (time histories), ``spectra.csv`` (Welch spectra over the statistics window),
``history.png``, ``spectra.png``, ``track.png`` and ``track_spectrum.csv`` (track disks: raw and
burnished profiles and their PSDs), ``final_fields.npz`` and ``summary.json`` (statistics: mean,
3σ, extremes of the transducer FH, minimum spacing, pitch, roll and the contact/friction forces
over ``t >= stats_start_us``; spectral peaks; the track RMS; the air-bearing modes; timings).
``--json`` prints one object (run directory + headline). The runner is registered as the
``"dynamics"`` workflow in :data:`tfc.workflows.WORKFLOWS`.
"""
from __future__ import annotations

import argparse
import logging
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ..dynamics.run_config import build_interface, parse_dynamics_table
from ..dynamics.spectra import series_statistics, welch_spectrum
from ..errors import ConfigError, InputFileError, Problem
from ..workflows.base import WORKFLOWS, WorkflowResult

log = logging.getLogger(__name__)

NAME = "dynamics"
HELP = "partial-contact slider dynamics with thermal protrusion from a workflow TOML (spec §8.4, §9)"

# history key -> (label, display factor, dB reference in SI², tag)
_SPECTRA = {
    "fh_transducer": ("transducer FH", 1e9, 1e-18, "nm2_Hz"),
    "pitch": ("pitch", 1e6, 1e-12, "urad2_Hz"),
    "roll": ("roll", 1e6, 1e-12, "urad2_Hz"),
    "contact_force": ("contact force", 1e3, 1e-6, "mN2_Hz"),
    "shear_x": ("shear x", 1e3, 1e-6, "mN2_Hz"),
    "shear_y": ("shear y", 1e3, 1e-6, "mN2_Hz"),
}
_STATS = {"fh_transducer": ("nm", 1e9), "min_spacing": ("nm", 1e9), "min_gap": ("nm", 1e9),
          "pitch": ("urad", 1e6), "roll": ("urad", 1e6), "contact_force": ("mN", 1e3),
          "adhesion_force": ("mN", 1e3), "friction_x": ("mN", 1e3), "friction_y": ("mN", 1e3),
          "shear_x": ("mN", 1e3), "shear_y": ("mN", 1e3), "offtrack": ("nm", 1e9), "downtrack": ("nm", 1e9)}


def add_arguments(p: argparse.ArgumentParser) -> None:
    from ._workflow import add_workflow_arguments

    add_workflow_arguments(p)


def run(args: argparse.Namespace) -> int:
    from ._workflow import run_workflow_command

    return run_workflow_command(args, NAME, _print)


def _print(result) -> None:
    h = result.headline
    print(f"dynamics run: {result.run_dir}")
    print(f"  transducer FH mean {h['fh_transducer_mean_nm']:.4g} nm, 3σ {h['fh_transducer_3sigma_nm']:.4g} nm,"
          f" min spacing {h['min_spacing_min_nm']:.4g} nm (t >= {h['stats_start_us']:.4g} µs)")
    print(f"  contact force mean {h['contact_force_mean_mN']:.4g} mN, peak {h['contact_force_max_mN']:.4g} mN;"
          f" {h['steps']} steps at {h['steps_per_s']:.3g} steps/s")


def load_protrusion_npz(path: str | Path, grid) -> tuple[np.ndarray, dict]:
    """The ``tfc export-protrusion`` NPZ interpolated onto ``grid`` (m, toward the disk)."""
    path = Path(path)
    try:
        data = np.load(path)
    except (OSError, ValueError) as exc:
        raise InputFileError(str(path), None, f"cannot read the protrusion NPZ: {exc}") from None
    need = ("grid_x_m", "grid_y_m", "protrusion_m")
    missing = [k for k in need if k not in data.files]
    if missing:
        raise InputFileError(str(path), None, f"missing arrays {missing}; expected {list(need)} "
                                              f"(written by tfc export-protrusion)")
    gx, gy, prot = (np.asarray(data[k], float) for k in need)
    if prot.shape != (gx.size, gy.size) or not np.all(np.isfinite(prot)):
        raise InputFileError(str(path), None, f"protrusion_m must be finite with shape (len(grid_x_m), "
                                              f"len(grid_y_m)) = {(gx.size, gy.size)}, got {prot.shape}")
    from ..geometry.grid import ABSGrid

    src = ABSGrid(gx, gy)
    X, Y = grid.mesh()
    inside = (X >= gx[0]) & (X <= gx[-1]) & (Y >= gy[0]) & (Y <= gy[-1])
    out = np.where(inside, src.interpolate(prot, X, Y), 0.0)
    if "slider_length_m" in data.files and abs(float(data["slider_length_m"]) - grid.length) > 1e-9:
        log.warning("protrusion NPZ slider length %.4g mm differs from the case's %.4g mm",
                    float(data["slider_length_m"]) * 1e3, grid.length * 1e3)
    info = {"npz_file": str(path), "peak_protrusion_nm": float(out.max()) * 1e9}
    if "power_W" in data.files:
        info["power_mW"] = float(data["power_W"]) * 1e3
    return out, info


def _static_solver(pb, grid, slip):
    """Static solver of the reference attitude: contact-aware with the case's interface when it has
    contact or adhesion (the same one the coupled TFC loop uses), else the plain air bearing."""
    from ..airbearing.setup import interface_active
    from ..airbearing.steady import StaticAirBearing

    if interface_active(pb.interface):
        from ..airbearing.interface_static import ContactAwareAirBearing
        return ContactAwareAirBearing(pb.slider, grid, pb.conditions, slip, interface=pb.interface)
    return StaticAirBearing(pb.slider, grid, pb.conditions, slip)


def build_run(doc: Mapping[str, Any], base_dir: str | Path = "."):
    """Case, setup, coupled model and reference static solution of a dynamics workflow document.

    Returns ``(case, setup, slider, static_result, extras)``; used by the runner and the benchmark.
    """
    from ..airbearing.conditions import Attitude, OperatingConditions
    from ..airbearing.setup import make_grid, static_problem_from_case
    from ..config import load_case
    from ..dynamics.config import build_track
    from ..dynamics.coupled import CoupledSlider, dynamic_suspension
    from ..dynamics.newmark import NewmarkParameters
    from ..dynamics.slider_eom import SliderBody

    base_dir = Path(base_dir)
    src = doc.get("case")
    if not isinstance(src, str) or not src:
        raise ConfigError([Problem("case", "a case (builtin:NAME or a path) is required", src)])
    if not src.startswith("builtin:") and not Path(src).is_absolute():
        src = str(base_dir / src)
    case = load_case(src, overrides=doc.get("overrides") or None)
    cond = OperatingConditions.from_case(case)
    setup = parse_dynamics_table(doc.get("dynamics", {}), base_dir, disk_speed=cond.speed)
    pb = static_problem_from_case(case)
    slip = setup.slip_model or pb.slip_model
    extras: dict[str, Any] = {}
    # one grid per case (issue 17.4): the [dynamics] table sizes its own (fixed, graded or uniform)
    # grid, the transient Reynolds and contact grid; when it differs from the case's, say so and record both
    case_grid = {"grid": f"{pb.nx}x{pb.ny}", "grid_kind": pb.grid_kind}
    # with a heater power the coupled loop makes the grid (CoupledTFC: the case's kind at the dynamics size)
    dyn_grid = {"grid": f"{setup.grid_nx}x{setup.grid_ny}",
                "grid_kind": pb.grid_kind if setup.protrusion["source"] == "power" else setup.grid_kind}
    extras["grids"] = {"dynamics": dyn_grid, "case": case_grid}
    if dyn_grid != case_grid:
        log.warning("dynamics flies on a %s %s grid ([dynamics] grid_nx/grid_ny/grid_kind), not on the case's "
                    "%s %s grid ([solver]); the static reference below is solved on the dynamics grid",
                    dyn_grid["grid"], dyn_grid["grid_kind"], case_grid["grid"], case_grid["grid_kind"])
    prot = None
    if setup.protrusion["source"] == "power":
        from ..coupling.loop import CoupledTFC

        tfc = CoupledTFC(case, grid=(setup.grid_nx, setup.grid_ny))
        point = tfc.equilibrium(setup.protrusion["power"])
        ab, res, prot = tfc.airbearing, point.static, point.protrusion
        extras["thermal"] = point.summary()
        if ab.slip_model_name != slip:
            ab = _static_solver(pb, ab.grid, slip)
            res = ab.solve_attitude(pb.suspension, Attitude(res.fh, res.pitch, res.roll), prot, res.pressure,
                                    tol=pb.tolerance, max_iterations=pb.max_iterations)
    else:
        grid = make_grid(pb.slider, setup.grid_nx, setup.grid_ny, setup.grid_kind)
        ab = _static_solver(pb, grid, slip)
        if setup.protrusion["source"] == "npz":
            prot, extras["protrusion"] = load_protrusion_npz(setup.protrusion["npz_file"], grid)
        res0 = ab.solve_attitude(pb.suspension, pb.initial, None, tol=pb.tolerance,
                                 max_iterations=pb.max_iterations)
        res = res0
        if prot is not None:
            res = ab.solve_attitude(pb.suspension, Attitude(res0.fh, res0.pitch, res0.roll), prot,
                                    res0.pressure, tol=pb.tolerance, max_iterations=pb.max_iterations)
    s = case.slider
    body = SliderBody.from_box(s.length, s.width, s.thickness, setup.body.get("density"))
    over = {k: v for k, v in setup.body.items() if k != "density"}
    if over:
        from dataclasses import replace

        body = replace(body, **over)
    springs = dict(setup.springs)
    if setup.dof == 3:
        springs = {k: v for k, v in springs.items() if k in ("k_z", "c_z", "k_pitch", "c_pitch", "k_roll", "c_roll")}
    susp = dynamic_suspension(pb.suspension, **springs)
    track, raw = build_track(setup.disk) if setup.disk["kind"] != "flat" else (None, None)
    atol = [setup.tol_z, setup.tol_angle, setup.tol_angle, setup.tol_z, setup.tol_z, setup.tol_angle][: setup.dof]
    nm = NewmarkParameters(beta=setup.beta, gamma=setup.gamma, solver="quasi-newton", rtol=1e-12, atol=atol,
                           max_iter=setup.max_iterations, max_halvings=setup.max_halvings)
    model = build_interface(setup.interface, pb.interface)
    slider = CoupledSlider(ab, body, susp, pb.suspension, model, ndof=setup.dof, protrusion=prot, track=track,
                           track_mode=setup.disk.get("mode", "moving"), xi0=setup.disk.get("xi0", 0.0) or 0.0,
                           reynolds={"scheme": setup.reynolds_scheme, "tol": setup.reynolds_tol,
                                     "h_floor": setup.air_floor}, newmark=nm, tangent=setup.tangent)
    slider.reference_from_static(res)
    extras["track"], extras["track_raw"] = track, raw
    return case, setup, slider, res, extras


def run_dynamics_workflow(doc: Mapping[str, Any], *, base_dir: str | Path = ".",
                          out_root: str | Path | None = None) -> WorkflowResult:
    """Run a ``workflow = "dynamics"`` document and write its run record."""
    from ..io.plot_dynamics import plot_histories, plot_spectra
    from ..io.records import RunRecord

    # validate everything that needs no solve before the record is created
    from ..airbearing.conditions import OperatingConditions
    from ..config import load_case

    src = doc.get("case")
    if isinstance(src, str) and src:
        csrc = src if src.startswith("builtin:") or Path(src).is_absolute() else str(Path(base_dir) / src)
        case0 = load_case(csrc, overrides=doc.get("overrides") or None)
        pre = parse_dynamics_table(doc.get("dynamics", {}), base_dir,
                                   disk_speed=OperatingConditions.from_case(case0).speed)
        resolved_case = case0.resolved()
    else:
        raise ConfigError([Problem("case", "a case (builtin:NAME or a path) is required", src)])
    config = {"workflow": "dynamics", "case": src, "dynamics": pre.resolved, "resolved_case": resolved_case}
    for key in ("name", "description", "overrides"):
        if key in doc:
            config[key] = doc[key]
    with RunRecord.create("dynamics", config, out_root=out_root) as rec:
        with rec.stage("setup"):
            case, setup, slider, res, extras = build_run(doc, base_dir)
            q0 = np.zeros(setup.dof)
            q0[:3] = setup.perturbation
            v0 = np.zeros(setup.dof)
            v0[0] = -setup.vz          # initial_vz_mm_s > 0: toward the disk (spacing decreasing)
        with rec.stage("modes"):
            extras["air_bearing_modes"] = _air_bearing_modes(slider)
        with rec.stage("solve"):
            out = slider.run(setup.duration, setup.step, perturbation=q0, velocity=v0,
                             output_every=setup.output_every, heat_map_start=setup.stats_start)
        with rec.stage("outputs"):
            headline = _write_outputs(rec, setup, slider, res, out, extras, plot_histories, plot_spectra)
    return WorkflowResult(rec.path, headline)


def _write_outputs(rec, setup, slider, res, out, extras, plot_histories, plot_spectra) -> dict:
    from ..dynamics.coupled import HISTORY_FIELDS
    from ._workflow import write_track_outputs

    h = out.history
    names, cols = [], []
    for key, arr in h.items():
        unit, f = HISTORY_FIELDS.get(key, ("", 1.0))
        names.append(f"{key}_{unit}" if key != "t" else "t_us")
        cols.append(np.asarray(arr, float) * f)
    rec.write_csv("history.csv", names, np.column_stack(cols))
    si = {"nm": "m", "urad": "rad", "mN": "N", "us": "s", "count": "count", "pJ": "J", "mW": "W"}
    rec.write_npz("history.npz", **{f"{k}_{si[HISTORY_FIELDS.get(k, ('count', 1))[0]]}": np.asarray(v)
                                    for k, v in h.items()})
    g = slider.grid
    rec.write_npz("final_fields.npz", grid_x_m=g.x, grid_y_m=g.y, pressure_Pa=out.p_final,
                  protrusion_m=np.zeros(g.shape) if slider.protrusion is None else slider.protrusion,
                  contact_pressure_Pa=(out.interface.p_elastic + out.interface.p_asperity)
                  if out.interface is not None else np.zeros(g.shape),
                  friction_heat_flux_W_m2=out.friction_heat_flux if out.friction_heat_flux is not None
                  else np.zeros(g.shape))
    t = h["t"]
    stats = {}
    for key, (unit, f) in _STATS.items():
        if key not in h:
            continue
        s = series_statistics(t, h[key], setup.stats_start)
        for k in ("mean", "three_sigma", "min", "max", "peak_to_peak"):
            stats[f"{key}_{'3sigma' if k == 'three_sigma' else k}_{unit}"] = s[k] * f
    sel = t >= setup.stats_start
    fs = 1.0 / (setup.step * setup.output_every)
    spectra, peaks = {}, {}
    if np.count_nonzero(sel) >= 16:
        header, cols = [], []
        for key, (label, f, ref, tag) in _SPECTRA.items():
            sig = h[key][sel]
            if not np.ptp(sig) > 0.0:
                continue
            sp = welch_spectrum(sig, fs, nperseg=setup.spectrum_nperseg or None)
            db = sp.db(ref)
            if not header:
                header.append("f_kHz")
                cols.append(sp.f * 1e-3)
            header.append(f"{key}_psd_dB_re_{tag}")
            cols.append(db)
            spectra[f"{label} (dB re 1 {tag.replace('2_Hz', '²/Hz')})"] = (sp.f * 1e-3, db)
            k = int(np.argmax(sp.psd[1:]) + 1) if sp.f.size > 1 else 0
            peaks[f"{key}_peak_frequency_kHz"] = float(sp.f[k]) * 1e-3
        if header:
            rec.write_csv("spectra.csv", header, np.column_stack(cols))
    t_us = t * 1e6
    series = {"transducer FH (nm)": h["fh_transducer"] * 1e9, "min spacing (nm)": h["min_spacing"] * 1e9,
              "pitch (µrad)": h["pitch"] * 1e6, "roll (µrad)": h["roll"] * 1e6,
              "contact force (mN)": h["contact_force"] * 1e3, "friction x (mN)": h["friction_x"] * 1e3}
    if slider.ndof == 6:
        series["off-track (nm)"] = h["offtrack"] * 1e9
        series["down-track (nm)"] = h["downtrack"] * 1e9
    rec.save_figure("history.png", plot_histories(t_us, series, title="coupled partial-contact dynamics",
                                                  window_start_us=setup.stats_start * 1e6))
    if spectra:
        rec.save_figure("spectra.png", plot_spectra(spectra, title="Welch spectra (Hann)"))
    track = extras.get("track")
    info: dict[str, Any] = write_track_outputs(rec, track, extras.get("track_raw")) if track is not None else {}
    run_summary = out.summary()
    summary = {"statistics": stats, "stats_start_us": setup.stats_start * 1e6, **peaks, "run": run_summary,
               "static": {"fh_nm": res.fh * 1e9, "transducer_fh_nm": (res.poi_fh[0] if res.poi_fh else res.fh) * 1e9,
                          "pitch_urad": res.pitch * 1e6, "roll_urad": res.roll * 1e6,
                          "min_spacing_nm": res.min_spacing * 1e9},
               "air_bearing_modes": extras.get("air_bearing_modes"),
               "quasi_static_modes": slider.modes().summary(), "body": slider.body.summary(),
               "suspension": slider.suspension.summary(),
               "interface": slider.interface_model.summary() if slider.interface_model is not None else None,
               **info, **{k: v for k, v in extras.items() if k in ("thermal", "protrusion", "grids")}}
    rec.write_json("summary.json", summary)
    headline = {k: stats[k] for k in ("fh_transducer_mean_nm", "fh_transducer_3sigma_nm", "fh_transducer_min_nm",
                                      "min_spacing_min_nm", "pitch_mean_urad", "roll_mean_urad",
                                      "contact_force_mean_mN", "contact_force_max_mN", "friction_x_max_mN")}
    headline.update({"stats_start_us": setup.stats_start * 1e6, "steps": run_summary["steps"],
                     "steps_per_s": run_summary["steps_per_s"], "wall_s": run_summary["wall_s"]})
    im = slider.interface_model
    if im is not None and im.surface is not None:
        # asperity contact acts below the glide height (spec §2.7): the run is in intermittent
        # contact when its minimum spacing falls below it and the mean contact force is > 0
        headline["glide_height_nm"] = im.surface.glide_height * 1e9
    headline.update(peaks)
    return headline


if "dynamics" not in WORKFLOWS:
    WORKFLOWS.add("dynamics", run_dynamics_workflow, summary=HELP,
                  citation="spec §8.4, §9 (coupled partial-contact slider dynamics)")


def _air_bearing_modes(slider) -> dict:
    """Air-bearing modes of the slider on its compressible film about the static attitude
    (:meth:`CoupledSlider.film_modes`), with the participation of each; the quasi-static
    analysis beside it in the summary is valid only far below the film's relaxation rate."""
    from scipy.sparse.linalg import ArpackError

    log.info("air-bearing modes (film eigen-analysis) ...")
    try:
        fm = slider.film_modes()
    except (ArpackError, np.linalg.LinAlgError, RuntimeError) as exc:   # diagnostics only: the run goes on
        log.warning("air-bearing modes not available: %s", exc)
        return {"modes": [], "error": str(exc)}
    out = fm.summary()
    for m, part in zip(out["modes"], fm.participation):
        m["participation"] = float(part)
    for f, z in zip(fm.frequencies_hz, fm.damping_ratios):
        if z < 0.0:
            log.warning("air-bearing mode at %.1f kHz is linearly unstable (damping ratio %.4f): the "
                        "flying state is self-excited at this grid", f * 1e-3, z)
    return out
