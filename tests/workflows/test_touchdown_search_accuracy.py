"""The touch-down search on the quick start (workflows/touchdown_femto.toml) at 97² against a
dense power scan on the same model (issue #13 verification; 129² and 193²:
benchmarks/touchdown_search.py). The reported power flies, its minimum spacing is within
0.05 nm of the threshold, and it lies within 2 % of where the scan crosses the threshold."""
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_quick_start_touchdown_matches_a_dense_scan_at_97():
    from tfc.config.loader import validate_table
    from tfc.coupling.continuation import PowerPath, scan_crossing
    from tfc.assembly import coupled_loop
    from tfc.workflows.base import load_workflow
    from tfc.workflows.cases import workflow_case
    from tfc.workflows.touchdown import PROTOCOL, SPACING_TOLERANCE, run_touchdown

    doc, base = load_workflow(ROOT / "workflows" / "touchdown_femto.toml")
    doc["overrides"].update({"solver.grid_nx": 97, "solver.grid_ny": 97})
    case = workflow_case(doc, base)
    _, proto = validate_table(PROTOCOL, doc["touchdown"])
    model = coupled_loop(case)
    out = run_touchdown(case, proto, model)
    td = out.touchdown_point
    assert out.search["termination"] == "crossing"
    assert td.static.min_spacing <= proto.threshold + SPACING_TOLERANCE

    # the reference: every 10 mW from 0, each from the previous, halving at the branch end
    scan = scan_crossing(PowerPath(model, min_step=0.5 * proto.tolerance), 10e-3, proto.max_power,
                         lambda p: p.static.min_spacing, proto.threshold)
    ref = scan.power if scan.power is not None else scan.last_flying
    assert abs(out.touchdown_power - ref) <= 0.02 * ref, (out.touchdown_power, ref, scan.ended_by, scan.points)
