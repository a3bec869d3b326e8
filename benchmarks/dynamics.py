"""Benchmark of the coupled 3-DOF partial-contact dynamics (spec §9.1, §9.5).

The built-in micro-trailing-pad slider (``builtin:femto-mtp``, spec §12.4) with a frozen Gaussian
protrusion (σ = 25 µm) at the transducer, sized by a few static solves so that the transducer
flies ``--target-gap-nm`` (default 0.5 nm, inside the asperity band) above the disk, over a moving
synthetic track (RMS 0.2 nm), with elastic + GW contact, intermolecular adhesion, friction and
shear (Table 2.1 interface). After ``--warmup`` steps, ``--steps`` steps of ``dt`` (default 100 ns)
are timed (from the static attitude: the track and the contact then drive the motion). One JSON line per grid:

``grid, steps, dt_ns, wall_s, steps_per_s, cpu_s, steps_per_cpu_s (CPU time of this process: the
one-core rate on a shared machine, with load_average_1min), airbearing_s, interface_s, integration_s (the rest:
Newmark algebra, tangents, bookkeeping), mean_iterations_per_step, reynolds_factorizations,
contact_steps (steps with a contact force), mean_contact_force_mN, static_solver,
case_contact_model, coupling_stop, peak_rss_MB``.

The case becomes solvers through :mod:`tfc.assembly` as in the workflows: the static air bearing
(:func:`~tfc.assembly.air_bearing`) carries the case's ``[interface]`` in its balance (contact-aware
when that has contact or adhesion; femto-mtp's has none, ``static_solver`` and
``case_contact_model`` say which), and :func:`~tfc.assembly.coupled_slider` builds the slider.

    .venv/bin/python benchmarks/dynamics.py [--grids 128,256] [--steps 200] [--dt-ns 100]
        [--coupling-stop correction|contraction] [--competitor [--rounds N]]

``--competitor`` (issue 18: the same steps/s with and without a competing process on the other
core): after the warm-up the timed run is made twice from the same state — once alone, once while a
CPU-bound process (a pure-Python busy loop, no BLAS) runs pinned to another core than this
process — and each gives its line, with ``competitor`` false/true, the cores this process and the
competitor were pinned to, and ``steps_per_s_ratio`` and ``steps_per_cpu_s_ratio`` (with / alone:
wall, and CPU time of this process) on the second; ``--rounds``
pairs alternate. On a shared machine the load average of each line says what else ran (others'
processes then share the benchmark's core too).
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
import resource
import subprocess
import sys
import time

import numpy as np


def build(n: int, target_gap: float):
    from tfc.airbearing.conditions import Attitude
    from tfc.airbearing.setup import make_grid
    from tfc.assembly import air_bearing, coupled_slider, static_problem
    from tfc.config import load_case
    from tfc.dynamics.interface_forces import InterfaceModel
    from tfc.dynamics.tracks import synthetic_track

    case = load_case("builtin:femto-mtp")
    pb = static_problem(case)
    grid = make_grid(pb.slider, n, n, "graded")
    ab = air_bearing(pb, grid)   # the case's [interface] in the static balance, as the workflows solve it
    res = ab.solve_attitude(pb.suspension, pb.initial)
    X, Y = grid.mesh()
    poi = pb.slider.points_of_interest[0]
    shape = np.exp(-((X - poi.x) ** 2 + (Y - poi.y) ** 2) / (2 * 25e-6 ** 2))
    amp = 0.0
    for _ in range(8):                          # fixed point on the amplitude
        d = res.poi_fh[0] - target_gap
        amp += d
        # start lifted by the added protrusion so that the start spacing stays positive
        res = ab.solve_attitude(pb.suspension, Attitude(res.fh + d + 0.5e-9, res.pitch, res.roll),
                                amp * shape, res.pressure)
        if abs(res.poi_fh[0] - target_gap) < 0.05e-9:
            break
    prot = amp * shape
    V = pb.conditions.speed
    track = synthetic_track(0.2e-9, 2e-3, 0.25e-6, kappa_min=10e3 / V, kappa_max=2e6 / V, exponent=1.0,
                            seed=1, speed=V)
    # box body, Table 5.1 springs, the Table 2.1 per-cell interface of the dynamics
    cs = coupled_slider(pb, ab, res, InterfaceModel.table_2_1(), protrusion=prot, track=track)
    return cs, res, amp, type(ab).__name__, case.interface.contact_model


def pin_cores() -> tuple[int | None, int | None]:
    """Pin this process to its first allowed core; returns (that core, another allowed core for the
    competitor), or (None, None) without Linux affinity or with a single core (nothing pinned)."""
    try:
        cores = sorted(os.sched_getaffinity(0))
        if len(cores) >= 2:
            os.sched_setaffinity(0, {cores[0]})
            return cores[0], cores[1]
    except (AttributeError, OSError):
        pass
    return None, None


def start_competitor(core: int | None) -> subprocess.Popen:
    """A CPU-bound process (a pure-Python busy loop: no BLAS, no memory traffic), pinned to ``core``."""
    proc = subprocess.Popen([sys.executable, "-c", "while True:\n    pass"])
    if core is not None:
        os.sched_setaffinity(proc.pid, {core})
    time.sleep(0.2)                            # the busy loop runs before the timing starts
    return proc


def stop_competitor(proc: subprocess.Popen) -> None:
    proc.terminate()
    proc.wait(timeout=10)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--grids", default="128,256")
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--warmup", type=int, default=20)
    ap.add_argument("--dt-ns", type=float, default=100.0)
    ap.add_argument("--target-gap-nm", type=float, default=0.5)
    ap.add_argument("--coupling-stop", default="correction", choices=("correction", "contraction"),
                    help="when a step's coupling iteration ends (tfc.dynamics.newmark, [dynamics] coupling_stop)")
    ap.add_argument("--competitor", action="store_true",
                    help="time the run alone and with a CPU-bound process on the other core (issue 18)")
    ap.add_argument("--rounds", type=int, default=1, help="--competitor: alone/with-competitor pairs")
    a = ap.parse_args(argv)
    dt = a.dt_ns * 1e-9
    for n in (int(x) for x in a.grids.split(",")):
        t0 = time.perf_counter()
        cs, res, amp, static_solver, case_contact = build(n, a.target_gap_nm * 1e-9)
        cs.newmark = dataclasses.replace(cs.newmark, stop=a.coupling_stop)     # as [dynamics] coupling_stop does
        setup_s = time.perf_counter() - t0
        cs.run(a.warmup * dt, dt)            # first factorizations and contact compliances
        if not a.competitor:
            emit(timed(cs, a.steps, dt), n, a, res, amp, static_solver, case_contact, setup_s)
            continue
        own, other = pin_cores()                # both timed runs on the same core
        info = {"benchmark_core": own, "competitor_core": other}
        for k in range(a.rounds):               # alternating, so that a drift of the machine's load shows
            alone = timed(cs, a.steps, dt)    # each run starts from the reference: the same steps
            emit(alone, n, a, res, amp, static_solver, case_contact, setup_s, competitor=False, round=k, **info)
            proc = start_competitor(other)
            try:
                loaded = timed(cs, a.steps, dt)
            finally:
                stop_competitor(proc)
            emit(loaded, n, a, res, amp, static_solver, case_contact, setup_s, competitor=True, round=k, **info,
                 steps_per_s_ratio=(loaded[0].steps / loaded[0].wall_s) / (alone[0].steps / alone[0].wall_s),
                 steps_per_cpu_s_ratio=alone[1] / loaded[1])
    return 0


def timed(cs, steps: int, dt: float):
    """``steps`` coupled steps of ``dt``: (run result, CPU seconds of this process, 1-min load average)."""
    c0 = time.process_time()
    r = cs.run(steps * dt, dt)
    return r, time.process_time() - c0, os.getloadavg()[0]


def emit(measured, n, a, res, amp, static_solver, case_contact, setup_s, **extra) -> None:
    """One JSON line of a timed run."""
    r, cpu, load = measured
    h = r.history
    contact = h["contact_force"][1:]
    out = {"grid": f"{n}x{n}", "steps": r.steps, "dt_ns": a.dt_ns, "wall_s": r.wall_s,
           "steps_per_s": r.steps / r.wall_s, "cpu_s": cpu, "steps_per_cpu_s": r.steps / cpu,
           "load_average_1min": load, "airbearing_s": r.timings["airbearing"],
           "interface_s": r.timings["interface"], "integration_s": r.timings["integration"],
           "mean_iterations_per_step": float(np.mean(h["iterations"][1:])),
           "reynolds_factorizations": r.reynolds_factorizations,
           "contact_steps": int(np.count_nonzero(contact > 0)),
           "mean_contact_force_mN": float(np.mean(contact)) * 1e3,
           "protrusion_nm": amp * 1e9, "static_transducer_fh_nm": res.poi_fh[0] * 1e9,
           "static_solver": static_solver, "case_contact_model": case_contact,
           "coupling_stop": a.coupling_stop,
           "setup_s": setup_s,
           "peak_rss_MB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0, **extra}
    sys.stdout.write(json.dumps(out) + "\n")
    sys.stdout.flush()


if __name__ == "__main__":
    raise SystemExit(main())
