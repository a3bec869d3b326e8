"""The ``contact-curves`` workflow: asperity contact, adhesion and net-adhesion curves of an interface.

Reads the case's ``[interface]`` table (``tfc.contact.interface_parameters.InterfaceParameters``; display units,
missing keys from the ``dissertation-table-2.1`` preset, spec §12.1–§12.2), computes for FH on the
configured range (spacing of the mean surface planes)

* P(FH), A/A_n(FH) of every asperity contact model (GW, CEB, KE; spec §3),
* the adhesion stress of every adhesion model (spec §5),
* the net adhesion of the chosen pair (spec §5.6; GW + IDMT when the case chooses ``none``),
* flat and rough adhesion stress together (flat law, each IDMT model and its summit part) on a log
  FH grid over 0.1–100 nm (``adhesion_ranges.csv`` / ``.png``), so their ranges are visible,

and writes ``contact_curves.csv``, ``adhesion_curves.csv``, ``net_adhesion.csv``, ``summary.json`` and
the PNG plots into a run record of kind ``contact-curves``. The workflow's ``[overrides]``
(``"interface.KEY" = VALUE``; ``tfc contact-curves CASE --set interface.KEY=VALUE``) change keys of
the ``[interface]`` table. FH values whose separation of the mean asperity planes
d = FH − y_s − t is ≤ 0 lie outside the asperity models' validity (spec §3.1): they are counted,
logged, flagged in the CSVs (``d_nm``, ``outside_validity``) and shaded in the plots.
"""
from __future__ import annotations

import logging
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ..errors import ConfigError, Problem
from .base import WORKFLOWS, WorkflowResult

log = logging.getLogger(__name__)

#: FH range (m) of the flat-vs-rough adhesion comparison (log axis)
RANGE_FH = (0.1e-9, 100e-9)
RANGE_POINTS = 241


def apply_overrides(table: dict, overrides: dict) -> dict:
    """``{"interface.preset": "dissertation-case-3"}`` applied to the ``[interface]`` table.

    Only ``interface.*`` fields shape the curves; any other field is an error naming it.
    """
    out = dict(table)
    problems = []
    for key, value in overrides.items():
        head, _, rest = key.partition(".")
        if head != "interface" or not rest or "." in rest:
            problems.append(Problem(f"--set {key}", "contact-curves takes only interface.KEY overrides", value))
            continue
        out[rest] = value
    if problems:
        raise ConfigError(problems)
    return out


def read_interface_table(source: str, overrides: dict | None = None) -> dict:
    """The ``[interface]`` table in display units, from a TOML path or ``builtin:NAME``.

    A TOML file is parsed directly (so keys that only this command knows pass); a builtin case goes
    through :func:`tfc.config.load_case` and its resolved display dict. ``overrides``
    (``{"interface.KEY": value}``, checked by :func:`apply_overrides`) are applied to the case
    before it is resolved, so a changed ``preset`` brings its own surfaces.
    """
    overrides = overrides or {}
    if source.startswith("builtin:"):
        from ..config import load_case

        apply_overrides({}, overrides)
        return dict(load_case(source, overrides=overrides).resolved().get("interface", {}))
    import tomllib

    from ..errors import InputFileError
    path = Path(source)
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except FileNotFoundError:
        raise InputFileError(str(path), None, "file not found") from None
    except tomllib.TOMLDecodeError as e:
        raise InputFileError(str(path), getattr(e, "lineno", None), f"invalid TOML: {e}") from None
    return apply_overrides(dict(data.get("interface", {})), overrides)


def compute_curves(params) -> dict:
    """All curves as arrays (SI), plus the model instances used."""
    from ..adhesion import adhesion_stress, net_adhesion_stress, tabor_parameter

    s = params.surface
    fh = np.linspace(params.fh_range[0], params.fh_range[1], params.points)
    d = s.separation(fh)
    below = d <= 0.0
    if np.any(below):
        log.warning("%d of %d FH values (FH <= %.3g nm) give a separation of the mean asperity planes "
                    "d = FH - y_s - t <= 0: outside the asperity models' validity (spec §3.1); flagged in the "
                    "CSVs and shaded in the plots", int(below.sum()), fh.size,
                    float(fh[below].max()) * 1e9)
    contact = {}
    for name in ("gw", "ceb", "ke"):
        r = params.make_contact(name).evaluate(s, s.separation(fh), derivative=False)
        contact[name] = (r.pressure, r.area_fraction)
    adhesion = {}
    fh_log = np.geomspace(*RANGE_FH, RANGE_POINTS)
    ranges = {}
    o = params.adhesion_options
    constants = sum(o.get(k) is not None for k in ("hamaker", "dgamma", "eps")) >= 2
    for name in ("intermolecular", "idmt", "ceb-idmt", "ke-idmt") if constants else ():
        model = params.make_adhesion(name)
        adhesion[name] = adhesion_stress(model, s, fh, derivative=False).stress
        ranges[name] = adhesion_stress(model, s, fh_log, derivative=False).stress
        if name != "intermolecular":
            ranges[f"{name}_summits"] = model.asperity_part(s, s.separation(fh_log), derivative=False).stress
    cm = params.contact_model if params.contact_model != "none" else "gw"
    am = params.adhesion_model if params.adhesion_model != "none" else "idmt"
    chosen = params.make_adhesion(am)
    net = net_adhesion_stress(params.make_contact(cm), chosen, s, fh, derivative=False)
    law = params.make_adhesion("intermolecular")
    # the warning bound is the chosen model's own validity limit unless the case sets one
    threshold = params.tabor_threshold if params.tabor_threshold is not None else getattr(chosen, "tabor_limit", None)
    tabor = tabor_parameter(s.R, law.dgamma, s.E, law.eps, threshold=threshold if threshold is not None else 1.0,
                            warn=threshold is not None)
    return {"fh": fh, "d": d, "below_zero": below, "contact": contact, "adhesion": adhesion, "net": net,
            "pair": (cm, am), "tabor": tabor, "tabor_threshold": threshold, "law": law, "fh_log": fh_log,
            "ranges": ranges, "adhesion_range": getattr(chosen, "range", None)}


