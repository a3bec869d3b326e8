"""Display units ↔ SI (spec §1.1).

Config keys carry their unit as a suffix (``preload_gf``, ``radius_mm``, ``temperature_C``); the
loader converts once, at load, with :func:`to_si`. Output columns carry the unit the same way and
use :func:`from_si`.
"""
from __future__ import annotations

import math

G_STANDARD = 9.80665  # m/s², the gf → N factor (spec §1.1; the dissertation's ch. 5 uses 9.8)
ZERO_CELSIUS = 273.15

# suffix -> (factor, offset, SI unit):  SI = value * factor + offset
UNITS: dict[str, tuple[float, float, str]] = {
    "m": (1.0, 0.0, "m"),
    "mm": (1e-3, 0.0, "m"),
    "um": (1e-6, 0.0, "m"),
    "nm": (1e-9, 0.0, "m"),
    "rad": (1.0, 0.0, "rad"),
    "mrad": (1e-3, 0.0, "rad"),
    "urad": (1e-6, 0.0, "rad"),
    "deg": (math.pi / 180.0, 0.0, "rad"),
    "N": (1.0, 0.0, "N"),
    "mN": (1e-3, 0.0, "N"),
    "gf": (G_STANDARD * 1e-3, 0.0, "N"),
    "kg": (G_STANDARD, 0.0, "N"),  # CML's f0 "kg" is kilogram-force
    "Nm": (1.0, 0.0, "N m"),
    "uNm": (1e-6, 0.0, "N m"),
    "Nm_rad": (1.0, 0.0, "N m/rad"),
    "uNm_rad": (1e-6, 0.0, "N m/rad"),
    "N_m": (1.0, 0.0, "N/m"),
    "Pa": (1.0, 0.0, "Pa"),
    "kPa": (1e3, 0.0, "Pa"),
    "MPa": (1e6, 0.0, "Pa"),
    "GPa": (1e9, 0.0, "Pa"),
    "atm": (101325.0, 0.0, "Pa"),
    "Pa_s": (1.0, 0.0, "Pa s"),
    "K": (1.0, 0.0, "K"),
    "C": (1.0, ZERO_CELSIUS, "K"),
    "W": (1.0, 0.0, "W"),
    "mW": (1e-3, 0.0, "W"),
    "ohm": (1.0, 0.0, "ohm"),
    "ohm_m": (1.0, 0.0, "ohm m"),
    "W_m2K": (1.0, 0.0, "W/(m² K)"),
    "W_mK": (1.0, 0.0, "W/(m K)"),
    "J_m2": (1.0, 0.0, "J/m²"),
    "J": (1.0, 0.0, "J"),
    "per_um2": (1e12, 0.0, "1/m²"),
    "per_K": (1.0, 0.0, "1/K"),
    "rpm": (2.0 * math.pi / 60.0, 0.0, "rad/s"),
    "m_s": (1.0, 0.0, "m/s"),
    "s": (1.0, 0.0, "s"),
    "ms": (1e-3, 0.0, "s"),
    "us": (1e-6, 0.0, "s"),
    "ns": (1e-9, 0.0, "s"),
    "mm_s": (1e-3, 0.0, "m/s"),
    "mg": (1e-6, 0.0, "kg"),
    "kg_m2": (1.0, 0.0, "kg m²"),
    "kg_m3": (1.0, 0.0, "kg/m³"),
    "Ns_m": (1.0, 0.0, "N s/m"),
    "Nms_rad": (1.0, 0.0, "N m s/rad"),
    "Hz": (1.0, 0.0, "Hz"),
    "kHz": (1e3, 0.0, "Hz"),
    "percent": (1e-2, 0.0, "1"),
}


def to_si(value, unit: str):
    """Convert ``value`` (scalar or array) given in ``unit`` to SI."""
    factor, offset, _ = UNITS[unit]
    return value * factor + offset


def from_si(value, unit: str):
    """Convert an SI ``value`` to ``unit``."""
    factor, offset, _ = UNITS[unit]
    return (value - offset) / factor


def si_unit(unit: str) -> str:
    return UNITS[unit][2]


def split_key(key: str) -> tuple[str, str | None]:
    """``"preload_gf"`` → ``("preload", "gf")``; a key without a known unit suffix → ``(key, None)``.

    The longest matching suffix wins, so ``stiffness_uNm_rad`` splits as ``uNm_rad``.
    """
    parts = key.split("_")
    for n in range(min(3, len(parts) - 1), 0, -1):
        suffix = "_".join(parts[-n:])
        if suffix in UNITS:
            return "_".join(parts[:-n]), suffix
    return key, None


def rpm_to_rad_s(rpm: float) -> float:
    return to_si(rpm, "rpm")
