"""Benchmark of the dynamic touch-down workflow (issue 15 item 5): a heater-power curve of
partial-contact dynamics on the built-in femto TFC slider (the interface and track of
``workflows/dynamic_touchdown_femto.toml``), serial and on a local process pool.

Defaults are the issue's target: 10 powers, 0.3 ms simulated per power (after 0.02 ms settling)
at 128 x 128, serial and on 2 workers (goal: <= 15 min on 2 cores, and >= 40 coupled steps/s per
core). One JSON line per figure: ``name, value, unit, grid, engine, workers, powers, sim_time_ms`` (wall and
CPU time — the machine is shared, so the CPU seconds and the load average go with the wall time).
The balance of the workers: each power's run time (its record's start to end), the idle tail of
the dynamics stage (the last run's end minus the one before it: one worker already idle) and the
makespan that list scheduling of the measured run times gives in power order and in the engine's
longest-first order (:func:`tfc.workflows.dynamic_touchdown.longest_first`).

    .venv/bin/python benchmarks/dynamic_touchdown.py [--grid 128] [--powers 10] [--sim-time-ms 0.3]
        [--engines serial,process] [--jobs 2] [--coupling-stop correction|contraction]

Reduced check (a minute or two): ``--grid 33 --powers 4 --sim-time-ms 0.02 --engines process``.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _cpu_s() -> float:
    """CPU seconds of this process and its (finished) worker processes."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def _run_span(run_dir: str) -> tuple[float, float]:
    """(start, end) of a run record, POSIX seconds."""
    from datetime import datetime

    m = json.loads((Path(run_dir) / "manifest.json").read_text())
    return datetime.fromisoformat(m["started_utc"]).timestamp(), datetime.fromisoformat(m["ended_utc"]).timestamp()


def list_schedule(durations, workers: int) -> float:
    """Makespan of running ``durations`` in this order on ``workers`` (each next one to the first
    free worker, as a process pool takes its queue)."""
    free = [0.0] * max(1, workers)
    for d in durations:
        i = free.index(min(free))
        free[i] += d
    return max(free)


def balance_figures(summary, workers: int) -> list[tuple[str, object, str]]:
    """Per-power run times and the schedule figures of the docstring, from the run records
    (``summary``: the curve's summary.json)."""
    spans = {k: _run_span(v) for k, v in (summary.get("power_runs") or {}).items()}   # keys: f"{mW:g}"
    if not spans:
        return []
    dur = {k: e - s for k, (s, e) in spans.items()}
    ends = sorted(e for _, e in spans.values())
    from tfc.workflows.dynamic_touchdown import longest_first

    spacing = {f"{r['power_mW']:g}": r.get("static_min_spacing_nm") for r in summary["rows"]}
    by_power = sorted(dur, key=float)
    h = {float(k): None if spacing.get(k) is None else spacing[k] * 1e-9 for k in by_power}
    lpt = [f"{P:g}" for P in longest_first(h)]      # the engine's order
    return [("dynamics_run_s_by_power", {k: round(dur[k], 1) for k in by_power}, "s"),
            ("dynamics_runs_sum_s", sum(dur.values()), "s"),
            ("dynamics_tail_idle_s", ends[-1] - ends[-2] if len(ends) > 1 else 0.0, "s"),
            ("schedule_makespan_power_order_s", list_schedule([dur[k] for k in by_power], workers), "s"),
            ("schedule_makespan_longest_first_s", list_schedule([dur[k] for k in lpt], workers), "s"),
            ("schedule_lower_bound_s", max(sum(dur.values()) / max(1, workers), max(dur.values())), "s")]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--grid", type=int, default=128)
    ap.add_argument("--powers", type=int, default=10)
    # the shipped workflow's range: the re-laid femto-tfc (issue #12 item 5) touches down dynamically
    # at ~107 mW and statically at ~126 mW on its 25² settings (80 mW reached neither)
    ap.add_argument("--max-power-mW", type=float, default=170.0)
    ap.add_argument("--sim-time-ms", type=float, default=0.3)
    ap.add_argument("--settle-time-ms", type=float, default=0.02)
    ap.add_argument("--engines", default="serial,process")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--coupling-stop", default=None, choices=("correction", "contraction"),
                    help="[dynamics] coupling_stop of the runs (default: the workflow's)")
    a = ap.parse_args(argv)

    import tfc.workflows.builtin  # noqa: F401
    from tfc.workflows import apply_overrides, load_workflow, run_workflow

    doc, base = load_workflow(ROOT / "workflows" / "dynamic_touchdown_femto.toml")
    powers = [float(x) for x in np.linspace(0.0, a.max_power_mW, a.powers)]
    grid = f"{a.grid}x{a.grid}"
    for engine in a.engines.split(","):
        extra = {} if a.coupling_stop is None else {"dynamic_touchdown.dynamics.coupling_stop": a.coupling_stop}
        d = apply_overrides(doc, {**extra, "dynamic_touchdown.powers_mW": powers,
                                  "dynamic_touchdown.sim_time_ms": a.sim_time_ms,
                                  "dynamic_touchdown.settle_time_ms": a.settle_time_ms,
                                  "dynamic_touchdown.engine": engine,
                                  "dynamic_touchdown.jobs": a.jobs if engine != "serial" else 0,
                                  "dynamic_touchdown.dynamics.grid_nx": a.grid,
                                  "dynamic_touchdown.dynamics.grid_ny": a.grid})
        with tempfile.TemporaryDirectory() as out:
            t0, c0 = time.perf_counter(), _cpu_s()
            res = run_workflow(d, base_dir=base, out_root=out)
            wall, cpu = time.perf_counter() - t0, _cpu_s() - c0
            manifest = json.loads((Path(res.run_dir) / "manifest.json").read_text())
            balance = balance_figures(json.loads((Path(res.run_dir) / "summary.json").read_text()),
                                      a.jobs if engine != "serial" else 1)
        rows = [r for r in res.headline["rows"] if r.get("status") == "ok"]
        common = {"grid": grid, "engine": engine, "workers": a.jobs if engine != "serial" else 1,
                  "powers": a.powers, "sim_time_ms": a.sim_time_ms, "coupling_stop": a.coupling_stop}
        figures = [("dynamic_touchdown_wall", wall, "s"),
                   ("dynamic_touchdown_cpu", cpu, "s"),      # this process + its workers
                   ("load_average_1min", os.getloadavg()[0], ""),
                   ("dynamic_touchdown_static_stage", manifest.get("stage_wall_s", {}).get("static"), "s"),
                   ("dynamic_touchdown_dynamics_stage", manifest.get("stage_wall_s", {}).get("dynamics"), "s"),
                   ("coupled_steps_per_s_mean", float(np.mean([r["steps_per_s"] for r in rows])) if rows else None,
                    "steps/s"),
                   ("coupled_steps_per_s_min", float(np.min([r["steps_per_s"] for r in rows])) if rows else None,
                    "steps/s"),
                   ("dynamic_touchdown_power", res.headline["dynamic_touchdown_power_mW"], "mW"),
                   ("static_touchdown_power", res.headline["static_touchdown_power_mW"], "mW"), *balance]
        for name, value, unit in figures:
            sys.stdout.write(json.dumps({"name": name, "value": value, "unit": unit, **common}) + "\n")
            sys.stdout.flush()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
