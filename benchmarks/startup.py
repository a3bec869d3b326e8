"""Start-up cost of the command line: CPU seconds of ``tfc --version``, ``tfc check`` (a built-in case
and every shipped ``workflows/*.toml``) and ``tfc list`` against a bare ``import numpy, scipy.sparse``
(issue 14, item 7: ``--version`` and ``check`` at most 0.3 s CPU, ``list`` at most 2x the bare import).

Usage (from the repository root)::

    .venv/bin/python benchmarks/startup.py [--repeat 5]

Each figure is the smallest user+system CPU time of ``--repeat`` fresh interpreter processes (the
minimum, since other processes on a shared machine only ever add to it). Prints one JSON object per
line: name, value, unit, the command, and for ``tfc list`` its ratio to the bare import.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

COMMANDS = {
    "bare_import_numpy_scipy_sparse": ["-c", "import numpy, scipy.sparse"],
    "tfc_version": ["-m", "tfc", "--version"],
    "tfc_check_case": ["-m", "tfc", "check", "builtin:femto-tfc"],
    "tfc_list": ["-m", "tfc", "list"],
    # one dry run per shipped workflow file: its case, body parameters and protocol, nothing solved
    **{f"tfc_check_workflow_{p.stem}": ["-m", "tfc", "check", f"workflows/{p.name}"]
       for p in sorted((REPO / "workflows").glob("*.toml"))},
}


def cpu_seconds(args: list[str]) -> float:
    """User+system CPU time of one child process running ``python *args``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run([sys.executable, *args], cwd=REPO, check=True, stdout=subprocess.DEVNULL,
                   env={**os.environ, "PYTHONDONTWRITEBYTECODE": "1"})
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    best = {name: min(cpu_seconds(cmd) for _ in range(args.repeat)) for name, cmd in COMMANDS.items()}
    bare = best["bare_import_numpy_scipy_sparse"]
    for name, value in best.items():
        row = {"name": f"{name}_cpu", "value": round(value, 4), "unit": "s",
               "command": "python " + " ".join(COMMANDS[name])}
        if name != "bare_import_numpy_scipy_sparse":
            row["ratio_to_bare_import"] = round(value / bare, 3)
        print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
