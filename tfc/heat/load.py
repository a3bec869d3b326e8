"""The ABS thermal load of a flying state: Robin coefficient, sink temperature and viscous surface
source on the air-bearing grid (spec §7.8; the models: :mod:`tfc.heat.models`)."""
from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from ..air.properties import AirProperties, mean_free_path
from ..units import ZERO_CELSIUS
from .fluxes import (chen_poiseuille_flux, conduction_coefficient, couette_flux, ju_couette_flux, slip_coefficient,
                     temperature_jump_coefficient, zhang_poiseuille_flux)
from .options import HeatOptions

log = logging.getLogger(__name__)


# ---- result ----------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class ABSThermalLoad:
    """ABS thermal boundary data for the FE model (spec §7.8), fields of shape (nx, ny).

    The heat flux into the slider at a slider surface temperature :math:`T_s` is
    :math:`q = h_{conv}\\,(T_{sink} - T_s) + q_{source}` (see :meth:`flux`).

    Attributes
    ----------
    htc : ndarray
        Robin coefficient :math:`h_{conv} = k/(h + 2b\\lambda)`, W/(m² K).
    sink_temperature : ndarray
        Sink temperature (the disk temperature), K.
    surface_source : ndarray
        Surface heat source into the slider, :math:`f_v q_{viscous}`, W/m².
    q_couette, q_poiseuille : ndarray
        Per-wall viscous heating terms of spec §7.1–7.4 (zero where switched off), W/m².
    mean_free_path : ndarray
        Local mean free path used, m.
    conduction_flux : ndarray | None
        :math:`-h_{conv}(T_s - T_d)` when a slider temperature was given, W/m².
    jump_coefficient, slip_coefficient : float
        b and a of spec §7.1.
    options : HeatOptions
    cell_area : ndarray | None
        Control-volume areas (m²) when a grid was given, for integrated powers.
    shear_work, poiseuille_work : float | None
        Mechanical work that the viscous heating may at most dissipate (W; docs/heat.md):
        the Couette shear work of the disk on the film and, with ``faces``, the Poiseuille
        pressure work of the Reynolds face fluxes.
    """

    htc: np.ndarray
    sink_temperature: np.ndarray
    surface_source: np.ndarray
    q_couette: np.ndarray
    q_poiseuille: np.ndarray
    mean_free_path: np.ndarray
    jump_coefficient: float
    slip_coefficient: float
    options: HeatOptions
    conduction_flux: np.ndarray | None = None
    cell_area: np.ndarray | None = None
    clipped_nodes: int = 0
    shear_work: float | None = None
    poiseuille_work: float | None = None

    @property
    def q_viscous(self) -> np.ndarray:
        """Per-wall viscous heating :math:`q_{Couette} + q_{Poiseuille}`, W/m² (spec §7.1)."""
        return self.q_couette + self.q_poiseuille

    def flux(self, slider_temperature) -> np.ndarray:
        """Heat flux into the slider :math:`h_{conv}(T_{sink} - T_s) + q_{source}`, W/m²."""
        return self.htc * (self.sink_temperature - np.asarray(slider_temperature, float)) \
            + self.surface_source

    def summary(self) -> dict[str, Any]:
        """Display-unit summary (unit in every key)."""
        out: dict[str, Any] = dict(self.options.resolved())
        out.update({
            "jump_coefficient_b": self.jump_coefficient,
            "slip_coefficient_a": self.slip_coefficient,
            "htc_min_W_m2K": float(self.htc.min()),
            "htc_max_W_m2K": float(self.htc.max()),
            "htc_mean_W_m2K": float(self.htc.mean()),
            "mean_free_path_min_nm": float(self.mean_free_path.min() * 1e9),
            "mean_free_path_max_nm": float(self.mean_free_path.max() * 1e9),
            "sink_temperature_min_C": float(self.sink_temperature.min() - ZERO_CELSIUS),
            "sink_temperature_max_C": float(self.sink_temperature.max() - ZERO_CELSIUS),
            "surface_source_max_W_m2": float(self.surface_source.max()),
            "surface_source_min_W_m2": float(self.surface_source.min()),
            "q_couette_max_W_m2": float(self.q_couette.max()),
            "q_poiseuille_max_W_m2": float(self.q_poiseuille.max()),
            "clipped_nodes": int(self.clipped_nodes),
        })
        if self.shear_work is not None:
            out["shear_work_mW"] = self.shear_work * 1e3
        if self.poiseuille_work is not None:
            out["poiseuille_work_mW"] = self.poiseuille_work * 1e3
        if self.cell_area is not None:
            out["surface_source_power_mW"] = float(np.sum(self.surface_source * self.cell_area) * 1e3)
            out["conductance_W_K"] = float(np.sum(self.htc * self.cell_area))
            if self.conduction_flux is not None:
                out["conduction_power_mW"] = float(np.sum(self.conduction_flux * self.cell_area) * 1e3)
        return out


