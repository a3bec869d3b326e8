"""Face-based Poiseuille viscous heating (spec §7.1–7.3 on the Reynolds faces of spec §6.5).

The Poiseuille heating must be what the film's pressure-driven flow can dissipate: on a smooth
film it converges to the analytic integral (observed order 2), it is exactly half the face
Poiseuille work for Zhang's continuum term, and across a rail edge it stays below the mechanical
work the air bearing delivers, where a node-centred gradient times the recess depth does not.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from tfc.air import custom_air
from tfc.airbearing.conditions import Attitude, OperatingConditions
from tfc.airbearing.steady import StaticAirBearing
from tfc.geometry.grid import ABSGrid
from tfc.heat import HeatOptions, abs_thermal_load

P0, T0, MU, LAM0 = 101325.0, 298.15, 1.806e-5, 63.5e-9
AIR = custom_air(P0, LAM0, MU, T0, conductivity=0.0261, gamma=1.4, prandtl=0.707)
L, W = 1.0e-3, 0.8e-3


class _Flat:
    length, width = L, W
    points_of_interest: list = []

    def surface_offset(self, x, y):
        return np.zeros(np.broadcast(np.asarray(x), np.asarray(y)).shape)


class _Step:
    """A pad (x > 0.6 L, |y − W/2| < W/4) raised by 2 µm above a recess: a rail edge."""

    length, width = L, W
    points_of_interest: list = []

    def surface_offset(self, x, y):
        x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        pad = (x > 0.6 * L) & (np.abs(y - 0.5 * W) < 0.25 * W)
        return np.where(pad, 0.0, 2e-6)


def _bearing(slider, n, lam=LAM0, slip="continuum", speed=20.0):
    cond = OperatingConditions(omega=speed / 0.02, radius=0.02, p0=P0, mean_free_path=lam, viscosity=MU)
    grid = ABSGrid.uniform(L, W, n, int(round(0.8 * (n - 1))) + 1)
    return StaticAirBearing(slider, grid, cond, slip), grid


def _zhang_pressure_only():
    return HeatOptions(model="zhang", viscous_couette=False, minimum_spacing=1e-12)


def test_smooth_film_face_heating_converges_to_the_integral_with_order_2():
    """p = p0 + A sin(πx/L) sin(πy/W) on a uniform 20 nm continuum film, no disk motion:
    ∫ h³|∇p|²/(24μ) dA = h³A²π²(1/L² + 1/W²) LW/(96μ)."""
    h, A = 20e-9, 0.3 * P0
    exact = h**3 * A**2 * math.pi**2 * (1 / L**2 + 1 / W**2) * L * W / (96 * MU)
    errs = []
    for n in (17, 33, 65):
        ab, grid = _bearing(_Flat(), n, lam=1e-15, speed=0.0)
        X, Y = grid.mesh()
        p = P0 + A * np.sin(math.pi * X / L) * np.sin(math.pi * Y / W)
        att = Attitude(h, 0.0, 0.0)
        faces = ab.film_faces(att, None, p)
        load = abs_thermal_load(spacing=ab.spacing(att), pressure=p, air=AIR, disk_temperature=T0,
                                disk_velocity=(0.0, 0.0), grid=grid, options=_zhang_pressure_only(),
                                faces=faces)
        total = float(np.sum(load.q_poiseuille * grid.cv_area))
        # Zhang's continuum pressure term is half the Poiseuille work of the face fluxes, exactly
        assert total == pytest.approx(0.5 * faces.poiseuille_work(p), rel=1e-12)
        errs.append(abs(total - exact) / exact)
    order = [math.log2(errs[k] / errs[k + 1]) for k in range(2)]
    assert errs[-1] < 2e-3, errs
    assert all(1.8 < o < 2.3 for o in order), (errs, order)


def test_rail_edge_heating_is_bounded_by_the_work_where_the_node_gradient_is_not():
    """Reynolds pressure on a 2 µm step at 10 nm: the face-based viscous source (both walls)
    is within the shear + Poiseuille work; the node gradient × recess depth is far above it."""
    ab, grid = _bearing(_Step(), 49, slip="fk-wb2")
    att = Attitude(10e-9, 50e-6, 0.0)
    sol = ab.solve_pressure(att)
    X, Y = grid.mesh()
    vel = ab.cond.velocity(X, Y, L, W)
    for model in ("zhang", "chen", "ju", "zhou"):
        opts = HeatOptions(model=model, viscous_source_factor=2.0)
        faces = ab.film_faces(att, None, sol.p)
        load = abs_thermal_load(spacing=sol.h, pressure=sol.p, air=AIR, disk_temperature=T0,
                                disk_velocity=vel, grid=grid, options=opts, faces=faces)
        source = float(np.sum(load.surface_source * grid.cv_area))
        bound = load.shear_work + load.poiseuille_work
        assert 0.0 < source <= bound * (1 + 1e-12), (model, source, bound)
        pois = 2.0 * float(np.sum(load.q_poiseuille * grid.cv_area))
        assert abs(pois) <= load.poiseuille_work
        if model == "zhang":
            # observed: node-based 3.1e-3 W, 5× the Poiseuille work 6.2e-4 W, and growing with
            # refinement (5.0e-3 W at 97²); face-based 1.64e-4 W (1.65e-4 W at 97²)
            node = abs_thermal_load(spacing=sol.h, pressure=sol.p, air=AIR, disk_temperature=T0,
                                    disk_velocity=vel, grid=grid, options=opts)
            assert 2.0 * float(np.sum(node.q_poiseuille * grid.cv_area)) > 3 * load.poiseuille_work


@pytest.mark.parametrize("name", ["femto-tfc", "femto-mtp", "pico-tfc"])
def test_builtin_viscous_source_within_the_mechanical_work(name):
    """Every model on every built-in flying at 0 mW (coarse 49² grid): total viscous source
    into the slider ≤ Couette shear work + Poiseuille pressure work of the same face fluxes."""
    from tfc.airbearing.setup import make_air_bearing, make_grid
    from tfc.assembly import static_problem
    from tfc.airbearing.conditions import SuspensionLoad
    from tfc.config import load_case
    from tfc.config.physics import air_properties, disk_temperature

    case = load_case(f"builtin:{name}")
    pb = static_problem(case)
    grid = make_grid(pb.slider, 49, 49, "graded")
    ab = make_air_bearing(pb, grid)
    res = ab.solve_attitude(SuspensionLoad.from_obj(case.suspension), pb.initial, tol=pb.tolerance)
    X, Y = grid.mesh()
    vel = pb.conditions.velocity(X, Y, pb.slider.length, pb.slider.width)
    air = air_properties(case)
    faces = ab.film_faces(Attitude(res.fh, res.pitch, res.roll), None, res.pressure)
    for model in ("zhang", "chen", "ju", "zhou"):
        load = abs_thermal_load(spacing=res.spacing, pressure=res.pressure, air=air,
                                disk_temperature=disk_temperature(case), disk_velocity=vel, grid=grid,
                                options=HeatOptions(model=model), faces=faces)
        source = float(np.sum(load.surface_source * grid.cv_area))
        bound = load.shear_work + load.poiseuille_work
        assert 0.0 < source <= bound * (1 + 1e-12), (name, model, source, bound)
