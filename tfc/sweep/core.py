"""``run_sweep``: expand a sweep into cases, reuse cached ones, run the rest on an engine, and
write the sweep's run record (table, comparison plots, summary)."""
from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from ..errors import TfcError
from ..io.records import DEFAULT_ROOT, RunRecord
from ..progress import progress
from . import table as tbl
from ..workflows.engines import make_engine
from .plots import comparison_figures, numeric_columns
from .spec import SweepSpec, load_sweep, value_text
from ..workflows.worker import make_task, read_cache_entry

log = logging.getLogger(__name__)

CACHE_DIRNAME = "sweep-cache"


class SweepCaseFailed(TfcError, RuntimeError):
    """A case of a sweep with ``on_failure = "error"`` failed: the sweep stopped there (its table
    holds the cases that finished; the others are ``pending``)."""

    def __init__(self, case_id: str, error: str | None):
        self.case_id, self.error = case_id, error
        super().__init__(f"sweep case {case_id} failed (on_failure = \"error\" stops the sweep): {error}")


@dataclass
class SweepResult:
    """The outcome of :func:`run_sweep`.

    Attributes
    ----------
    run_dir
        The sweep's run directory (``table.csv``, ``table.nc``, ``plots/``, ``cases/``).
    columns, rows
        The sweep table: one dict per case, in case order, keyed by ``columns``.
    counts
        ``cases`` (rows), ``unique`` (distinct configurations), ``cached`` (reused from the
        cache), ``ran`` (run now), ``ok``, ``failed``, ``pending`` (not run: interrupted).
    engine
        The engine's description (name, workers, scheduler).
    """

    run_dir: Path
    columns: list[str]
    rows: list[dict[str, Any]]
    counts: dict[str, int]
    engine: dict[str, Any]
    wall_s: float
    cache_dir: Path
    files: dict[str, str] = field(default_factory=dict)
    #: how the sweep ended: ``complete``, the failed cases it recorded, or where it stopped
    termination: str = "complete"

    @property
    def ok(self) -> bool:
        """True when every case finished without error."""
        return self.counts.get("failed", 0) == 0 and self.counts.get("pending", 0) == 0

    def column(self, name: str) -> list[Any]:
        """One column of the table, in case order."""
        return [r.get(name) for r in self.rows]

    def summary(self) -> dict[str, Any]:
        return {"run_dir": str(self.run_dir), "counts": dict(self.counts), "termination": self.termination,
                "engine": self.engine, "wall_s": self.wall_s, "cache_dir": str(self.cache_dir), "files": self.files,
                "columns": self.columns, "rows": self.rows}


