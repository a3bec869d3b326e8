"""Mesh (names, quality, cache), sampling, plotting and the `tfc thermal` command."""
import argparse
import json

import numpy as np
import pytest

from fem_models import BODY_MODELS, build_mesh
from fem_models.sampling import fe_abs_to_grid, grid_to_points
from tfc.errors import ConfigError
from tfc.geometry.grid import ABSGrid

from fem_test_helpers import coarse_body


def test_mesh_names_regions_and_cache(tmp_path):
    body = coarse_body()
    bm = build_mesh(body, cache=True, cache_dir=tmp_path)
    m = bm.mesh
    assert set(m.subdomains) == {"substrate", "overcoat", "writer", "shield", "pole", "coil", "heater"}
    assert {"abs", "back", "leading", "trailing", "inner", "outer", "sides"} <= set(m.boundaries)
    # every box face is a node plane and each region is represented exactly
    for r in body.regions[1:]:
        vol = bm.element_volume[m.subdomains[r.name]].sum()
        assert np.isclose(vol, r.volume, rtol=1e-9), r.name
    assert np.isclose(bm.element_volume.sum(), body.length * body.width * body.thickness)
    assert (tmp_path / f"{body.key()}.npz").exists() and (tmp_path / f"{body.key()}.vtu").exists()
    again = build_mesh(body, cache=True, cache_dir=tmp_path)
    assert np.array_equal(again.x, bm.x) and np.array_equal(again.region_id, bm.region_id)
    import meshio
    mm = meshio.read(tmp_path / f"{body.key()}.vtu")
    assert mm.cells[0].data.shape == (m.nelements, 8)


def test_mesh_refinement_is_graded_and_aspect_limit():
    b1 = BODY_MODELS.get("femto-tfc")(mesh_resolution=0.5)
    b2 = BODY_MODELS.get("femto-tfc")(mesh_resolution=1.0)
    n1, n2 = build_mesh(b1, cache=False), build_mesh(b2, cache=False)
    assert n2.mesh.nvertices > 2 * n1.mesh.nvertices
    h = b2.heater_box
    assert np.any(np.isclose(n2.x, h.lo[0])) and np.any(np.isclose(n2.x, h.hi[0]))
    with pytest.raises(ConfigError) as e:
        build_mesh(BODY_MODELS.get("femto-tfc")(mesh_max_aspect=50), cache=False)
    assert "aspect ratio" in str(e.value)


def test_per_axis_grading_changes_only_its_axis():
    """``mesh_grading_x`` refines the x planes only (docs/fem.md, "Dome convergence"); unset, the
    mesh and its cache key are those of ``mesh_grading``; a non-positive slope is a ConfigError."""
    from fem_models.mesh import _planes

    base = coarse_body(mesh_resolution=0.5)
    graded = coarse_body(mesh_resolution=0.5, mesh_grading_x=0.2)
    (x0, y0, z0), (x1, y1, z1) = _planes(base), _planes(graded)
    assert x1.size > x0.size and np.array_equal(y0, y1) and np.array_equal(z0, z1)
    for b in (base, graded):   # every box face stays a node plane
        for r in b.regions[1:]:
            assert np.isclose(_planes(b)[0], r.lo[0]).any() and np.isclose(_planes(b)[0], r.hi[0]).any()
    assert coarse_body(mesh_resolution=0.5, mesh_grading_x=None).key() == base.key()
    assert graded.key() != base.key()
    same = coarse_body(mesh_resolution=0.5, mesh_grading_x=base.mesh.grading)
    assert all(np.array_equal(a, b) for a, b in zip(_planes(same), _planes(base)))
    for bad in (0.0, "steep"):
        with pytest.raises(ConfigError) as e:
            coarse_body(mesh_grading_z=bad)
        assert "mesh_grading_z" in str(e.value)


def test_sampling_grid_and_fe():
    g = ABSGrid.uniform(1.0, 2.0, 5, 9)
    X, Y = g.mesh()
    f = 1 + 2 * X + 3 * Y + X * Y
    xq = np.array([-1.0, 0.3, 2.0])
    yq = np.array([0.5, 1.1, 3.0])
    v = grid_to_points(g, f, xq, yq)
    ex = lambda x, y: 1 + 2 * x + 3 * y + x * y  # noqa: E731
    assert np.allclose(v, [ex(0.0, 0.5), ex(0.3, 1.1), ex(1.0, 2.0)])  # clamped to the edges
    xn, yn = np.array([0, 0.2, 0.7, 1.0]), np.array([0, 1.5, 2.0])
    vals = ex(*np.meshgrid(xn, yn, indexing="ij"))
    assert np.allclose(fe_abs_to_grid(xn, yn, vals, g), f)  # bilinear field sampled exactly


