"""The coefficient and flux formulas of the HDI heat-transfer models (spec §7.1–§7.5; the models,
their options and the equations: :mod:`tfc.heat.models`)."""
from __future__ import annotations

import logging

import numpy as np


log = logging.getLogger(__name__)


# ---- coefficient formulas (spec §7.1) ---------------------------------------------------------
def temperature_jump_coefficient(thermal_accommodation: float, gamma: float,
                                 prandtl: float) -> float:
    """:math:`b = 2\\frac{2-\\sigma_T}{\\sigma_T}\\frac{\\gamma}{\\gamma+1}\\frac{1}{P_r}` (spec §7.1)."""
    s = thermal_accommodation
    return 2.0 * (2.0 - s) / s * gamma / (gamma + 1.0) / prandtl


def slip_coefficient(momentum_accommodation: float) -> float:
    """:math:`a = (2-\\alpha)/\\alpha` (spec §7.1)."""
    return (2.0 - momentum_accommodation) / momentum_accommodation


# ---- flux formulas (vectorized; all arrays broadcast) ----------------------------------------
def conduction_coefficient(conductivity: float, spacing, b: float, lam) -> np.ndarray:
    """ABS film coefficient :math:`h_{conv} = k/(h + 2b\\lambda)`, W/(m² K) (spec §7.1, §7.8)."""
    return conductivity / (np.asarray(spacing) + 2.0 * b * np.asarray(lam))


def couette_flux(viscosity: float, speed2, spacing, c: float, lam) -> np.ndarray:
    """Couette heating per wall :math:`\\mu |U|^2 h/[2(h + 2c\\lambda)^2]`, W/m² (spec §7.1).

    ``c`` is the slip coefficient *a* (default) or the printed *b* (spec Appendix A.6(b)).
    """
    h = np.asarray(spacing)
    return viscosity * np.asarray(speed2) * h / (2.0 * (h + 2.0 * c * np.asarray(lam)) ** 2)


def zhang_poiseuille_flux(viscosity: float, u_dot_grad, grad2, spacing, a: float, b: float,
                          lam) -> np.ndarray:
    """Zhang's Poiseuille (+ Couette–Poiseuille coupling) heating, W/m² (spec §7.2).

    .. math:: -\\frac{h^3\\,\\mathbf U\\cdot\\nabla p}{6(h+2b\\lambda)(h+2a\\lambda)}
              + \\frac{h^3}{24\\mu}|\\nabla p|^2
    """
    h, lam = np.asarray(spacing), np.asarray(lam)
    return (-h**3 * u_dot_grad / (6.0 * (h + 2.0 * b * lam) * (h + 2.0 * a * lam))
            + h**3 * grad2 / (24.0 * viscosity))


def chen_poiseuille_flux(viscosity: float, u_dot_grad, grad2, spacing, a: float, b: float,
                         lam) -> np.ndarray:
    """Chen's Poiseuille (+ coupling) heating, W/m² (spec §7.3).

    .. math:: -\\frac{h\\,(ah\\lambda + bh\\lambda + 2ab\\lambda^2)\\,\\mathbf U\\cdot\\nabla p}
              {6(h+2b\\lambda)(h+2a\\lambda)} + \\frac{a h^2\\lambda}{4\\mu}|\\nabla p|^2
    """
    h, lam = np.asarray(spacing), np.asarray(lam)
    num = h * (a * h * lam + b * h * lam + 2.0 * a * b * lam**2)
    return (-num * u_dot_grad / (6.0 * (h + 2.0 * b * lam) * (h + 2.0 * a * lam))
            + a * h**2 * lam * grad2 / (4.0 * viscosity))


def ju_couette_flux(density, speed2, mean_speed: float, spacing, lam) -> np.ndarray:
    """Ju's Couette heating :math:`\\frac18\\rho|U|^2\\bar c\\,\\frac{2\\lambda}{h+2\\lambda}`,
    :math:`\\bar c = \\sqrt{8R_gT/\\pi}`, W/m² (spec §7.4)."""
    lam = np.asarray(lam)
    return 0.125 * np.asarray(density) * np.asarray(speed2) * mean_speed * 2.0 * lam / (
        np.asarray(spacing) + 2.0 * lam)


# ---- model descriptions -----------------------------------------------------------------------