# ---- the mechanical work the film dissipates --------------------------------------------------
def couette_shear_work(air: AirProperties, options: "HeatOptions", pressure, spacing, lam, speed2,
                       a: float) -> np.ndarray:
    r"""Couette shear work of the disk on the film per area, W/m²: :math:`\mu|U|^2/(h+2a\lambda)`.

    It bounds the whole Couette dissipation (both walls): :math:`2q_C = \mu|U|^2h/(h+2a\lambda)^2`.
    For Ju's kinetic model the viscosity is its own kinetic-theory value
    :math:`\mu_{kin} = \rho\bar c\lambda/2` (docs/heat.md: Ju's 2q_C equals this work exactly).
    """
    h, lam = np.asarray(spacing), np.asarray(lam)
    if options.spec.couette == "ju":
        mu = 0.5 * np.asarray(pressure) / (air.gas_constant * air.temperature) * air.mean_molecular_speed * lam
        return mu * speed2 / (h + 2.0 * lam)
    c = a if options.couette_slip == "momentum" else temperature_jump_coefficient(
        options.sigma_t, air.gamma, air.prandtl)
    return air.viscosity * speed2 / (h + 2.0 * c * lam)


# ---- face-based Poiseuille heating ------------------------------------------------------------
def _poiseuille_fn(options: "HeatOptions") -> Callable[..., np.ndarray]:
    return zhang_poiseuille_flux if options.poiseuille_form == "zhang" else chen_poiseuille_flux


def face_poiseuille_power(faces, pressure, air: AirProperties, options: "HeatOptions",
                          a: float, b: float) -> np.ndarray:
    r"""Per-wall Poiseuille + coupling heating of every Reynolds face, W (spec §7.2, §7.3).

    On face f (dual cell Δℓ) each segment s (spacing :math:`h_s`, area share :math:`w_s`) has
    the normal gradient :math:`g_s = r_s\,\Delta p_f/\Delta_f` of the series chain
    (:mod:`tfc.airbearing.film_faces`) and the local mean free path at the face mean pressure;

    .. math:: W_f = \Delta_f\ell_f \sum_s w_s\,q_P(h_s, \lambda_s;\ U_{n,f}\,g_s,\ g_s^2)

    with :math:`q_P` the model's Poiseuille term written for one gradient component
    (:math:`\mathbf U\cdot\nabla p \to U_n g`, :math:`|\nabla p|^2 \to g^2`); x- and y-faces
    together integrate the two components.  A pressure jump across a rail edge is thereby
    carried by the pad-side segments that conduct the flow, never by the recess depth.
    """
    dp, pbar = faces.face_pressure_drop(pressure)
    sf = faces.seg_face
    g = faces.seg_gradient_ratio * (dp / faces.delta)[sf]
    h = np.maximum(faces.seg_spacing, options.minimum_spacing)
    xi, om = options.xi_omega
    lam = mean_free_path(options.law, air, pbar[sf], spacing=h, xi=xi, omega=om,
                         reference_temperature=options.zhou_reference_temperature,
                         reference_mean_free_path=options.zhou_reference_mean_free_path)
    lam = np.broadcast_to(lam, h.shape)
    q = _poiseuille_fn(options)(air.viscosity, faces.normal_velocity[sf] * g, g * g, h, a, b, lam)
    return np.bincount(sf, q * faces.seg_area_fraction, faces.delta.size) * faces.area