def run_contact_curves_workflow(doc: Mapping[str, Any], *, base_dir: str | Path = ".",
                                out_root: str | Path | None = None) -> WorkflowResult:
    """Run a ``workflow = "contact-curves"`` document and write its run record."""
    from ..contact.interface_parameters import InterfaceParameters
    from ..io.plot_contact import plot_adhesion_curves, plot_adhesion_ranges, plot_contact_curves, \
        plot_net_adhesion
    from .base import run_record

    src = doc.get("case")
    if not isinstance(src, str) or not src:
        raise ConfigError([Problem("case", "a case (builtin:NAME or a path) is required", src)])
    if not src.startswith("builtin:") and not Path(src).is_absolute():
        src = str(Path(base_dir) / src)
    table = read_interface_table(src, dict(doc.get("overrides") or {}))
    params = InterfaceParameters.from_dict(table)
    config = {"workflow": "contact-curves", "case": doc.get("case"), "interface": params.display}
    with run_record("contact-curves", config=config, out_root=out_root) as rec:
        with rec.stage("curves"):
            c = compute_curves(params)
        fh_nm = c["fh"] * 1e9
        fh_invalid_nm = float(fh_nm[c["below_zero"]].max()) if np.any(c["below_zero"]) else None
        with rec.stage("write"):
            flag = c["below_zero"].astype(float)
            cols = ["fh_nm", "d_nm", "outside_validity"]
            data = [fh_nm, c["d"] * 1e9, flag]
            for name, (p, a) in c["contact"].items():
                cols += [f"{name}_pressure_MPa", f"{name}_area_fraction"]
                data += [p * 1e-6, a]
            rec.write_csv("contact_curves.csv", cols, np.column_stack(data))
            if c["adhesion"]:
                rec.write_csv("adhesion_curves.csv", ["fh_nm", "d_nm", "outside_validity"]
                              + [f"{n}_stress_MPa" for n in c["adhesion"]],
                              np.column_stack([fh_nm, c["d"] * 1e9, flag] + [v * 1e-6 for v in c["adhesion"].values()]))
                rec.write_csv("adhesion_ranges.csv", ["fh_nm"] + [f"{n}_stress_MPa" for n in c["ranges"]],
                              np.column_stack([c["fh_log"] * 1e9] + [v * 1e-6 for v in c["ranges"].values()]))
            net = c["net"]
            rec.write_csv("net_adhesion.csv", ["fh_nm", "d_nm", "outside_validity", "adhesion_MPa", "contact_MPa",
                                               "net_MPa", "area_fraction"],
                          np.column_stack([fh_nm, c["d"] * 1e9, flag, net.adhesion * 1e-6, net.contact * 1e-6,
                                           net.net * 1e-6, net.area_fraction]))
            surf = params.surface.summary()
            summary = {**surf, "contact_model": c["pair"][0], "adhesion_model": c["pair"][1],
                       "contact_distance_nm": c["law"].eps * 1e9, "surface_energy_J_m2": c["law"].dgamma,
                       "hamaker_J": c["law"].A, **c["tabor"].summary(), "tabor_threshold": c["tabor_threshold"],
                       "adhesion_range_nm": None if c["adhesion_range"] is None else c["adhesion_range"] * 1e9,
                       "points_outside_validity": int(c["below_zero"].sum()), **net.summary()}
            rec.write_json("summary.json", summary)
        with rec.stage("plots"):
            rec.save_figure("contact_curves.png", plot_contact_curves(
                fh_nm, {n: v[0] * 1e-6 for n, v in c["contact"].items()},
                {n: v[1] for n, v in c["contact"].items()}, params.surface.glide_height * 1e9, fh_invalid_nm))
            if c["adhesion"]:
                rec.save_figure("adhesion_curves.png",
                                plot_adhesion_curves(fh_nm, {n: v * 1e-6 for n, v in c["adhesion"].items()},
                                                     fh_invalid_nm))
                rec.save_figure("adhesion_ranges.png", plot_adhesion_ranges(
                    c["fh_log"] * 1e9, {n: v * 1e-6 for n, v in c["ranges"].items()},
                    params.surface.glide_height * 1e9, params.surface.sigma * 1e9))
            rec.save_figure("net_adhesion.png", plot_net_adhesion(fh_nm, net.adhesion * 1e-6, net.contact * 1e-6,
                                                                  net.net * 1e-6, f"{c['pair'][0]} + {c['pair'][1]}",
                                                                  fh_invalid_nm))
    headline = {k: surf[k] for k in ("sigma_nm", "R_um", "eta_per_um2", "sigma_s_nm", "y_s_nm", "psi",
                                     "glide_height_nm", "E_GPa")}
    headline["points_outside_validity"] = int(c["below_zero"].sum())
    return WorkflowResult(rec.path, headline)


# summary and citation: tfc.workflows.builtin.BUILTIN_WORKFLOWS (listed without importing this module)
WORKFLOWS.add("contact-curves", run_contact_curves_workflow)
