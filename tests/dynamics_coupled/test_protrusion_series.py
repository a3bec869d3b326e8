"""A time-varying protrusion (tfc.dynamics.protrusion_series) as the ABS shape of the coupled
dynamics: a heater step while flying settles to the static attitude on the final protrusion."""
from __future__ import annotations

import json

import numpy as np
import pytest

from tfc.airbearing.setup import make_grid
from tfc.assembly import static_problem
from tfc.airbearing.steady import StaticAirBearing
from tfc.dynamics.coupled import CoupledSlider, dynamic_suspension
from tfc.dynamics.newmark import NewmarkParameters
from tfc.dynamics.protrusion_series import ProtrusionSeries
from tfc.dynamics.slider_eom import RigidSlider, Suspension
from tfc.errors import ConfigError


def test_series_interpolates_in_time_and_holds_its_ends(tmp_path):
    f = np.stack([np.zeros((3, 2)), np.ones((3, 2)), 3 * np.ones((3, 2))])
    s = ProtrusionSeries(np.array([0.0, 1.0, 2.0]), f)
    assert np.allclose(s.at(0.25), 0.25) and np.allclose(s.at(1.5), 2.0)
    assert np.allclose(s.at(-1.0), 0.0) and np.allclose(s.at(5.0), 3.0)
    with pytest.raises(ConfigError, match="increasing"):
        ProtrusionSeries(np.array([0.0, 0.0, 1.0]), f)
    path = tmp_path / "series.npz"
    np.savez(path, time_s=s.time, grid_x_m=np.array([0.0, 1.0, 2.0]), grid_y_m=np.array([0.0, 1.0]),
             protrusion_m=f)
    r = ProtrusionSeries.from_npz(path, time_offset=1.0)
    assert np.allclose(r.at(1.25), 0.25) and r.shape == (3, 2)


def test_heater_step_while_flying_settles_on_the_final_protrusion(mtp_case):
    pb = static_problem(mtp_case)
    grid = make_grid(pb.slider, 25, 25, "graded")
    ab = StaticAirBearing(pb.slider, grid, pb.conditions, pb.slip_model)
    res0 = ab.solve_attitude(pb.suspension, pb.initial, tol=1e-8)
    X, Y = grid.mesh()
    L, W = grid.length, grid.width
    dome = 2e-9 * np.exp(-(((X - L) / (0.08 * L)) ** 2) - ((Y - 0.5 * W) / (0.15 * W)) ** 2)
    tau = 20e-6
    t = np.linspace(0.0, 150e-6, 31)
    series = ProtrusionSeries(t, (1 - np.exp(-t / tau))[:, None, None] * dome[None])
    res1 = ab.solve_attitude(pb.suspension, pb.initial, added_height=dome, tol=1e-8)
    t51 = Suspension.table_5_1()
    g = 0.6
    nm = NewmarkParameters(beta=(g + 0.5) ** 2 / 4, gamma=g, solver="quasi-newton", rtol=1e-12,
                           atol=[1e-14, 1e-11, 1e-11], max_iter=12, max_halvings=6)
    cs = CoupledSlider(ab, RigidSlider.femto(), dynamic_suspension(pb.suspension, k_z=t51.k_z, c_z=t51.c_z,
                                                                  k_pitch=t51.k_pitch, k_roll=t51.k_roll,
                                                                  c_pitch=t51.c_pitch, c_roll=t51.c_roll),
                       pb.suspension, None, newmark=nm, protrusion=series)
    cs.reference_from_static(res0)   # the unheated flying state is the t = 0 state
    r = cs.run(250e-6, 1e-6)
    h = r.history
    fh1 = float(grid.interpolate(ab.spacing(type(pb.initial)(res1.fh, res1.pitch, res1.roll), dome),
                                 *cs.transducer))
    fh0 = cs._ref_info["fh_transducer"]
    assert fh0 - fh1 > 0.2e-9                             # the dome lowers the transducer
    assert abs(h["fh_transducer"][0] - fh0) < 0.01e-9      # starts on the unheated attitude
    assert abs(h["fh_transducer"][-1] - fh1) < 0.02e-9     # ends on the static one with the dome


# --- `[dynamics.protrusion] source = "series"`: `tfc dynamics` flies a heater step in one run -------

def _write_series(path, case, tau, t_end, peak=2.0e-9, nt=21):
    """A heater step in the format of tfc heater-response's protrusion_series.npz: a Gaussian dome
    at the transducer growing as 1 − exp(−t/τ), on its own (uniform) grid."""
    s = case.slider
    gx, gy = np.linspace(0.0, s.length, 41), np.linspace(0.0, s.width, 31)
    X, Y = np.meshgrid(gx, gy, indexing="ij")
    xt, yt = s.points_of_interest[0].x, s.points_of_interest[0].y
    dome = peak * np.exp(-((X - xt) ** 2 + (Y - yt) ** 2) / (2 * (40e-6) ** 2))
    t = np.concatenate([[0.0], np.geomspace(0.05 * tau, t_end, nt - 1)])
    np.savez(path, time_s=t, grid_x_m=gx, grid_y_m=gy, protrusion_m=(1 - np.exp(-t / tau))[:, None, None] * dome,
             power_W=np.where(t > 0, 0.04, 0.0))
    return t


