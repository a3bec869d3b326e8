"""The ``two-dof`` workflow: the Ono–Yamane 2-DOF contact-slider model (spec §11).

Writes a run record (kind ``two-dof``) with the time history (``history.csv``, ``history.npz``),
statistics over the window ``t >= stats_start_us`` (mean, 3σ, extremes, contact-force peaks),
Welch spectra (``spectra.csv``), PNG plots of the histories and spectra, the disk track (when one
is used), every static equilibrium of the model on a flat disk (``equilibria.csv``, stable and
unstable, both contact branches; :mod:`tfc.dynamics.two_dof_equilibria`) with the one the run
ended in, and ``summary.json``. A pad spacing below zero (the pad inside the disk) during the run
or at the equilibrium it ended in is logged as a warning and reported (``pad_penetration_nm``).
The runner is registered as the ``"two-dof"`` workflow in :data:`tfc.workflows.WORKFLOWS`;
``tfc two-dof WF.toml`` (:mod:`tfc.commands.two_dof`) runs it from the command line.
"""
from __future__ import annotations

import logging
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ..config.two_dof import build_disk, build_track, parse_two_dof_table
from ..dynamics.spectra import welch_spectrum
from ..dynamics.two_dof import OnoYamaneModel
from .base import WORKFLOWS, WorkflowResult

log = logging.getLogger(__name__)


# signal -> (label, SI-to-display factor, dB reference in SI², dB label)
_SPECTRA = {
    "fh_pad": ("pad FH", 1e9, 1e-18, "dB re 1 nm²/Hz"),
    "theta": ("pitch", 1e6, 1e-12, "dB re 1 µrad²/Hz"),
    "f_c": ("contact force", 1e3, 1e-6, "dB re 1 mN²/Hz"),
}


