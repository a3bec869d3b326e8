"""Figures of the dynamic touch-down workflow: observables vs heater power with the static and
dynamic touch-down powers marked, and a waterfall of the slider-velocity spectra."""
from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure

#: panels of :func:`observables_figure`: (title with unit, [(column, label, style), ...])
PANELS = (
    ("transducer spacing (nm)", [("static_fh_transducer_nm", "static", "k--"),
                                 ("fh_transducer_mean_nm", "dynamic mean", "o-"),
                                 ("min_spacing_mean_nm", "min spacing, mean", "s-")]),
    ("3σ modulation (nm)", [("fh_transducer_3sigma_nm", "transducer FH", "o-"),
                            ("min_spacing_3sigma_nm", "min spacing", "s-")]),
    ("pitch / roll 3σ (µrad)", [("pitch_3sigma_urad", "pitch", "o-"), ("roll_3sigma_urad", "roll", "s-")]),
    ("contact force (mN)", [("contact_force_mean_mN", "mean", "o-"), ("contact_force_peak_mN", "peak", "s--"),
                            ("static_track_contact_force_mN", "static, track (rigid)", "C0:"),
                            ("static_flat_contact_force_mN", "static, flat", "C0-.")]),
    ("friction / adhesion (mN)", [("friction_force_mean_mN", "friction, mean", "o-"),
                                  ("adhesion_force_mean_mN", "adhesion, mean", "s-")]),
    ("time in contact (–)", [("contact_time_fraction", "fraction", "o-")]),
    ("AE band energy (dB re 1 (mm/s)²)", [("ae_band_energy_dB", "band-passed velocity", "o-")]),
    ("friction heat (mW)", [("friction_heat_mean_mW", "mean", "o-")]),
    ("air-bearing modes: smallest damping ratio (–)", [("min_damping_ratio", "min damping ratio", "o-")]),
)


def observables_figure(rows: Sequence[Mapping[str, Any]], summary: Mapping[str, Any]) -> Figure:
    """A 3×3 grid of the per-power observables; the static (dashed grey) and dynamic (red)
    touch-down powers drawn in every panel, and the static onsets of the dynamics' interface law
    (blue: under the track dotted, flat disk dash-dotted; docs/dynamic_touchdown.md §4.1)."""
    P = np.array([r["power_mW"] for r in rows], float)
    fig = Figure(figsize=(12.0, 9.0))
    axes = fig.subplots(3, 3, sharex=True).ravel()
    ps, pd = summary.get("static_touchdown_power_mW"), summary.get("dynamic_touchdown_power_mW")
    for ax, (title, series) in zip(axes, PANELS):
        handles = []
        for col, label, style in series:
            y = np.array([np.nan if r.get(col) is None else float(r[col]) for r in rows])
            if np.any(np.isfinite(y)):
                handles += ax.plot(P, y, style, ms=4, lw=1.0, label=label)
        if ps is not None:
            ax.axvline(ps, color="0.4", ls="--", lw=1.0,
                       label=f"static TD {ps:.1f} mW ({summary.get('static_criterion')})")
        if pd is not None:
            ax.axvline(pd, color="C3", lw=1.2,
                       label=f"dynamic TD {pd:.1f} mW ({summary.get('dynamic_touchdown_reported_by')})")
        refs = summary.get("static_references") or {}
        for key, style, name in (("track_onset_mW", ":", "static onset, track"),
                                 ("flat_disk_onset_mW", "-.", "static onset, flat")):
            if refs.get(key) is not None:
                ax.axvline(refs[key], color="C0", ls=style, lw=1.0, label=f"{name} {refs[key]:.1f} mW")
        back = (summary.get("backoff") or {}).get("power_mW")
        if back is not None and ax is axes[0]:
            ax.axvline(back, color="C2", ls=":", lw=1.2, label=f"backoff {back:.1f} mW")
        ax.set_title(title, fontsize=9)
        if len(handles) > 1 and ax is not axes[0]:
            ax.legend(handles=handles, fontsize=7)
        ax.grid(True, alpha=0.3)
        ax.tick_params(labelsize=8)
    axes[0].legend(fontsize=7)   # the first panel's legend also names the touch-down lines
    for ax in axes[-3:]:
        ax.set_xlabel("heater power (mW)")
    fig.suptitle(f"dynamic touch-down: {summary.get('sim_time_ms'):g} ms simulated per power after "
                 f"{summary.get('settle_time_ms'):g} ms settling", fontsize=11)
    fig.tight_layout()
    return fig


def waterfall_figure(spectra: Mapping[float, Mapping[str, np.ndarray]], band: tuple[float, float] | None,
                     offset_dB: float = 20.0) -> Figure:
    """Welch spectra of the slider's vertical velocity at the transducer, one per power, each
    shifted up by ``offset_dB`` from the previous one (the AE band shaded)."""
    fig = Figure(figsize=(8.0, 6.0))
    ax = fig.add_subplot(1, 1, 1)
    for i, (P, sp) in enumerate(sorted(spectra.items())):
        f = np.asarray(sp["f_Hz"]) * 1e-3
        db = np.asarray(sp["velocity_psd_dB_re_mm2_s2_Hz"])
        k = f > 0
        ax.plot(f[k], db[k] + i * offset_dB, lw=0.9, label=f"{P:g} mW")
        ax.text(f[k][-1], db[k][-1] + i * offset_dB, f" {P:g} mW", fontsize=7, va="center")
    if band is not None:
        ax.axvspan(band[0] * 1e-3, band[1] * 1e-3, color="C1", alpha=0.12, label="AE band")
    ax.set_xscale("log")
    ax.set_xlabel("frequency (kHz)")
    ax.set_ylabel(f"velocity PSD (dB re 1 (mm/s)²/Hz), +{offset_dB:g} dB per power")
    ax.set_title("slider velocity at the transducer: spectra vs heater power")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    return fig
