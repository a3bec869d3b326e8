"""The built-in workflow kinds, declared (name, summary, citation, ``"module:runner"``) without
importing their runners: listing and validating workflows stays cheap, and a kind's module is
imported when the kind runs (:meth:`tfc.registry.Registry.declare`). :data:`tfc.workflows.WORKFLOWS`
imports this module on its first look-up, so ``run_workflow``, ``tfc check``, ``tfc list`` and the
sweeps see every kind without importing anything first. A new workflow adds its line to
:data:`BUILTIN_WORKFLOWS` (see :mod:`tfc.workflows`).
"""
from __future__ import annotations

from .base import WORKFLOWS

# kind -> ("module:runner", summary, citation)
BUILTIN_WORKFLOWS: dict[str, tuple[str, str, str]] = {
    "static": ("tfc.workflows.static:run_static_workflow",
               "static flying attitude of a case", "spec §6.6"),
    "touchdown": ("tfc.workflows.touchdown:run_touchdown_workflow",
                  "heater-power sweep of the coupled TFC loop and touch-down power search", "spec §8.1, §8.2"),
    "compare-heat-models": ("tfc.workflows.compare_heat_models:run_compare_workflow",
                            "Zhang / Chen / Ju / Zhou models × powers × ambient temperatures on the coupled "
                            "loop, up to touch-down", "spec §7, §12.7"),
    "ambient-sweep": ("tfc.workflows.ambient_sweep:run_ambient_sweep_workflow",
                      "transducer FH, protrusion and temperatures vs the drive's ambient temperature at 0 mW "
                      "and the heater powers, split into air properties, ambient expansion and heater",
                      "spec §7.7, §7.9, §13"),
    "export-protrusion": ("tfc.workflows.export_protrusion:run_export_workflow",
                          "converged protrusion profiles at given powers (CSV, NPZ, VTU, CML user-defined "
                          "geometry)", "spec §8.1, §7.9"),
    "fit-body": ("tfc.workflows.fit_body:run_fit_body_workflow",
                 "fit body parameters to a target protrusion map (ANSYS, measured, or tfc)",
                 "issue 12; docs/fem.md (Calibration)"),
    "thermal": ("tfc.workflows.thermal:run_thermal_workflow",
                "FE slider body: temperature and thermal protrusion at a heater power", "spec §7.8, §7.9, §13"),
    "contact-curves": ("tfc.workflows.contact_curves:run_contact_curves_workflow",
                       "asperity contact, adhesion and net-adhesion curves of the case's interface",
                       "spec §3, §5, §12.1–§12.2"),
    "heater-response": ("tfc.workflows.heater_response:run_heater_response",
                        "heater transient: temperature, protrusion and FH vs time after a power step, pulse "
                        "train or sine sweep; settle times, frequency response, VTU time series",
                        "spec §7.8, §8.1, §13; docs/heater_response.md"),
    "dynamic-touchdown": ("tfc.workflows.dynamic_touchdown:run_dynamic_touchdown_workflow",
                          "heater-power sweep of partial-contact dynamics on the coupled protrusion: dynamic vs "
                          "static touch-down power", "spec §8.1–§8.4, §9"),
    "two-dof": ("tfc.workflows.two_dof:run_two_dof_workflow",
                "run the Ono–Yamane 2-DOF contact-slider model from a workflow TOML (spec §11)",
                "spec §11 (Ono–Yamane 2-DOF model, Table 6.2)"),
    "dynamics": ("tfc.workflows.dynamics:run_dynamics_workflow",
                 "partial-contact slider dynamics with thermal protrusion from a workflow TOML (spec §8.4, §9)",
                 "spec §8.4, §9 (coupled partial-contact slider dynamics)"),
}
WORKFLOW_MODULES = [ref.partition(":")[0] for ref, _, _ in BUILTIN_WORKFLOWS.values()]

for _kind, (_ref, _summary, _citation) in BUILTIN_WORKFLOWS.items():
    if _kind not in WORKFLOWS:
        WORKFLOWS.declare(_kind, _ref, summary=_summary, citation=_citation)

__all__ = ["BUILTIN_WORKFLOWS", "WORKFLOWS", "WORKFLOW_MODULES"]
