"""Sweep files: expansion, validation errors, table helpers."""
from __future__ import annotations

import math

import numpy as np
import pytest

from tfc.errors import ConfigError
from tfc.sweep import load_sweep, make_engine, read_netcdf
from tfc.workflows.plugins import import_plugins
from tfc.sweep.table import flatten, write_netcdf


def test_product_and_zip_expansion(make_sweep):
    doc = make_sweep(h_out=(20.0, 30.0), speeds=(5.0, 10.0, 15.0),
                     zip_fail=[(False, 1e-5), (False, 2e-5)])
    spec = load_sweep(doc)
    assert spec.n_cases == 2 * 3 * 2
    assert [d.label for d in spec.dimensions] == [
        "test_wedge.h_out_nm", "U_m_s", "test_wedge.fail+test_wedge.mu_Pa_s"]
    cases = spec.cases()
    assert [c.case_id for c in cases[:3]] == ["c0000", "c0001", "c0002"]
    # last dimension fastest; zipped fields move together
    assert cases[0].values == {"test_wedge.h_out_nm": 20.0, "test_wedge.speed_m_s": 5.0,
                               "test_wedge.fail": False, "test_wedge.mu_Pa_s": 1e-5}
    assert cases[1].values["test_wedge.mu_Pa_s"] == 2e-5
    assert cases[2].values["test_wedge.speed_m_s"] == 10.0
    assert cases[-1].index == (1, 2, 1)
    assert cases[-1].doc["test_wedge"]["h_out_nm"] == 30.0
    assert cases[-1].doc["test_wedge"]["h_in_nm"] == 60.0   # base values are kept
    assert len({c.config_hash for c in cases}) == len(cases)
    # the hash depends only on the resolved document
    assert load_sweep(doc).cases()[5].config_hash == cases[5].config_hash


def test_case_fields_go_through_overrides_and_linspace(make_sweep):
    doc = make_sweep()
    doc["sweep"]["axes"] = [{"field": "case.disk.rpm", "linspace": [5400, 7200, 3]}]
    cases = load_sweep(doc).cases()
    assert [c.doc["overrides"]["disk.rpm"] for c in cases] == [5400.0, 6300.0, 7200.0]


def test_base_from_file_relative_to_sweep_file(tmp_path, wf_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "base.toml").write_text(
        'workflow = "test-wedge"\ncase = "mycase.toml"\n[test_wedge]\nh_in_nm = 80.0\n')
    (tmp_path / "sw.toml").write_text(
        f'base = "sub/base.toml"\n[sweep]\nimports = ["{wf_path}"]\n'
        '[[sweep.axes]]\nfield = "test_wedge.h_out_nm"\nvalues = [10.0, 20.0]\n')
    spec = load_sweep(tmp_path / "sw.toml")
    assert spec.name == "sw"
    assert spec.base_dir == (tmp_path / "sub").resolve()
    # a relative case path is made absolute, so the document (and hash) is self-contained
    assert spec.base["case"] == str((tmp_path / "sub" / "mycase.toml").resolve())
    assert spec.cases()[1].doc["test_wedge"] == {"h_in_nm": 80.0, "h_out_nm": 20.0}


