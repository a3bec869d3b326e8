"""Benchmark of the heater transient (issue 16, docs/heater_response.md): a 0–10 ms heater step of
the built-in femto body under a non-uniform ABS film coefficient.

Prints one JSON line per figure (``name``, ``value``, ``unit``, ``thermal_dofs``,
``elastic_dofs``): body set-up, the transient's wall and CPU time, steps, CG iterations,
preconditioner set-ups, the adjoint protrusion probe's elastic solve, the 63/90/99 % times of the
transducer protrusion, and the largest per-step energy-balance error. Goal (issue 16): the
0–10 ms step at >= 150k DOFs in <= 60 s on 2 cores.

Usage::

    python benchmarks/heater_response.py [--resolution 1.1] [--power-mW 40] [--htc 1e5]
                                         [--scheme bdf2] [--tolerance 1e-4] [--t-end-ms 10]
                                         [--capacity consistent|lumped] [--solver-tol 1e-9]

``--resolution 1.1`` gives 165.6k elastic DOFs (``SliderBody.dofs``; 55.2k temperature DOFs).
Timings depend on the machine load (the development machine is shared).
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from fem_models import BODY_MODELS, AbsLoad, SliderBody  # noqa: E402
from fem_models.step_response import settle_times  # noqa: E402
from fem_models.transient import BodyTransient, StepControl  # noqa: E402
from fem_models.waveforms import PowerStep  # noqa: E402
from tfc.geometry.grid import ABSGrid  # noqa: E402
from tfc.threads import blas_limited  # noqa: E402


def abs_field(grid: ABSGrid, h0: float) -> AbsLoad:
    """Film coefficient h0, doubled toward the trailing pad (as benchmarks/fem_body.py)."""
    X, Y = grid.mesh()
    h = h0 * (1.0 + np.exp(-((X - grid.length) / (0.2 * grid.length)) ** 2) * np.cos(np.pi * (Y / grid.width - 0.5)) ** 2)
    return AbsLoad(htc=h, grid=grid)


@blas_limited
def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--model", default="femto-tfc")
    ap.add_argument("--resolution", type=float, default=1.1)
    ap.add_argument("--power-mW", type=float, default=40.0)
    ap.add_argument("--htc", type=float, default=1e5)
    ap.add_argument("--scheme", default="bdf2")
    ap.add_argument("--tolerance", type=float, default=1e-4)
    ap.add_argument("--t-end-ms", type=float, default=10.0)
    ap.add_argument("--capacity", default="consistent", choices=("consistent", "lumped"))
    ap.add_argument("--solver-tol", type=float, default=StepControl.solver_tol, help="relative CG residual per step")
    a = ap.parse_args()

    def emit(name, value, unit, **extra):
        print(json.dumps({"name": name, "value": value, "unit": unit, "model": a.model,
                          "resolution": a.resolution, "capacity": a.capacity, "solver_tol": a.solver_tol, "thermal_dofs": int(body.cond.n),
                          "elastic_dofs": int(body.dofs), **extra}), flush=True)

    t0 = time.perf_counter()
    model = BODY_MODELS.get(a.model)(mesh_resolution=a.resolution)
    body = SliderBody(model)
    grid = ABSGrid.uniform(model.length, model.width, 201, 201)
    tr = BodyTransient(body, abs_field(grid, a.htc), capacity=a.capacity)
    emit("setup", time.perf_counter() - t0, "s")
    x, y = model.transducer
    t1 = time.perf_counter()
    g, p0 = tr.protrusion_probe(x, y)
    emit("protrusion_probe_elastic_solve", time.perf_counter() - t1, "s")
    P = a.power_mW * 1e-3
    c0, t2 = time.process_time(), time.perf_counter()
    res = tr.run(PowerStep(0.0, P), StepControl(t_end=a.t_end_ms * 1e-3, dt_initial=1e-8, tolerance=a.tolerance,
                                                         solver_tol=a.solver_tol),
                 a.scheme, probes={"protrusion": g, "transducer": tr.temperature_probe(x, y)})
    wall, cpu = time.perf_counter() - t2, time.process_time() - c0
    emit("transient_step_wall", wall, "s", scheme=a.scheme, t_end_ms=a.t_end_ms, goal_s=60.0)
    emit("transient_step_cpu", cpu, "s", scheme=a.scheme)
    emit("steps", res.steps, "count", rejected=res.rejected)
    emit("cg_iterations", res.cg_iterations, "count")
    emit("preconditioner_setups", res.amg_setups, "count")
    emit("max_step_balance_error", float(np.max(res.energy["balance_error"])), "1")
    prot = res.probes["protrusion"] + p0
    y_fin = float(tr.steady(P) @ g + p0)
    for f, v in settle_times(res.time, prot, y_fin).items():
        emit(f"raw_protrusion_t{int(round(100 * f))}", None if v is None else v * 1e3, "ms")
    emit("final_raw_protrusion", y_fin * 1e9, "nm")


if __name__ == "__main__":
    main()