def run_sweep(path_or_doc: str | Path | Mapping[str, Any], engine: str = "process",
              jobs: int | None = None, scheduler: str | None = None,
              dask_local: int | None = None, out_root: str | Path | None = None, *,
              cache_dir: str | Path | None = None, use_cache: bool = True,
              retry_failed: bool = True, base_dir: str | Path | None = None) -> SweepResult:
    """Run a parameter sweep (see ``docs/sweeps.md``).

    Parameters
    ----------
    path_or_doc
        A sweep TOML path, or the parsed sweep document.
    engine
        ``"serial"`` (in-process), ``"process"`` (local process pool) or ``"dask"``.
    jobs
        Worker processes of the process engine (default: the number of usable cores); with
        ``engine="dask"`` and no ``scheduler``, the LocalCluster size if ``dask_local`` is unset.
    scheduler
        Address of a running Dask scheduler (``tcp://HOST:PORT``); implies ``engine="dask"``.
    dask_local
        Start a Dask ``LocalCluster`` with this many single-threaded worker processes.
    out_root
        Root of run records (default ``./results``); the sweep record is
        ``<out_root>/sweep-<UTC>-<hash>/`` and each case's record lies under its ``cases/``.
    cache_dir
        Case cache directory (default: ``[sweep] cache`` of the file, else
        ``<out_root>/sweep-cache``); one JSON entry per case configuration hash.
    use_cache
        Reuse finished cases found in the cache (entries are always written).
    retry_failed
        Re-run cases whose cache entry records a failure (default); ``False`` reuses the
        recorded failure.
    base_dir
        Directory for relative paths when ``path_or_doc`` is a mapping (default: cwd).

    Returns
    -------
    SweepResult

    Raises
    ------
    tfc.errors.ConfigError
        For an invalid sweep file or engine choice, before anything runs.
    SweepCaseFailed
        With ``[sweep] on_failure = "error"``, at the first failed case (a cached failure
        included); the sweep's table is written with the cases that finished.
    """
    if scheduler or dask_local:
        engine = "dask" if engine == "process" else engine
    spec = load_sweep(path_or_doc, base_dir)
    eng = make_engine(engine, jobs=jobs, scheduler=scheduler, dask_local=dask_local,
                      imports=spec.imports)
    root = Path(out_root) if out_root is not None else DEFAULT_ROOT
    cache = Path(cache_dir) if cache_dir is not None else (spec.cache or root / CACHE_DIRNAME)
    cache = cache.resolve()
    cache.mkdir(parents=True, exist_ok=True)
    cases = spec.cases()
    t0 = time.perf_counter()

    with RunRecord.create("sweep", spec.resolved(), out_root=root, base_dir=spec.base_dir) as rec:
        rec.extra["sweep"] = {"name": spec.name, "engine": eng.describe(), "cache_dir": str(cache),
                              "n_cases": len(cases)}
        cases_root = rec.path.resolve() / "cases"
        outcomes: dict[str, dict[str, Any]] = {}
        unique: dict[str, Any] = {}
        for c in cases:
            unique.setdefault(c.config_hash, c)
        if use_cache:
            for h in unique:
                entry = read_cache_entry(cache, h)
                if entry is not None and (entry["status"] == "ok" or not retry_failed):
                    outcomes[h] = {**entry, "cached": True}
        tasks = [make_task(c.case_id, h, c.doc, spec.base_dir, cases_root / c.case_id, cache,
                           spec.imports)
                 for h, c in unique.items() if h not in outcomes]
        log.info("sweep %s: %d cases (%d distinct), %d from the cache, %d to run on %s",
                 spec.name, len(cases), len(unique), len(outcomes), len(tasks), eng.describe())

        def finish_table(interrupted: bool, termination: str | None = None) -> SweepResult:
            result = _write_outputs(rec, spec, cases, outcomes, eng.describe(), cache,
                                    time.perf_counter() - t0, plots=not interrupted, termination=termination)
            rec.extra["sweep"]["counts"] = result.counts
            return result

        def stop_at(out: dict[str, Any]) -> None:
            """``on_failure = "error"``: the first failed case ends the sweep."""
            if spec.on_failure == "error" and out["status"] != "ok":
                raise SweepCaseFailed(out["case_id"], out.get("error"))

        try:
            for out in sorted(outcomes.values(), key=lambda o: o["case_id"]):   # a cached failure
                stop_at(out)
            with rec.stage("run"), progress("sweep", total=len(tasks), logger=log) as prog:
                tracker = _Tracker(prog, len(tasks), eng)

                def on_result(out: dict[str, Any]) -> None:
                    outcomes[out["config_hash"]] = {**out, "cached": False}
                    tracker.step(out)
                    stop_at(out)

                eng.run(tasks, on_result)
        except BaseException as exc:
            ended = (f"stopped at the failed case {exc.case_id} (on_failure = \"error\")"
                     if isinstance(exc, SweepCaseFailed) else f"interrupted ({type(exc).__name__})")
            try:
                finish_table(interrupted=True, termination=ended)
            except Exception:  # the original error matters more than the partial table
                log.exception("could not write the partial sweep table")
            raise
        with rec.stage("table"):
            result = finish_table(interrupted=False)
        n_failed = result.counts.get("failed", 0)
        if cases and n_failed == len(cases):
            rec.outcome = ("failed", f"every case failed ({n_failed} of {len(cases)}); see table.csv")
    log.info("sweep %s done: %s (%s)", spec.name, result.counts, rec.path)
    return result


class _Tracker:
    """done / running / failed and an ETA, one progress line per finished case."""

    def __init__(self, prog, total: int, engine) -> None:
        self.prog, self.total, self.engine = prog, total, engine
        self.done = self.failed = 0
        self.t0 = time.perf_counter()

    def step(self, out: Mapping[str, Any]) -> None:
        self.done += 1
        self.failed += out["status"] != "ok"
        left = self.total - self.done
        running = min(self.engine.concurrency, left)
        elapsed = time.perf_counter() - self.t0
        eta = elapsed / self.done * left
        wall = out.get("wall_s")
        took = f"{wall:.1f} s" if isinstance(wall, float) and math.isfinite(wall) else "-"
        self.prog.step(f"{out['case_id']} {out['status']} ({took}) | done {self.done}/"
                       f"{self.total}, running {running}, failed {self.failed}, "
                       f"ETA {_fmt_eta(eta) if left else '0 s'}")


