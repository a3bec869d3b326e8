"""Static flying attitude as a workflow (``workflow = "static"``, spec §6.6).

The case's air bearing at its flying attitude; the optional ``[static]`` table changes the solve
without editing the case (grid, grid kind, slip and face model, the shear moment) and asks for
every static root in a range of the transducer spacing h_TEC (``roots_nm``: continuation in
spacing, :func:`tfc.airbearing.spacing_scan.equilibria_in_spacing`; stable and unstable, with
the case's interface in the balance). The run record (kind ``static``) holds ``summary.json``,
``fields.csv``, ``fields.npz``, ``history.csv``, ``abs.vtu``, ``pressure.png``, ``spacing.png``
and, with ``roots_nm``, ``roots.csv`` and ``spacing_scan.csv``. ``tfc static`` runs it.
"""
from __future__ import annotations

import dataclasses
import logging
from pathlib import Path
from typing import Any, Mapping

from ..config.loader import validate_table
from ..config.schema import Field as F, Section
from ..errors import ConfigError, Problem
from .base import WORKFLOWS, WorkflowResult
from .cases import workflow_case

log = logging.getLogger(__name__)

PROTOCOL = Section("static", "Static flying attitude (spec §6.6): changes of the case's solve.", (
    F("grid_nx", "int", None, "Air-bearing grid nodes along x (default: the case's solver.grid_nx).", min=9,
      nullable=True),
    F("grid_ny", "int", None, "Air-bearing grid nodes along y (default: the case's solver.grid_ny).", min=9,
      nullable=True),
    F("grid_kind", "choice", None, "Grid construction (default: the case's solver.grid).",
      choices=("uniform", "graded", "adaptive"), nullable=True),
    F("slip_model", "choice", None, "Slip model (default: the case's solver.slip_model).",
      choices="tfc.airbearing.flow_factors:SLIP_MODELS", nullable=True),
    F("face_model", "choice", None, "Rail edges inside cells: sub-cell series/parallel faces or one mean gap.",
      choices=("series", "average"), nullable=True),
    F("shear_moment", "bool", None, "Include the moment of the ABS shear about the pivot on the back face "
      "in the pitch/roll balance, as CML Air does (default: the solver's own choice).", nullable=True),
    F("roots_nm", "floats", None, "Also find every static root with h_TEC in [LO, HI] (two values).",
      min=0.0, min_exclusive=True, nullable=True),
    F("roots_points", "int", 11, "Spacings of the root scan over roots_nm.", min=2),
))


def check_protocol(disp: Mapping[str, Any]) -> None:
    """The rules between the keys of a validated ``[static]`` table."""
    roots = disp["roots_nm"]
    if roots is not None and not (len(roots) == 2 and roots[0] < roots[1]):
        raise ConfigError([Problem("static.roots_nm", "expected [LO, HI] with 0 < LO < HI (nm)", roots)])


def static_setup(doc: Mapping[str, Any], base_dir: Path):
    """``(case, problem, config, roots)`` of a static workflow document, every rule checked
    (``roots``: the h_TEC values of the root scan, m, or ``None``)."""
    import numpy as np

    from ..assembly import static_problem
    from ..resources import check_grid_memory

    disp, _ = validate_table(PROTOCOL, doc.get("static", {}) or {})
    check_protocol(disp)
    roots = disp["roots_nm"]
    case = workflow_case(doc, base_dir)
    pb = static_problem(case)
    changes = {k: disp[k] for k in ("grid_kind", "slip_model", "face_model") if disp[k] is not None}
    if disp["grid_nx"] is not None:
        changes["nx"] = disp["grid_nx"]
    if disp["grid_ny"] is not None:
        changes["ny"] = disp["grid_ny"]
    if disp["shear_moment"] is not None:
        changes["shear_moment"] = disp["shear_moment"]
    pb = dataclasses.replace(pb, **changes)
    check_grid_memory(pb.nx, pb.ny, "static.grid_nx/grid_ny" if "nx" in changes or "ny" in changes
                      else "solver.grid_nx/grid_ny")  # before the record
    config = {"workflow": "static", "case": case.resolved(), "static": pb.describe()}
    if roots is not None:
        config["roots"] = {"h_tec_nm": roots, "points": disp["roots_points"]}
    h_roots = None if roots is None else np.linspace(roots[0], roots[1], disp["roots_points"]) * 1e-9
    return case, pb, config, h_roots


def run_static_workflow(doc: Mapping[str, Any], *, base_dir: Path = Path("."), out_root=None) -> WorkflowResult:
    """Run a ``workflow = "static"`` document and write its run record."""
    from ..airbearing.setup import solve_static
    from ..io.abs_fields import write_record
    from .base import run_record

    case, pb, config, h_roots = static_setup(doc, Path(base_dir))
    with run_record("static", config, out_root, base_dir=case.base_dir) as rec:
        with rec.stage("solve"):
            ab, result = solve_static(pb)
        with rec.stage("write"):
            write_record(rec, result, vtu=case.outputs.vtu, png=case.outputs.png, csv=case.outputs.csv)
        scan = None
        if h_roots is not None:
            with rec.stage("roots"):
                scan = _scan_roots(rec, pb, ab, result, h_roots)
    headline = {**result.summary(), "grid_kind": pb.grid_kind}
    c = pb.conditions  # the air the solve used (= the record's [derived.air])
    headline["air"] = {"p0_Pa": c.p0, "mean_free_path_nm": c.mean_free_path * 1e9, "viscosity_Pa_s": c.viscosity}
    if scan is not None:
        headline["roots"] = scan.summary()["roots"]
    return WorkflowResult(rec.path, headline)


def _scan_roots(rec, pb, ab, result, h_values):
    """Every static root in the h_TEC range (continuation in spacing) into the run record."""
    import numpy as np

    from ..airbearing import Attitude
    from ..airbearing.contact_static import ContactAwareAirBearing
    from ..airbearing.spacing_scan import equilibria_in_spacing

    solver = ab if isinstance(ab, ContactAwareAirBearing) else ContactAwareAirBearing.from_solver(
        ab, interface=pb.interface)
    scan = equilibria_in_spacing(solver, pb.suspension, h_values,
                                 initial=Attitude(float(np.max(h_values)), result.pitch, result.roll),
                                 tol=min(pb.tolerance, 1e-7))
    rec.write_csv("spacing_scan.csv", ["h_tec_nm", "force_residual_mN", "pitch_urad", "roll_urad"],
                  np.column_stack([scan.h * 1e9, scan.force_residual * 1e3, scan.pitch * 1e6, scan.roll * 1e6]))
    rows = scan.summary()["roots"]
    cols = ["fh_nm", "pitch_urad", "roll_urad", "min_spacing_nm", "stable", "contact_force_mN",
            "adhesion_force_mN"]
    rec.write_csv("roots.csv", cols, [[float(r[c]) for c in cols] for r in rows])
    log.info("%d static root(s) with h_TEC in [%.4g, %.4g] nm: %s", len(rows), scan.h.min() * 1e9,
             scan.h.max() * 1e9, "; ".join(f"{r['fh_nm']:.4g} nm ({'stable' if r['stable'] else 'unstable'})"
                                          for r in rows) or "none")
    return scan


# summary and citation: tfc.workflows.builtin.BUILTIN_WORKFLOWS (listed without importing this module)
WORKFLOWS.add("static", run_static_workflow)
