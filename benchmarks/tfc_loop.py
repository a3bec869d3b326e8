"""Benchmark of the coupled TFC loop (issue: HDI heat transfer, coupled loop, workflows).

Per power: coupling iterations, wall time split (air bearing / heat model / FE), transducer FH
and minimum spacing; then the whole curve time. Prints one JSON line per figure.

    python benchmarks/tfc_loop.py                      # production: 193², FE mesh_resolution 1.0
    python benchmarks/tfc_loop.py --grid 97 --mesh-resolution 0.5 --powers 0,10,20,30,40
"""
from __future__ import annotations

import argparse
import json
import resource
import time


def emit(name, value, unit, **extra):
    print(json.dumps({"name": name, "value": value, "unit": unit, **extra}), flush=True)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", default="builtin:femto-tfc")
    ap.add_argument("--grid", type=int, default=193)
    ap.add_argument("--mesh-resolution", type=float, default=1.0)
    ap.add_argument("--powers", default="0,10,20,30,40,50,60,70,80,90,100", help="mW, comma separated")
    a = ap.parse_args()

    from tfc.config import load_case
    from tfc.assembly import coupled_loop
    from tfc.errors import CrashError

    case = load_case(a.case, {"solver.grid_nx": a.grid, "solver.grid_ny": a.grid,
                              "body.overrides": {"mesh_resolution": a.mesh_resolution}})
    t0 = time.perf_counter()
    model = coupled_loop(case)
    setup = time.perf_counter() - t0
    tags = {"grid": model.grid.describe(), "fe_dofs": model.body.dofs, "case": a.case}
    emit("setup_wall", round(setup, 3), "s", **tags)
    warm = None
    t_curve = time.perf_counter()
    for P in [float(p) for p in a.powers.split(",")]:
        t = time.perf_counter()
        try:
            pt = model.equilibrium(P * 1e-3, warm)
        except CrashError:
            emit("touchdown_passed", P, "mW", **tags)
            break
        warm = pt
        w = pt.wall_s
        emit("equilibrium_wall", round(time.perf_counter() - t, 3), "s", power_mW=P,
             iterations=pt.iterations, airbearing_s=round(w["airbearing"], 3), heat_s=round(w["heat"], 4),
             fe_s=round(w["fe"], 3), fh_transducer_nm=round(pt.transducer_fh * 1e9, 4),
             min_spacing_nm=round(pt.static.min_spacing * 1e9, 4), **tags)
    emit("curve_wall", round(time.perf_counter() - t_curve, 3), "s", **tags)
    emit("peak_memory", resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, "MiB", **tags)


if __name__ == "__main__":
    main()
