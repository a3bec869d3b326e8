"""Static air bearing: flow factors, Reynolds solver, flying attitude (spec §6)."""
from .conditions import Attitude, OperatingConditions, SuspensionLoad
from .flow_factors import SLIP_MODELS, FlowFactor, fk_poiseuille_flow_rate, get_slip_model
from .gridgen import adapted_grid, graded_grid
from .oned import OneDResult, solve_1d
from .results import StaticResult
from .steady import PressureSolution, StaticAirBearing

__all__ = ["Attitude", "OperatingConditions", "SuspensionLoad", "SLIP_MODELS", "FlowFactor",
           "fk_poiseuille_flow_rate", "get_slip_model", "adapted_grid", "graded_grid", "OneDResult",
           "solve_1d", "StaticResult", "PressureSolution", "StaticAirBearing"]

from .setup import StaticProblem, solve_static  # noqa: E402

__all__ += ["StaticProblem", "solve_static"]

from .interface_static import (  # noqa: E402
    ContactAwareAirBearing, ContactStaticResult, contact_force_threshold, contact_onset, continuation_in_rpm)

__all__ += ["ContactAwareAirBearing", "ContactStaticResult", "contact_force_threshold", "contact_onset",
            "continuation_in_rpm"]
