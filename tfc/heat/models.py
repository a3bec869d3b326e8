"""Head–disk-interface heat-transfer models: Zhang, Chen, Ju, Zhou (spec §7).

The heat flux from the air bearing into the slider (positive heats the slider, spec §7.1) is

.. math::
    q_{ABS} = \\underbrace{-\\frac{k\\,(T_s - T_d)}{h + 2b\\lambda}}_{q_{conduction}}
              + q_{Couette} + q_{Poiseuille},
    \\qquad b = 2\\,\\frac{2-\\sigma_T}{\\sigma_T}\\,\\frac{\\gamma}{\\gamma+1}\\,\\frac1{P_r},
    \\qquad a = \\frac{2-\\alpha}{\\alpha}.

and it is handed to the finite-element model as (spec §7.8)

* a Robin (convection) condition on the ABS with coefficient
  :math:`h_{conv} = k/(h + 2b\\lambda)` and sink temperature :math:`T_d` (the disk temperature),
* a surface heat source :math:`f_v\\,q_{viscous}` with the named factor
  :data:`VISCOUS_SOURCE_FACTOR` :math:`f_v = 2` of spec §7.8 (configurable),

so that :math:`q_{ABS} = h_{conv}(T_d - T_s) + f_v q_{viscous}` with :math:`f_v = 1` reproduces
the flux of §7.1 exactly.

Viscous terms, written for a disk velocity :math:`\\mathbf U = (U_x, U_y)` in slider axes (spec
§7.1 writes them for :math:`\\mathbf U = U\\hat x`; :math:`U\\,\\partial_x p` becomes
:math:`\\mathbf U\\cdot\\nabla p` and :math:`U^2` becomes :math:`|\\mathbf U|^2`, which is exact for
the slip-flow solution they come from, see ``docs/heat.md``):

* Couette (Zhang, Chen, Zhou): :math:`q_C = \\mu|\\mathbf U|^2 h / [2(h + 2c\\lambda)^2]` with
  :math:`c = a` by default (see below; :math:`c = b` as printed in spec §7.1 on request),
* Zhang Poiseuille (spec §7.2):
  :math:`-\\frac{h^3\\,\\mathbf U\\cdot\\nabla p}{6(h+2b\\lambda)(h+2a\\lambda)}
  + \\frac{h^3}{24\\mu}|\\nabla p|^2`,
* Chen Poiseuille (spec §7.3):
  :math:`-\\frac{h(ah\\lambda + bh\\lambda + 2ab\\lambda^2)\\,\\mathbf U\\cdot\\nabla p}
  {6(h+2b\\lambda)(h+2a\\lambda)} + \\frac{a h^2\\lambda}{4\\mu}|\\nabla p|^2`,
* Ju (spec §7.4): Couette only,
  :math:`\\frac18\\rho|\\mathbf U|^2\\sqrt{8R_gT/\\pi}\\,\\frac{2\\lambda}{h+2\\lambda}`,
  :math:`\\rho = p/(R_gT)` with the local pressure and the ambient temperature.

Spec Appendix A.6(b) doubts the *b* in the Couette term.  Solving the slip-flow Couette problem
(first-order velocity slip :math:`a\\lambda`) with temperature-jump walls gives a uniform
dissipation :math:`\\mu|\\mathbf U|^2/(h+2a\\lambda)^2` that splits evenly between the walls
whatever *b* is, i.e. :math:`q_C = \\mu U^2h/[2(h+2a\\lambda)^2]`; the same calculation reproduces
Zhang's Poiseuille terms exactly (derivation in ``docs/heat.md``; Ju, J. Heat Transfer 122:817,
2000, quotes the same Couette form with :math:`a = 1`).  Option ``couette_slip`` selects
``"momentum"`` (*a*, default) or ``"temperature-jump"`` (*b*, as printed).

Mean free path (spec §7.5 RECON, §7.9): :math:`\\lambda = \\lambda_0 p_0/p` for Zhang, Chen and Ju,
Zhou's :math:`\\lambda = \\xi (T/T_0)^{\\omega_\\lambda+0.5}\\lambda_0p_0/p` for Zhou, optionally the
boundary-scattering corrected :math:`\\lambda_m` (``mean_free_path_law = "boundary-scattering"``);
the same local λ enters conduction and viscous terms.  Air properties (k, μ, γ, Pr, R_g) are
those of the :class:`~tfc.air.AirProperties` record, i.e. at the ambient temperature.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass


from ..registry import Registry

log = logging.getLogger(__name__)


#: Factor on q_viscous for the FE surface source (spec §7.8: "twice the viscous heating flux").
VISCOUS_SOURCE_FACTOR = 2.0
#: Default lower bound on the spacing used in the heat-transfer formulas (m): 0.1 nm.
MINIMUM_SPACING = 1e-10

HEAT_MODELS = Registry("heat-transfer model")



@dataclass(frozen=True)
class HeatModel:
    """One HDI heat-transfer model (an entry of :data:`HEAT_MODELS`).

    Attributes
    ----------
    name : str
    thermal_accommodation : float
        Default σ_T (spec §7.7: 0.9 for Zhang/Chen/Zhou, 1.0 for Ju).
    mean_free_path_law : str
        Default mean-free-path law (registry :data:`tfc.air.MFP_LAWS`).
    couette : str
        ``"slip"`` (§7.1 form) or ``"ju"`` (§7.4 form).
    poiseuille : str | None
        ``"zhang"``, ``"chen"``, ``"zhou"`` (Zhang or Chen, chosen by option ``zhou_viscous``)
        or ``None`` (Ju: no Poiseuille term).
    """

    name: str
    thermal_accommodation: float
    mean_free_path_law: str
    couette: str
    poiseuille: str | None

    @property
    def has_poiseuille(self) -> bool:
        return self.poiseuille is not None


def _add_model(model: HeatModel, summary: str, citation: str) -> None:
    HEAT_MODELS.add(model.name, model, summary=summary, citation=citation, options={
        "thermal_accommodation": model.thermal_accommodation,
        "mean_free_path_law": model.mean_free_path_law,
        "poiseuille": model.poiseuille or "none",
    })


_add_model(HeatModel("zhang", 0.9, "constant", "slip", "zhang"),
           "temperature-jump conduction + slip-flow Couette/Poiseuille heating",
           "spec §7.2; S. Zhang & D. B. Bogy, Int. J. Heat Mass Transf. 42:1791 (1999)")
_add_model(HeatModel("chen", 0.9, "constant", "slip", "chen"),
           "temperature-jump conduction + Chen's viscous heating (CML default)",
           "spec §7.3; L. Chen, D. B. Bogy et al. (CML)")
_add_model(HeatModel("ju", 1.0, "constant", "ju", None),
           "temperature-jump conduction (sigma_T = 1) + Boltzmann-based Couette heating",
           "spec §7.4; Y. S. Ju, J. Heat Transfer 122:817 (2000)")
_add_model(HeatModel("zhou", 0.9, "zhou", "slip", "zhou"),
           "Zhang/Chen structure with a temperature-dependent mean free path",
           "spec §7.5; W. Zhou et al. (HDI rarefied-gas heat transfer)")

ZHOU_VISCOUS = ("chen", "zhang")
COUETTE_SLIP = ("momentum", "temperature-jump")
#: ABS conduction: "temperature-jump" k/(h + 2bλ) (spec §7.1) or "continuum" k/h (no jump)
CONDUCTION_FORMS = ("temperature-jump", "continuum")


