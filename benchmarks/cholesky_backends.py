"""Factorization and solve cost of the FE body's elastic operator per CHOLMOD binding (docs/fem.md).

Assembles a body's constrained elastic stiffness (as :class:`fem_models.SliderBody` does), then
factorizes it with one binding of :data:`fem_models.cholesky.CHOLESKY_BACKENDS` in the
nested-dissection order the body uses, and solves the two right-hand sides of a coupling iteration
(``u0``, ``u1``) at once. Prints one JSON line: DOFs, factor wall and CPU time, two-column solve
wall and CPU time (median of ``--repeat``), relative residual, peak memory (ru_maxrss) before and
after the factorization. Run each binding in its own process (peak memory is per process)::

    python benchmarks/cholesky_backends.py --backend scikit-sparse [--model femto-tfc] [--resolution 1.0]
    python benchmarks/cholesky_backends.py --backend cvxopt

Timings depend on the machine load (the development machine is shared; see docs/fem.md).
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from fem_models import BODY_MODELS, SliderBody, cholesky  # noqa: E402


def rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--backend", required=True, choices=list(cholesky.CHOLESKY_BACKENDS))
    p.add_argument("--model", default="femto-tfc")
    p.add_argument("--resolution", type=float, default=1.0)
    p.add_argument("--repeat", type=int, default=3)
    a = p.parse_args(argv)
    sb = SliderBody(BODY_MODELS.get(a.model)(mesh_resolution=a.resolution), cache=False, elastic_solver="amg")
    op = sb._elastic_solver
    A, order = op.Am, op._order
    b = np.random.default_rng(0).standard_normal((A.shape[0], 2)) * op._keep[:, None]
    rss0 = rss_mb()
    t, c = time.perf_counter(), time.process_time()
    F = cholesky.CholeskySolver(A, order, backend=a.backend)
    factor_s, factor_cpu = time.perf_counter() - t, time.process_time() - c
    walls, cpus = [], []
    for _ in range(a.repeat):
        t, c = time.perf_counter(), time.process_time()
        x = F.solve(b)
        walls.append(time.perf_counter() - t)
        cpus.append(time.process_time() - c)
    rel = float(np.max(np.linalg.norm(A @ x - b, axis=0) / np.linalg.norm(b, axis=0)))
    print(json.dumps({"case": "cholesky_backend", "backend": a.backend, "model": a.model,
                      "resolution": a.resolution, "dofs": int(A.shape[0]), "nnz_A": int(A.nnz),
                      "factor_s": factor_s, "factor_cpu_s": factor_cpu,
                      "solve_2rhs_s": float(np.median(walls)), "solve_2rhs_cpu_s": float(np.median(cpus)),
                      "relative_residual": rel, "rss_before_factor_MB": rss0, "peak_rss_MB": rss_mb(),
                      "load_average_1min": os.getloadavg()[0]}), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
