"""Running sweeps: tables, engines, cache, resume after a crash, failing cases."""
from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tfc.io.records import read_manifest
from tfc.sweep import read_netcdf, run_sweep

from _wf import wedge_closed_form  # noqa: E402  (tests/sweep is on sys.path under pytest)

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
STABLE = ("case_id", "config_hash", "test_wedge.h_out_nm", "U_m_s", "status", "load_N",
          "load_gf", "pressure.max_kPa", "pressure.x_max_mm", "h_nm.0", "h_nm.1", "error")


def stable(rows):
    """The engine-independent part of a table (no wall times, run dirs or cache flags)."""
    return [{k: r.get(k) for k in STABLE} for r in rows]


def read_csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_serial_sweep_writes_records_table_and_plots(tmp_path, make_sweep):
    res = run_sweep(make_sweep(extra_sweep={"plots": True}), engine="serial", out_root=tmp_path)
    assert res.counts == {"cases": 6, "unique": 6, "cached": 0, "ran": 6, "ok": 6, "failed": 0,
                          "pending": 0}
    assert res.ok
    man = read_manifest(res.run_dir)
    assert man["kind"] == "sweep" and man["status"] == "ok"
    assert man["sweep"]["counts"]["ok"] == 6
    assert res.columns[:5] == ["case_id", "config_hash", "test_wedge.h_out_nm", "U_m_s", "status"]
    assert res.columns[-3:] == ["wall_s", "run_dir", "error"]
    # numbers: the closed-form wedge load for each case
    for r in res.rows:
        cf = wedge_closed_form(1.8e-5, r["U_m_s"], 1e-3, 60e-9, r["test_wedge.h_out_nm"] * 1e-9)
        assert r["load_N"] == pytest.approx(cf["load_per_width"] * 0.7e-3, rel=1e-12)
        assert r["h_nm.1"] == r["test_wedge.h_out_nm"]
        # each case has its own finished run record under the sweep's cases/
        rd = Path(r["run_dir"])
        assert rd.parent.parent == (res.run_dir / "cases").resolve()
        assert read_manifest(rd)["status"] == "ok"
    # CSV, netCDF and JSON tables agree
    rows_csv = read_csv(res.run_dir / "table.csv")
    assert [r["case_id"] for r in rows_csv] == [f"c{i:04d}" for i in range(6)]
    assert [float(r["load_N"]) for r in rows_csv] == res.column("load_N")
    nc = read_netcdf(res.run_dir / "table.nc")
    assert nc["load_N"] == res.column("load_N")
    assert nc["config_hash"] == res.column("config_hash")
    assert nc["status"] == ["ok"] * 6
    tab = json.loads((res.run_dir / "table.json").read_text())
    assert tab["columns"] == res.columns
    # comparison plots: one per numeric headline result
    assert (res.run_dir / "plots" / "load_N.png").stat().st_size > 1000
    assert (res.run_dir / "plots" / "pressure.max_kPa.png").is_file()


def test_engines_give_identical_tables(tmp_path, make_sweep):
    pytest.importorskip("distributed")
    doc = make_sweep(nx=24, ny=12)
    serial = run_sweep(doc, engine="serial", out_root=tmp_path / "s")
    pool = run_sweep(doc, engine="process", jobs=2, out_root=tmp_path / "p")
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        dask = run_sweep(doc, scheduler=cluster.scheduler_address, out_root=tmp_path / "d")
    assert dask.engine["scheduler"] == cluster.scheduler_address
    assert pool.engine["engine"] == "process" and dask.engine["engine"] == "dask"
    assert serial.counts["ran"] == pool.counts["ran"] == dask.counts["ran"] == 6
    extra = ("fv_load_N", "side_leakage_ratio")
    for other in (pool, dask):
        assert stable(other.rows) == stable(serial.rows)
        assert other.column("fv_load_N") == serial.column("fv_load_N")
        assert other.columns == serial.columns
    assert all(c in serial.columns for c in extra)
    # the workers ran in other processes
    assert {Path(r).parent.name for r in pool.column("run_dir")} == {f"c{i:04d}" for i in range(6)}


