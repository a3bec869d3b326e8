"""The validated options of the HDI heat-transfer model, the ``[heat]`` table of a case (spec §7;
:mod:`tfc.heat.models`)."""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass, fields, replace
from typing import Any, Mapping


from ..air.properties import MFP_LAWS, ZHOU_MOLECULES
from ..errors import ConfigError, Problem
from ..registry import did_you_mean
from ..units import ZERO_CELSIUS
from .models import (CONDUCTION_FORMS, COUETTE_SLIP, HEAT_MODELS, HeatModel, MINIMUM_SPACING,
                     VISCOUS_SOURCE_FACTOR, ZHOU_VISCOUS)

log = logging.getLogger(__name__)


# ---- options ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class HeatOptions:
    """Validated options of the HDI heat-transfer model (SI inside).

    Attributes
    ----------
    model : str
        Name in :data:`HEAT_MODELS` ("zhang", "chen", "ju", "zhou").
    thermal_accommodation : float | None
        σ_T in (0, 1]; ``None`` → the model's default (spec §7.7).
    momentum_accommodation : float
        α in (0, 1] (spec §7.7 RECON default 1, so a = 1).
    viscous_couette, viscous_poiseuille : bool
        Switch the Couette and the Poiseuille/coupling heating terms (the latter does not exist in
        Ju's model).
    mean_free_path_law : str | None
        Name in :data:`tfc.air.MFP_LAWS`; ``None`` → the model's default ("zhou" for Zhou,
        "constant" otherwise).
    zhou_molecule : str
        Zhou molecular model "hs", "vss" (default, spec §7.5/§12.7) or "vhs".
    zhou_xi, zhou_omega : float | None
        Custom ξ and ω_λ, overriding the molecule's values.
    zhou_reference_temperature : float | None
        Reference temperature T₀ (K) of Zhou's law; ``None`` → the ambient temperature.
    zhou_reference_mean_free_path : float | None
        λ₀ (m) at (T₀, p₀); ``None`` → the air record's λ (no T₀) or the hard-sphere λ at T₀.
    zhou_viscous : str
        Which viscous part Zhou's model uses ("chen" or "zhang", spec §7.5).
    couette_slip : str
        "momentum" (h + 2aλ, derived; default) or "temperature-jump" (h + 2bλ, as printed in
        spec §7.1; see Appendix A.6(b)).
    conduction : str
        "temperature-jump" (k/(h + 2bλ), spec §7.1; default) or "continuum" (k/h: Fourier
        conduction with no temperature jump, the continuum form some published Zhang-model
        comparisons use, so that Zhang can differ from Chen in conduction as well).
    viscous_source_factor : float
        Factor on q_viscous for the FE surface source (spec §7.8: 2).
    minimum_spacing : float
        Lower bound (m) applied to the spacing in these formulas (contact or overlap regions).
    """

    model: str = "chen"
    thermal_accommodation: float | None = None
    momentum_accommodation: float = 1.0
    viscous_couette: bool = True
    viscous_poiseuille: bool = True
    mean_free_path_law: str | None = None
    zhou_molecule: str = "vss"
    zhou_xi: float | None = None
    zhou_omega: float | None = None
    zhou_reference_temperature: float | None = None
    zhou_reference_mean_free_path: float | None = None
    zhou_viscous: str = "chen"
    couette_slip: str = "momentum"
    conduction: str = "temperature-jump"
    viscous_source_factor: float = VISCOUS_SOURCE_FACTOR
    minimum_spacing: float = MINIMUM_SPACING

    def __post_init__(self) -> None:
        problems = self.problems()
        if problems:
            raise ConfigError(problems)

    # ---- validation -----------------------------------------------------------------------
    def problems(self, path: str = "heat", explicit: set[str] | None = None) -> list[Problem]:
        """All invalid settings as :class:`~tfc.errors.Problem` (paths are case-file keys).

        ``explicit`` holds the keys the user set, so that e.g. asking for the Poiseuille term of
        Ju's model is reported while the default ``viscous_poiseuille = True`` is not.
        """
        out: list[Problem] = []
        explicit = explicit or set()
        p = HEAT_MODELS.check(self.model, f"{path}.model")
        if p:
            return [p]
        m: HeatModel = HEAT_MODELS.get(self.model)

        def num(key, value, lo, hi, lo_open=True, allow_none=False, disp=lambda v: v):
            if value is None and allow_none:
                return
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                out.append(Problem(f"{path}.{key}", f"must be a finite number, got {value!r}", value))
                return
            low_bad = value <= lo if lo_open else value < lo
            if low_bad or (hi is not None and value > hi):
                rng = f"{'(' if lo_open else '['}{disp(lo)}, {disp(hi) if hi is not None else '∞'}]"
                out.append(Problem(f"{path}.{key}", f"must be in {rng}, got {disp(value)!r}",
                                   disp(value)))

        num("thermal_accommodation", self.thermal_accommodation, 0.0, 1.0, allow_none=True)
        num("momentum_accommodation", self.momentum_accommodation, 0.0, 1.0)
        num("viscous_source_factor", self.viscous_source_factor, 0.0, None, lo_open=False)
        num("minimum_spacing_nm", self.minimum_spacing, 0.0, None, disp=lambda v: v * 1e9)
        for key in ("viscous_couette", "viscous_poiseuille"):
            if not isinstance(getattr(self, key), bool):
                out.append(Problem(f"{path}.{key}", f"must be true or false, got "
                                   f"{getattr(self, key)!r}", getattr(self, key)))
        if self.mean_free_path_law is not None:
            lp = MFP_LAWS.check(self.mean_free_path_law, f"{path}.mean_free_path_law")
            if lp:
                out.append(lp)
            elif m.name == "zhou" and self.mean_free_path_law != "zhou":
                out.append(Problem(f"{path}.mean_free_path_law",
                                   f"the zhou model is defined by the 'zhou' law, got "
                                   f"{self.mean_free_path_law!r}; use model 'chen' or 'zhang' for "
                                   "another law", self.mean_free_path_law))
        for key, choices in (("zhou_molecule", tuple(ZHOU_MOLECULES)),
                             ("zhou_viscous", ZHOU_VISCOUS), ("couette_slip", COUETTE_SLIP),
                             ("conduction", CONDUCTION_FORMS)):
            v = getattr(self, key)
            if v not in choices:
                out.append(Problem(f"{path}.{key}", f"unknown value {v!r}{did_you_mean(v, choices)}"
                                   f"; allowed: {', '.join(choices)}", v))
        num("zhou_xi", self.zhou_xi, 0.0, None, allow_none=True)
        num("zhou_omega", self.zhou_omega, -0.5, None, allow_none=True)
        num("zhou_reference_temperature_C", self.zhou_reference_temperature, 0.0, None,
            allow_none=True, disp=lambda v: v - ZERO_CELSIUS)
        num("zhou_reference_mean_free_path_nm", self.zhou_reference_mean_free_path, 0.0, None,
            allow_none=True, disp=lambda v: v * 1e9)
        if not m.has_poiseuille and self.viscous_poiseuille and "viscous_poiseuille" in explicit:
            out.append(Problem(f"{path}.viscous_poiseuille",
                               f"the {m.name} model has no Poiseuille heating term (spec §7.4)",
                               True))
        return out

    # ---- construction from a case-file table ----------------------------------------------
    @classmethod
    def from_dict(cls, d: Mapping[str, Any] | None, path: str = "heat") -> "HeatOptions":
        """Build from a ``[heat]`` table in display units, reporting every problem at once.

        Keys: ``model``, ``thermal_accommodation``, ``momentum_accommodation``,
        ``viscous_heating`` (sets both switches), ``viscous_couette``, ``viscous_poiseuille``
        (override ``viscous_heating``), ``mean_free_path_law``, ``zhou_molecule``, ``zhou_xi``,
        ``zhou_omega``, ``zhou_reference_temperature_C``, ``zhou_reference_mean_free_path_nm``,
        ``zhou_viscous``, ``couette_slip``, ``conduction``, ``viscous_source_factor``,
        ``minimum_spacing_nm``.
        """
        d = dict(d or {})
        problems: list[Problem] = []
        kwargs: dict[str, Any] = {}
        explicit: set[str] = set()
        for key, value in d.items():
            if key not in HEAT_KEYS:
                problems.append(Problem(f"{path}.{key}", f"unknown key{did_you_mean(key, HEAT_KEYS)}"
                                        f"; allowed: {', '.join(HEAT_KEYS)}", value))
                continue
            attr, unit, kind = HEAT_KEYS[key]
            explicit.add(key)
            if kind == "bool":
                if not isinstance(value, bool):
                    problems.append(Problem(f"{path}.{key}", f"must be true or false, got {value!r}",
                                            value))
                    continue
            elif kind == "str":
                if not isinstance(value, str):
                    problems.append(Problem(f"{path}.{key}", f"must be a string, got {value!r}",
                                            value))
                    continue
            else:
                if isinstance(value, bool) or not isinstance(value, (int, float)):
                    problems.append(Problem(f"{path}.{key}", f"must be a number, got {value!r}",
                                            value))
                    continue
                value = float(value)
                if unit == "C":
                    value = value + ZERO_CELSIUS
                elif unit == "nm":
                    value = value * 1e-9
            if key == "viscous_heating":
                kwargs.setdefault("viscous_couette", value)
                kwargs.setdefault("viscous_poiseuille", value)
                continue
            kwargs[attr] = value
        # the specific switches win over viscous_heating whatever the key order
        for key in ("viscous_couette", "viscous_poiseuille"):
            if key in d and isinstance(d[key], bool):
                kwargs[key] = d[key]
        if "viscous_heating" in explicit and "viscous_poiseuille" not in explicit:
            model_name = kwargs.get("model", cls.model)
            if model_name in HEAT_MODELS and not HEAT_MODELS.get(model_name).has_poiseuille:
                kwargs["viscous_poiseuille"] = False
        if problems:
            # validate the rest as well, so that every problem is listed at once
            try:
                cls._build(kwargs, path, explicit)
            except ConfigError as e:
                problems += e.problems
            raise ConfigError(problems)
        opts = cls._build(kwargs, path, explicit)
        if opts.law != "zhou":
            unused = sorted(k for k in explicit if k.startswith("zhou_"))
            if unused:
                # not an error: a model comparison reuses one [heat] table for every model
                log.warning("%s: %s apply only to the 'zhou' mean-free-path law; ignored for "
                            "model %r", path, ", ".join(unused), opts.model)
        return opts

    @classmethod
    def _build(cls, kwargs: dict, path: str, explicit: set[str]) -> "HeatOptions":
        obj = object.__new__(cls)
        defaults = {f.name: f.default for f in fields(cls)}
        for name, default in defaults.items():
            object.__setattr__(obj, name, kwargs.get(name, default))
        problems = obj.problems(path, explicit)
        if problems:
            raise ConfigError(problems)
        return obj

    # ---- resolved values ------------------------------------------------------------------
    @property
    def spec(self) -> HeatModel:
        return HEAT_MODELS.get(self.model)

    @property
    def sigma_t(self) -> float:
        """σ_T actually used (the model default when not set)."""
        return (self.spec.thermal_accommodation if self.thermal_accommodation is None
                else float(self.thermal_accommodation))

    @property
    def law(self) -> str:
        return self.mean_free_path_law or self.spec.mean_free_path_law

    @property
    def xi_omega(self) -> tuple[float, float]:
        """(ξ, ω_λ) of Zhou's law: the molecule's values, overridden by custom ones."""
        xi, om = ZHOU_MOLECULES[self.zhou_molecule]
        return (xi if self.zhou_xi is None else float(self.zhou_xi),
                om if self.zhou_omega is None else float(self.zhou_omega))

    @property
    def poiseuille_form(self) -> str | None:
        p = self.spec.poiseuille
        return self.zhou_viscous if p == "zhou" else p

    def resolved(self) -> dict[str, Any]:
        """Every option with defaults filled in, display units (for run records)."""
        xi, om = self.xi_omega
        out: dict[str, Any] = {
            "model": self.model,
            "thermal_accommodation": self.sigma_t,
            "momentum_accommodation": self.momentum_accommodation,
            "viscous_couette": self.viscous_couette,
            "viscous_poiseuille": bool(self.viscous_poiseuille and self.spec.has_poiseuille),
            "mean_free_path_law": self.law,
            "couette_slip": self.couette_slip,
            "conduction": self.conduction,
            "viscous_source_factor": self.viscous_source_factor,
            "minimum_spacing_nm": _display(self.minimum_spacing * 1e9),
        }
        if self.law == "zhou":
            out.update(zhou_molecule=self.zhou_molecule, zhou_xi=xi, zhou_omega=om,
                       zhou_viscous=self.zhou_viscous)
            if self.zhou_reference_temperature is not None:
                out["zhou_reference_temperature_C"] = _display(self.zhou_reference_temperature - ZERO_CELSIUS)
            if self.zhou_reference_mean_free_path is not None:
                out["zhou_reference_mean_free_path_nm"] = _display(self.zhou_reference_mean_free_path * 1e9)
        return out

    def with_(self, **changes: Any) -> "HeatOptions":
        """A copy with some options changed (validated again)."""
        return replace(self, **changes)