def run_two_dof_workflow(doc: Mapping[str, Any], *, base_dir: str | Path = ".",
                         out_root: str | Path | None = None) -> WorkflowResult:
    """Run a ``workflow = "two-dof"`` document and write its run record."""
    from ..io.plot_dynamics import plot_histories, plot_spectra
    from .outputs import write_track_outputs
    from .base import run_record

    setup = parse_two_dof_table(doc.get("two_dof", {}), base_dir)
    config = {"workflow": "two-dof", "two_dof": setup.resolved}
    for key in ("name", "description"):
        if key in doc:
            config[key] = doc[key]
    with run_record("two-dof", config, out_root=out_root) as rec:
        with rec.stage("setup"):
            track, raw_track = build_track(setup.disk)
            disk = build_disk(setup.disk, track)
            model = OnoYamaneModel(setup.params, disk, contact_enabled=setup.contact)
            y0 = model.initial_state_vector(setup.initial_fh, setup.initial_pitch, setup.initial_vz)
        with rec.stage("solve"):
            res = model.integrate(y0, setup.duration, setup.step, setup.output_every, setup.energy_mode)
        check = {}
        if setup.check_step > 0:
            with rec.stage("step-check"):
                ratio = int(round(setup.step / setup.check_step))
                fine = model.integrate(y0, setup.duration, setup.check_step,
                                       setup.output_every * ratio, setup.energy_mode)
                n = min(fine.t.size, res.t.size)
                dfh = np.abs(fine.fh_pad[:n] - res.fh_pad[:n])
                dth = np.abs(fine.theta[:n] - res.theta[:n])
                check = {"check_step_ns": setup.check_step * 1e9,
                         "check_max_dfh_nm": float(dfh.max()) * 1e9,
                         "check_max_dpitch_urad": float(dth.max()) * 1e6,
                         "check_touch_downs": fine.summary()["touch_downs"]}
        with rec.stage("outputs"):
            stats = res.summary(setup.stats_start)
            names, data = res.columns()
            rec.write_csv("history.csv", names, data)
            rec.write_npz("history.npz", t_s=res.t, z_g_m=res.z_g, pitch_rad=res.theta,
                          vz_m_s=res.vz, vpitch_rad_s=res.vtheta, fh_pad_m=res.fh_pad,
                          s_front_m=res.s_front, s_rear_m=res.s_rear, disk_pad_m=res.disk_pad,
                          f_cr_N=res.f_cr, f_m_N=res.f_m, state=res.state, energy_J=res.energy)
            if res.transitions:
                rec.write_csv("transitions.csv", ["t_us", "from", "to", "d_nm"],
                              [[t * 1e6, a, b, d * 1e9] for t, a, b, d in res.transitions])
            sel = res.t >= setup.stats_start
            fs = 1.0 / (setup.step * setup.output_every)
            spectra, spec_cols, peaks = {}, None, {}
            if np.count_nonzero(sel) >= 16:
                cols, header = [], []
                for key, (label, _, ref, dbl) in _SPECTRA.items():
                    sig = getattr(res, key)[sel]
                    if not np.ptp(sig) > 0.0:
                        log.info("%s is constant over the statistics window; no spectrum", label)
                        continue
                    sp = welch_spectrum(sig, fs, nperseg=setup.spectrum_nperseg or None)
                    db = sp.db(ref)
                    spectra[f"{label} ({dbl})"] = (sp.f * 1e-3, db)
                    if spec_cols is None:
                        spec_cols = sp.f * 1e-3
                        header.append("f_kHz")
                        cols.append(spec_cols)
                    tag = dbl.replace("dB re 1 ", "").replace("²/Hz", "2_Hz").replace("µ", "u")
                    header.append(f"{key}_psd_dB_re_{tag}")
                    cols.append(db)
                    k = int(np.argmax(sp.psd[1:]) + 1) if sp.f.size > 1 else 0
                    peaks[f"{key}_peak_frequency_kHz"] = float(sp.f[k]) * 1e-3
                rec.write_csv("spectra.csv", header, np.column_stack(cols))
            t_us = res.t * 1e6
            d_s, d_e = setup.params.contact.d_s * 1e9, setup.params.contact.d_e * 1e9
            fig = plot_histories(t_us, {
                "pad FH (nm)": res.fh_pad * 1e9,
                "pitch (µrad)": res.theta * 1e6,
                "contact force (mN)": res.f_c * 1e3,
                "energy (nJ)": res.energy * 1e9,
            }, title="Ono–Yamane 2-DOF", window_start_us=setup.stats_start * 1e6,
                marks={"pad FH (nm)": [(d_s, "d_s"), (d_e, "d_e")]})
            rec.save_figure("history.png", fig)
            if np.count_nonzero(sel) >= 2:
                rec.save_figure("history_window.png", plot_histories(t_us[sel], {
                    "pad FH (nm)": res.fh_pad[sel] * 1e9,
                    "pitch (µrad)": res.theta[sel] * 1e6,
                    "contact force (mN)": res.f_c[sel] * 1e3,
                }, title=f"statistics window t >= {setup.stats_start * 1e6:.4g} µs",
                    marks={"pad FH (nm)": [(d_s, "d_s"), (d_e, "d_e")]}))
            if spectra:
                rec.save_figure("spectra.png", plot_spectra(spectra, title="Welch spectra (Hann)"))
            track_info = write_track_outputs(rec, track, raw_track) if track is not None else {}
            eq_info = _equilibria_outputs(rec, setup, res)
            summary = {"statistics": stats, **peaks, **check, "disk": disk.describe(), **track_info,
                       "equilibria": eq_info, "parameters": setup.params.summary()}
            rec.write_json("summary.json", summary)
        headline = {k: stats[k] for k in ("fh_pad_mean_nm", "fh_pad_3sigma_nm", "fh_pad_min_nm",
                                          "pitch_mean_urad", "contact_force_mean_mN",
                                          "contact_force_peak_mN", "touch_downs", "take_offs",
                                          "stats_start_us", "energy_final_J")}
        headline.update(peaks)
        headline.update(check)
        headline.update({"equilibria": len(eq_info["list"]), "equilibria_list": eq_info["list"],
                         "final_equilibrium_index": eq_info["final_index"],
                         "final_equilibrium": eq_info["final"], "pad_penetration_nm": eq_info["pad_penetration_nm"]})
    return WorkflowResult(rec.path, headline)


