"""Run records: every computing command writes its own self-describing directory.

``results/<kind>-<UTC timestamp>-<short config hash>/`` holds ``config.toml`` (the resolved
configuration), ``manifest.json`` (tfc version, git commit, config hash, library versions,
start/end time, per-stage wall time, status ok/failed with the error), the run's data and
``report.html``, a self-contained page of all of it (:mod:`tfc.io.report`).
Every file is written atomically; an existing run directory is never reused; a failed run is
marked ``failed`` in its manifest, with the error, instead of being left half-written.
"""
from __future__ import annotations

import csv
import datetime as _dt
import io
import json
import logging
import os
import platform
import subprocess
import sys
import time
import traceback
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterator, Mapping, Sequence

import numpy as np

from .. import __version__
from ..jsonable import config_hash, jsonable as _jsonable  # noqa: F401  (config_hash: imported from here too)
from .atomic import atomic_path, atomic_write

log = logging.getLogger(__name__)

DEFAULT_ROOT = Path("results")


def git_commit() -> str | None:
    """The commit of the tfc source checkout, if it is a git checkout."""
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True,
                             text=True, timeout=5)
    except (OSError, subprocess.SubprocessError):
        return None
    if out.returncode != 0:
        return None
    commit = out.stdout.strip()
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                           capture_output=True, text=True, timeout=5).stdout.strip()
    return commit + ("-dirty" if dirty else "")


