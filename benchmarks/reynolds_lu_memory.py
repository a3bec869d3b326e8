"""Memory of the sparse LU of the Reynolds Jacobian, the floor of the static solve's peak RSS (issue 17 item 5).

Builds the static air bearing of /work/shared/reference/cml-femto-tfc (TFC3) on a graded grid,
assembles the Reynolds Jacobian at ambient pressure and the initial attitude (the same sparsity as
every Newton step) and factorizes it as the solver does (:func:`tfc.airbearing.reynolds.factorize`,
SuperLU, minimum-degree ordering on Aᵀ+A), in a fresh process per grid. Prints one JSON line per
grid: grid, unknowns, nnz of the matrix and of L + U, the RSS before the factorization
(interpreter, libraries and the solver's set-up), the RSS the LU keeps (lu_MB) and the peak RSS
while it is built (peak_rss_MB, ``resource.getrusage`` high-water mark), and the factorization time.

    .venv/bin/python benchmarks/reynolds_lu_memory.py [--grids 385,769] [--ordering MMD_AT_PLUS_A]
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

REF = Path(__file__).resolve().parents[1].parent / "shared" / "reference" / "cml-femto-tfc"


def _rss_MB() -> float:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


def one(n: int, ordering: str | None) -> dict:
    import scipy.sparse.linalg as spla

    from tfc.airbearing.reynolds import factorize
    from tfc.airbearing.setup import make_air_bearing, make_grid
    from tfc.assembly import cml_static_problem

    pb = cml_static_problem(REF / "rail.dat", REF / "run.dat")
    ab = make_air_bearing(pb, make_grid(pb.slider, n, n, "graded"))
    hf = ab.face_spacing(pb.initial)
    if ab.face_model == "series":
        hf = (hf, ab.segment_spacing(pb.initial))
    import numpy as np

    ff = ab.flux_function(hf)(*ab.net.gather(np.ones(ab.n)))
    J = ab.net.jacobian(ff)
    del ff, hf
    before = _rss_MB()
    t0 = time.perf_counter()
    if ordering:
        lu = spla.splu(J.tocsc(), permc_spec=ordering, diag_pivot_thresh=0.1, options={"SymmetricMode": True})
    else:
        lu = factorize(J)
    wall = time.perf_counter() - t0
    return {"name": "reynolds_lu_memory", "grid": f"{n}x{n}", "unknowns": int(ab.n), "matrix_nnz": int(J.nnz),
            "lu_nnz": int(lu.nnz), "ordering": ordering or "MMD_AT_PLUS_A (solver default)",
            "rss_before_MB": round(before, 1), "lu_MB": round(_rss_MB() - before, 1),
            "peak_rss_MB": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0, 1),
            "factorize_s": round(wall, 2), "load_average_1min": round(os.getloadavg()[0], 2)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--grids", default="385,769")
    ap.add_argument("--ordering", default=None, help="SuperLU permc_spec instead of the solver's (e.g. COLAMD)")
    ap.add_argument("--one", type=int, default=None, help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if not (REF / "rail.dat").exists():
        print(json.dumps({"skipped": f"{REF} not found"}))
        return 0
    if a.one:
        print(json.dumps(one(a.one, a.ordering)), flush=True)
        return 0
    for n in (int(s) for s in a.grids.split(",")):
        cmd = [sys.executable, __file__, "--one", str(n)] + (["--ordering", a.ordering] if a.ordering else [])
        print(subprocess.run(cmd, capture_output=True, text=True, check=True).stdout.strip(), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
