"""A start that crashes (initial FH below the crown or a recess) is retried from higher flying
heights before a crash is reported (issue 20): same equilibrium as from the usual start."""
from __future__ import annotations

import dataclasses
import logging
from pathlib import Path

import pytest

from tfc.airbearing.conditions import Attitude
from tfc.airbearing.setup import solve_static
from tfc.assembly import cml_case, cml_static_problem, static_problem
from tfc.config import load_case
from tfc.errors import CrashError

REF = Path(__file__).resolve().parents[3] / "shared" / "reference" / "cml-femto-tfc"


def _problem(initial_fh_nm):
    case = load_case("builtin:femto-tfc", {"solver.grid_nx": 25, "solver.grid_ny": 25, "solver.grid": "graded",
                                           "solver.initial_fh_nm": initial_fh_nm})
    return static_problem(case)


def test_a_crashing_start_is_retried_and_finds_the_same_equilibrium(caplog):
    _, usual = solve_static(_problem(12.0))
    with caplog.at_level(logging.WARNING, logger="tfc.airbearing.setup"):
        _, retried = solve_static(_problem(0.5))
    assert "retrying from FH" in caplog.text
    assert retried.fh == pytest.approx(usual.fh, rel=1e-6, abs=1e-13)
    assert retried.pitch == pytest.approx(usual.pitch, rel=1e-6)


def test_a_crash_from_every_start_is_reported_with_the_starts_tried():
    pb = _problem(12.0)
    heavy = dataclasses.replace(pb, suspension=dataclasses.replace(pb.suspension, preload=pb.suspension.preload * 1e3))
    with pytest.raises(CrashError, match="also from initial FH up to 60 nm"):
        solve_static(heavy)


@pytest.mark.skipif(not REF.is_dir(), reason="shared/reference CML files not available")
def test_cml_crown_25_nm_from_hm_5_nm_flies(tmp_path):
    rail = tmp_path / "rail.dat"
    text = (REF / "rail.dat").read_text(errors="replace")
    assert "1.5000E-008      5.0000E-009" in text
    rail.write_text(text.replace("1.5000E-008      5.0000E-009", "2.5000E-008      5.0000E-009"))
    case = cml_case(rail, REF / "run.dat")
    pb = dataclasses.replace(cml_static_problem(rail, REF / "run.dat", case), nx=33, ny=33, grid_kind="graded")
    assert pb.initial.h_tec == pytest.approx(5e-9)
    _, res = solve_static(pb)
    assert 5e-9 < res.fh < 15e-9 and res.min_spacing > 0