def test_second_run_is_all_cache_hits(tmp_path, make_sweep):
    doc = make_sweep()
    first = run_sweep(doc, engine="serial", out_root=tmp_path)
    second = run_sweep(doc, engine="serial", out_root=tmp_path)
    assert second.counts["ran"] == 0 and second.counts["cached"] == 6
    assert second.run_dir != first.run_dir
    assert stable(second.rows) == stable(first.rows)
    assert second.column("run_dir") == first.column("run_dir")   # reuses the recorded runs
    assert all(second.column("cached")) and not any(first.column("cached"))
    assert not (second.run_dir / "cases").exists()
    # the same column order from the cache as from a fresh run
    header = [(r / "table.csv").read_text().splitlines()[0] for r in (first.run_dir, second.run_dir)]
    assert header[0] == header[1]
    # a larger sweep that contains the first one only runs the new cases
    bigger = run_sweep(make_sweep(h_out=(20.0, 30.0, 40.0, 50.0)), engine="serial",
                       out_root=tmp_path)
    assert bigger.counts["ran"] == 2 and bigger.counts["cached"] == 6
    # use_cache=False runs everything again
    again = run_sweep(doc, engine="serial", out_root=tmp_path, use_cache=False)
    assert again.counts["ran"] == 6


def test_failing_case_is_recorded_and_the_rest_go_on(tmp_path, make_sweep):
    doc = make_sweep(h_out=(20.0, 30.0), speeds=(10.0,), zip_fail=[(False, 1e-5), (True, 2e-5)])
    res = run_sweep(doc, engine="serial", out_root=tmp_path)
    assert res.counts["ok"] == 2 and res.counts["failed"] == 2 and not res.ok
    failed = [r for r in res.rows if r["status"] == "failed"]
    assert [r["case_id"] for r in failed] == ["c0001", "c0003"]
    assert all("ValueError: test_wedge.fail is set" in r["error"] for r in failed)
    assert all(r["load_N"] is None for r in failed)
    # the failed case's own run record says so, with the error
    man = read_manifest(failed[0]["run_dir"])
    assert man["status"] == "failed" and "test_wedge.fail" in man["error"]
    rows_csv = read_csv(res.run_dir / "table.csv")
    assert [r["status"] for r in rows_csv] == ["ok", "failed", "ok", "failed"]
    assert read_manifest(res.run_dir)["status"] == "ok"
    # by default failed cases are retried; keep_failed reuses the recorded failure
    again = run_sweep(doc, engine="serial", out_root=tmp_path)
    assert again.counts["ran"] == 2 and again.counts["cached"] == 2
    kept = run_sweep(doc, engine="serial", out_root=tmp_path, retry_failed=False)
    assert kept.counts["ran"] == 0 and kept.counts["failed"] == 2
    assert kept.column("error") == res.column("error")


def test_on_failure_record_states_the_failed_cases(tmp_path, make_sweep):
    doc = make_sweep(h_out=(20.0, 30.0), speeds=(10.0,), zip_fail=[(False, 1e-5), (True, 2e-5)])
    res = run_sweep(doc, engine="serial", out_root=tmp_path)
    assert res.termination == ('2 of 4 cases failed, recorded (on_failure = "record"): c0001, c0003')
    assert json.loads((res.run_dir / "summary.json").read_text())["termination"] == res.termination
    ok = run_sweep(make_sweep(h_out=(20.0,), speeds=(10.0,)), engine="serial", out_root=tmp_path)
    assert ok.termination == "complete"


@pytest.mark.parametrize("engine", ["serial", "process"])
def test_on_failure_error_stops_at_the_first_failed_case(tmp_path, make_sweep, engine):
    """``[sweep] on_failure = "error"``: the first failed case ends the sweep with its error; the
    table keeps the cases that finished (the rest pending) and the sweep record says failed."""
    from tfc.sweep.core import SweepCaseFailed

    doc = make_sweep(h_out=(20.0, 30.0), speeds=(10.0,), zip_fail=[(False, 1e-5), (True, 2e-5)],
                     extra_sweep={"on_failure": "error"})
    with pytest.raises(SweepCaseFailed, match=r"sweep case c000[13] failed .*test_wedge.fail is set"):
        run_sweep(doc, engine=engine, jobs=1, out_root=tmp_path / "out")
    (run,) = (p for p in (tmp_path / "out").glob("sweep-*") if p.name != "sweep-cache")
    assert read_manifest(run)["status"] == "failed" and (run / "error.txt").is_file()
    rows = read_csv(run / "table.csv")
    assert rows[0]["status"] == "ok" and rows[1]["status"] == "failed"   # one worker: in case order
    assert {r["status"] for r in rows[2:]} <= {"pending", "ok", "failed"}
    assert json.loads((run / "summary.json").read_text())["termination"].startswith("stopped at the failed case")
    # a cached failure stops it too, before anything runs
    with pytest.raises(SweepCaseFailed):
        run_sweep(doc, engine="serial", out_root=tmp_path / "out", retry_failed=False,
                  cache_dir=tmp_path / "out" / "sweep-cache")