def _fmt_eta(s: float) -> str:
    if s < 90:
        return f"{s:.0f} s"
    if s < 5400:
        return f"{s / 60:.1f} min"
    return f"{s / 3600:.1f} h"


def _write_outputs(rec: RunRecord, spec: SweepSpec, cases, outcomes, engine: dict,
                   cache: Path, wall: float, plots: bool, termination: str | None = None) -> SweepResult:
    axis_labels = [a.label for a in spec.axes]
    reserved = set(tbl.LEAD_COLUMNS) | set(tbl.STATUS_COLUMNS) | set(tbl.TAIL_COLUMNS) \
        | set(axis_labels)
    rows: list[dict[str, Any]] = []
    for c in cases:
        out = outcomes.get(c.config_hash)
        row: dict[str, Any] = {"case_id": c.case_id, "config_hash": c.config_hash}
        for a in spec.axes:
            row[a.label] = value_text(c.values[a.field])
        flat: dict[str, Any] = {}
        if out is None:
            row.update(status="pending", cached=False)
            tail = {"wall_s": None, "run_dir": None, "error": None}
        else:
            row.update(status=out["status"], cached=bool(out.get("cached")))
            for k, v in tbl.flatten(out.get("headline") or {}).items():
                flat[f"headline.{k}" if k in reserved else k] = v
            tail = {"wall_s": out.get("wall_s"), "run_dir": out.get("run_dir"),
                    "error": out.get("error")}
        row["_headline_flat"], row["_index"] = flat, c.index
        row.update(flat)
        row.update(tail)
        rows.append(row)
    hcols = tbl.headline_columns(rows, sorted(reserved))
    columns = [*tbl.LEAD_COLUMNS, *axis_labels, *tbl.STATUS_COLUMNS, *hcols, *tbl.TAIL_COLUMNS]
    counts = {
        "cases": len(rows),
        "unique": len({c.config_hash for c in cases}),
        "cached": sum(1 for o in outcomes.values() if o.get("cached")),
        "ran": sum(1 for o in outcomes.values() if not o.get("cached")),
        "ok": sum(r["status"] == "ok" for r in rows),
        "failed": sum(r["status"] == "failed" for r in rows),
        "pending": sum(r["status"] == "pending" for r in rows),
    }
    files: dict[str, str] = {}
    files["table.csv"] = str(rec.write_csv("table.csv", columns, tbl.csv_rows(columns, rows)))
    with rec.atomic_path("table.nc") as tmp:
        tbl.write_netcdf(tmp, columns, rows, {
            "title": f"tfc sweep {spec.name}", "sweep_hash": rec.config_hash,
            "engine": engine.get("engine", ""), "source": spec.source or "(document)",
            "axes": ", ".join(f"{a.label}={a.field}" for a in spec.axes)})
    files["table.nc"] = str(rec.path / "table.nc")
    public = [{c: r.get(c) for c in columns} for r in rows]
    files["table.json"] = str(rec.write_json("table.json", {"columns": columns, "rows": public}))
    if plots and spec.plots:
        metrics = numeric_columns(hcols, rows)
        if isinstance(spec.plots, list):
            missing = [m for m in spec.plots if m not in metrics]
            if missing:
                log.warning("sweep.plots: no numeric headline column %s", ", ".join(missing))
            metrics = [m for m in spec.plots if m in metrics]
        for metric, fig in comparison_figures(spec.dimensions, rows, metrics):
            name = f"plots/{tbl.nc_name(metric, set())}.png"
            files[name] = str(rec.save_figure(name, fig))
    if termination is None:
        termination = "complete" if not counts["failed"] else (
            f"{counts['failed']} of {counts['cases']} cases failed, recorded (on_failure = \"record\"): "
            + ", ".join(r["case_id"] for r in rows if r["status"] == "failed"))
    result = SweepResult(run_dir=rec.path, columns=columns, rows=public, counts=counts,
                         engine=engine, wall_s=wall, cache_dir=cache, files=files, termination=termination)
    rec.write_json("summary.json", {k: v for k, v in result.summary().items() if k != "rows"})
    return result
