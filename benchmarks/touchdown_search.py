"""Touch-down search against a dense power scan (issue #13 verification).

On the quick start (``workflows/touchdown_femto.toml``, its sweep and search settings) at the
given air-bearing grid: the touch-down search's power, its minimum spacing and cost, then a dense
power scan (fixed step from 0 mW, each point continued from the previous one, halving at the
branch end) and where it crosses the threshold. Prints one JSON line per figure.

    python benchmarks/touchdown_search.py --grid 129
    python benchmarks/touchdown_search.py --grid 193 --scan-step 5
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def emit(name, value, unit, **extra):
    print(json.dumps({"name": name, "value": value, "unit": unit, **extra}), flush=True)


def workflow_at_grid(workflow: str, grid: int, mesh_resolution: float | None = None):
    """``(doc, base)`` of a workflow file with its air-bearing grid set to ``grid``² and, when
    given, its body's ``mesh_resolution`` (the rest of its overrides kept)."""
    from tfc.workflows.base import load_workflow

    doc, base = load_workflow(workflow)
    ov = dict(doc.get("overrides") or {})
    ov["solver.grid_nx"] = ov["solver.grid_ny"] = grid
    if mesh_resolution is not None:
        ov["body.overrides"] = {**ov.get("body.overrides", {}), "mesh_resolution": mesh_resolution}
    doc["overrides"] = ov
    return doc, base


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--workflow", default=str(ROOT / "workflows" / "touchdown_femto.toml"))
    ap.add_argument("--grid", type=int, default=193)
    ap.add_argument("--mesh-resolution", type=float, default=None, help="default: the workflow's")
    ap.add_argument("--scan-step", type=float, default=5.0, help="dense scan step (mW)")
    ap.add_argument("--threshold", type=float, default=None, help="threshold_nm (default: the workflow's)")
    ap.add_argument("--tolerance", type=float, default=None, help="tolerance_mW (default: the workflow's)")
    ap.add_argument("--grid-check", action="store_true", help="also the workflow's grid-error estimate")
    ap.add_argument("--no-scan", action="store_true")
    ap.add_argument("--no-search", action="store_true", help="only the dense scan (the reference)")
    ap.add_argument("--log", action="store_true", help="log the search and scan steps to stderr")
    a = ap.parse_args()
    if a.log:
        import logging

        logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s: %(message)s", datefmt="%H:%M:%S")

    from tfc.config.loader import validate_table
    from tfc.assembly import coupled_loop
    from tfc.workflows.cases import workflow_case
    from tfc.workflows.touchdown import PROTOCOL, run_touchdown

    doc, base = workflow_at_grid(a.workflow, a.grid, a.mesh_resolution)
    case = workflow_case(doc, base)
    td_doc = dict(doc.get("touchdown", {}))
    if a.threshold is not None:
        td_doc["threshold_nm"] = a.threshold
    if a.tolerance is not None:
        td_doc["tolerance_mW"] = a.tolerance
    _, proto = validate_table(PROTOCOL, td_doc)
    model = coupled_loop(case)
    tags = {"grid": model.grid.describe(), "fe_dofs": model.body.dofs, "workflow": Path(a.workflow).name}
    threshold = proto.threshold * 1e9

    if a.no_search:
        return scan(a, model, proto, tags, None)
    w0, c0 = time.perf_counter(), time.process_time()
    out = run_touchdown(case, proto, model)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    td = out.touchdown_point
    P_td = out.touchdown_power * 1e3
    s_td = td.static.min_spacing * 1e9
    emit("search_touchdown_power", round(P_td, 4), "mW", termination=out.search.get("termination"), **tags)
    emit("search_min_spacing", round(s_td, 4), "nm", threshold_nm=threshold, **tags)
    emit("search_coupled_solves", out.search.get("coupled_solves"), "solves", **tags)
    emit("search_wall", round(wall, 1), "s", cpu_s=round(cpu, 1), **tags)
    if a.grid_check:
        from tfc.coupling.resolution import GridCheck
        from tfc.workflows.coupled_outputs import metric_rows, touchdown_grid_check

        w0, c0 = time.perf_counter(), time.process_time()
        grid = touchdown_grid_check(GridCheck.from_case(model), out, metric_rows(model, out.points),
                                    proto.tolerance * 1e3)
        emit("grid_error_touchdown_power", grid and grid["touchdown_power_error_mW"], "mW",
             at_power_mW=grid and grid["power_mW"], error_min_spacing_nm=grid and grid["error_min_spacing_nm"],
             error_fh_transducer_nm=grid and grid["error_fh_transducer_nm"],
             wall_s=round(time.perf_counter() - w0, 1), cpu_s=round(time.process_time() - c0, 1), **tags)
    if not a.no_scan:
        scan(a, model, proto, tags, (P_td, s_td))


def scan(a, model, proto, tags, searched) -> None:
    """The dense scan and, after a search, its comparison with the searched power."""
    from tfc.coupling.continuation import PowerPath, scan_crossing
    from tfc.coupling.resolution import quantities

    path = PowerPath(model, min_step=0.5 * proto.tolerance)
    w0, c0 = time.perf_counter(), time.process_time()
    sc = scan_crossing(path, a.scan_step * 1e-3, proto.max_power, lambda p: p.static.min_spacing,
                      proto.threshold)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    ref = sc.power if sc.power is not None else sc.last_flying
    emit("scan_reference_power", round(ref * 1e3, 4), "mW", ended_by=sc.ended_by,
         last_flying_mW=round(sc.last_flying * 1e3, 4), last_min_spacing_nm=round(sc.last_value * 1e9, 4),
         step_mW=a.scan_step, **tags)
    curve = [[round(q * 1e3, 4)] + [round(v, 4) for v in quantities(path.points[q]).values()]
             for q, _ in sc.points]
    emit("scan_curve", curve, "mW," + ",".join(quantities(path.points[sc.points[0][0]])), **tags)
    emit("scan_wall", round(wall, 1), "s", cpu_s=round(cpu, 1), solves=path.solves, **tags)
    if searched is not None:
        P_td, s_td = searched
        emit("search_vs_scan", round(100.0 * (P_td - ref * 1e3) / (ref * 1e3), 3), "%", **tags)
        emit("search_spacing_above_threshold", round(s_td - proto.threshold * 1e9, 4), "nm", limit_nm=0.05, **tags)


if __name__ == "__main__":
    main()
