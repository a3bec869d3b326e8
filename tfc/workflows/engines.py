"""Execution engines: in-process serial, a local process pool, and Dask distributed.

Every engine runs the same :func:`tfc.workflows.worker.run_case` on the same task dicts and hands
each outcome to ``on_result`` in the calling process as soon as it is known, so the numbers
are identical whichever engine ran them; only wall time and run directories differ.

The engines run workflow documents, so they sit with the workflows: a workflow that runs other
workflows in parallel (the dynamic touch-down's powers) and the sweeps above (:mod:`tfc.sweep`)
both use them (``tests/foundation/test_layering.py``).
"""
from __future__ import annotations

import logging
import multiprocessing
import os
import uuid
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Callable, Iterator, Sequence

from ..errors import ConfigError, Problem
from ..registry import Registry
from . import worker

log = logging.getLogger(__name__)

ENGINES = Registry("sweep engine")

OnResult = Callable[[dict[str, Any]], None]


def default_jobs() -> int:
    """The number of CPU cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # pragma: no cover - not on Linux
        return max(1, os.cpu_count() or 1)


def lost_worker_outcome(task: dict[str, Any], detail: str) -> dict[str, Any]:
    """A failed outcome for a case whose worker process died (not cached: it re-runs)."""
    return {"case_id": task["case_id"], "config_hash": task["config_hash"], "status": "failed",
            "headline": {}, "run_dir": worker._newest_run_dir(Path(task["out_root"])),
            "wall_s": float("nan"), "error": detail, "worker": None,
            "finished_utc": worker._now()}


class Engine:
    """Base class: ``run(tasks, on_result)``; ``concurrency`` cases run at once."""

    name = "engine"
    concurrency = 1

    def describe(self) -> dict[str, Any]:
        return {"engine": self.name, "workers": self.concurrency}

    def run(self, tasks: Sequence[dict[str, Any]], on_result: OnResult) -> None:
        raise TypeError(f"{type(self).__name__} does not implement run()")


@ENGINES.register("serial", summary="in-process, one case after another (debugging, tiny sweeps)")
class SerialEngine(Engine):
    """Run the cases one by one in this process."""

    name = "serial"

    def run(self, tasks, on_result):
        for task in tasks:
            on_result(worker.run_case(task))


@contextmanager
def single_thread_environment() -> Iterator[None]:
    """Put one-thread BLAS settings into ``os.environ`` while worker processes are spawned.

    Spawned workers inherit the environment at start, before they import numpy, which is the
    only time these variables take effect. The previous values are restored afterwards.
    """
    saved = {k: os.environ.get(k) for k in worker.SINGLE_THREAD_ENV}
    os.environ.update(worker.SINGLE_THREAD_ENV)
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


@ENGINES.register("process", summary="local process pool (--jobs N, default: the core count)")
class ProcessEngine(Engine):
    """A spawn-context process pool with one BLAS thread per worker.

    A worker that dies (segfault, out-of-memory kill, ``os._exit``) breaks the pool; the cases
    it took down are then re-run one at a time in a fresh single-worker pool, so only the case
    that really kills its worker is recorded as failed.
    """

    name = "process"

    def __init__(self, jobs: int | None = None, imports: Sequence[str] = ()):
        self.concurrency = int(jobs) if jobs else default_jobs()
        self.imports = list(imports)

    def _pool(self, n: int) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("spawn"),
                                   initializer=worker.init_worker, initargs=(self.imports,))

    def run(self, tasks, on_result):
        if not tasks:
            return
        n = min(self.concurrency, len(tasks))
        lost: list[dict[str, Any]] = []
        with single_thread_environment():
            pool = self._pool(n)
            clean = False
            try:
                futures = {}
                for t in tasks:
                    try:
                        futures[pool.submit(worker.run_case, t)] = t
                    except BrokenProcessPool:  # a worker died while the cases were queued
                        lost.append(t)
                for fut in as_completed(futures):
                    try:
                        out = fut.result()
                    except BrokenProcessPool:
                        lost.append(futures[fut])
                        continue
                    on_result(out)
                clean = True
            finally:
                if not clean:  # interrupted: stop the running cases now (they are not committed)
                    _terminate(pool)
                pool.shutdown(wait=clean, cancel_futures=True)
            if lost:
                log.warning("a worker process died; re-running the %d case(s) it took down one "
                            "at a time", len(lost))
                self._isolate(sorted(lost, key=lambda t: t["case_id"]), on_result)

    def _isolate(self, tasks, on_result) -> None:
        pool = self._pool(1)
        clean = False
        try:
            for task in tasks:
                try:
                    out = pool.submit(worker.run_case, task).result()
                except BrokenProcessPool:
                    out = lost_worker_outcome(
                        task, "worker process died while running this case (crash, os._exit "
                              "or killed, e.g. out of memory)")
                    log.warning("case %s: %s", task["case_id"], out["error"])
                    pool.shutdown(wait=True)
                    pool = self._pool(1)
                on_result(out)
            clean = True
        finally:
            if not clean:
                _terminate(pool)
            pool.shutdown(wait=clean, cancel_futures=True)


def _terminate(pool: ProcessPoolExecutor) -> None:
    """Terminate a pool's worker processes (the stdlib has no public way before Python 3.14)."""
    terminate = getattr(pool, "terminate_workers", None)
    if callable(terminate):  # Python >= 3.14
        terminate()
        return
    for proc in list((getattr(pool, "_processes", None) or {}).values()):
        try:
            proc.terminate()
        except (OSError, ValueError):  # already gone
            continue


