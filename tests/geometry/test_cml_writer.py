"""CML writer (tfc.io.cml_writer): write → read back with tfc's own importer → same slider
and same static solution (spec §6.4, §6.6; CML Air manual v8 §4.1)."""
from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tfc.airbearing.setup import solve_static
from tfc.assembly import cml_static_problem, static_problem
from tfc.config import load_case
from tfc.geometry.cml import read_rail_dat, read_run_dat
from tfc.io.cml_writer import CML_MIN_POIS, export_cml, rail_dat_text
from tfc.geometry.slider import PointOfInterest, Rail, SliderGeometry, WallProfile

REF = Path(__file__).resolve().parents[3] / "shared" / "reference"
BUILTINS = ("femto-tfc", "pico-tfc", "femto-mtp")


def assert_same_geometry(a: SliderGeometry, b: SliderGeometry) -> None:
    """Every field CML carries is equal, bit for bit; POIs padded to CML's minimum by repeating the last."""
    for k in ("length", "width", "thickness", "base_recess", "taper_length", "taper_angle", "crown", "camber", "twist"):
        assert getattr(a, k) == getattr(b, k), k
    assert len(a.rails) == len(b.rails)
    for ra, rb in zip(a.rails, b.rails):
        np.testing.assert_array_equal(ra.points, rb.points)
        assert ra.recess == rb.recess and ra.ramp_recess == rb.ramp_recess
        wa = np.zeros(len(ra.points), int) if ra.walls is None else ra.walls
        np.testing.assert_array_equal(wa, rb.walls)
    assert len(a.wall_profiles) == len(b.wall_profiles)
    for wa, wb in zip(a.wall_profiles, b.wall_profiles):
        np.testing.assert_array_equal(wa.distances, wb.distances)
        np.testing.assert_array_equal(wa.recesses, wb.recesses)
    pa = [(p.x, p.y) for p in a.points_of_interest]
    pb = [(p.x, p.y) for p in b.points_of_interest]
    assert len(pb) == max(len(pa), CML_MIN_POIS)
    assert pb[:len(pa)] == pa and all(p == pa[-1] for p in pb[len(pa):])
    xs = np.linspace(0, a.length, 97)
    ys = np.linspace(0, a.width, 89)
    np.testing.assert_array_equal(a.surface_offset_tensor(xs, ys), b.surface_offset_tensor(xs, ys))


def _ramp_wall_taper_slider() -> SliderGeometry:
    """Every rail.dat feature at once: a ramp, walled step rails, a taper, crown/camber/twist."""
    mm = 1e-3
    return SliderGeometry(
        length=1.0 * mm, width=0.8 * mm, thickness=0.3 * mm, base_recess=2.5e-6,
        taper_length=0.05 * mm, taper_angle=8e-3, crown=12e-9, camber=-3e-9, twist=1.5e-9,
        rails=[Rail("ramp", np.array([[0.0, 0.1], [0.3, 0.1], [0.3, 0.7], [0.0, 0.7]]) * mm,
                    ramp_recess=(0.2e-6, 0.0, 0.0)),
               Rail("pad", np.array([[0.7, 0.3], [0.98, 0.3], [0.98, 0.5], [0.7, 0.5]]) * mm, recess=0.0,
                    walls=np.array([1, 0, 1, 2]))],
        wall_profiles=[WallProfile(np.array([0.0, 5e-6, 20e-6]), np.array([0.0, 0.5e-6, 2.5e-6])),
                       WallProfile(np.array([0.0, 10e-6]), np.array([0.0, 2.5e-6]))],
        points_of_interest=[PointOfInterest(f"p{i}", (0.97 - 0.01 * i) * mm, 0.4 * mm) for i in range(5)],
        name="all-features")


@pytest.mark.parametrize("name", BUILTINS)
def test_builtin_rail_dat_round_trip(name, tmp_path):
    case = load_case(f"builtin:{name}")
    res = export_cml(case, tmp_path)
    assert_same_geometry(case.slider, read_rail_dat(res.rail_dat))
    assert any("padded" in n for n in res.notes)  # the built-ins have fewer than 4 POIs


def test_every_rail_feature_round_trips(tmp_path):
    geom = _ramp_wall_taper_slider()
    (tmp_path / "rail.dat").write_text(rail_dat_text(geom), encoding="latin-1")
    back = read_rail_dat(tmp_path / "rail.dat")
    assert_same_geometry(geom, back)
    assert [p.name for p in back.points_of_interest][0] == "transducer"  # CML files carry no names