@pytest.mark.parametrize("mutate, path, words", [
    (lambda d: d.update(bse=1), "bse", ["did you mean 'base'"]),
    (lambda d: d.pop("base"), "base", ["missing"]),
    (lambda d: d.update(workflow="test-wedge"), "workflow", ["not a sweep file"]),
    (lambda d: d.update(base="nope.toml"), "base", ["no such workflow file"]),
    (lambda d: d["base"].update(workflow="test-wedg"), "base.workflow",
     ["did you mean 'test-wedge'"]),
    (lambda d: d["sweep"].update(axis=[]), "sweep.axis", ["did you mean 'axes'"]),
    (lambda d: d["sweep"]["axes"][0].pop("values"), "sweep.axes[0].values", ["missing"]),
    (lambda d: d["sweep"]["axes"][0].update(values=[]), "sweep.axes[0].values", ["non-empty"]),
    (lambda d: d["sweep"]["axes"][1].update(vals=[1]), "sweep.axes[1].vals",
     ["did you mean 'values'"]),
    (lambda d: d["sweep"]["axes"][0].update(field="test_wedg.h_out_nm"), "sweep.axes[0].field",
     ["unknown field root 'test_wedg'", "did you mean 'test_wedge'"]),
    (lambda d: d["sweep"]["axes"][0].update(field="workflow"), "sweep.axes[0].field",
     ["cannot be swept"]),
    (lambda d: d["sweep"]["axes"][0].update(field="case"), "sweep.axes[0].field",
     ["names no case field"]),
    (lambda d: d["sweep"]["axes"][0].update(linspace=[0, 1, 2]), "sweep.axes[0]",
     ["either values or linspace"]),
    (lambda d: d["sweep"]["axes"][1].update(field="test_wedge.h_out_nm"), "sweep.axes[1].field",
     ["swept twice"]),
    (lambda d: d["sweep"].update(zip=[{"axes": [{"field": "test_wedge.mu_Pa_s", "values": [1, 2]},
                                                {"field": "test_wedge.nx", "values": [1]}]}]),
     "sweep.zip[0].axes", ["equal numbers of values", "test_wedge.nx: 1"]),
    (lambda d: d["sweep"].update(imports=["no/such/plugin.py"]), "sweep.imports[0]",
     ["no such file"]),
    (lambda d: d["sweep"].update(imports=["tfc_no_such_module_xyz"]), "sweep.imports[0]",
     ["cannot import"]),
    (lambda d: d["sweep"].update(axes=[]), "sweep.axes", ["no axes"]),
    (lambda d: d["sweep"].update(plots="yes"), "sweep.plots", ["true, false or a list"]),
])
def test_bad_sweep_files_name_the_field(make_sweep, mutate, path, words):
    doc = make_sweep()
    mutate(doc)
    with pytest.raises(ConfigError) as err:
        load_sweep(doc)
    assert path in err.value.paths(), str(err.value)
    msg = str(err.value)
    for w in words:
        assert w in msg


