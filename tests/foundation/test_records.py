import json
import os

import numpy as np
import pytest

from tfc.io import atomic
from tfc.io.atomic import atomic_write
from tfc.io.records import RunRecord, config_hash, read_manifest


def test_layout_and_manifest(tmp_path):
    cfg = {"disk": {"rpm": 7200.0}, "case": {"name": "x"}}
    with RunRecord.create("static", cfg, tmp_path) as rec:
        with rec.stage("solve"):
            rec.write_json("summary.json", {"fh_nm": 10.0, "a": np.float64(1.5)})
            rec.write_csv("fields.csv", ["x_mm", "p_Pa"], np.array([[0.0, 1.0], [1.0, 2.0]]))
            rec.write_npz("fields.npz", p=np.ones(3))
    name = rec.path.name
    kind, stamp, short = name.split("-")[0], name.split("-")[1], name.split("-")[2]
    assert kind == "static" and stamp.endswith("Z") and short == config_hash(cfg)[:8]
    files = sorted(p.name for p in rec.path.iterdir())
    assert files == ["citations.txt", "config.toml", "fields.csv", "fields.npz", "manifest.json", "report.html",
                     "summary.json"]
    m = read_manifest(rec.path)
    assert m["status"] == "ok" and m["config_hash"] == config_hash(cfg)
    assert {"python", "numpy", "scipy", "scikit-fem"} <= set(m["versions"])
    assert m["stage_wall_s"]["solve"] >= 0 and m["tfc_version"]
    assert m["started_utc"] and m["ended_utc"]
    assert (rec.path / "fields.csv").read_text().splitlines()[0] == "x_mm,p_Pa"
    assert json.loads((rec.path / "summary.json").read_text())["a"] == 1.5


def test_config_hash_ignores_key_order():
    assert config_hash({"a": 1, "b": {"c": 2, "d": 3}}) == config_hash({"b": {"d": 3, "c": 2}, "a": 1})
    assert config_hash({"a": 1}) != config_hash({"a": 2})


def test_never_overwrites_an_existing_run(tmp_path):
    cfg = {"a": 1}
    paths = set()
    for _ in range(5):  # same config, same second: five distinct directories
        with RunRecord.create("k", cfg, tmp_path) as rec:
            rec.write_text("x.txt", str(rec.path))
        paths.add(rec.path)
    assert len(paths) == 5
    for p in paths:
        assert (p / "x.txt").read_text() == str(p)


def test_failed_run_is_marked_failed(tmp_path):
    with pytest.raises(RuntimeError):
        with RunRecord.create("k", {"a": 1}, tmp_path) as rec:
            raise RuntimeError("solver exploded")
    m = read_manifest(rec.path)
    assert m["status"] == "failed" and "solver exploded" in m["error"]
    assert "RuntimeError" in (rec.path / "error.txt").read_text()


def test_crash_mid_write_leaves_no_partial_file(tmp_path):
    target = tmp_path / "data.csv"
    with pytest.raises(KeyboardInterrupt):
        with atomic_write(target) as fh:
            fh.write("x_mm,y_mm\n1,2\n")
            raise KeyboardInterrupt  # the process is interrupted half way
    assert not target.exists()
    assert list(tmp_path.iterdir()) == []  # no temporary left behind either


def test_crash_during_rename_keeps_old_content(tmp_path, monkeypatch):
    target = tmp_path / "summary.json"
    target.write_text('{"old": true}')

    def boom(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(atomic.os, "replace", boom)
    with pytest.raises(OSError):
        with atomic_write(target) as fh:
            fh.write('{"new": ')
    assert target.read_text() == '{"old": true}'
    assert sorted(p.name for p in tmp_path.iterdir()) == ["summary.json"]


def test_writes_stay_inside_the_run_directory(tmp_path):
    with RunRecord.create("k", {}, tmp_path) as rec:
        with pytest.raises(ValueError, match="outside"):
            rec.write_text("../escape.txt", "x")


def test_atomic_write_refuses_overwrite_when_asked(tmp_path):
    p = tmp_path / "a.txt"
    p.write_text("keep")
    with pytest.raises(FileExistsError):
        with atomic_write(p, overwrite=False) as fh:
            fh.write("new")
    assert p.read_text() == "keep"


def test_record_files_are_group_readable(tmp_path):
    """Run records are shared: every file gets 0666 less the umask (0644 under umask 022),
    not the 0600 of a temporary file; files in sub-folders too."""
    old = os.umask(0o022)
    try:
        with RunRecord.create("demo", {"a": 1}, tmp_path) as rec:
            rec.write_text("P_10mW/Usergeom01.dat", "0 1 0 1\n2 2\n")
            rec.write_npz("fields.npz", x=np.zeros(3))
    finally:
        os.umask(old)
    for name in ("P_10mW/Usergeom01.dat", "fields.npz", "manifest.json", "config.toml"):
        assert (rec.path / name).stat().st_mode & 0o777 == 0o644, name