def test_on_failure_is_a_declared_sweep_option(make_sweep):
    from tfc.errors import ConfigError
    from tfc.sweep import load_sweep

    with pytest.raises(ConfigError, match=r"sweep.on_failure.*did you mean 'error'"):
        load_sweep(make_sweep(extra_sweep={"on_failure": "eror"}))
    assert load_sweep(make_sweep(extra_sweep={"on_failure": "error"})).on_failure == "error"


def _assert_clean_cache(cache: Path, n_expected: int) -> None:
    files = sorted(cache.iterdir())
    assert not [f for f in files if f.name.startswith(".") or ".tmp" in f.name], files
    assert len(files) == n_expected
    for f in files:
        entry = json.loads(f.read_text())
        assert entry["status"] == "ok" and entry["config_hash"] == f.stem


def test_interrupted_serial_sweep_resumes(tmp_path, make_sweep, monkeypatch):
    doc = make_sweep()                       # h_out 20, 30, 40 x speeds 5, 10: case 2 is h=30
    monkeypatch.setenv("TFC_TEST_WEDGE_CRASH", "interrupt@30")
    with pytest.raises(KeyboardInterrupt):
        run_sweep(doc, engine="serial", out_root=tmp_path)
    (killed,) = [p for p in tmp_path.iterdir() if p.name.startswith("sweep-") and p.name != "sweep-cache"]
    man = read_manifest(killed)
    assert man["status"] == "interrupted" and "KeyboardInterrupt" in man["error"]
    partial = read_csv(killed / "table.csv")
    assert [r["status"] for r in partial] == ["ok", "ok"] + ["pending"] * 4
    _assert_clean_cache(tmp_path / "sweep-cache", 2)
    monkeypatch.delenv("TFC_TEST_WEDGE_CRASH")
    res = run_sweep(doc, engine="serial", out_root=tmp_path)
    assert res.counts["cached"] == 2 and res.counts["ran"] == 4 and res.ok
    assert res.column("cached") == [True, True, False, False, False, False]
    _assert_clean_cache(tmp_path / "sweep-cache", 6)


def test_killed_sweep_process_resumes(tmp_path, make_sweep):
    """A sweep process that dies mid-case (os._exit) leaves no corrupt record; re-run resumes."""
    doc = make_sweep()
    (tmp_path / "sw.json").write_text(json.dumps(doc))
    script = ("import json, sys; from tfc.sweep import run_sweep; "
              "run_sweep(json.load(open(sys.argv[1])), engine='serial', out_root=sys.argv[2])")
    env = {**os.environ, "TFC_TEST_WEDGE_CRASH": "exit@30",
           "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.run([sys.executable, "-c", script, str(tmp_path / "sw.json"),
                           str(tmp_path / "out")], env=env, cwd=REPO, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 3, proc.stderr
    out = tmp_path / "out"
    _assert_clean_cache(out / "sweep-cache", 2)
    (killed,) = [p for p in out.iterdir() if p.name.startswith("sweep-") and p.name != "sweep-cache"]
    assert read_manifest(killed)["status"] == "running"      # it never finished
    half = list((killed / "cases" / "c0002").iterdir())       # the case that was running
    assert len(half) == 1 and read_manifest(half[0])["status"] == "running"
    res = run_sweep(doc, engine="serial", out_root=out)
    assert res.counts["cached"] == 2 and res.counts["ran"] == 4 and res.ok
    rows = read_csv(res.run_dir / "table.csv")
    assert len(rows) == 6 and all(r["status"] == "ok" for r in rows)
    assert all(float(r["load_N"]) > 0 for r in rows)
    _assert_clean_cache(out / "sweep-cache", 6)


def test_ctrl_c_stops_a_process_pool_sweep_cleanly(tmp_path, make_sweep):
    """SIGINT to a pool sweep: the workers stop, the partial table is written, re-run resumes."""
    doc = make_sweep(h_out=(20.0, 30.0, 40.0, 50.0), speeds=(10.0,))
    (tmp_path / "sw.json").write_text(json.dumps(doc))
    script = ("import json, signal, sys\n"
              "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
              "from tfc.sweep import run_sweep\n"
              "if __name__ == '__main__':\n"
              "    try:\n"
              "        run_sweep(json.load(open(sys.argv[1])), engine='process', jobs=2,\n"
              "                  out_root=sys.argv[2])\n"
              "    except KeyboardInterrupt:\n"
              "        sys.exit(130)\n")
    (tmp_path / "run.py").write_text(script)
    env = {**os.environ, "TFC_TEST_WEDGE_CRASH": "sigint-parent@30",
           "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.run([sys.executable, str(tmp_path / "run.py"), str(tmp_path / "sw.json"),
                           str(tmp_path / "out")], env=env, cwd=REPO, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 130, proc.stderr
    out = tmp_path / "out"
    (killed,) = [p for p in out.iterdir() if p.name.startswith("sweep-") and p.name != "sweep-cache"]
    man = read_manifest(killed)
    assert man["status"] == "interrupted" and "KeyboardInterrupt" in man["error"]
    partial = read_csv(killed / "table.csv")
    assert partial[1]["status"] == "pending"               # the interrupted case
    n_done = sum(r["status"] == "ok" for r in partial)
    # a case that finished in its worker just before the interrupt is committed to the cache
    # although the table (written by the sweep process) still calls it pending
    n_committed = len(list((out / "sweep-cache").iterdir()))
    assert n_done <= n_committed <= 3
    _assert_clean_cache(out / "sweep-cache", n_committed)
    res = run_sweep(doc, engine="serial", out_root=out)
    assert res.counts["cached"] == n_committed and res.counts["ran"] == 4 - n_committed
    assert res.ok


