"""tfc — thermal flying-height control of hard-disk-drive sliders.

An open thermo-mechanical workflow: generalized-Reynolds air bearing, finite-element slider body,
head–disk-interface heat transfer, the coupled TFC loop, contact/adhesion and partial-contact
dynamics. SI units inside; display units (nm, µrad, mW, gf, mm, °C, rpm) only at the edges.

The Python API (:mod:`tfc.api`) is re-exported here and imported on first use::

    import tfc
    r = tfc.touchdown("builtin:femto-tfc", powers_mW=[0, 20, 40, 60])
    r.summary(), r.arrays, r.plot()
"""
from __future__ import annotations

import logging

from .lazy import lazy_exports

__version__ = "0.1.0"

logging.getLogger(__name__).addHandler(logging.NullHandler())

# (the dynamics job is tfc.api.dynamics: tfc.dynamics is the dynamics package)
__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    ".api": ["Result", "load_case", "run_workflow", "touchdown", "compare_heat_models", "export_protrusion",
             "ambient_sweep", "static", "thermal", "contact_curves", "two_dof", "fit_body", "heater_response",
             "dynamic_touchdown"],
})
__all__ += ["__version__"]