def library_versions() -> dict[str, str]:
    """Versions of Python and of every library tfc may use (installed ones; dask where present)."""
    from importlib import metadata

    versions = {"python": platform.python_version(), "numpy": np.__version__}
    for dist in ("scipy", "scikit-fem", "meshio", "matplotlib", "pyamg", "threadpoolctl", "tomli-w",
                 "tqdm", "dask", "distributed"):
        try:
            versions[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:  # an optional library being absent is not an error
            continue
    return versions


def blas_info() -> list[dict[str, Any]]:
    """The loaded BLAS/OpenMP libraries and their thread counts (what the solvers ran with)."""
    try:
        from threadpoolctl import threadpool_info

        return [{k: i.get(k) for k in ("user_api", "internal_api", "version", "num_threads")}
                for i in threadpool_info()]
    except Exception:  # threadpoolctl is a dependency; a failing inspection must not fail a run
        return []


class RunRecord:
    """One run's directory. Use :meth:`create` as a context manager (see module docstring)."""

    def __init__(self, path: Path, kind: str, config: Mapping[str, Any], chash: str):
        self.path, self.kind, self.config, self.config_hash = path, kind, dict(config), chash
        self.stages: dict[str, float] = {}
        self.files: list[str] = []
        self.started = _now()
        self._t0 = time.perf_counter()
        self.status = "running"
        self.error: str | None = None
        self.extra: dict[str, Any] = {}
        self.report = True   # write report.html at finish (tfc.io.report)
        self.citation: str | None = None   # the job's own reference (citations.txt, the report)
        # (status, error) a run that ended without an exception reports instead of "ok" (e.g. a
        # sweep whose every case failed)
        self.outcome: tuple[str, str] | None = None

    # ---- creation ------------------------------------------------------------------------
    @classmethod
    def create(cls, kind: str, config: Mapping[str, Any], out_root: str | os.PathLike | None = None,
               base_dir: str | os.PathLike | None = None, citation: str | None = None) -> "RunRecord":
        """Make a fresh run directory ``<root>/<kind>-<UTC>-<hash8>`` (never an existing one).

        ``citation`` is the job's own reference, first in ``citations.txt`` and the report (a
        workflow's comes from its registry entry: :func:`tfc.workflows.base.run_record`).

        The hash covers the configuration and the content of every file it references
        (:func:`tfc.io.inputs.content_hash`; relative paths resolve against ``base_dir``, default
        the working directory); the manifest lists those files with their SHA-256 (``inputs``).
        """
        from .inputs import content_hash

        from ..resources import check_output_dir

        root = check_output_dir(Path(out_root) if out_root is not None else DEFAULT_ROOT)
        chash, digests = content_hash(config, base_dir)
        stamp = _dt.datetime.now(_dt.timezone.utc).strftime("%Y%m%dT%H%M%S%fZ")
        base = f"{kind}-{stamp}-{chash[:8]}"
        for n in range(1000):
            path = root / (base if n == 0 else f"{base}-{n}")
            try:
                path.mkdir()  # atomic: fails if it exists, so two runs never share a directory
                break
            except FileExistsError:
                continue
        else:  # pragma: no cover - 1000 runs in the same microsecond
            raise FileExistsError(f"could not create a fresh run directory under {root}")
        rec = cls(path, kind, config, chash)
        rec.citation = citation
        if digests:
            rec.extra["inputs"] = digests
        rec._write_config()
        rec._write_manifest()
        log.info("run record %s", path)
        return rec

    def __enter__(self) -> "RunRecord":
        return self

    def __exit__(self, exc_type, exc, tb) -> bool:
        if exc is None:
            self.finish(*(self.outcome or ("ok",)))
        elif isinstance(exc, KeyboardInterrupt):  # Ctrl-C, or SIGTERM through the CLI's handler
            self.finish("interrupted", error=f"interrupted ({type(exc).__name__})")
        else:
            self.finish("failed", error="".join(traceback.format_exception_only(exc_type, exc)).strip(),
                        trace="".join(traceback.format_exception(exc_type, exc, tb)))
        return False

    # ---- timing --------------------------------------------------------------------------
    @contextmanager
    def stage(self, name: str) -> Iterator[None]:
        t0 = time.perf_counter()
        try:
            yield
        finally:
            self.stages[name] = self.stages.get(name, 0.0) + time.perf_counter() - t0

    # ---- writers (all atomic, all inside the run directory) ------------------------------
    def file(self, name: str) -> Path:
        """The path of ``name`` inside the run directory (listed in the manifest once written)."""
        p = (self.path / name).resolve()
        if self.path.resolve() not in p.parents:
            raise ValueError(f"{name!r} is outside the run directory")
        return p

    @contextmanager
    def atomic_path(self, name: str) -> Iterator[Path]:
        with atomic_path(self.file(name)) as tmp:
            yield tmp
        self.files.append(name)  # only a file that exists enters the manifest (not after ENOSPC)

    def write_text(self, name: str, text: str) -> Path:
        p = self.file(name)
        with atomic_write(p) as fh:
            fh.write(text)
        self.files.append(name)
        return p

    def write_bytes(self, name: str, data: bytes) -> Path:
        p = self.file(name)
        with atomic_write(p, "wb") as fh:
            fh.write(data)
        self.files.append(name)
        return p

    def write_json(self, name: str, obj: Any) -> Path:
        return self.write_text(name, json.dumps(_jsonable(obj), indent=2, sort_keys=False) + "\n")

    def write_csv(self, name: str, header: Sequence[str], rows) -> Path:
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(list(header))
        for row in (rows.tolist() if isinstance(rows, np.ndarray) else rows):
            w.writerow([_csv_cell(v) for v in row])
        return self.write_text(name, buf.getvalue())

    def write_npz(self, name: str, **arrays) -> Path:
        with self.atomic_path(name) as tmp:
            with open(tmp, "wb") as fh:
                np.savez_compressed(fh, **arrays)
        return self.path / name

    def save_figure(self, name: str, fig) -> Path:
        with self.atomic_path(name) as tmp:
            fig.savefig(tmp, dpi=150, bbox_inches="tight")
        try:  # free pyplot-managed figures too; a plain Figure needs nothing
            import matplotlib.pyplot as plt
            plt.close(fig)
        except Exception:
            pass
        return self.path / name

    # ---- manifest ------------------------------------------------------------------------
    def finish(self, status: str, error: str | None = None, trace: str | None = None) -> None:
        self.status, self.error = status, error
        self.ended = _now()
        self.stages.setdefault("total", time.perf_counter() - self._t0)
        self.stages["total"] = time.perf_counter() - self._t0
        try:
            if trace:
                self.write_text("error.txt", trace)
            self._write_citations()
            if self.report:
                self._write_report()
            self._write_manifest()
        except OSError as exc:  # e.g. the disk filled up: the original error is the one to report
            log.warning("could not finish the run record %s (%s)", self.path, exc)
            if status == "ok":
                raise

    def _write_citations(self) -> None:
        """``citations.txt``: the references of the job and of every model its settings name
        (:func:`tfc.io.report.citations_for`); like the report, a failure is logged, not raised."""
        from .report import citations_for

        try:
            text = "\n".join(citations_for(self.kind, self.config or {}, self.citation)) + "\n"
        except Exception as exc:  # noqa: BLE001 - the run's results come first
            log.warning("citations.txt of %s not written: %s: %s", self.path, type(exc).__name__, exc)
            return
        self.write_text("citations.txt", text)

    def _write_report(self) -> None:
        """``report.html`` (:mod:`tfc.io.report`). The report only presents what the run wrote: a
        failure to render it is logged and leaves the run's results and status alone."""
        from .report import render_report

        self.files.append("report.html")
        try:
            text = render_report(self.path, self.manifest(), self.config, job_citation=self.citation)
            with atomic_write(self.path / "report.html") as fh:
                fh.write(text)
        except Exception as exc:  # noqa: BLE001 - see docstring
            self.files.remove("report.html")
            log.warning("report.html of %s not written: %s: %s", self.path, type(exc).__name__, exc)

    def manifest(self) -> dict[str, Any]:
        return {
            "kind": self.kind,
            "tfc_version": __version__,
            "git_commit": git_commit(),
            "config_hash": self.config_hash,
            "versions": library_versions(),
            "command": sys.argv,
            "cwd": os.getcwd(),
            "host": platform.node(),
            "blas": blas_info(),
            "started_utc": self.started,
            "ended_utc": getattr(self, "ended", None),
            "stage_wall_s": {k: round(v, 6) for k, v in self.stages.items()},
            "status": self.status,
            "error": self.error,
            "files": sorted(set(self.files)),
            **self.extra,
        }

    def _write_manifest(self) -> None:
        with atomic_write(self.path / "manifest.json") as fh:
            fh.write(json.dumps(_jsonable(self.manifest()), indent=2) + "\n")

    def _write_config(self) -> None:
        import tomli_w

        with atomic_write(self.path / "config.toml", "wb") as fh:
            fh.write(tomli_w.dumps(_tomlable(self.config)).encode())


def read_manifest(run_dir: str | os.PathLike) -> dict[str, Any]:
    return json.loads((Path(run_dir) / "manifest.json").read_text())


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="milliseconds")


def _csv_cell(v):
    if isinstance(v, (float, np.floating)):
        return repr(float(v))
    return v


def _tomlable(obj: Any) -> Any:
    """TOML has no null: drop ``None`` values (they mean "default")."""
    if isinstance(obj, Mapping):
        return {str(k): _tomlable(v) for k, v in obj.items() if v is not None}
    if isinstance(obj, (list, tuple)):
        return [_tomlable(v) for v in obj if v is not None]
    return _jsonable(obj)
