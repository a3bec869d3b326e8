"""The coupled dynamics on the compiled face-flux kernels and on the NumPy reference
(tfc.airbearing.kernels, ``TFC_KERNELS``): the same trajectory to round-off (spec §9.1, §6.5)."""
from __future__ import annotations

import numpy as np
import pytest

from tfc.airbearing import kernels
from tfc.airbearing.setup import make_grid
from tfc.airbearing.steady import StaticAirBearing
from tfc.assembly import static_problem
from tfc.dynamics.coupled import CoupledSlider, dynamic_suspension
from tfc.dynamics.slider_eom import RigidSlider, Suspension


@pytest.mark.skipif(not kernels.numba_available(), reason="numba (extra 'fast') not installed")
def test_perturbed_flight_is_the_same_trajectory_on_both_paths(monkeypatch, mtp_case):
    """20 steps of 0.5 µs from a perturbed attitude (25², FK–WB2 with rail-edge series faces): the
    transducer spacing, pitch and roll of both paths agree within 1e-10 nm / 1e-10 µrad."""
    pb = static_problem(mtp_case)
    ab = StaticAirBearing(pb.slider, make_grid(pb.slider, 25, 25, "graded"), pb.conditions, pb.slip_model,
                          face_model=pb.face_model, n_sub=pb.n_sub)
    monkeypatch.setenv(kernels.KERNELS_ENV, "numpy")
    res = ab.solve_attitude(pb.suspension, pb.initial, tol=1e-8)
    t51 = Suspension.table_5_1()
    runs = {}
    for backend in ("numpy", "numba"):
        monkeypatch.setenv(kernels.KERNELS_ENV, backend)
        cs = CoupledSlider(ab, RigidSlider.femto(), dynamic_suspension(pb.suspension, k_z=t51.k_z, c_z=t51.c_z,
                                                                       k_pitch=t51.k_pitch, k_roll=t51.k_roll),
                           pb.suspension, None)
        cs.reference_from_static(res)
        runs[backend] = cs.run(10e-6, 0.5e-6, perturbation=np.array([0.5e-9, 5e-6, 1e-6])).history
    ref, new = runs["numpy"], runs["numba"]
    assert np.ptp(ref["fh_transducer"]) > 0.1e-9                       # it moved
    np.testing.assert_array_equal(new["iterations"], ref["iterations"])
    assert np.abs(new["fh_transducer"] - ref["fh_transducer"]).max() < 1e-19
    assert np.abs(new["pitch"] - ref["pitch"]).max() < 1e-16
    assert np.abs(new["roll"] - ref["roll"]).max() < 1e-16
