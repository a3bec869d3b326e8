"""The calibrated ``femto-cml`` body against the one published temperature curve of its slider
(issue #12 item 5: the heater temperature rise in the published range; docs/fem.md, "Published
ranges").

The CML Flying Touchdown Code Manual (S. Sakhalkar, CML, UC Berkeley, June 2020; in
github.com/cml-berkeley/flying-td, docs/Flying Touchdown Code Manual.pdf, §1.4 "Example Simulation
Result") plots the ECS temperature increase versus TFC power that its ANSYS slider model computed
for the flying-td slider (Model 1: the Rail.dat/Run.dat/TFCrun of ../shared/reference, the same
run whose 70 mW protrusion ``femto-cml`` was fitted to). The ECS is the ABS element at
x = 827.0 µm, y = 350.0 µm (element 72 of its ele_x.dat/ele_y.dat), the transducer. The values
below are read off that figure (±0.2 K). The temperatures were not fitted: the fit saw only the
protrusion map. Above 50 mW the ANSYS curve bends over (phonon conduction and the disk's
temperature rise in that workflow, which the case's Chen model leaves out, and it flies lower,
1.7 nm against 2.9 nm at 70 mW), so the comparison stops at 40 mW.
"""
from pathlib import Path

import numpy as np
import pytest

REF = Path(__file__).resolve().parents[3] / "shared" / "reference" / "cml-femto-flyingtd"

#: ECS temperature increase (K) at TFC power (mW), ANSYS, read off the manual's §1.4 figure
ANSYS_ECS_RISE_K = {10.0: 6.7, 20.0: 13.1, 30.0: 19.0, 40.0: 24.2}


def test_femto_cml_transducer_temperature_follows_the_ansys_ecs_curve():
    """65² graded air bearing, mesh resolution 0.5, power continuation 0 → 40 mW: the ABS
    temperature rise at the transducer within 8 % of the ANSYS ECS curve (measured +0.0 to
    +1.3 % here; +3.7 to +5.8 % at the calibration's 129² and resolution 1.0, docs/fem.md); the
    heater's peak above it and in the sourced range the built-ins are held to (0.5–1.0 K/mW,
    test_transducer_on_dome.HEATER_RISE_K_PER_MW; measured 0.77–0.83 K/mW)."""
    if not (REF / "Rail.dat").exists():
        pytest.skip("shared CML reference files are absent")
    from tfc.assembly import coupled_loop
    from tfc.config.loader import validate_case
    from tfc.coupling.continuation import PowerPath
    from tfc.geometry.cml import cml_to_case_dict

    raw = cml_to_case_dict(REF / "Rail.dat", REF / "Run.dat", REF / "TFCrun_model1.dat")
    raw["solver"].update({"grid_nx": 65, "grid_ny": 65, "grid": "graded"})
    raw.setdefault("heat", {})["model"] = "chen"
    raw["body"] = {**raw["body"], "overrides": {**raw["body"].get("overrides", {}), "mesh_resolution": 0.5}}
    case = validate_case(raw, "flying-td", REF)
    assert case.body.model in ("auto", "femto-cml")
    model = coupled_loop(case)
    path = PowerPath(model)
    tr = case.slider.transducer
    for power_mW, ansys in ANSYS_ECS_RISE_K.items():
        b = path.solve(power_mW * 1e-3).body
        bm = b.body_mesh
        i, j = int(np.argmin(np.abs(bm.x - tr.x))), int(np.argmin(np.abs(bm.y - tr.y)))
        assert abs(bm.x[i] - 827.0e-6) < 2e-6 and abs(bm.y[j] - 350.0e-6) < 2e-6   # the ECS element
        ecs = float(b.abs_temperature[i, j] - b.ambient_temperature)
        assert ecs == pytest.approx(ansys, rel=0.08), (power_mW, ecs)
        heater = b.heater["heater_peak_rise_K"]
        assert ecs < heater and 0.5 <= heater / power_mW <= 1.0, (power_mW, heater)
