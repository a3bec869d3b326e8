"""The assembly's air-bearing and coupled-slider builders (tfc.assembly.air_bearing, coupled_slider),
which the benchmarks use instead of wiring solvers by hand."""
from __future__ import annotations

import numpy as np

from tfc.assembly import air_bearing, coupled_slider, static_problem
from tfc.config import load_case

SMALL = {"solver.grid_nx": 17, "solver.grid_ny": 17}


def test_air_bearing_carries_the_case_interface():
    from tfc.airbearing.contact_static import ContactAwareAirBearing
    from tfc.airbearing.steady import StaticAirBearing

    plain = air_bearing(load_case("builtin:femto-mtp", SMALL))
    assert type(plain) is StaticAirBearing and plain.grid.shape == (17, 17)
    case = load_case("builtin:femto-mtp", {**SMALL, "interface.contact_model": "gw"})
    ab = air_bearing(static_problem(case))
    assert isinstance(ab, ContactAwareAirBearing) and ab.slip_model_name == case.solver.slip_model


def test_coupled_slider_is_referenced_to_the_static_attitude_with_table_5_1_springs():
    from tfc.dynamics.coupled import CoupledSlider, dynamic_suspension
    from tfc.dynamics.slider_eom import RigidSlider, Suspension

    pb = static_problem(load_case("builtin:femto-mtp", SMALL))
    ab = air_bearing(pb)
    res = ab.solve_attitude(pb.suspension, pb.initial)
    cs = coupled_slider(pb, ab, res)
    t = Suspension.table_5_1()
    s = pb.slider
    by_hand = CoupledSlider(ab, RigidSlider.from_box(s.length, s.width, s.thickness),
                            dynamic_suspension(pb.suspension, k_z=t.k_z, c_z=t.c_z, k_pitch=t.k_pitch,
                                               c_pitch=t.c_pitch, k_roll=t.k_roll, c_roll=t.c_roll),
                            pb.suspension, None)
    by_hand.reference_from_static(res)
    assert cs.body == by_hand.body and cs.suspension == by_hand.suspension
    a, b = cs.run(5e-7, 1e-7).history, by_hand.run(5e-7, 1e-7).history
    assert set(a) == set(b) and all(np.array_equal(a[k], b[k]) for k in a if k not in ("wall_s",))
