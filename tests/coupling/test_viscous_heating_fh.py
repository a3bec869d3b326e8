"""Viscous heating changes the flying height by well under a few per cent (issue #13
verification; published comparisons find under a few per cent): on every built-in case, the
coupled equilibrium at 30 mW with the viscous terms on and off, for Chen's model (the default)
and Ju's (the largest source on the femto slider). The full table, every model at 0 and 30 mW:
benchmarks/viscous_fh.py."""
import numpy as np
import pytest

from tfc.config import load_case
from tfc.coupling.continuation import PowerPath
from tfc.assembly import coupled_loop
from tfc.heat import HeatOptions


@pytest.mark.slow
@pytest.mark.parametrize("name", ["femto-tfc", "femto-mtp", "pico-tfc"])
def test_viscous_heating_changes_fh_by_less_than_a_few_percent(name):
    case = load_case(f"builtin:{name}", {"solver.grid_nx": 49, "solver.grid_ny": 49,
                                         "body.overrides": {"mesh_resolution": 0.5}})
    model = coupled_loop(case)
    P = 30e-3
    for heat in ("chen", "ju"):
        off = PowerPath(model, HeatOptions(model=heat, viscous_couette=False, viscous_poiseuille=False)).solve(P)
        opts = HeatOptions(model=heat)   # both viscous terms on (Ju's has no Poiseuille term)
        on = PowerPath(model, opts).solve(P)
        source = float(np.sum(model.thermal_load(on.static, opts).surface_source * model.grid.cv_area))
        assert 0.0 < source < P, (name, heat, source)   # heats the slider, less than the heater does
        rel = abs(on.transducer_fh - off.transducer_fh) / off.transducer_fh
        assert 0.0 < rel < 0.03, (name, heat, on.transducer_fh, off.transducer_fh)
