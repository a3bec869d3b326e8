"""HDI heat-transfer models (spec §7): Zhang, Chen, Ju, Zhou, one registry of choices.

:mod:`~tfc.heat.models` (the registry, the equations), :mod:`~tfc.heat.fluxes` (coefficient and flux
formulas), :mod:`~tfc.heat.options` (the ``[heat]`` options), :mod:`~tfc.heat.load` (the ABS thermal
load of a flying state).
"""
from __future__ import annotations

from .fluxes import (chen_poiseuille_flux, conduction_coefficient, couette_flux, ju_couette_flux, slip_coefficient,
                     temperature_jump_coefficient, zhang_poiseuille_flux)
from .models import COUETTE_SLIP, HEAT_MODELS, HeatModel, MINIMUM_SPACING, VISCOUS_SOURCE_FACTOR, ZHOU_VISCOUS
from .options import HEAT_KEYS, HeatOptions
from .load import ABSThermalLoad, abs_thermal_load

__all__ = [
    "COUETTE_SLIP", "HEAT_KEYS", "HEAT_MODELS", "MINIMUM_SPACING", "VISCOUS_SOURCE_FACTOR",
    "ZHOU_VISCOUS", "ABSThermalLoad", "HeatModel", "HeatOptions", "abs_thermal_load",
    "chen_poiseuille_flux", "conduction_coefficient", "couette_flux", "ju_couette_flux",
    "slip_coefficient", "temperature_jump_coefficient", "zhang_poiseuille_flux",
]
