"""What runs on an engine worker: one workflow document (a case of a sweep, a power of the dynamic
touch-down), and its cache entry.

Everything here is importable by name (``tfc.workflows.worker.run_case``) so that a spawned
process-pool worker or a remote Dask worker can run it; a task is a plain picklable dict
(see :func:`make_task`) and so is the outcome.
"""
from __future__ import annotations

import json
import logging
import math
import os
import signal
import socket
import time
import traceback
from pathlib import Path
from typing import Any, Mapping, Sequence

log = logging.getLogger(__name__)

#: BLAS/OpenMP thread counts forced to one in every worker (one core per case).
SINGLE_THREAD_ENV = {
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "VECLIB_MAXIMUM_THREADS": "1",
    "NUMEXPR_NUM_THREADS": "1",
}

CACHE_FORMAT = 1


def init_worker(imports: Sequence[str] = ()) -> None:
    """Process-pool initializer: one BLAS thread, SIGINT ignored, then the sweep's plugins.

    The environment variables only bind if set before numpy is first imported; the process
    engine therefore also puts them in the environment the workers are spawned with.
    """
    for k, v in SINGLE_THREAD_ENV.items():
        os.environ[k] = v
    # Ctrl-C reaches the whole process group: the sweep process handles it (it stops the
    # workers and writes the partial table), so a worker does not abort its case on its own.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    from ..threads import apply_process_policy

    apply_process_policy(1)
    if imports:
        from .plugins import import_plugins

        import_plugins(list(imports))


def make_task(case_id: str, chash: str, doc: Mapping[str, Any], base_dir: str | Path,
              out_root: str | Path, cache_dir: str | Path | None,
              imports: Sequence[str]) -> dict[str, Any]:
    """The picklable description of one case that :func:`run_case` executes."""
    return {
        "case_id": case_id,
        "config_hash": chash,
        "doc": dict(doc),
        "base_dir": str(base_dir),
        "out_root": str(out_root),
        "cache_dir": None if cache_dir is None else str(cache_dir),
        "imports": list(imports),
    }


def run_case(task: Mapping[str, Any]) -> dict[str, Any]:
    """Run one case through :func:`tfc.workflows.base.run_workflow`; commit its cache entry.

    An exception from the workflow makes a ``failed`` outcome (with the error message) rather
    than propagating, so the rest of the sweep goes on. ``KeyboardInterrupt``/``SystemExit``
    propagate and leave no cache entry, so an interrupted case is re-run next time.

    Returns
    -------
    dict
        ``case_id, config_hash, status ("ok"|"failed"), headline, run_dir, wall_s, error,
        worker, finished_utc``; plain JSON types only, identical on every engine.
    """
    from .plugins import import_plugins, load_builtin_workflows

    load_builtin_workflows()               # both are imports: a no-op after the first case
    import_plugins(task.get("imports") or ())
    from .base import run_workflow

    out_root = Path(task["out_root"])
    t0 = time.perf_counter()
    headline: dict[str, Any] = {}
    error = None
    try:
        res = run_workflow(task["doc"], base_dir=task["base_dir"], out_root=out_root)
        status, run_dir, headline = "ok", str(Path(res.run_dir).resolve()), plain(res.headline)
    except Exception as exc:  # recorded as a failed case; the sweep goes on
        status = "failed"
        error = "".join(traceback.format_exception_only(type(exc), exc)).strip()
        run_dir = _newest_run_dir(out_root)
        log.warning("case %s failed: %s", task["case_id"], error)
    wall = time.perf_counter() - t0
    outcome = {
        "case_id": task["case_id"],
        "config_hash": task["config_hash"],
        "status": status,
        "headline": headline,
        "run_dir": run_dir,
        "wall_s": wall,
        "error": error,
        "worker": f"{socket.gethostname()}:{os.getpid()}",
        "finished_utc": _now(),
    }
    if task.get("cache_dir"):
        write_cache_entry(Path(task["cache_dir"]), outcome)
    return outcome


# ---- the case cache --------------------------------------------------------------------------

def cache_file(cache_dir: Path, chash: str) -> Path:
    return Path(cache_dir) / f"{chash}.json"


def write_cache_entry(cache_dir: Path, outcome: Mapping[str, Any]) -> Path:
    """Commit a finished case atomically: the entry exists complete or not at all."""
    from .. import __version__
    from ..io.atomic import atomic_write

    path = cache_file(cache_dir, outcome["config_hash"])
    entry = {"format": CACHE_FORMAT, "tfc_version": __version__, **plain(dict(outcome))}
    with atomic_write(path) as fh:
        # the headline keeps the workflow's key order, so a resumed table has a fresh one's columns
        fh.write(json.dumps(entry, indent=1) + "\n")
    return path


def read_cache_entry(cache_dir: Path, chash: str) -> dict[str, Any] | None:
    """The committed outcome of case ``chash``, or ``None`` when it must (re-)run.

    An entry is ignored when it is unreadable, from another tfc version or cache format, or
    (for an ``ok`` case) when its run directory no longer holds a finished run record.
    """
    from .. import __version__

    path = cache_file(cache_dir, chash)
    try:
        entry = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return None
    except (OSError, ValueError) as exc:
        log.warning("ignoring unreadable cache entry %s (%s)", path, exc)
        return None
    if entry.get("format") != CACHE_FORMAT or entry.get("tfc_version") != __version__:
        log.info("cache entry %s is from tfc %s: case re-runs", path.name, entry.get("tfc_version"))
        return None
    if entry.get("config_hash") != chash or entry.get("status") not in ("ok", "failed"):
        log.warning("ignoring inconsistent cache entry %s", path)
        return None
    if entry["status"] == "ok":
        rd = entry.get("run_dir")
        if not rd or not (Path(rd) / "manifest.json").is_file():
            log.info("cache entry %s: run directory %s is gone; case re-runs", path.name, rd)
            return None
    return entry


# ---- helpers ---------------------------------------------------------------------------------

def plain(obj: Any) -> Any:
    """Convert numpy scalars/arrays, paths and tuples to plain JSON types (recursively)."""
    if isinstance(obj, Mapping):
        return {str(k): plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [plain(v) for v in obj]
    if isinstance(obj, Path):
        return str(obj)
    tolist = getattr(obj, "tolist", None)  # numpy arrays and scalars
    if callable(tolist) and type(obj).__module__ == "numpy":
        return plain(tolist())
    if isinstance(obj, float) and not math.isfinite(obj):
        return obj  # json writes NaN/Infinity and reads them back
    return obj


def _newest_run_dir(out_root: Path) -> str | None:
    try:
        dirs = [p for p in out_root.iterdir() if p.is_dir()]
    except OSError:
        return None
    if not dirs:
        return None
    return str(max(dirs, key=lambda p: p.stat().st_mtime).resolve())


def _now() -> str:
    import datetime as _dt

    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="milliseconds")
