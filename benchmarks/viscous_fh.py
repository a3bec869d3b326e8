"""Effect of viscous heating on the flying height (issue #13 verification): on every built-in
case, each heat model with its viscous terms on and off, the coupled equilibrium at the given
heater powers (reached by power continuation). Prints one JSON line per (case, model, power):
transducer FH off/on, their difference in nm and %, and the viscous source into the slider.

    python benchmarks/viscous_fh.py --grid 49 --mesh-resolution 0.5 --powers 0,30
"""
from __future__ import annotations

import argparse
import json
import time


def emit(name, value, unit, **extra):
    print(json.dumps({"name": name, "value": value, "unit": unit, **extra}), flush=True)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", default="femto-tfc,femto-mtp,pico-tfc")
    ap.add_argument("--models", default="chen,zhang,ju,zhou")
    ap.add_argument("--grid", type=int, default=49)
    ap.add_argument("--mesh-resolution", type=float, default=0.5)
    ap.add_argument("--powers", default="0,30", help="mW, comma separated")
    a = ap.parse_args()

    import numpy as np

    from tfc.config import load_case
    from tfc.coupling.continuation import PowerPath
    from tfc.assembly import coupled_loop
    from tfc.heat import HeatOptions

    powers = [float(p) * 1e-3 for p in a.powers.split(",")]
    for name in a.cases.split(","):
        case = load_case(f"builtin:{name}", {"solver.grid_nx": a.grid, "solver.grid_ny": a.grid,
                                             "body.overrides": {"mesh_resolution": a.mesh_resolution}})
        model = coupled_loop(case)
        tags = {"case": name, "grid": model.grid.describe(), "fe_dofs": model.body.dofs}
        for heat in a.models.split(","):
            t0 = time.process_time()
            paths = {on: PowerPath(model, HeatOptions(model=heat, viscous_couette=on, viscous_poiseuille=on))
                     for on in (False, True)}
            for P in powers:
                off, on = (paths[v].solve(P) for v in (False, True))
                load = model.thermal_load(on.static, paths[True].heat_options)
                source = float(np.sum(load.surface_source * model.grid.cv_area))
                d = (on.transducer_fh - off.transducer_fh) * 1e9
                emit("viscous_fh_change", round(100.0 * d / (off.transducer_fh * 1e9), 3), "%", model=heat,
                     power_mW=P * 1e3, fh_off_nm=round(off.transducer_fh * 1e9, 4),
                     fh_on_nm=round(on.transducer_fh * 1e9, 4), dfh_nm=round(d, 4),
                     viscous_source_mW=round(source * 1e3, 4), **tags)
            emit("cpu", round(time.process_time() - t0, 1), "s", model=heat, **tags)


if __name__ == "__main__":
    main()
