"""Plots of the heater-response workflow: histories vs time and the frequency response.

``matplotlib.figure.Figure`` directly (no pyplot); save with ``RunRecord.save_figure``.
"""
from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure

__all__ = ["response_figure", "frequency_response_figure"]


def response_figure(hist: np.ndarray, stored: Sequence[Mapping[str, Any]], headline: Mapping[str, Any]) -> Figure:
    """Power, temperatures, protrusion (with the 63/90/99 % times) and FH vs time (log time axis).

    ``hist`` columns: time_ms, power_mW, transducer_C, heater_C, protrusion_nm (history.csv).
    """
    pulses = headline.get("mode") == "pulse-train"   # linear time axis; a step's on a log axis
    k0 = 0 if pulses else 1   # the initial state at t = 0 has no place on a log axis
    t = hist[k0:, 0]
    has_fh = bool(stored) and "fh_transducer_nm" in stored[0]
    n = 4 if has_fh else 3
    fig = Figure(figsize=(8.0, 2.0 * n + 0.8))
    axes = fig.subplots(n, 1, sharex=True)
    axes[0].step(t, hist[k0:, 1], where="pre", lw=1.0, color="k")
    axes[0].set_ylabel("heater power (mW)")
    axes[1].plot(t, hist[k0:, 3], lw=1.0, label="heater (mean)")
    axes[1].plot(t, hist[k0:, 2], lw=1.0, label="transducer (ABS)")
    axes[1].set_ylabel("temperature (°C)")
    axes[1].legend(fontsize=8, loc="best")
    axes[2].plot(t, hist[k0:, 4], lw=1.0, label="every step")
    ts = np.array([r["time_ms"] for r in stored])
    ps = np.array([r["protrusion_nm"] for r in stored])
    show = ts >= 0 if pulses else ts > 0
    axes[2].plot(ts[show], ps[show], "o", ms=3, label="store times")
    for key, style in (("t63_ms", ":"), ("t90_ms", "--"), ("t99_ms", "-.")):
        v = headline.get(key)
        if v:
            axes[2].axvline(v, color="0.4", ls=style, lw=0.8, label=f"{key[1:3]} %: {v:.3g} ms")
    axes[2].set_ylabel("transducer protrusion (nm)")
    axes[2].legend(fontsize=8, loc="best")
    if has_fh:
        fh = np.array([r["fh_transducer_nm"] for r in stored])
        axes[3].plot(ts[show], fh[show], "o-", ms=3, lw=1.0)
        axes[3].set_ylabel("transducer FH (nm)")
    for ax in axes:
        if not pulses:
            ax.set_xscale("log")
        ax.grid(True, which="both", alpha=0.3)
    axes[-1].set_xlabel("time (ms)")
    title = f"heater response ({headline.get('mode')}, {headline.get('scheme')}, ABS load {headline.get('coupling')})"
    axes[0].set_title(title, fontsize=10)
    fig.tight_layout()
    return fig


def frequency_response_figure(f_Hz: np.ndarray, G: np.ndarray, sine_rows: Sequence[Mapping[str, Any]],
                              headline: Mapping[str, Any]) -> Figure:
    """Bode plot of the transducer protrusion per mW: from the step (line) and the sine runs
    (markers), with the −3 dB bandwidth."""
    fig = Figure(figsize=(7.0, 5.5))
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    fk = np.asarray(f_Hz) * 1e-3
    ax1.loglog(fk, np.abs(G), lw=1.2, label="from the step response")
    ax2.semilogx(fk, np.degrees(np.angle(G)), lw=1.2)
    if sine_rows:
        sf = [r["f_kHz"] for r in sine_rows]
        ax1.loglog(sf, [r["gain_nm_per_mW"] for r in sine_rows], "o", label="sine runs")
        ax2.semilogx(sf, [r["phase_deg"] for r in sine_rows], "o")
    bw = headline.get("bandwidth_3db_kHz")
    g0 = headline.get("dc_gain_nm_per_mW")
    if g0:
        ax1.axhline(abs(g0) / np.sqrt(2), color="0.5", ls=":", lw=0.8)
    if bw:
        for ax in (ax1, ax2):
            ax.axvline(bw, color="0.4", ls="--", lw=0.8)
        ax1.text(bw, abs(g0) / np.sqrt(2) if g0 else np.abs(G).max(), f"  −3 dB: {bw:.3g} kHz", fontsize=8,
                 va="bottom")
    ax1.set_ylabel("gain (nm/mW)")
    ax2.set_ylabel("phase (deg)")
    ax2.set_xlabel("frequency (kHz)")
    ax1.legend(fontsize=8)
    for ax in (ax1, ax2):
        ax.grid(True, which="both", alpha=0.3)
    ax1.set_title("transducer protrusion per heater mW", fontsize=10)
    fig.tight_layout()
    return fig
