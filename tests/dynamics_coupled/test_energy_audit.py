"""Energy audit of the coupled dynamics (tfc.dynamics.energy): with average-acceleration Newmark
the kinetic + spring energy change equals the summed work of the force groups to the coupling
tolerance; on a flat disk without contact the film is the only dissipation besides the dampers."""
from __future__ import annotations

import numpy as np
import pytest

from tfc.airbearing.setup import make_grid
from tfc.assembly import static_problem
from tfc.airbearing.steady import StaticAirBearing
from tfc.dynamics.coupled import CoupledSlider, dynamic_suspension
from tfc.dynamics.energy import ENERGY_FIELDS, energy_balance
from tfc.dynamics.slider_eom import RigidSlider, Suspension


@pytest.fixture(scope="module", params=[True, False], ids=["shear-moment", "no-shear-moment"])
def free_oscillation(mtp_case, request):
    pb = static_problem(mtp_case)
    grid = make_grid(pb.slider, 17, 17, "graded")
    ab = StaticAirBearing(pb.slider, grid, pb.conditions, pb.slip_model, shear_moment=request.param)
    res = ab.solve_attitude(pb.suspension, pb.initial, tol=1e-8)
    t51 = Suspension.table_5_1()
    cs = CoupledSlider(ab, RigidSlider.femto(), dynamic_suspension(
        pb.suspension, k_z=t51.k_z, c_z=t51.c_z, k_pitch=t51.k_pitch, k_roll=t51.k_roll, c_pitch=t51.c_pitch,
        c_roll=t51.c_roll), pb.suspension, None)
    cs.reference_from_static(res)
    out = cs.run(20e-6, 0.1e-6, perturbation=np.array([0.5e-9, 2e-6, 0.5e-6]))
    return request.param, out


def test_the_energy_balance_closes(free_oscillation):
    shear_moment, run = free_oscillation
    h = run.history
    assert all(k in h for k in ENERGY_FIELDS)
    e = energy_balance(h, 0.0)
    # the slider was released with potential energy in the film and springs: energy flows
    assert abs(e["work_air_pJ"]) > 1e-3
    assert e["relative_residual"] < 1e-4
    # no interface: no contact or adhesion work; the tangential work is the air shear's (with the
    # pivot's reaction: the shear moment of the static balance, on by default); the dampers only
    # take energy out
    assert e["work_contact_pJ"] == e["work_adhesion_pJ"] == 0.0
    assert (e["work_tangential_pJ"] != 0.0) == shear_moment
    assert e["work_damping_pJ"] < 0.0
    # a released oscillation decays: the film and the dampers take more out than they put in
    assert e["delta_mechanical_pJ"] < 0.0


def test_the_balance_over_a_later_window(free_oscillation):
    h = free_oscillation[1].history
    e = energy_balance(h, 10e-6)
    assert e["window_start_us"] == pytest.approx(10.0, abs=0.2)
    assert e["relative_residual"] < 1e-4
