"""Moment of the ABS shear about the pivot in the attitude balance (spec §6.3, §6.6; CML Air's
balance, docs/airbearing.md "Comparison with CML Air")."""
import dataclasses

import pytest

from tfc.airbearing.setup import solve_static
from tfc.assembly import static_problem
from tfc.config import load_case


def _problem(**changes):
    case = load_case("builtin:femto-tfc", overrides={"solver.grid_nx": 33, "solver.grid_ny": 33,
                                                     "suspension.pitch_torque_uNm": 0.3,
                                                     "suspension.offset_x_mm": 0.02})
    return dataclasses.replace(static_problem(case), **changes)


def test_balance_includes_shear_moment_about_pivot():
    """M_p + T_p − z_l F_sx = 0 and M_r + T_r − z_l F_sy = 0 at the converged attitude."""
    pb = _problem(shear_moment=True, tolerance=1e-8)
    ab, r = solve_static(pb)
    zl, s = pb.slider.thickness, pb.suspension
    F, Mp, Mr = ab.forces(r.pressure, *ab.load_point(s))
    scale = s.preload * ab.L
    assert F == pytest.approx(s.preload, rel=1e-7)
    # the shear of the converged state, so the fixed point is converged, not only the last pass
    assert abs(Mp + s.pitch_torque - zl * r.shear_x) < 1e-6 * scale
    assert abs(Mr + s.roll_torque - zl * r.shear_y) < 1e-6 * s.preload * ab.W
    # the shear moment is not negligible: a sizeable fraction of the applied pitch torque
    assert zl * r.shear_x > 0.2 * s.pitch_torque
    _, r0 = solve_static(_problem(tolerance=1e-8))
    assert r.pitch < r0.pitch and r.fh > r0.fh  # the drag at the ABS pitches the slider down


def test_zero_pivot_height_is_the_plain_balance():
    slider = dataclasses.replace(_problem().slider, thickness=0.0)
    _, a = solve_static(_problem(slider=slider, shear_moment=True))
    _, b = solve_static(_problem(slider=slider))
    assert (a.fh, a.pitch, a.roll) == pytest.approx((b.fh, b.pitch, b.roll), rel=1e-12, abs=1e-18)


def test_static_cli_shear_moment_option(tmp_path, capsys):
    """``tfc static --shear-moment`` flies with the pivot moment of the shear (a different attitude)."""
    import json

    from tfc.cli import main

    base = ["static", "builtin:femto-tfc", "--grid", "17x17", "--no-vtu", "--no-png", "--json",
            "--out", str(tmp_path)]
    assert main(base) == 0
    plain = json.loads(capsys.readouterr().out)
    assert main([*base, "--shear-moment"]) == 0
    with_moment = json.loads(capsys.readouterr().out)
    assert with_moment["pitch_urad"] != plain["pitch_urad"]
