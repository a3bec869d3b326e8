"""Rough-surface statistics, statistical asperity contact (GW/CEB/KE) and influence-coefficient
elastic contact (spec §2–§4).

Per-cell API for the air-bearing / attitude solvers (spec §3.6, §6.6)::

    from tfc.contact import asperity_contact, asperity_pressure, asperity_pressure_derivative
    r = asperity_contact("ke", surface, fh_field)   # r.pressure [Pa], r.area_fraction, r.dpressure [Pa/m]
"""
from __future__ import annotations

from .asperity import (CONTACT_MODELS, AsperityContact, AsperityModel, asperity_contact, asperity_pressure,
                       asperity_pressure_derivative, make_model)
from .elastic import ElasticContactResult, elastic_contact, elastic_contact_nonuniform
from .influence import FFTOperator, influence_matrix, love_c, symmetrized
from .roughness import (ContactMaterial, SpectralMoments, SurfaceParameters, combine_moments, equivalent_surface,
                        equivalent_surface_from_materials, hardness_factor, hertz_modulus,
                        moments_from_summary, spectral_moments)

__all__ = ["CONTACT_MODELS", "AsperityContact", "AsperityModel", "asperity_contact", "asperity_pressure",
           "asperity_pressure_derivative", "make_model", "ElasticContactResult", "elastic_contact",
           "elastic_contact_nonuniform", "FFTOperator", "influence_matrix", "love_c", "symmetrized",
           "ContactMaterial", "SpectralMoments", "SurfaceParameters", "combine_moments", "equivalent_surface",
           "equivalent_surface_from_materials", "hardness_factor", "hertz_modulus", "moments_from_summary",
           "spectral_moments"]