# ---- the entry point -------------------------------------------------------------------------
def _field(value, shape: tuple[int, ...], name: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    try:
        arr = np.broadcast_to(arr, shape)
    except ValueError:
        raise ValueError(f"{name} has shape {arr.shape}, expected {shape} or a scalar") from None
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains {int(np.sum(~np.isfinite(arr)))} non-finite value(s)")
    return arr


def abs_thermal_load(model: str | None = None, *, spacing, pressure, air: AirProperties,
                     disk_temperature, disk_velocity=None, pressure_gradient=None,
                     grid=None, slider_temperature=None,
                     options: HeatOptions | None = None, faces=None) -> ABSThermalLoad:
    """ABS heat-transfer boundary data of an HDI model (spec §7.1–7.5, §7.8, §7.9).

    Parameters
    ----------
    model : str, optional
        Name in :data:`HEAT_MODELS`; overrides ``options.model`` when given.
    spacing : array (nx, ny)
        Local slider–disk spacing h, m (values below ``options.minimum_spacing`` are raised to
        it; their number is reported as ``clipped_nodes``).
    pressure : array (nx, ny)
        Local air-bearing pressure p, Pa (absolute, > 0).
    air : AirProperties
        Air at the ambient temperature (k, μ, γ, Pr, R_g, λ₀ at p₀).
    disk_temperature : float or array
        Disk temperature T_d, K — the sink temperature of the Robin condition.
    disk_velocity : (Ux, Uy)
        Disk velocity in slider axes, scalars or (nx, ny) fields, m/s.  Required when a viscous
        term is on (so that viscous heating is never dropped silently).
    pressure_gradient : (dp/dx, dp/dy), optional
        Fields in Pa/m for a node-wise Poiseuille term; computed from ``grid`` (second-order
        ``numpy.gradient`` on the node grid) when omitted and neither these nor ``faces`` are
        given.  Node-wise gradients are fine on smooth films but not across rail edges (a
        pressure jump times the recess depth): the coupled loop passes ``faces``.
    faces : FilmFaces, optional
        The Reynolds face network (:meth:`StaticAirBearing.film_faces
        <tfc.airbearing.steady.StaticAirBearing.film_faces>`): the Poiseuille and coupling terms
        are then evaluated per face segment with the face pressure drop and the segment spacing
        the Reynolds flux uses, and each face's power is shared by its two nodes
        (:func:`face_poiseuille_power`, ``docs/heat.md``).  Needs ``grid``.
    grid : ABSGrid, optional
        The ABS grid (for the gradient and for integrated powers in the summary).
    slider_temperature : float or array, optional
        Slider ABS temperature T_s, K; when given the conduction flux is returned as well.
    options : HeatOptions, optional
        Model options (default ``HeatOptions(model)``).

    Returns
    -------
    ABSThermalLoad
        ``htc = k/(h + 2bλ)``, ``sink_temperature = T_d``,
        ``surface_source = f_v (q_Couette + q_Poiseuille)``.
    """
    if options is None:
        options = HeatOptions(model=model or "chen")
    elif model is not None and model != options.model:
        options = options.with_(model=model)
    spec = options.spec
    h_raw = np.asarray(spacing, dtype=float)
    shape = h_raw.shape
    if not np.all(np.isfinite(h_raw)):
        raise ValueError(f"spacing contains {int(np.sum(~np.isfinite(h_raw)))} non-finite value(s)")
    clipped = int(np.sum(h_raw < options.minimum_spacing))
    if clipped:
        log.debug("heat: %d node(s) with spacing below %.3g nm raised to it", clipped,
                  options.minimum_spacing * 1e9)
    h = np.maximum(h_raw, options.minimum_spacing)
    p = _field(pressure, shape, "pressure")
    if np.any(p <= 0.0):
        raise ValueError(f"pressure must be > 0 Pa everywhere; {int(np.sum(p <= 0))} node(s) are not")
    t_d = _field(disk_temperature, shape, "disk_temperature")
    if np.any(t_d <= 0.0):
        raise ValueError("disk_temperature must be > 0 K")

    sigma_t = options.sigma_t
    b = temperature_jump_coefficient(sigma_t, air.gamma, air.prandtl)
    a = slip_coefficient(options.momentum_accommodation)
    xi, om = options.xi_omega
    lam = mean_free_path(options.law, air, p, spacing=h, xi=xi, omega=om,
                         reference_temperature=options.zhou_reference_temperature,
                         reference_mean_free_path=options.zhou_reference_mean_free_path)
    lam = np.broadcast_to(lam, shape)
    # continuum conduction: no temperature jump (b = 0 in the conduction term only)
    htc = conduction_coefficient(air.conductivity, h, 0.0 if options.conduction == "continuum" else b, lam)

    zeros = np.zeros(shape)
    q_c, q_p = zeros, zeros
    use_p = options.viscous_poiseuille and spec.has_poiseuille
    if options.viscous_couette or use_p:
        if disk_velocity is None:
            raise ValueError("viscous heating is on: give disk_velocity=(Ux, Uy) in m/s, or "
                             "switch viscous_couette/viscous_poiseuille off")
        ux = _field(disk_velocity[0], shape, "disk_velocity[0]")
        uy = _field(disk_velocity[1], shape, "disk_velocity[1]")
        speed2 = ux * ux + uy * uy
        if options.viscous_couette:
            if spec.couette == "ju":
                density = p / (air.gas_constant * air.temperature)
                q_c = ju_couette_flux(density, speed2, air.mean_molecular_speed, h, lam)
            else:
                c = a if options.couette_slip == "momentum" else b
                q_c = couette_flux(air.viscosity, speed2, h, c, lam)
        if use_p and faces is not None:
            if grid is None:
                raise ValueError("face-based Poiseuille heating (faces=...) needs the grid")
            fp = face_poiseuille_power(faces, p, air, options, a, b)
            q_p = faces.to_nodes(fp, grid.cv_area)
        elif use_p:
            if pressure_gradient is None:
                if grid is None:
                    raise ValueError("the Poiseuille heating term needs pressure_gradient or grid")
                gx, gy = np.gradient(p, grid.x, grid.y, edge_order=2)
            else:
                gx = _field(pressure_gradient[0], shape, "pressure_gradient[0]")
                gy = _field(pressure_gradient[1], shape, "pressure_gradient[1]")
            u_dot_grad = ux * gx + uy * gy
            grad2 = gx * gx + gy * gy
            q_p = _poiseuille_fn(options)(air.viscosity, u_dot_grad, grad2, h, a, b, lam)
    source = options.viscous_source_factor * (q_c + q_p)
    w_shear = w_pois = None
    if grid is not None and disk_velocity is not None:
        speed2 = sum(_field(u, shape, "disk_velocity") ** 2 for u in disk_velocity[:2])
        w_shear = float(np.sum(couette_shear_work(air, options, p, h, lam, speed2, a)
                               * np.asarray(grid.cv_area)))
        if faces is not None:
            w_pois = faces.poiseuille_work(p)

    conduction = None
    if slider_temperature is not None:
        t_s = _field(slider_temperature, shape, "slider_temperature")
        conduction = -htc * (t_s - t_d)
    area = None
    if grid is not None:
        area = np.asarray(grid.cv_area)
        if area.shape != shape:
            raise ValueError(f"grid shape {area.shape} does not match the fields {shape}")
    return ABSThermalLoad(htc=np.asarray(htc, float), sink_temperature=np.array(t_d, float),
                          surface_source=np.asarray(source, float),
                          q_couette=np.array(q_c, float), q_poiseuille=np.array(q_p, float),
                          mean_free_path=np.array(lam, float), jump_coefficient=b,
                          slip_coefficient=a, options=options, conduction_flux=conduction,
                          cell_area=area, clipped_nodes=clipped, shear_work=w_shear,
                          poiseuille_work=w_pois)


