"""A time-varying protrusion (tfc.dynamics.protrusion_series) as the ABS shape of the coupled
dynamics: a heater step while flying settles to the static attitude on the final protrusion."""
from __future__ import annotations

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
