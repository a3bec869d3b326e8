"""Grid study of the air-bearing modes on the compressible film (spec §9.1, §9.3).

For a built-in case (default ``builtin:femto-mtp``, FK-WB2) on graded grids of increasing size:
the static flying attitude, then :meth:`tfc.dynamics.coupled.CoupledSlider.film_modes` with the
Table 5.1 suspension and the box body of the case's slider. One JSON line per grid:

``grid, states, method (dense | shift-invert), fh_nm, static_solver, case_contact_model, modes:
[{frequency_kHz, damping_ratio, participation}], static_s, modes_s, peak_rss_MB``.

The case becomes solvers through :mod:`tfc.assembly` as in the workflows: the static air bearing
(:func:`~tfc.assembly.air_bearing`) carries the case's ``[interface]`` (contact-aware when that has
contact or adhesion; femto-mtp's has none: ``static_solver``, ``case_contact_model``).

The first pitch and roll modes converge quickly with the grid; the second pitch mode is
sensitive to how the rail edges are resolved — compare grids before quoting it.

    .venv/bin/python benchmarks/airbearing_modes.py [--case builtin:femto-mtp] [--grids 25,49,97,129]
"""
from __future__ import annotations

import argparse
import json
import resource
import sys
import time


def main(argv=None) -> int:
    from tfc.airbearing.setup import make_grid
    from tfc.assembly import air_bearing, coupled_slider, static_problem
    from tfc.config import load_case

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--case", default="builtin:femto-mtp")
    ap.add_argument("--grids", default="25,49,97,129")
    ap.add_argument("--dense-limit", type=int, default=1000)
    a = ap.parse_args(argv)
    case = load_case(a.case)
    pb = static_problem(case)
    for n in (int(x) for x in a.grids.split(",")):
        t0 = time.perf_counter()
        grid = make_grid(pb.slider, n, n, "graded")
        ab = air_bearing(pb, grid)   # the case's [interface] in the static balance, as the workflows solve it
        res = ab.solve_attitude(pb.suspension, pb.initial, tol=1e-8)
        cs = coupled_slider(pb, ab, res)   # box body, Table 5.1 springs, no per-cell interface
        t1 = time.perf_counter()
        fm = cs.film_modes(dense_limit=a.dense_limit)
        t2 = time.perf_counter()
        states = (n - 2) ** 2 + 6
        out = {"case": a.case, "grid": f"{n}x{n}", "states": states,
               "method": "dense" if states <= a.dense_limit else "shift-invert",
               "fh_nm": res.fh * 1e9, "static_solver": type(ab).__name__,
               "case_contact_model": case.interface.contact_model,
               "modes": [{"frequency_kHz": float(f) * 1e-3, "damping_ratio": float(z), "participation": float(p)}
                         for f, z, p in zip(fm.frequencies_hz, fm.damping_ratios, fm.participation)],
               "static_s": t1 - t0, "modes_s": t2 - t1,
               "peak_rss_MB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}
        sys.stdout.write(json.dumps(out) + "\n")
        sys.stdout.flush()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