@pytest.mark.skipif(not (REF / "cml-femto-tfc").is_dir(), reason="shared/reference not available")
@pytest.mark.parametrize("folder,rail", [("cml-femto-tfc", "rail.dat"), ("cml-femto-flyingtd", "Rail.dat")])
def test_reference_rail_dat_rewrites_identically(folder, rail, tmp_path):
    """A real CML design (walls, 4 POIs) → tfc → rail.dat → tfc: nothing lost."""
    geom = read_rail_dat(REF / folder / rail)
    (tmp_path / "rail.dat").write_text(rail_dat_text(geom), encoding="latin-1")
    assert_same_geometry(geom, read_rail_dat(tmp_path / "rail.dat"))


def _same_problem(pa, pb) -> None:
    for k in ("omega", "radius", "skew", "p0", "mean_free_path", "viscosity", "accommodation"):
        # the importer keeps 12 significant digits (cml._r) and a custom λ is rescaled from its
        # file pressure to p0, so a written-and-read λ agrees to ~1e-12, not to the last bit
        rel = 1e-11 if k == "mean_free_path" else 1e-15
        assert getattr(pb.conditions, k) == pytest.approx(getattr(pa.conditions, k), rel=rel, abs=1e-300), k
    for k, v in dataclasses.asdict(pa.suspension).items():
        assert getattr(pb.suspension, k) == pytest.approx(v, rel=1e-15, abs=1e-300), k
    assert pb.initial.as_tuple() == pytest.approx(pa.initial.as_tuple(), rel=1e-15)
    assert (pb.nx, pb.ny, pb.slip_model) == (pa.nx, pa.ny, pa.slip_model)


@pytest.mark.parametrize("air", ["standard", "custom"])
def test_run_dat_round_trip_and_same_static_solution(air, tmp_path):
    """Same conditions, load and attitude from the written run.dat; same static FH on a coarse grid."""
    overrides = {"solver.slip_model": "fk", "solver.grid_nx": 33, "solver.grid_ny": 33, "disk.skew_deg": 4.5,
                 "suspension.offset_x_mm": 0.021, "suspension.pitch_torque_uNm": 0.3,
                 "suspension.roll_torque_uNm": -0.05, "air.temperature_C": 40.0}
    if air == "custom":
        overrides.update({"air.properties": "custom", "air.p0_Pa": 95000.0, "air.mean_free_path_nm": 70.1,
                          "air.viscosity_Pa_s": 1.9e-5})
    case = load_case("builtin:femto-tfc", overrides=overrides)
    res = export_cml(case, tmp_path)
    assert read_run_dat(res.run_dat).use_standard_air is (air == "standard")
    pa = static_problem(case)
    pb = cml_static_problem(res.rail_dat, res.run_dat)
    _same_problem(pa, pb)
    assert pb.grid_kind == "adaptive"  # CML's iadpt = 1 stands for tfc's graded grid
    pb = dataclasses.replace(pb, grid_kind=pa.grid_kind)
    ra, rb = solve_static(pa)[1], solve_static(pb)[1]
    assert rb.fh == pytest.approx(ra.fh, rel=1e-9)
    assert (rb.pitch, rb.roll) == pytest.approx((ra.pitch, ra.roll), rel=1e-9, abs=1e-15)
    assert np.asarray(rb.summary()["poi_fh_nm"])[:2] == pytest.approx(np.asarray(ra.summary()["poi_fh_nm"]), rel=1e-9)


def test_inexact_settings_are_named(tmp_path):
    case = load_case("builtin:femto-tfc", overrides={"solver.slip_model": "wb2", "solver.grid": "uniform",
                                                      "solver.grid_nx": 40})
    res = export_cml(case, tmp_path)
    text = " | ".join(res.notes)
    assert "'wb2' has no CML imodel" in text and "40 becomes 33" in text
    assert read_run_dat(res.run_dat).iadpt == 0
    with pytest.raises(FileExistsError, match="force"):
        export_cml(case, tmp_path)
    export_cml(case, tmp_path, force=True)


def test_cli_export_cml(tmp_path):
    out = tmp_path / "cml"
    cmd = [sys.executable, "-m", "tfc.cli", "-q", "export-cml", "builtin:pico-tfc", "-o", str(out), "--json"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert (out / "rail.dat").is_file() and (out / "run.dat").is_file()
    r2 = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert r2.returncode != 0 and "--force" in r2.stderr
