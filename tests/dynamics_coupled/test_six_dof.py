"""6-DOF coupled run (spec §9.2): air shear drives the in-plane motion; at rest the suspension's
in-plane springs (at the load point) balance the shear force, and the off-track/down-track outputs follow eq. (3)."""
from __future__ import annotations

import math

import numpy as np

from tfc.airbearing.setup import make_grid
from tfc.assembly import static_problem
from tfc.airbearing.steady import StaticAirBearing
from tfc.dynamics.coupled import CoupledSlider, dynamic_suspension
from tfc.dynamics.interface_forces import InterfaceModel, TABLE_2_1_MATERIALS
from tfc.dynamics.newmark import NewmarkParameters
from tfc.dynamics.slider_eom import RigidSlider, offtrack_downtrack


def test_in_plane_static_deflection_by_air_shear(mtp_case):
    pb = static_problem(mtp_case)
    grid = make_grid(pb.slider, 21, 21, "graded")
    ab = StaticAirBearing(pb.slider, grid, pb.conditions, pb.slip_model)
    res = ab.solve_attitude(pb.suspension, pb.initial)
    body = RigidSlider.femto()
    k, ky = 1.3e5, 1.0
    c = math.sqrt(k * body.mass)                       # ζ = 0.5 in-plane
    susp = dynamic_suspension(pb.suspension, k_x=k, k_y=k, c_x=c, c_y=c, k_yaw=ky,
                              c_yaw=math.sqrt(ky * body.I_yaw), k_z=15.9, c_z=4.7e-5)
    model = InterfaceModel(E_star=85e9, asperity_model="none", mu_f=0.3, air_shear=True)
    g = 0.6
    nm = NewmarkParameters(beta=(g + 0.5) ** 2 / 4, gamma=g, solver="quasi-newton", rtol=1e-12,
                           atol=[1e-14, 1e-11, 1e-11, 1e-13, 1e-13, 1e-11], max_iter=12, max_halvings=6)
    cs = CoupledSlider(ab, body, susp, pb.suspension, model, ndof=6, newmark=nm)
    cs.reference_from_static(res)
    r = cs.run(60e-6, 0.5e-6)
    h = r.history
    fx, fy = h["shear_x"][-1], h["shear_y"][-1]
    assert fx > 0                                       # Couette drag along the disk motion
    # the in-plane springs act at the load point on the upper surface (ρ_L = (0, 0, −h_top)):
    # u_L = (x + h_top θ̃, y + h_top φ̃) must carry the shear force, k u_L = F
    ux = h["x"][-1] + body.h_top * (h["pitch"][-1] - cs.q_ref[1])
    uy = h["y"][-1] + body.h_top * (h["roll"][-1] - cs.q_ref[2])
    assert abs(k * ux - fx) < 2e-3 * abs(fx)
    assert abs(k * uy - fy) < 2e-3 * abs(fx)
    gc = math.hypot(ab.L - body.x_g, 0.5 * ab.W - body.y_g)
    off, down = offtrack_downtrack(h["x"][-1], h["y"][-1], h["yaw"][-1], gc, pb.conditions.skew)
    assert math.isclose(h["offtrack"][-1], float(off), rel_tol=1e-12, abs_tol=1e-18)
    assert math.isclose(h["downtrack"][-1], float(down), rel_tol=1e-12, abs_tol=1e-18)
    # the static balance has the shear moment about the pivot too: the in-plane springs at the
    # load point carry it here, so the attitude stays that of the static solution
    assert abs(h["fh_transducer"][-1] - cs._ref_info["fh_transducer"]) < 1e-9
