"""Metal structures of the effective bodies (issue 12 items 5/6): NiFe shield and pole, Cu coil.

They carry the thermal pole-tip protrusion: with the drive's ambient away from the stress-free
temperature, the metals' larger α (NiFe 12e-6/K, Cu 17e-6/K against 6.5e-6/K for the alumina
film) makes the transducer stand out of the ABS with the heater off.
"""
import numpy as np
import pytest

from fem_models import AbsLoad, BODY_MODELS, SliderBody
from fem_models.materials import MATERIALS
from tfc.errors import ConfigError

from fem_test_helpers import coarse_body

T25 = 298.15
REALISTIC = ["femto-tfc", "pico-tfc", "femto-mtp", "femto-cml"]


@pytest.mark.parametrize("name", REALISTIC)
def test_realistic_bodies_carry_nife_and_cu_with_sources(name):
    body = BODY_MODELS.get(name)()
    w = body.region("writer")
    shield, pole, coil = body.region("shield"), body.region("pole"), body.region("coil")
    assert (shield.material, pole.material, coil.material) == ("nife", "nife", "copper")
    # the shield and pole lie in the block, ABS to block height
    assert shield.lo[0] >= w.lo[0] - 1e-12 and pole.hi[0] <= w.hi[0] + 1e-12
    assert shield.lo[2] == pole.lo[2] == 0.0 and np.isclose(shield.hi[2], w.hi[2])
    # 1.5 µm NiFe either side of a gap centred on the transducer: the re-laid built-ins' 0.1 µm
    # read gap, the transducer between the metal layers (fem_models.body._READ_GAP), femto-mtp's pole
    # 1.0 µm (fem_models.body._MTP); femto-cml its calibrated 2.0 / 1.0 µm either side of 3 µm
    # (tfc/builtin/bodies/femto-cml.toml)
    ts, tp = {"femto-cml": (2.0e-6, 1.0e-6), "femto-mtp": (1.5e-6, 1.0e-6)}.get(name, (1.5e-6, 1.5e-6))
    assert np.isclose(shield.hi[0] - shield.lo[0], ts) and np.isclose(pole.hi[0] - pole.lo[0], tp)
    assert np.isclose(pole.lo[0] - shield.hi[0], 3e-6 if name == "femto-cml" else 0.1e-6)
    assert np.isclose(0.5 * (pole.lo[0] + shield.hi[0]), body.transducer[0])
    # the coil lies behind the block, between shield and pole
    assert np.isclose(coil.lo[2], w.hi[2]) and coil.lo[0] >= shield.hi[0] and coil.hi[0] <= pole.lo[0]
    # the heater stays in the effective part of the stack, off the metal layers
    h = body.heater_box
    assert shield.hi[0] <= h.lo[0] + 1e-12 and h.hi[0] <= pole.lo[0] + 1e-12
    for m in ("nife", "copper"):
        mat = body.materials[m]
        assert mat.expansion > MATERIALS["alumina_film"].expansion and len(mat.source) > 40


def test_metal_structures_bad_sizes_are_config_errors():
    with pytest.raises(ConfigError, match="shield_thickness"):
        BODY_MODELS.get("femto-tfc")(shield_thickness_um=4.0, pole_thickness_um=3.0)
    with pytest.raises(ConfigError, match="coil_height"):
        BODY_MODELS.get("femto-tfc")(coil_height_um=-1.0)
    with pytest.raises(ConfigError, match="coil_height"):
        BODY_MODELS.get("femto-tfc")(coil_height_um=215.0)


def test_ambient_thermal_pole_tip_protrusion_sign_and_magnitude():
    """Heater off, the body 50 K above its stress-free temperature, back-roller supports (a
    homogeneous body would expand free of stress, tests/fem/test_heater.py): the metal structures
    add a thermal pole-tip protrusion at the transducer (window-relative, with minus without the
    metal). Hand estimate: the free expansion of the metal over the stack height above that of
    the alumina, Δα·ΔT·h = (12 − 6.5)e-6/K · 50 K · 20 µm = 5.5 nm, is an upper bound — the 1.5 µm
    layers are held by the stack around them; the FE value must be positive and within an order
    of magnitude of it (measured 0.27 of it at resolution 0.5 on the default mesh)."""
    dT = 50.0
    tr = {}
    for metal in (False, True):
        body = coarse_body(metal_structures=metal)
        sb = SliderBody(body, constraint="back-roller", ambient_temperature=T25 + dT, cache=False)
        sol = sb.solve(0.0, AbsLoad(htc=1e5))
        bm = sol.body_mesh
        i, j = np.argmin(np.abs(bm.x - body.transducer[0])), np.argmin(np.abs(bm.y - body.transducer[1]))
        tr[metal] = sol.relative_protrusion()[i, j]
    height = body.region("writer").hi[2]
    bound = (MATERIALS["nife"].expansion - MATERIALS["alumina_film"].expansion) * dT * height
    ptp = tr[True] - tr[False]
    assert ptp > 0.0
    assert 0.1 * bound < ptp < bound, (ptp, bound)
