"""Moment of the ABS shear about the pivot in the attitude balance, on by default (spec §6.3, §6.6;
CML Air's balance; tfc.airbearing.shear.ShearMoment, docs/airbearing.md "Comparison with CML Air")."""
import dataclasses

import numpy as np
import pytest

from tfc.airbearing.conditions import Attitude
from tfc.airbearing.setup import solve_static
from tfc.airbearing.shear import gradient_matrix
from tfc.assembly import static_problem
from tfc.config import load_case


def _problem(**changes):
    case = load_case("builtin:femto-tfc", overrides={"solver.grid_nx": 33, "solver.grid_ny": 33,
                                                     "suspension.pitch_torque_uNm": 0.3,
                                                     "suspension.offset_x_mm": 0.02})
    return dataclasses.replace(static_problem(case), **changes)


def test_balance_includes_shear_moment_about_pivot_by_default():
    """M_p + T_p − z_l F_sx = 0 and M_r + T_r − z_l F_sy = 0 at the converged attitude."""
    pb = _problem(tolerance=1e-10)
    assert pb.shear_moment
    ab, r = solve_static(pb)
    zl, s = pb.slider.thickness, pb.suspension
    F, Mp, Mr = ab.forces(r.pressure, *ab.load_point(s))
    assert F == pytest.approx(s.preload, rel=1e-9)
    # the shear of the converged state (the reported shear force)
    assert abs(Mp + s.pitch_torque - zl * r.shear_x) < 1e-9 * s.preload * ab.L
    assert abs(Mr + s.roll_torque - zl * r.shear_y) < 1e-9 * s.preload * ab.W
    # the shear moment is not negligible: a sizeable fraction of the applied pitch torque
    assert zl * r.shear_x > 0.2 * s.pitch_torque
    _, r0 = solve_static(_problem(tolerance=1e-10, shear_moment=False))
    F0, Mp0, _ = ab.forces(r0.pressure, *ab.load_point(s))
    assert abs(Mp0 + s.pitch_torque) < 1e-9 * s.preload * ab.L   # the plain balance without it
    assert r.pitch < r0.pitch and r.fh > r0.fh  # the drag at the ABS pitches the slider down


def test_shear_stiffness_is_the_derivative_of_the_shear_moment():
    """The exact ∂T^s/∂q along the Reynolds solution against central differences of converged solves."""
    pb = _problem()
    ab, r = solve_static(pb)
    att = Attitude(r.fh, r.pitch, r.roll)
    sol = ab.solve_pressure(att, tol=1e-13)
    ab.attitude_sensitivity(sol, *ab.load_point(pb.suspension))
    K = ab.shear_stiffness(sol)
    assert np.all(K[0] == 0.0)
    for k, step in enumerate((1e-11, 1e-8, 1e-8)):
        dq = np.zeros(3)
        dq[k] = step
        q = np.array(att.as_tuple())
        up = ab.solve_pressure(Attitude(*(q + dq)), p_init=sol.p, tol=1e-13)
        dn = ab.solve_pressure(Attitude(*(q - dq)), p_init=sol.p, tol=1e-13)
        fd = (ab.shear_torques(up) - ab.shear_torques(dn)) / (2 * step)
        assert K[1:, k] == pytest.approx(fd, rel=2e-5, abs=1e-6 * np.abs(K[1:]).max())


def test_attitude_newton_stays_quadratic_with_the_shear_moment():
    """The bordered Newton's last steps contract quadratically: e_{k+1} ≤ C e_k² with a modest C."""
    _, r = solve_static(_problem(tolerance=1e-12))
    res = [h["residual"] for h in r.history if "reynolds_residual" in h]
    tail = [e for e in res if e > 1e-13]
    assert len(tail) >= 3
    ratios = [b / a ** 2 for a, b in zip(tail[1:-1], tail[2:])]
    assert max(ratios) < 1e4, res
    assert res[-1] < 1e-12


def test_gradient_matrix_is_numpy_gradient():
    x = np.cumsum(np.random.default_rng(1).uniform(0.5, 2.0, 11))
    f = np.random.default_rng(2).standard_normal((11, 4))
    assert gradient_matrix(x) @ f == pytest.approx(np.gradient(f, x, axis=0), abs=1e-12)


def test_zero_pivot_height_is_the_plain_balance():
    slider = dataclasses.replace(_problem().slider, thickness=0.0)
    _, a = solve_static(_problem(slider=slider))
    _, b = solve_static(_problem(slider=slider, shear_moment=False))
    assert (a.fh, a.pitch, a.roll) == pytest.approx((b.fh, b.pitch, b.roll), rel=1e-12, abs=1e-18)


def test_static_cli_no_shear_moment_option(tmp_path, capsys):
    """``tfc static --no-shear-moment`` flies without the pivot moment of the shear (another attitude)."""
    import json

    from tfc.cli import main

    base = ["static", "builtin:femto-tfc", "--grid", "17x17", "--no-vtu", "--no-png", "--json",
            "--out", str(tmp_path)]
    assert main(base) == 0
    default = json.loads(capsys.readouterr().out)
    assert main([*base, "--no-shear-moment"]) == 0
    plain = json.loads(capsys.readouterr().out)
    assert default["pitch_urad"] < plain["pitch_urad"]