def test_plot_body_figure():
    from tfc.io.plot_body import abs_maps_figure
    g = ABSGrid.uniform(1e-3, 1e-3, 11, 11)
    X, _ = g.mesh()
    fig = abs_maps_figure(g, X, X, X, window=(0.75, 1, 0.33, 0.67), title="t")
    assert len(fig.axes) == 6


@pytest.mark.slow
def test_thermal_command_end_to_end(tmp_path, capsys):
    thermal = pytest.importorskip("tfc.commands.thermal")
    p = argparse.ArgumentParser()
    thermal.add_arguments(p)
    args = p.parse_args(["builtin:femto-tfc", "--power-mW", "50", "--abs-htc-W-m2K", "1e5", "--json",
                         "--out", str(tmp_path), "--grid", "61x51", "--mesh-resolution", "0.5"])
    assert thermal.run(args) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert out["heat_balance_error"] < 5e-3 and out["peak_protrusion_nm"] > 0
    assert out["heater_peak_temperature_C"] >= out["heater_mean_temperature_C"] > 25.0
    assert out["heater_resistance_change_percent"] > 0 and out["heater_source"] == "uniform"
    run = tmp_path / out["run_dir"].split("/")[-1]
    for f in ("summary.json", "body.vtu", "abs_maps.png", "protrusion.png", "protrusion.npz", "protrusion.csv"):
        assert (run / f).exists(), f
    d = np.load(run / "protrusion.npz")
    assert d["relative_protrusion_m"].shape == (61, 51)


def test_thermal_command_htc_file(tmp_path, capsys):
    thermal = pytest.importorskip("tfc.workflows.thermal")
    g = ABSGrid.uniform(0.85e-3, 0.70e-3, 21, 17)
    np.savez(tmp_path / "h.npz", x_m=g.x, y_m=g.y, htc_W_m2K=np.full(g.shape, 1e5))
    grid, h, st, q = thermal.read_htc_file(tmp_path / "h.npz", 0.85e-3, 0.70e-3)
    assert h.shape == (21, 17) and st is None and q is None
    X, Y = g.mesh()
    rows = np.column_stack([X.ravel() * 1e3, Y.ravel() * 1e3, np.full(X.size, 2e5)])
    np.savetxt(tmp_path / "h.csv", rows[::-1], delimiter=",", header="x_mm,y_mm,htc_W_m2K", comments="")
    grid2, h2, _, _ = thermal.read_htc_file(tmp_path / "h.csv", 0.85e-3, 0.70e-3)
    assert np.allclose(grid2.x, g.x) and np.allclose(h2, 2e5)
    from tfc.errors import InputFileError
    with pytest.raises(InputFileError):
        thermal.read_htc_file(tmp_path / "missing.npz", 1, 1)


def test_body_parameters_and_model_lookup():
    from fem_models import body_for_slider, get_body_model
    b = body_for_slider(0.85e-3, 0.70e-3, 0.23e-3, (0.845e-3, 0.35e-3), heater_recess_um=2.5,
                        h_back_W_m2K=2000.0, heater_gap=1e-6)
    h, w = b.heater_box, b.region("writer")
    assert np.isclose(h.lo[2], 2.5e-6) and b.h_back == 2000.0
    assert np.isclose(w.lo[0] - h.hi[0], 1e-6)            # gap in SI
    assert np.isclose(w.hi[0], 0.849e-3)                 # shifted to keep the 1 µm margin
    auto = get_body_model("auto", (1.24e-3, 0.5e-3), {}, outline=(1.25e-3, 1.0e-3, 0.3e-3),
                          slider_name="pico-tfc")
    assert auto.name == "pico-tfc" and np.isclose(auto.length, 1.25e-3)
    par = get_body_model("auto", None, {}, outline=(1.0e-3, 0.8e-3, 0.3e-3), slider_name="custom")
    assert par.name == "parametric" and np.isclose(par.width, 0.8e-3)
    moved = get_body_model("pico-tfc", None, {}, outline=(1.2e-3, 1.0e-3, 0.3e-3))
    assert np.isclose(moved.length, 1.2e-3) and np.isclose(
        moved.region("overcoat").hi[0] - moved.region("overcoat").lo[0], 18e-6)  # the re-laid film (issue #12 item 5; 45 µm before)
    assert set(BODY_MODELS.names()) >= {"femto-tfc", "pico-tfc", "femto-mtp"}