def _equilibria_outputs(rec, setup, res) -> dict:
    """Every static equilibrium (flat disk), the one the run ended in, pad-penetration warnings.

    The end state is the mean pad FH and pitch over the statistics window on the final branch; the
    equilibrium nearest to it (1 nm ~ 1 µrad) is the one the run ended in (with waviness the run
    oscillates about it).
    """
    from ..dynamics.two_dof_equilibria import DEFAULT_FH_RANGE, DEFAULT_PITCH_SPAN, find_equilibria, \
        nearest_equilibrium

    eqs = find_equilibria(setup.params, contact_enabled=setup.contact, fh_range=setup.equilibrium_fh_range,
                          pitch_range=setup.equilibrium_pitch_range)
    rows = [e.summary() for e in eqs]
    cols = ["fh_pad_nm", "pitch_urad", "z_g_nm", "branch", "stable", "s_front_nm", "s_rear_nm",
            "contact_force_mN", "real_contact_force_mN", "meniscus_force_mN", "penetration_nm",
            "max_eigenvalue_real_per_s"]
    rec.write_csv("equilibria.csv", cols, [[r[c] if not isinstance(r[c], bool) else int(r[c]) for c in cols]
                                           for r in rows])
    sel = res.t >= setup.stats_start
    fh_end = float(np.mean(res.fh_pad[sel]))
    th_end = float(np.mean(res.theta[sel]))
    k, dist = nearest_equilibrium(eqs, fh_end, th_end, int(res.state[-1]))
    final = rows[k] if k >= 0 else None
    pen_run = max(0.0, -float(np.min(res.fh_pad)))
    pen = max(pen_run, final["penetration_nm"] * 1e-9 if final else 0.0)
    if pen > 0.0:
        log.warning("the contact pad penetrates the disk by %.4g nm (minimum pad spacing %.4g nm during the "
                    "run%s): the contact law of spec §11.5 is a spring into the disk, outside the "
                    "model's physical range", pen * 1e9, float(np.min(res.fh_pad)) * 1e9,
                    f"; equilibrium reached at pad FH {final['fh_pad_nm']:.4g} nm" if final else "")
    others = [r for j, r in enumerate(rows) if j != k]
    if final is not None:
        log.info("the run ended at equilibrium %d (pad FH %.4g nm, pitch %.4g µrad, %s, %s; distance %.3g); "
                 "%d other equilibria: %s", k, final["fh_pad_nm"], final["pitch_urad"], final["branch"],
                 "stable" if final["stable"] else "unstable", dist, len(others),
                 "; ".join(f"{r['fh_pad_nm']:.4g} nm / {r['pitch_urad']:.4g} µrad ({r['branch']}, "
                           f"{'stable' if r['stable'] else 'unstable'})" for r in others) or "none")
    return {"list": rows, "final_index": k, "final": final, "end_state_fh_pad_nm": fh_end * 1e9,
            "end_state_pitch_urad": th_end * 1e6, "distance_nm_urad": dist if k >= 0 else None,
            "pad_penetration_nm": pen * 1e9, "scan": {
                "disk": "flat",
                "fh_range_nm": [x * 1e9 for x in setup.equilibrium_fh_range] if setup.equilibrium_fh_range
                else [(setup.params.fh0 + d) * 1e9 for d in DEFAULT_FH_RANGE],
                "pitch_range_urad": [x * 1e6 for x in setup.equilibrium_pitch_range]
                if setup.equilibrium_pitch_range else [(setup.params.theta0 + d) * 1e6
                                                       for d in (-DEFAULT_PITCH_SPAN, DEFAULT_PITCH_SPAN)]}}


# summary and citation: tfc.workflows.builtin.BUILTIN_WORKFLOWS (listed without importing this module)
WORKFLOWS.add("two-dof", run_two_dof_workflow)