@ENGINES.register("dask", summary="Dask distributed: --scheduler tcp://HOST:PORT or "
                                  "--dask-local N (a LocalCluster)")
class DaskEngine(Engine):
    """Submit the cases to a Dask distributed cluster (an existing one, or a LocalCluster).

    With ``scheduler`` the engine connects to a running scheduler; otherwise it starts a
    ``LocalCluster(n_workers=dask_local, processes=True, threads_per_worker=1)`` for the
    duration of the sweep. Workers must see the same filesystem as this process (run records
    and the cache are written by the workers) and have tfc and the sweep's plugins installed.
    """

    name = "dask"

    def __init__(self, scheduler: str | None = None, dask_local: int | None = None,
                 imports: Sequence[str] = ()):
        if scheduler and dask_local:
            raise ConfigError([Problem("engine", "give either a scheduler address or "
                                                 "dask_local, not both", scheduler)])
        self.scheduler = scheduler
        self.dask_local = None if scheduler else int(dask_local or default_jobs())
        self.concurrency = self.dask_local or 1
        self.imports = list(imports)

    def describe(self) -> dict[str, Any]:
        return {"engine": self.name, "workers": self.concurrency,
                "scheduler": self.scheduler or f"LocalCluster({self.dask_local})"}

    def _client(self):
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise ConfigError([Problem("engine", "the dask engine needs dask.distributed: "
                                                 "pip install 'tfc[dask]'", "dask")]) from None
        if self.scheduler:
            try:
                client = Client(self.scheduler, timeout="30s")
            except OSError as exc:
                raise ConfigError([Problem("scheduler", f"cannot connect to the Dask scheduler "
                                                        f"{self.scheduler!r}: {exc}",
                                           self.scheduler)]) from None
            return client, None
        with single_thread_environment():
            cluster = LocalCluster(n_workers=self.dask_local, threads_per_worker=1,
                                   processes=True, dashboard_address=None,
                                   env=dict(worker.SINGLE_THREAD_ENV))
        return Client(cluster), cluster

    def run(self, tasks, on_result):
        if not tasks:
            return
        from distributed import as_completed as dask_completed

        client, cluster = self._client()
        try:
            nthreads = sum(client.nthreads().values())
            self.concurrency = max(1, nthreads)
            log.info("dask: %d worker thread(s) at %s", nthreads, client.scheduler.address)
            futures = {}
            for t in tasks:
                key = f"tfc-case-{t['case_id']}-{t['config_hash'][:12]}-{uuid.uuid4().hex[:8]}"
                f = client.submit(worker.run_case, t, pure=False, key=key)
                futures[f] = t
            for fut in dask_completed(list(futures)):
                try:
                    out = fut.result()
                except Exception as exc:  # e.g. KilledWorker: the case could not be run
                    out = lost_worker_outcome(futures[fut], f"dask: {type(exc).__name__}: {exc}")
                    log.warning("case %s: %s", futures[fut]["case_id"], out["error"])
                on_result(out)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()


def make_engine(engine: str = "process", *, jobs: int | None = None, scheduler: str | None = None,
                dask_local: int | None = None, imports: Sequence[str] = ()) -> Engine:
    """Build an engine by name (``"serial"``, ``"process"``, ``"dask"``)."""
    problems = []
    p = ENGINES.check(engine, "engine")
    if p:
        problems.append(p)
    if jobs is not None and (not isinstance(jobs, int) or isinstance(jobs, bool) or jobs < 1):
        problems.append(Problem("jobs", "must be a whole number >= 1", jobs))
    if dask_local is not None and (not isinstance(dask_local, int) or dask_local < 1):
        problems.append(Problem("dask_local", "must be a whole number of workers >= 1", dask_local))
    if engine != "dask" and (scheduler or dask_local):
        problems.append(Problem("engine", f"scheduler/dask_local need engine='dask', got "
                                          f"{engine!r}", engine))
    if problems:
        raise ConfigError(problems)
    if engine == "serial":
        return SerialEngine()
    if engine == "process":
        return ProcessEngine(jobs, imports)
    return DaskEngine(scheduler, dask_local or (jobs if not scheduler else None), imports)
