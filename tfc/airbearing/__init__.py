"""Static air bearing: flow factors, Reynolds solver, flying attitude (spec §6)."""
from ..lazy import lazy_exports

# each submodule is imported on first use of one of its names (start-up cost, tfc.lazy)
__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    ".conditions": ["Attitude", "OperatingConditions", "SuspensionLoad"],
    ".flow_factors": ["SLIP_MODELS", "FlowFactor", "fk_poiseuille_flow_rate", "get_slip_model"],
    ".gridgen": ["adapted_grid", "graded_grid"],
    ".oned": ["OneDResult", "solve_1d"],
    ".results": ["StaticResult"],
    ".steady": ["PressureSolution", "StaticAirBearing"],
    ".setup": ["StaticProblem", "solve_static"],
    ".contact_static": ["ContactAwareAirBearing", "ContactStaticResult", "contact_force_threshold", "contact_onset"],
    ".rpm_continuation": ["continuation_in_rpm"],
})
