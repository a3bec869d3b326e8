"""The headline numbers of the quick start and of every shipped workflow at coarse settings stay the
same (issue 14: no solver change moves a number): the test runs that already fly them (the shipped
workflows' coarse runs, the quick start's touch-down) hand their headline to :func:`check`, which
compares every recorded quantity with ``tests/headline_reference.json`` at a relative tolerance of
1e-6 and names the quantity that drifted.

When the physics changes on purpose, regenerate the reference (one command, it reruns exactly those
tests with the recording switched on) and say so in the commit message::

    python tests/regenerate_headlines.py
"""
from __future__ import annotations

import json
import math
import os
import re
from pathlib import Path
from typing import Any, Iterator

REFERENCE = Path(__file__).resolve().parent / "headline_reference.json"
REGENERATE = "python tests/regenerate_headlines.py"
#: set by the regeneration script: the tests record their headlines instead of comparing them
UPDATE_ENV = "TFC_UPDATE_HEADLINES"
RTOL = 1e-6
#: absolute floor (display units: nm, mW, µrad, ...) for quantities that are zero up to round-off
ATOL = 1e-9

#: the test that records each entry (``python tests/regenerate_headlines.py`` runs these)
SOURCES = {
    "touchdown_femto.toml": "tests/workflows/test_coupled_outputs.py::test_touchdown_headline_is_unchanged",
    "quick-start-python": "tests/workflows/test_front_door.py::test_index_opens_with_a_short_python_touchdown_that_runs",
    "compare_heat_models_femto.toml": "tests/workflows/test_tfc_workflows.py::test_shipped_compare_file_gives_a_full_table",
    "dynamics_thermal_protrusion_contact.toml":
        "tests/dynamics_coupled/test_dynamics_workflow.py::test_thermal_protrusion_example_touches",
    "dynamic_touchdown_femto.toml":
        "tests/workflows/test_dynamic_touchdown.py::test_shipped_workflow_runs_and_reports_both_touchdown_powers",
    "heater_response_femto.toml": "tests/workflows/test_heater_response.py::test_shipped_heater_response_runs",
    **{name: f"tests/workflows/test_shipped_workflows.py::test_shipped_workflow_runs_coarse[{name}]"
       for name in ("ambient_sweep_femto.toml", "dynamics_partial_contact_mtp.toml", "dynamics_thermal_protrusion.toml",
                    "export_protrusion_femto.toml", "two_dof_ono_yamane.toml")},
}

#: keys that are not results: timings, memory, paths, the echoed settings
VOLATILE = re.compile(r"(^|_)(wall|elapsed|cpu|rss|setup|timings?)(_|$)|_s$|per_s$|^run_dir$|^settings$|^files$"
                      r"|^engine$|^worker$|_utc$")


def quantities(headline: Any, prefix: str = "") -> Iterator[tuple[str, float]]:
    """Every numeric leaf of a headline as ``(dotted path, value)`` (``rows[2].fh_transducer_nm``),
    timings, paths and settings left out."""
    if isinstance(headline, dict):
        for k, v in headline.items():
            if not VOLATILE.search(str(k)):
                yield from quantities(v, f"{prefix}.{k}" if prefix else str(k))
    elif isinstance(headline, (list, tuple)):
        for i, v in enumerate(headline):
            yield from quantities(v, f"{prefix}[{i}]")
    elif isinstance(headline, (int, float)) and not isinstance(headline, bool):
        yield prefix, float(headline)


def _close(a: float, b: float) -> bool:
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return abs(a - b) <= RTOL * max(abs(a), abs(b)) + ATOL


def _load() -> dict[str, Any]:
    return json.loads(REFERENCE.read_text(encoding="utf-8")) if REFERENCE.is_file() else {}


def record(name: str, headline: Any) -> None:
    """Write ``name``'s quantities into the reference file (the regeneration run)."""
    ref = _load()
    ref["_about"] = (f"headline numbers at coarse settings (tests/headline_reference.py); regenerate with "
                     f"`{REGENERATE}` when the physics changes on purpose")
    ref[name] = dict(quantities(headline))
    text = json.dumps(dict(sorted(ref.items())), indent=1, sort_keys=False) + "\n"
    REFERENCE.write_text(text, encoding="utf-8")


def check(name: str, headline: Any) -> None:
    """Assert that the headline of run ``name`` has every reference quantity, each within RTOL; in a
    regeneration run (``TFC_UPDATE_HEADLINES=1``), record it instead."""
    if os.environ.get(UPDATE_ENV):
        record(name, headline)
        return
    ref = _load().get(name)
    assert ref, f"no reference headline for {name!r} in {REFERENCE.name}: run `{REGENERATE}`"
    got = dict(quantities(headline))
    drifted = [f"  {q}: reference {v!r}, now {got[q]!r} (rel {abs(got[q] - v) / max(abs(v), 1e-300):.2e})"
               for q, v in ref.items() if q in got and not _close(got[q], v)]
    missing = [f"  {q}: reference {v!r}, now absent" for q, v in ref.items() if q not in got]
    assert not drifted and not missing, (
        f"the headline of {name} changed at coarse settings (rtol {RTOL:g}):\n" + "\n".join(drifted + missing)
        + f"\nIf the physics changed on purpose, regenerate the reference with `{REGENERATE}` and say so in "
          "the commit message.")