#: ``[heat]`` case-file keys -> (HeatOptions attribute, display unit, kind)
HEAT_KEYS: dict[str, tuple[str, str | None, str]] = {
    "model": ("model", None, "str"),
    "thermal_accommodation": ("thermal_accommodation", None, "float"),
    "momentum_accommodation": ("momentum_accommodation", None, "float"),
    "viscous_heating": ("viscous_heating", None, "bool"),
    "viscous_couette": ("viscous_couette", None, "bool"),
    "viscous_poiseuille": ("viscous_poiseuille", None, "bool"),
    "mean_free_path_law": ("mean_free_path_law", None, "str"),
    "zhou_molecule": ("zhou_molecule", None, "str"),
    "zhou_xi": ("zhou_xi", None, "float"),
    "zhou_omega": ("zhou_omega", None, "float"),
    "zhou_reference_temperature_C": ("zhou_reference_temperature", "C", "float"),
    "zhou_reference_mean_free_path_nm": ("zhou_reference_mean_free_path", "nm", "float"),
    "zhou_viscous": ("zhou_viscous", None, "str"),
    "couette_slip": ("couette_slip", None, "str"),
    "conduction": ("conduction", None, "str"),
    "viscous_source_factor": ("viscous_source_factor", None, "float"),
    "minimum_spacing_nm": ("minimum_spacing", "nm", "float"),
}




def _display(v: float) -> float:
    """SI → display conversions add round-off (0.1e-9 * 1e9 = 0.10000000000000002); 12
    significant digits keep a resolved configuration reloadable to the same hash."""
    return float(f"{v:.12g}")
