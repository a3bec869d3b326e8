"""Benchmark of the static air bearing on the CML femto example (spec §6.5, §6.6).

Runs /work/shared/reference/cml-femto-tfc (rail.dat + run.dat: 10 000 rpm, r = 27 mm, skew 5.5°,
0.8 gf preload, xf0 = 63 µm, xfs = 0.32 µN m, FK slip, standard air) at several grid sizes and
prints one JSON line per grid: grid, fh_nm, pitch_urad, roll_urad, min_spacing_nm, iterations,
wall_s and cpu_s (attitude solve incl. grid set-up; CPU seconds of this process), kernels (the
face-flux path, ``TFC_KERNELS``: "numba" or "numpy", tfc.airbearing.kernels), peak_rss_MB (resource.getrusage high-water mark of a
fresh process per grid, so each grid's figure is its own; the 769² target is ≤ 700 MB, issue 17;
benchmarks/static_memory_probe.py gives it per stage of one Newton step)
and import_rss_MB (the same process before the solve: interpreter, numpy, scipy, tfc),
factorizations (sparse LUs of the Reynolds Jacobian in the whole attitude solve; lu_nnz: nnz(L + U)
of the last, the SuperLU factor whose build alone peaks at ≈ 15 bytes per entry, or with the AMG
solver the entries of its multigrid hierarchy), linear_solver (``--linear-solver``: "auto" = the
LU up to 300 k unknowns, AMG-preconditioned BiCGStab above, i.e. at 769²; "lu"; "amg"), ``--chord R``:
chord steps in the pressure solves, ``newton_pressure(chord_ratio=R)``, issue 18 item 4) and the
load average.

    .venv/bin/python benchmarks/static_airbearing.py [--grids 129,193,257,385] [--grid-kind graded]
        [--profile 193] [--chord 0.25] [--linear-solver auto|lu|amg]
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
import resource
import sys
import time
from pathlib import Path

REF = Path(__file__).resolve().parents[1].parent / "shared" / "reference" / "cml-femto-tfc"



def cml_reference_files(ref: Path) -> tuple[Path, Path] | None:
    """The rail and run files of a CML reference folder (either spelling), or None."""
    rail = next((ref / n for n in ("rail.dat", "Rail.dat") if (ref / n).exists()), None)
    run = next((ref / n for n in ("run.dat", "Run.dat") if (ref / n).exists()), None)
    return None if rail is None or run is None else (rail, run)

def main(argv=None) -> int:
    from tfc.airbearing.reynolds import resolve_linear_solver
    from tfc.airbearing.setup import solve_static
    from tfc.assembly import cml_static_problem

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--grids", default="129,193,257,385")
    ap.add_argument("--grid-kind", default="graded", choices=("uniform", "graded", "adaptive"))
    ap.add_argument("--slip-model", default=None)
    ap.add_argument("--face-model", default=None, choices=("average", "series"))
    ap.add_argument("--n-sub", type=int, default=None)
    ap.add_argument("--no-shear-moment", action="store_true",
                    help="leave the shear moment about the pivot out of the balance (in by default, as CML)")
    ap.add_argument("--ref", default=str(REF))
    ap.add_argument("--profile", type=int, default=None, help="cProfile one grid size and print the top entries")
    ap.add_argument("--chord", type=float, default=None,
                    help="chord steps in the pressure solves at this contraction ratio (default: plain Newton)")
    ap.add_argument("--linear-solver", default="auto", choices=("auto", "lu", "amg"),
                    help="linear solver of the Reynolds Newton steps (default: LU up to 300 k unknowns, AMG above)")
    ap.add_argument("--in-process", action="store_true",
                    help="solve every grid in this process (peak RSS is then the largest so far)")
    a = ap.parse_args(argv)
    files = cml_reference_files(Path(a.ref))
    if files is None:
        print(json.dumps({"skipped": f"{a.ref} not found"}))
        return 0
    rail, run = files
    base = dataclasses.replace(cml_static_problem(rail, run), linear_solver=a.linear_solver)
    if a.slip_model:
        base = dataclasses.replace(base, slip_model=a.slip_model)
    if a.face_model:
        base = dataclasses.replace(base, face_model=a.face_model)
    if a.n_sub:
        base = dataclasses.replace(base, n_sub=a.n_sub)
    if a.no_shear_moment:
        base = dataclasses.replace(base, shear_moment=False)
    if a.profile:
        import cProfile
        import pstats

        pb = dataclasses.replace(base, nx=a.profile, ny=a.profile, grid_kind=a.grid_kind)
        prof = cProfile.Profile()
        prof.enable()
        solve_static(pb)
        prof.disable()
        pstats.Stats(prof, stream=sys.stderr).sort_stats("cumulative").print_stats(25)
        return 0
    grids = [int(s) for s in a.grids.split(",")]
    if len(grids) > 1 and not a.in_process:
        # one fresh process per grid: ru_maxrss is a per-process high-water mark
        import subprocess

        passed = [x for x in (argv if argv is not None else sys.argv[1:])]
        results = []
        for n in grids:
            args = _replace_grids(passed, n) + ["--in-process"]
            out = subprocess.run([sys.executable, __file__, *args], capture_output=True, text=True, check=True).stdout
            for line in out.splitlines():
                print(line, flush=True)
                results.append(json.loads(line))
        _print_change(results)
        return 0
    from tfc.airbearing.kernels import kernel_backend

    import_rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    count = _count_factorizations(a.chord)
    results = []
    for n in grids:
        pb = dataclasses.replace(base, nx=n, ny=n, grid_kind=a.grid_kind)
        count[0] = 0
        t0, c0 = time.perf_counter(), time.process_time()
        _, res = solve_static(pb)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        s = res.summary()
        row = {"grid": s["grid"], "grid_kind": a.grid_kind, "face_model": pb.face_model, "n_sub": pb.n_sub,
               "shear_moment": pb.shear_moment, "slip_model": s["slip_model"],
               "linear_solver": resolve_linear_solver(pb.linear_solver, (n - 2) * (n - 2)),
               "fh_nm": s["fh_nm"], "pitch_urad": s["pitch_urad"], "roll_urad": s["roll_urad"],
               "min_spacing_nm": s["min_spacing_nm"], "transducer_fh_nm": s["poi_fh_nm"][0] if s["poi_fh_nm"] else None,
               "iterations": s["iterations"], "newton_iterations": s["newton_iterations"],
               "residual": s["residual"], "wall_s": round(wall, 3), "cpu_s": round(cpu, 3),
               "kernels": kernel_backend(),
               "peak_rss_MB": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0, 1),
               "import_rss_MB": round(import_rss, 1), "factorizations": count[0], "lu_nnz": count[1], "chord_ratio": a.chord,
               "load_average_1min": round(os.getloadavg()[0], 2)}
        results.append(row)
        print(json.dumps(row), flush=True)
    _print_change(results)
    return 0


def _count_factorizations(chord_ratio: float | None) -> list[int]:
    """Count the Reynolds-Jacobian LUs (wraps ``factorize`` where the static solver calls it)."""
    from tfc.airbearing import reynolds, steady

    count = [0, 0]   # factorizations, nnz(L + U) of the last one
    inner = reynolds.factorize

    def counted(*args, **kw):
        count[0] += 1
        lu = inner(*args, **kw)
        count[1] = int(lu.nnz)
        return lu

    reynolds.factorize = steady.factorize = counted
    if chord_ratio is not None:
        reynolds.newton_pressure.__kwdefaults__["chord_ratio"] = float(chord_ratio)
    return count


def _replace_grids(argv: list[str], n: int) -> list[str]:
    out, skip = [], False
    for i, x in enumerate(argv):
        if skip:
            skip = False
            continue
        if x == "--grids":
            skip = True
            continue
        if x.startswith("--grids="):
            continue
        out.append(x)
    return out + ["--grids", str(n)]


def _print_change(results: list[dict]) -> None:
    if len(results) >= 2:
        f1, f2 = results[-2]["fh_nm"], results[-1]["fh_nm"]
        print(json.dumps({"fh_change_finest_pct": round(100 * abs(f2 - f1) / f2, 4),
                          "grids": [results[-2]["grid"], results[-1]["grid"]]}), flush=True)


if __name__ == "__main__":
    sys.exit(main())