def test_process_pool_survives_a_dying_worker(tmp_path, make_sweep, monkeypatch):
    monkeypatch.setenv("TFC_TEST_WEDGE_CRASH", "exit@30")   # inherited by the spawned workers
    res = run_sweep(make_sweep(h_out=(20.0, 30.0, 40.0), speeds=(10.0,)), engine="process",
                    jobs=2, out_root=tmp_path)
    assert [r["status"] for r in res.rows] == ["ok", "failed", "ok"]
    assert "worker process died" in res.rows[1]["error"]
    # the lost case is not cached: it runs again next time
    monkeypatch.delenv("TFC_TEST_WEDGE_CRASH")
    again = run_sweep(make_sweep(h_out=(20.0, 30.0, 40.0), speeds=(10.0,)), engine="serial",
                      out_root=tmp_path)
    assert again.counts["ran"] == 1 and again.ok


def test_duplicate_configurations_run_once(tmp_path, make_sweep):
    res = run_sweep(make_sweep(h_out=(20.0, 20.0), speeds=(10.0,)), engine="serial",
                    out_root=tmp_path)
    assert res.counts["cases"] == 2 and res.counts["unique"] == 1 and res.counts["ran"] == 1
    assert res.rows[0]["run_dir"] == res.rows[1]["run_dir"]
    assert res.rows[0]["case_id"] != res.rows[1]["case_id"]


def test_progress_lines(tmp_path, make_sweep, caplog):
    import logging

    with caplog.at_level(logging.INFO, logger="tfc.sweep"):
        run_sweep(make_sweep(speeds=(10.0,)), engine="serial", out_root=tmp_path)
    lines = [r.getMessage() for r in caplog.records if r.getMessage().startswith("sweep [")]
    assert len(lines) == 3
    assert "done 3/3, running 0, failed 0, ETA 0 s" in lines[-1]
    assert "ETA" in lines[0] and "running 1" in lines[0]


@pytest.mark.parametrize("engine, kw", [("process", {"jobs": 2}), ("dask", {"dask_local": 2})])
def test_workers_run_single_threaded_blas(tmp_path, wf_path, engine, kw):
    if engine == "dask":
        pytest.importorskip("distributed")
    before = os.environ.get("OMP_NUM_THREADS")
    doc = {"base": {"workflow": "test-env"},
           "sweep": {"imports": [str(wf_path)], "plots": False,
                     "axes": [{"field": "test_env.tag", "values": [1, 2, 3, 4]}]}}
    res = run_sweep(doc, engine=engine, out_root=tmp_path, **kw)
    assert res.ok
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        assert res.column(var) == ["1"] * 4
    assert os.getpid() not in res.column("pid")
    assert len(set(res.column("pid"))) <= 2
    assert os.environ.get("OMP_NUM_THREADS") == before      # the parent is left as it was


def test_an_edited_input_file_is_recomputed_not_served_from_the_cache(tmp_path, make_sweep):
    """The cache key holds the content of every file a case reads (issue: stale results)."""
    params = tmp_path / "wedge_params.toml"
    params.write_text("h_in_nm = 60.0\n")
    doc = make_sweep(h_out=(20.0,), speeds=(5.0, 10.0), params_file="wedge_params.toml")
    first = run_sweep(doc, engine="serial", out_root=tmp_path / "out", base_dir=tmp_path)
    again = run_sweep(doc, engine="serial", out_root=tmp_path / "out", base_dir=tmp_path)
    assert first.counts["ran"] == 2 and again.counts["cached"] == 2
    params.write_text("h_in_nm = 80.0\n")
    edited = run_sweep(doc, engine="serial", out_root=tmp_path / "out", base_dir=tmp_path)
    assert edited.counts["ran"] == 2 and edited.counts["cached"] == 0
    assert all(a != b for a, b in zip(edited.column("load_N"), first.column("load_N")))
