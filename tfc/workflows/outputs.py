"""Writers shared by the workflows: per-point fields of the TFC loop (NPZ, CSV, VTU, PNG), curves and
the disk track of the dynamics runs."""
from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..io.abs_fields import abs_mesh

if TYPE_CHECKING:  # matplotlib loads when a figure is drawn: reading the PROTOCOL (tfc check) stays cheap
    from matplotlib.figure import Figure

ZERO_C = 273.15


def point_arrays(point) -> dict[str, Any]:
    """Fields of a coupled equilibrium on the air-bearing grid (SI), the NPZ of a TFC point.

    This is also the protrusion input format of the dynamics runs: ``grid_x_m``, ``grid_y_m``,
    ``protrusion_m`` (the field the air bearing flew on, positive toward the disk),
    ``protrusion_raw_m`` (ABS normal displacement), ``power_W``, ``slider_length_m``,
    ``slider_width_m``.
    """
    g = point.static.grid
    load = point.thermal_load
    return {
        "grid_x_m": np.asarray(g.x), "grid_y_m": np.asarray(g.y),
        "protrusion_m": point.protrusion, "protrusion_raw_m": point.protrusion_raw,
        "pressure_Pa": point.static.pressure, "spacing_m": point.static.spacing,
        "abs_temperature_K": point.abs_temperature, "abs_heat_flux_W_m2": point.abs_heat_flux,
        "htc_W_m2K": np.asarray(load.htc), "surface_source_W_m2": np.asarray(load.surface_source),
        "power_W": np.float64(point.power), "slider_length_m": np.float64(g.length),
        "slider_width_m": np.float64(g.width),
    }


def write_point_fields(rec, point, prefix: str, *, vtu: bool = True, png: bool = True, model=None,
                       heat: str | None = None) -> None:
    """``<prefix>.npz`` (:func:`point_arrays`) and, if asked, ``<prefix>_abs.vtu`` and
    ``<prefix>_abs_maps.png``; with the ``model`` (CoupledTFC) also the report figures
    ``<prefix>_trailing_pad.png`` and ``<prefix>_centreline.png``
    (:func:`tfc.workflows.coupled_outputs.write_report_figures`, ``heat`` names the heat model)."""
    rec.write_npz(f"{prefix}.npz", **point_arrays(point))
    if vtu:
        import meshio

        mesh = abs_mesh(point.static)
        mesh.point_data.update({
            "protrusion_nm": point.protrusion.ravel() * 1e9,
            "abs_temperature_C": point.abs_temperature.ravel() - ZERO_C,
            "abs_heat_flux_W_m2": point.abs_heat_flux.ravel(),
            "htc_W_m2K": np.broadcast_to(point.thermal_load.htc, point.protrusion.shape).ravel(),
        })
        with rec.atomic_path(f"{prefix}_abs.vtu") as tmp:
            meshio.write(str(tmp), mesh, file_format="vtu")
    if png:
        from ..io.plot_body import abs_maps_figure

        g = point.static.grid
        amb = point.body.ambient_temperature
        title = f"{point.power * 1e3:g} mW: transducer FH {point.transducer_fh * 1e9:.2f} nm"
        if model is not None:
            from .coupled_outputs import figure_title

            title = f"{figure_title(model, point, heat)}: transducer FH {point.transducer_fh * 1e9:.2f} nm"
        fig = abs_maps_figure(g, point.abs_temperature - amb, point.abs_heat_flux, point.protrusion * 1e9,
                              window=point.body.window, title=title)
        rec.save_figure(f"{prefix}_abs_maps.png", fig)
        if model is not None:
            from .coupled_outputs import write_report_figures

            write_report_figures(rec, model, point, prefix, heat)


def plot_touchdown_curve(outcome) -> Figure:
    """Transducer FH and minimum spacing against heater power, touch-down marked."""
    rows = outcome.rows()
    P = np.array([r["power_mW"] for r in rows])
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 4.5))
    ax = fig.add_subplot(1, 1, 1)
    ax.plot(P, [r["fh_transducer_nm"] for r in rows], "o-", label="transducer FH")
    ax.plot(P, [r["min_spacing_nm"] for r in rows], "s--", label="minimum spacing")
    ax.axhline(outcome.threshold * 1e9, color="0.5", lw=0.8)
    if outcome.touchdown_power is not None:
        ax.axvline(outcome.touchdown_power * 1e3, color="C3", lw=1.0,
                   label=f"touch-down {outcome.touchdown_power * 1e3:.1f} mW")
    ax.set_xlabel("heater power (mW)")
    ax.set_ylabel("spacing (nm)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    return fig


def write_track_outputs(rec, track, raw=None) -> dict:
    """Record the disk track of a run (spec §10): ``track.png`` (the raw and burnished profiles
    when burnished), ``track_spectrum.csv`` (Welch PSD of each, dB re 1 nm²/Hz against the
    temporal frequency at the track speed) and their summaries (RMS, peaks) for ``summary.json``."""
    from ..io.plot_dynamics import plot_track

    burnished = raw is not None and raw is not track
    tracks = {"raw": raw, "burnished": track} if burnished else {"track": track}
    info = {"track": track.summary()}
    if burnished:
        info["track_raw"] = raw.summary()
    step = max(1, track.n // 20000)
    rec.save_figure("track.png", plot_track(track.xi[::step] * 1e3,
                                            {k: t.z[::step] * 1e9 for k, t in tracks.items()},
                                            title=track.name))
    spectra = {k: t.spectrum() for k, t in tracks.items()}
    main = spectra["burnished" if burnished else "track"]
    columns, data = ["f_kHz", "psd_dB_re_nm2_Hz"], [main.f * 1e-3, main.db(1e-18)]
    if burnished:
        columns.append("raw_psd_dB_re_nm2_Hz")
        data.append(spectra["raw"].db(1e-18))
    rec.write_csv("track_spectrum.csv", columns, np.column_stack(data))
    return info
