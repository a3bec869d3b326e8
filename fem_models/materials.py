"""Material library of the FE slider body (spec §13).

Every value carries a source note. The four "CML" rows are the values the public CML TFC /
touchdown workflow uses (spec §13 table); the detailed-variant rows are mid-range literature
values quoted in spec §13 ("Literature ranges, for optional detailed models"). All values are
configurable through :func:`with_overrides` (``BodyModel`` overrides, ``materials = {...}``).

Isotropic linear thermoelasticity is assumed. The derived quantities are

.. math::

    \\lambda = \\frac{E\\nu}{(1+\\nu)(1-2\\nu)},\\qquad \\mu = \\frac{E}{2(1+\\nu)},\\qquad
    \\beta = (3\\lambda + 2\\mu)\\,\\alpha = \\frac{E\\,\\alpha}{1-2\\nu},

where :math:`\\beta` is the thermal stress modulus: the stress of a free thermal strain
:math:`\\alpha\\,\\Delta T\\,I` that is fully restrained is :math:`-\\beta\\,\\Delta T\\,I`.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Mapping

from tfc.errors import ConfigError, Problem

__all__ = ["Material", "MATERIALS", "with_overrides"]


@dataclass(frozen=True)
class Material:
    """Isotropic thermoelastic material (SI units).

    Attributes
    ----------
    name : str
        Library name.
    conductivity : float
        Thermal conductivity k, W/(m K).
    youngs_modulus : float
        Young's modulus E, Pa.
    poisson_ratio : float
        Poisson's ratio ν, in (-1, 0.5).
    expansion : float
        Linear thermal expansion coefficient α, 1/K.
    source : str
        Where the values come from.
    density : float
        Mass density ρ, kg/m³ (transient conduction only, :mod:`fem_models.transient`;
        0: not given).
    specific_heat : float
        Specific heat capacity c_p, J/(kg K) (transient only; 0: not given).
    capacity_source : str
        Where ρ and c_p come from.
    """

    name: str
    conductivity: float
    youngs_modulus: float
    poisson_ratio: float
    expansion: float
    source: str = ""
    density: float = 0.0
    specific_heat: float = 0.0
    capacity_source: str = ""

    @property
    def heat_capacity(self) -> float:
        """Volumetric heat capacity ρ c_p, J/(m³ K) (0 when not given)."""
        return self.density * self.specific_heat

    @property
    def lame(self) -> tuple[float, float]:
        """Lamé parameters (λ, μ) in Pa."""
        E, nu = self.youngs_modulus, self.poisson_ratio
        return E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)), E / (2.0 * (1.0 + nu))

    @property
    def thermal_modulus(self) -> float:
        """β = E α / (1 − 2ν) in Pa/K."""
        return self.youngs_modulus * self.expansion / (1.0 - 2.0 * self.poisson_ratio)

    def problems(self, path: str) -> list[Problem]:
        """Validation problems of this material (empty when valid)."""
        out = []
        for attr in ("conductivity", "youngs_modulus"):
            v = getattr(self, attr)
            if not (isinstance(v, (int, float)) and v > 0 and v < float("inf")):
                out.append(Problem(f"{path}.{attr}", "must be a positive finite number", v))
        nu = self.poisson_ratio
        if not (isinstance(nu, (int, float)) and -1.0 < nu < 0.5):
            out.append(Problem(f"{path}.poisson_ratio", "must lie in (-1, 0.5)", nu))
        a = self.expansion
        if not (isinstance(a, (int, float)) and abs(a) < 1e-3):
            out.append(Problem(f"{path}.expansion", "must be a finite number |α| < 1e-3 1/K", a))
        for attr in ("density", "specific_heat"):  # 0 = not given (steady runs need neither)
            v = getattr(self, attr)
            if not (isinstance(v, (int, float)) and 0 <= v < float("inf")):
                out.append(Problem(f"{path}.{attr}", "must be a finite number >= 0", v))
        return out


_CML = "spec §13 table (values of the public CML TFC/touchdown workflow, 25 °C reference)"
_LIT = "spec §13 literature range (mid value), for the detailed variant"

#: Density and specific heat (ρ kg/m³, c_p J/(kg K), source) of each library material, room
#: temperature. Spec §13 gives none; these are handbook values, the film values where films differ.
_CAPACITY = {
    "altic": (4220.0, 710.0, "AlTiC 70/30 wt% Al2O3-TiC by the rule of mixtures of bulk Al2O3 (3970 kg/m³, "
              "775 J/(kg K)) and TiC (4930 kg/m³, 568 J/(kg K)) handbook values (CRC Handbook of "
              "Chemistry and Physics); AlTiC substrate data sheets quote 4.2-4.3 g/cm³"),
    "alumina_film": (3100.0, 775.0, "sputtered amorphous Al2O3 film: density 3.0-3.3 g/cm³ of sputtered/ALD "
                     "alumina films (bulk 3.97), c_p of bulk Al2O3 at 25 °C (CRC Handbook)"),
    "heater": (8400.0, 450.0, "NiCr 80/20 heater film: bulk Nichrome 8400 kg/m³, 450 J/(kg K) (handbook)"),
    "rw_effective": (8000.0, 450.0, "effective reader/writer/shield block: volume mix of NiFe (8700 kg/m³, 460), "
                     "Cu (8960, 385) and alumina film (3100, 775); ρc_p = 3.6 MJ/(m³ K) (RECON)"),
    "nife": (8700.0, 460.0, "Ni80Fe20 permalloy: 8.7 g/cm³, 0.46 J/(g K) (soft-magnetic alloy data sheets)"),
    "copper": (8960.0, 385.0, "electroplated Cu: bulk Cu 8960 kg/m³, 385 J/(kg K) (CRC Handbook)"),
    "photoresist": (1200.0, 1500.0, "hard-baked novolak photoresist: about 1.2 g/cm³, c_p 1.2-1.7 J/(g K) of "
                    "cured phenolic/novolak resins (polymer handbook range, mid value)"),
}

#: The library. Keys are the names regions refer to.
MATERIALS: dict[str, Material] = {
    "altic": Material("altic", 20.0, 380e9, 0.3, 6.9e-6, "AlTiC (Al2O3-TiC) substrate; " + _CML),
    "alumina_film": Material("alumina_film", 1.8, 100e9, 0.3, 6.5e-6,
                             "sputtered Al2O3 overcoat film (not bulk alumina); " + _CML),
    "heater": Material("heater", 25.0, 120e9, 0.3, 11e-6, "thin-film heater (NiCr/W type); " + _CML),
    "rw_effective": Material("rw_effective", 50.0, 200e9, 0.3, 7e-6,
                             "effective reader/writer/shield block; " + _CML),
    "nife": Material("nife", 32.0, 200e9, 0.3, 12e-6,
                     "NiFe (Ni80Fe20 permalloy) shields and poles: α = 12e-6/K is the 80 % NiFe mean "
                     "CTE over -50…200 °C of soft-magnetic alloy data sheets (e.g. PML India, 'NiFe soft "
                     "magnetic alloys and their properties'), E = 190–200 GPa with ν = 0.3 for Ni-Fe "
                     "soft-magnetic alloys (MakeItFrom, Fe-Ni type 2: 190 GPa); k = 32 W/(m K) from "
                     "spec §13's film range 30–35 (bulk Mo-permalloy data sheets give 19); " + _LIT),
    "copper": Material("copper", 390.0, 115e9, 0.34, 17e-6,
                       "electroplated Cu coil: k = 390 W/(m K) (bulk Cu 398), α = 17e-6/K (bulk 16.5e-6), "
                       "E = 115 GPa (bulk 110–130), ν = 0.34 of bulk Cu (standard handbook values); " + _LIT),
    "photoresist": Material("photoresist", 0.2, 4e9, 0.35, 50e-6,
                            "hard-baked novolak photoresist coil insulation: k ≈ 0.2 W/(m K), E a few GPa, "
                            "α ≈ 50e-6/K (ν assumed 0.35); " + _LIT),
}

MATERIALS = {k: replace(m, density=_CAPACITY[k][0], specific_heat=_CAPACITY[k][1], capacity_source=_CAPACITY[k][2])
             if k in _CAPACITY else m for k, m in MATERIALS.items()}

_FIELDS = {
    "conductivity_W_mK": ("conductivity", 1.0),
    "conductivity": ("conductivity", 1.0),
    "youngs_modulus_GPa": ("youngs_modulus", 1e9),
    "youngs_modulus": ("youngs_modulus", 1.0),
    "E_GPa": ("youngs_modulus", 1e9),
    "poisson_ratio": ("poisson_ratio", 1.0),
    "nu": ("poisson_ratio", 1.0),
    "expansion_per_K": ("expansion", 1.0),
    "expansion": ("expansion", 1.0),
    "alpha_per_K": ("expansion", 1.0),
    "density_kg_m3": ("density", 1.0),
    "density": ("density", 1.0),
    "specific_heat_J_kgK": ("specific_heat", 1.0),
    "specific_heat": ("specific_heat", 1.0),
}


def with_overrides(library: Mapping[str, Material], overrides: Mapping[str, Any] | None,
                   path: str = "body.overrides.materials") -> dict[str, Material]:
    """Return a copy of ``library`` with per-material property overrides.

    Parameters
    ----------
    library : mapping
        Name → :class:`Material`.
    overrides : mapping or None
        ``{"alumina_film": {"conductivity_W_mK": 1.5}, ...}``. Accepted keys:
        ``conductivity_W_mK``, ``youngs_modulus_GPa`` (or ``E_GPa``), ``poisson_ratio`` (``nu``),
        ``expansion_per_K`` (``alpha_per_K``), ``density_kg_m3``, ``specific_heat_J_kgK``; unsuffixed
        SI names are accepted too. A new
        material may be defined by giving all four properties under a new name.

    Raises
    ------
    ConfigError
        Unknown material or property, or invalid values (all problems listed).
    """
    out = dict(library)
    problems: list[Problem] = []
    for mname, props in (overrides or {}).items():
        if not isinstance(props, Mapping):
            problems.append(Problem(f"{path}.{mname}", "must be a table of properties", props))
            continue
        base = out.get(mname)
        kw: dict[str, Any] = {}
        for key, val in props.items():
            if key not in _FIELDS:
                problems.append(Problem(f"{path}.{mname}.{key}", "unknown material property; allowed: "
                                        + ", ".join(sorted(_FIELDS)), key))
                continue
            attr, fac = _FIELDS[key]
            try:
                kw[attr] = float(val) * fac
            except (TypeError, ValueError):
                problems.append(Problem(f"{path}.{mname}.{key}", "must be a number", val))
        if base is None:
            missing = {"conductivity", "youngs_modulus", "poisson_ratio", "expansion"} - set(kw)
            if missing:
                problems.append(Problem(f"{path}.{mname}", "unknown material; a new material needs "
                                        f"all of conductivity, youngs_modulus, poisson_ratio, "
                                        f"expansion (missing {sorted(missing)}); known: "
                                        + ", ".join(out), mname))
                continue
            new = Material(mname, source="user override", **kw)
        else:
            new = replace(base, source=base.source + " [overridden: " + ", ".join(sorted(kw)) + "]", **kw)
        problems += new.problems(f"{path}.{mname}")
        out[mname] = new
    if problems:
        raise ConfigError(problems)
    return out
