"""Benchmark and mesh-refinement study of the FE slider body (docs/fem.md).

Prints JSON lines:

* ``{"case": "timing", ...}``: DOFs, mesh/assembly time, first solve (thermal + elastic), re-solve
  with a new ABS coefficient field (with ``auto`` solvers this one factorizes the elastic
  operator), re-solve at a new power, re-solve after a small (2 %) change as in a converging
  coupling loop, a further re-solve with a new ABS field (``resolve_factorized_s``: the cost of a
  coupling iteration's body solve once the policy has settled) and its ratio to the first solve,
  protrusion per mW, heat-balance error, iterations (0: factorized), the solvers used, peak
  memory (ru_maxrss); with ``--coupled`` every solve is a coupled loop's (the loop tolerances of
  :class:`fem_models.SliderBody`, the first solve of one power only, as in ``tfc touchdown``);
* ``{"case": "refinement", ...}`` (``--refine``): peak protrusion and temperature rise at mesh
  resolutions r (sizes divided by r), with the change between successive meshes.

Usage::

    python benchmarks/fem_body.py [--model femto-tfc] [--resolution 1.0] [--power-mW 50]
                                  [--htc 1e5] [--refine 0.5,0.71,1,1.41]
                                  [--elastic-solver auto|amg|direct] [--thermal-solver ...]
                                  [--cholesky-backend scikit-sparse|cvxopt] [--coupled]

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

from fem_models import BODY_MODELS, AbsLoad, SliderBody, cholesky  # noqa: E402
from tfc.geometry.grid import ABSGrid  # noqa: E402


def abs_field(grid: ABSGrid, h0: float, amp: float) -> AbsLoad:
    """A smooth non-uniform film coefficient (stronger cooling near the trailing pad)."""
    X, Y = grid.mesh()
    h = h0 * (1.0 + amp * np.exp(-((X - grid.length) / (0.2 * grid.length)) ** 2)
              * np.cos(np.pi * (Y / grid.width - 0.5)) ** 2)
    return AbsLoad(htc=h, grid=grid)


def timing(model: str, resolution: float, power: float, htc: float, constraint: str,
           elastic_solver: str = "auto", thermal_solver: str = "auto", coupled: bool = False) -> dict:
    body = BODY_MODELS.get(model)(mesh_resolution=resolution)
    grid = ABSGrid.uniform(body.length, body.width, 201, 201)
    t0 = time.perf_counter()
    sb = SliderBody(body, constraint=constraint, elastic_solver=elastic_solver, thermal_solver=thermal_solver)
    if coupled:  # as tfc.coupling.loop.CoupledTFC: every solve is a coupling iteration's
        sb.expect_resolves()
    setup = time.perf_counter() - t0
    t1, c1 = time.perf_counter(), time.process_time()
    s1 = sb.solve(power, abs_field(grid, htc, 0.5))
    first, first_cpu = time.perf_counter() - t1, time.process_time() - c1
    it1 = dict(s1.iterations)
    t2 = time.perf_counter()
    s2 = sb.solve(power, abs_field(grid, 1.2 * htc, 0.8))
    resolve = time.perf_counter() - t2
    t3 = time.perf_counter()
    s3 = sb.solve(2 * power, abs_field(grid, 1.2 * htc, 0.8))
    repower = time.perf_counter() - t3
    t4 = time.perf_counter()  # a coupling-loop-like small change (2 %) of the ABS field
    s4 = sb.solve(power, abs_field(grid, 1.224 * htc, 0.8))
    small = time.perf_counter() - t4
    # another new ABS field, as the next coupling iteration brings
    t5, c5 = time.perf_counter(), time.process_time()
    s5 = sb.solve(power, abs_field(grid, 0.9 * htc, 0.6))
    settled, settled_cpu = time.perf_counter() - t5, time.process_time() - c5
    pr = sb.protrusion_on(grid, s1)
    sm = s1.summary()
    return {"case": "timing", "model": model, "resolution": resolution, "constraint": constraint,
            "dofs": sm["dofs"], "thermal_dofs": sm["thermal_dofs"], "elements": sm["elements"],
            "mesh_s": sb.timings["mesh_s"], "setup_s": setup, "setup_timings": sb.timings,
            "first_solve_s": first, "first_solve_total_s": setup + first, "first_iterations": it1,
            "first_timings": s1.timings,
            "resolve_new_abs_s": resolve, "resolve_iterations": s2.iterations, "resolve_timings": s2.timings,
            "resolve_new_power_s": repower,
            "resolve_small_change_s": small, "resolve_small_change_iterations": s4.iterations,
            "resolve_factorized_s": settled, "resolve_factorized_iterations": s5.iterations,
            "resolve_factorized_timings": s5.timings,
            "resolve_factorized_over_first_solve": settled / first,
            "first_solve_cpu_s": first_cpu, "resolve_factorized_cpu_s": settled_cpu,
            "resolve_factorized_over_first_solve_cpu": settled_cpu / first_cpu,
            "elastic_solver": elastic_solver, "thermal_solver": thermal_solver, "coupled": coupled,
            "tolerances": [sb.loop_tol, sb.loop_elastic_tol] if coupled else [sb.tol, sb.elastic_tol],
            "elastic_solver_used": sb._elastic_solver.uses,
            "cholesky_backend": sb._elastic_solver._chol.backend if sb._elastic_solver.factorized else None,
            "resolve_factorized_peak_protrusion_nm": s5.summary()["peak_protrusion_nm"],
            "load_average_1min": os.getloadavg()[0],
            "power_mW": power * 1e3, "peak_protrusion_nm": sm["peak_protrusion_nm"],
            "grid_peak_protrusion_nm": pr.summary()["peak_protrusion_nm"],
            "protrusion_per_mW_nm_mW": sm["protrusion_per_mW_nm_mW"],
            "peak_temperature_rise_K": sm["peak_temperature_rise_K"],
            "heat_balance_error": max(s1.heat["balance_error"], s2.heat["balance_error"], s3.heat["balance_error"],
                                   s4.heat["balance_error"], s5.heat["balance_error"]),
            "peak_rss_MB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}


def refinement(model: str, resolutions: list[float], power: float, htc: float, constraint: str) -> list[dict]:
    out, prev = [], None
    for r in resolutions:
        body = BODY_MODELS.get(model)(mesh_resolution=r)
        t0 = time.perf_counter()
        sb = SliderBody(body, constraint=constraint)
        s = sb.solve(power, AbsLoad(htc=htc))
        sm = s.summary()
        row = {"case": "refinement", "model": model, "resolution": r, "dofs": sm["dofs"],
               "peak_protrusion_nm": sm["peak_protrusion_nm"],
               "peak_raw_protrusion_nm": sm["peak_raw_protrusion_nm"],
               "peak_temperature_rise_K": sm["peak_temperature_rise_K"],
               "heat_balance_error": sm["heat_balance_error"], "wall_s": time.perf_counter() - t0}
        if prev is not None:
            row["protrusion_change"] = abs(row["peak_protrusion_nm"] / prev["peak_protrusion_nm"] - 1)
            row["temperature_change"] = abs(row["peak_temperature_rise_K"] / prev["peak_temperature_rise_K"] - 1)
        out.append(row)
        print(json.dumps(row), flush=True)
        prev = row
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--model", default="femto-tfc")
    p.add_argument("--resolution", type=float, default=1.0)
    p.add_argument("--power-mW", type=float, default=50.0)
    p.add_argument("--htc", type=float, default=1e5, help="ABS film coefficient scale, W/(m² K)")
    p.add_argument("--constraint", default="back-fixed")
    p.add_argument("--refine", default="", help="comma-separated resolutions for the refinement study")
    p.add_argument("--no-timing", action="store_true")
    p.add_argument("--elastic-solver", default="auto", choices=["auto", "amg", "direct"])
    p.add_argument("--thermal-solver", default="auto", choices=["auto", "amg", "direct"])
    p.add_argument("--coupled", action="store_true",
                   help="announce a coupled loop first (SliderBody.expect_resolves): the solves at the loop "
                        "tolerances, as every coupling iteration of tfc touchdown")
    p.add_argument("--cholesky-backend", choices=list(cholesky.CHOLESKY_BACKENDS),
                   help="CHOLMOD binding (default: the first of them installed)")
    a = p.parse_args(argv)
    if a.cholesky_backend:
        cholesky.CHOLESKY_BACKENDS = (a.cholesky_backend,)
    if not a.no_timing:
        print(json.dumps(timing(a.model, a.resolution, a.power_mW * 1e-3, a.htc, a.constraint,
                                       a.elastic_solver, a.thermal_solver, a.coupled)), flush=True)
    if a.refine:
        refinement(a.model, [float(v) for v in a.refine.split(",")], a.power_mW * 1e-3, a.htc, a.constraint)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
