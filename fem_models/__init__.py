"""Open FE slider body for thermal flying-height control (replaces ANSYS; spec §7.8, §7.9, §13).

Public API::

    from fem_models import BODY_MODELS, body_for_slider, SliderBody, AbsLoad
    body = SliderBody(BODY_MODELS.get("femto-tfc")(), ambient_temperature=298.15)
    sol = body.solve(0.050, AbsLoad(htc=h_grid, grid=grid))     # 50 mW
    prot = body.protrusion_on(grid, sol)                         # ProtrusionField
    sol.summary()

See docs/fem.md.
"""
from tfc.lazy import lazy_exports

# each submodule is imported on first use of one of its names (start-up cost, tfc.lazy)
__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    ".body": ["BODY_MODELS", "PARAMETERS", "BodyModel", "Box", "MeshControls", "body_for_slider",
              "get_body_model"],
    ".heater": ["HeaterElectrics", "HeaterSpec"],
    ".materials": ["MATERIALS", "Material"],
    ".mesh": ["BodyMesh", "build_mesh"],
    ".sampling": ["AbsLoad"],
    ".solver": ["DEFAULT_WINDOW", "BodySolution", "ProtrusionField", "SliderBody", "to_meshio"],
})
