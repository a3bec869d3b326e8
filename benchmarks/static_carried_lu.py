"""The coupled loop's static attitude solves with and without the carried LU (issue 18).

Records the attitude solves of the quick start's coupled loop (``workflows/touchdown_femto.toml``:
its case and overrides, the given air-bearing grid) at the given powers, each equilibrium
continued from the previous one, then replays the same sequence of warm-started solves (protrusion, start
attitude, start pressure) twice: plain Newton (one LU per Newton step) and with the LU carried
from one solve to the next (GMRES preconditioned with it, :meth:`StaticAirBearing.solve_attitude`).
Prints one JSON line per figure: wall and CPU time of the replayed solves, their LU count, and the
largest difference of FH and pitch between the two.

    python benchmarks/static_carried_lu.py --grid 193 --powers 0,20,30
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

from touchdown_search import emit, workflow_at_grid   # this folder (run as a script)

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--workflow", default=str(ROOT / "workflows" / "touchdown_femto.toml"))
    ap.add_argument("--grid", type=int, default=193)
    ap.add_argument("--mesh-resolution", type=float, default=None, help="default: the workflow's")
    ap.add_argument("--powers", default="0,20,30", help="heater powers (mW) of the recorded equilibria")
    ap.add_argument("--repeat", type=int, default=2, help="replays of each kind (the fastest is reported)")
    a = ap.parse_args()

    import numpy as np

    import tfc.airbearing.reynolds as reynolds
    import tfc.airbearing.steady as steady
    from tfc.assembly import coupled_loop
    from tfc.threads import blas_limited
    from tfc.workflows.cases import workflow_case

    doc, base = workflow_at_grid(a.workflow, a.grid, a.mesh_resolution)
    model = coupled_loop(workflow_case(doc, base))
    ab, pb = model.airbearing, model.problem

    calls = []
    record = model.static

    def recorded(added=None, initial=None, p_init=None):
        r = record(added, initial, p_init)
        if p_init is not None:   # the warm-started solves (a cold one does not use a carried LU)
                calls.append((None if added is None else added.copy(), initial or pb.initial, p_init.copy()))
        return r
    model.static = recorded
    ab.carry_factorization = False        # the recorded sequence: plain Newton
    pt = None
    for P in (float(x) * 1e-3 for x in a.powers.split(",")):
        pt = model.equilibrium(P, pt)
    model.static = record

    count = [0]
    real = reynolds.factorize

    def counted(*args, **kw):
        count[0] += 1
        return real(*args, **kw)
    reynolds.factorize = steady.factorize = counted

    @blas_limited
    def replay(carry: bool):
        ab.carry_factorization, ab._carried = carry, first_lu
        count[0] = 0
        out = []
        t0, c0 = time.perf_counter(), time.process_time()
        per = []
        for added, init, p_init in calls:
            n = count[0]
            out.append(ab.solve_attitude(model.suspension, init, added, p_init, tol=pb.tolerance,
                                         max_iterations=pb.max_iterations))
            per.append(count[0] - n)
        return out, time.perf_counter() - t0, time.process_time() - c0, count[0]

    grid = {"grid": f"{a.grid}x{a.grid}", "unknowns": int(ab.n), "solves": len(calls), "powers_mW": a.powers,
            "gmres_rtol": reynolds.STALE_LU_RTOL}
    first_lu = ab._carried = None
    ab.carry_factorization = True
    model.static()                        # the cold start's LU: the first one carried
    first_lu = ab._carried
    plain, w0, c0, n0 = min((replay(False) for _ in range(a.repeat)), key=lambda r: r[1])
    carried, w1, c1, n1 = min((replay(True) for _ in range(a.repeat)), key=lambda r: r[1])
    emit("static_solves_plain_wall_s", w0, "s", cpu_s=c0, factorizations=n0, **grid)
    emit("static_solves_carried_lu_wall_s", w1, "s", cpu_s=c1, factorizations=n1, **grid)
    emit("static_solves_carried_over_plain", w1 / w0, "ratio", cpu_ratio=c1 / c0, **grid)
    emit("static_solves_carried_max_dfh_nm", max(abs(p.fh - q.fh) for p, q in zip(plain, carried)) * 1e9, "nm", **grid)
    emit("static_solves_carried_max_dpitch_urad",
         max(abs(p.pitch - q.pitch) for p, q in zip(plain, carried)) * 1e6, "urad", **grid)
    emit("load_average_1min", float(np.round(__import__("os").getloadavg()[0], 2)), "", **grid)


if __name__ == "__main__":
    main()