def test_bad_sweep_toml_file_names_the_source(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text('base = { workflow = "test-wedge" }\n[sweep]\naxes = [{ field = "test_wedge.nx" }]\n')
    with pytest.raises(ConfigError) as err:
        load_sweep(f)
    assert err.value.source == str(f)
    assert "sweep.axes[0].values" in err.value.paths()


def test_engine_choice_is_validated():
    with pytest.raises(ConfigError) as err:
        make_engine("proces")
    assert "did you mean 'process'" in str(err.value)
    with pytest.raises(ConfigError) as err:
        make_engine("process", jobs=0)
    assert err.value.paths() == ["jobs"]
    with pytest.raises(ConfigError):
        make_engine("serial", scheduler="tcp://x:1")


def test_plugin_is_imported_once(wf_path):
    from tfc.workflows.base import WORKFLOWS

    import_plugins([str(wf_path), str(wf_path)])
    assert "test-wedge" in WORKFLOWS


def test_flatten_headline():
    flat = flatten({"a_nm": 1.5, "fh": {"min_nm": 2, "at": {"x_mm": 0.1}}, "v": [1, 2],
                    "long": list(range(100)), "s": "x", "b": True, "n": None})
    assert flat == {"a_nm": 1.5, "fh.min_nm": 2, "fh.at.x_mm": 0.1, "v.0": 1, "v.1": 2,
                    "s": "x", "b": True, "n": None}


def test_netcdf_round_trip(tmp_path):
    rows = [{"case_id": "c0", "x": 1.5, "n": 3, "ok": True, "s": "héllo", "m": None},
            {"case_id": "c1", "x": None, "n": None, "ok": False, "s": None, "m": None}]
    cols = ["case_id", "x", "n", "ok", "s", "m"]
    write_netcdf(tmp_path / "t.nc", cols, rows, {"title": "t"})
    back = read_netcdf(tmp_path / "t.nc")
    assert back["case_id"] == ["c0", "c1"]
    assert back["x"][0] == 1.5 and math.isnan(back["x"][1])
    assert back["n"] == [3, -2147483647]
    assert back["ok"] == [1, 0]
    assert back["s"] == ["héllo", ""]
    assert np.isnan(back["m"]).all()


def test_case_fields_are_prechecked_with_load_case(make_sweep, monkeypatch):
    """A bad case field is reported at load time (through tfc.config.load_case)."""
    import tfc.config
    from tfc.errors import Problem

    seen = []

    def fake_load_case(source, overrides=None, base_dir=None):
        seen.append((source, dict(overrides or {})))
        for k, v in (overrides or {}).items():
            if k != "disk.rpm":
                raise ConfigError([Problem(k, "unknown field (did you mean 'disk.rpm'?)", v)])
            if v <= 0:
                raise ConfigError([Problem(k, "must be > 0", v)])
        return object()

    monkeypatch.setattr(tfc.config, "load_case", fake_load_case, raising=False)
    doc = make_sweep()
    doc["base"]["case"] = "builtin:pico-tfc"
    doc["sweep"]["axes"].append({"field": "case.disk.rpm", "values": [5400, -1]})
    with pytest.raises(ConfigError) as err:
        load_sweep(doc)
    assert err.value.paths() == ["sweep.axes[2].values[1]"]
    assert "case.disk.rpm = -1: disk.rpm: must be > 0" in str(err.value)
    assert seen[0] == ("builtin:pico-tfc", {})
    doc["sweep"]["axes"][2] = {"field": "case.disk.rpmm", "values": [5400]}
    with pytest.raises(ConfigError) as err:
        load_sweep(doc)
    assert "did you mean 'disk.rpm'" in str(err.value)
    # every problem at once: a bad field root does not hide a bad case value
    doc["sweep"]["axes"][1]["field"] = "test_wedg.speed_m_s"
    doc["sweep"]["axes"][2] = {"field": "case.disk.rpm", "values": [0]}
    with pytest.raises(ConfigError) as err:
        load_sweep(doc)
    assert err.value.paths() == ["sweep.axes[1].field", "sweep.axes[2].values[0]"]
    doc["sweep"]["axes"][1]["field"] = "test_wedge.speed_m_s"
    doc["sweep"]["axes"][2] = {"field": "case.disk.rpm", "values": [5400, 7200]}
    assert load_sweep(doc).n_cases == 3 * 2 * 2


def test_toml_zip_forms(tmp_path, wf_path):
    f = tmp_path / "z.toml"
    f.write_text(f"""
[base]
workflow = "test-wedge"
[sweep]
imports = ["{wf_path}"]
[[sweep.axes]]
field = "test_wedge.speed_m_s"
values = [5.0, 10.0]
[[sweep.zip]]
label = "film"
[[sweep.zip.axes]]
field = "test_wedge.h_in_nm"
values = [40.0, 80.0, 120.0]
[[sweep.zip.axes]]
field = "test_wedge.h_out_nm"
values = [10.0, 20.0, 30.0]
[[sweep.zip]]
axes = [{{ field = "test_wedge.nx", values = [0] }}]
""")
    spec = load_sweep(f)
    assert [d.label for d in spec.dimensions] == ["test_wedge.speed_m_s", "film", "test_wedge.nx"]
    cases = spec.cases()
    assert len(cases) == 6
    assert [(c.values["test_wedge.h_in_nm"], c.values["test_wedge.h_out_nm"]) for c in cases[:3]] \
        == [(40.0, 10.0), (80.0, 20.0), (120.0, 30.0)]