def _series_doc(npz="series.npz", **prot):
    return {"workflow": "dynamics", "case": "builtin:femto-mtp",
            "dynamics": {"grid_nx": 21, "grid_ny": 21, "duration_us": 40.0, "step_ns": 500.0,
                         "stats_start_us": 30.0, "newmark_gamma": 0.6, "newmark_beta": 0.3025,
                         "interface": {"enabled": False},
                         "protrusion": {"source": "series", "npz_file": npz, **prot}}}


def test_dynamics_workflow_flies_a_heater_step_from_a_series(tmp_path, mtp_case):
    """The transducer FH follows the protrusion: it starts on the unheated static FH and settles on
    the static FH with the final protrusion (the same field on the same grid), after the step that
    ``time_offset_us`` places 4 µs into the run."""
    from tfc.airbearing.conditions import Attitude
    from tfc.assembly import _static_solver
    from tfc.workflows.dynamics import run_dynamics_workflow

    _write_series(tmp_path / "series.npz", mtp_case, tau=4e-6, t_end=20e-6)
    out = run_dynamics_workflow(_series_doc(time_offset_us=4.0), base_dir=tmp_path, out_root=tmp_path / "res")
    h = np.load(out.run_dir / "history.npz")
    t, fh, pt = h["t_s"], h["fh_transducer_m"], h["protrusion_transducer_m"]
    pb = static_problem(mtp_case)
    grid = make_grid(pb.slider, 21, 21, "graded")
    ab = _static_solver(pb, grid, pb.slip_model)
    res0 = ab.solve_attitude(pb.suspension, pb.initial, tol=pb.tolerance)
    dome = ProtrusionSeries.from_npz(tmp_path / "series.npz", grid).fields[-1]
    res1 = ab.solve_attitude(pb.suspension, Attitude(res0.fh, res0.pitch, res0.roll), dome, res0.pressure,
                             tol=pb.tolerance)
    fh0, fh1 = res0.poi_fh[0], res1.poi_fh[0]
    assert fh0 - fh1 > 0.5e-9                                     # the step lowers the transducer
    assert np.all(pt[t <= 4e-6] == 0.0) and pt[-1] == pytest.approx(float(grid.interpolate(dome, *_poi(mtp_case))))
    assert np.all(np.abs(fh[t <= 4e-6] - fh0) < 0.01e-9)           # unheated until the step
    assert abs(fh[-1] - fh1) < 0.03e-9                            # settles on the static FH at the final protrusion
    assert out.headline["fh_transducer_final_nm"] == pytest.approx(fh[-1] * 1e9)
    summary = json.loads((out.run_dir / "summary.json").read_text())["protrusion"]
    assert summary["time_offset_us"] == 4.0 and summary["peak_protrusion_start_nm"] == 0.0
    fields = np.load(out.run_dir / "final_fields.npz")
    assert np.allclose(fields["protrusion_m"], dome)


def _poi(case):
    p = case.slider.points_of_interest[0]
    return p.x, p.y


def test_bad_series_files_are_clear_errors_before_any_record(tmp_path, mtp_case):
    from tfc.workflows.dynamics import run_dynamics_workflow

    t = _write_series(tmp_path / "series.npz", mtp_case, tau=4e-6, t_end=20e-6)
    with np.load(tmp_path / "series.npz") as d:
        arrays = dict(d)
    nan = dict(arrays, protrusion_m=arrays["protrusion_m"].copy())
    nan["protrusion_m"][3, 5, 5] = np.nan
    np.savez(tmp_path / "nan.npz", **nan)
    np.savez(tmp_path / "shape.npz", **dict(arrays, protrusion_m=arrays["protrusion_m"][:, :, :-1]))
    np.savez(tmp_path / "single.npz", **{k: v for k, v in arrays.items() if k != "time_s"} | {
        "protrusion_m": arrays["protrusion_m"][-1]})
    np.savez(tmp_path / "time.npz", **dict(arrays, time_s=t[::-1]))
    (tmp_path / "junk.npz").write_text("not an npz")
    cases = {"missing.npz": "no such file", "junk.npz": "cannot read", "nan.npz": "non-finite values",
             "shape.npz": "must have the shape", "single.npz": "source = 'npz'",
             "time.npz": "time_s must be a finite, strictly increasing"}
    for name, msg in cases.items():
        with pytest.raises(ConfigError, match=msg) as e:
            run_dynamics_workflow(_series_doc(name), base_dir=tmp_path, out_root=tmp_path / "res")
        assert "dynamics.protrusion.npz_file" in e.value.paths() and name in str(e.value)
    for offset in (-30.0, 40.0):   # the series entirely before / after the 40 µs run
        with pytest.raises(ConfigError, match="outside the run") as e:
            run_dynamics_workflow(_series_doc(time_offset_us=offset), base_dir=tmp_path, out_root=tmp_path / "res")
        assert e.value.paths() == ["dynamics.protrusion.time_offset_us"]
    with pytest.raises(ConfigError, match="series' only"):
        run_dynamics_workflow(dict(_series_doc(), dynamics={"protrusion": {"time_offset_us": 1.0}}),
                              base_dir=tmp_path, out_root=tmp_path / "res")
    assert not (tmp_path / "res").exists()
