"""Grid-check companions solved side by side (tfc.coupling.companions): same numbers as one by one."""
import os

import numpy as np
import pytest

from tfc.assembly import coupled_loop
from tfc.config import load_case
from tfc.coupling.companions import run_independent
from tfc.coupling.resolution import GridCheck

#: the air-bearing companions share the FE body of the fine model: the case where the caches matter
COARSE = {"solver.grid_nx": 33, "solver.grid_ny": 33, "body.overrides": {"mesh_resolution": 0.4},
          "coupling.grid_check": "air-bearing", "coupling.grid_check_levels": 3}


@pytest.fixture(scope="module")
def model():
    return coupled_loop(load_case("builtin:femto-tfc", COARSE))


def _pid_and_square(k):
    return os.getpid(), k * k


def test_run_independent_keeps_the_order_and_uses_workers():
    calls = [lambda k=k: _pid_and_square(k) for k in range(5)]
    serial = run_independent(calls, jobs=1)
    assert [v for _, v in serial] == [k * k for k in range(5)]
    assert {p for p, _ in serial} == {os.getpid()}
    forked = run_independent(calls, jobs=2)
    assert [v for _, v in forked] == [k * k for k in range(5)]
    assert os.getpid() not in {p for p, _ in forked}


def test_a_failing_call_raises_as_in_a_serial_loop():
    def boom():
        raise ValueError("companion exploded")

    for jobs in (1, 2):
        with pytest.raises(ValueError, match="companion exploded"):
            run_independent([lambda: 1, boom, lambda: 3], jobs=jobs)


def test_detached_body_leaves_the_original_state_alone(model):
    pt = model.equilibrium(0.02)
    body = model.body
    before = (body._state, list(body._u_history), list(body._theta_history), body._elastic_solver.history)
    copy = model.detached()
    assert copy.body is not body and copy.body.bm is body.bm and copy.body.elast is body.elast
    copy.equilibrium(0.03, warm=pt)
    assert body._state is before[0] and body._elastic_solver.history == before[3]
    assert all(a is b for a, b in zip(body._u_history, before[1])) and len(body._u_history) == len(before[1])
    assert all(a is b for a, b in zip(body._theta_history, before[2]))


@pytest.mark.slow
def test_companions_in_parallel_give_the_serial_estimate(model):
    pt = model.equilibrium(0.02)
    check = GridCheck.from_case(model)
    check.jobs = 1
    a = check.estimate(pt)
    check.jobs = 2   # the companions' caches are as before the first estimate (each solve detached)
    b = check.estimate(pt)
    assert set(a) == set(b) and a["error_fh_transducer_nm"] is not None
    # bit-identical: each companion starts from the same caches, whichever process runs it
    assert a["air_bearing"]["coarse"] == b["air_bearing"]["coarse"]
    assert a["air_bearing"]["middle"] == b["air_bearing"]["middle"]
    assert a["error_min_spacing_nm"] == b["error_min_spacing_nm"]
    assert np.isfinite(a["error_fh_transducer_nm"])


def _in_worker():
    """Inside a (spawned) worker process: the default runs the calls there, one by one."""
    return [p for p, _ in run_independent([lambda: _pid_and_square(1), lambda: _pid_and_square(2)])]


def test_a_worker_process_runs_the_calls_itself():
    from concurrent.futures import ProcessPoolExecutor
    import multiprocessing

    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        pids = pool.submit(_in_worker).result()
    assert len(set(pids)) == 1 and os.getpid() not in pids


def _cold(comp, power):
    """The companion's equilibrium at ``power`` by its own power continuation from a cold start."""
    from tfc.coupling.continuation import PowerPath

    path = PowerPath(comp.detached())
    for P in (0.0, 0.5 * power, power):
        pt = path.solve(P)
    return pt


def _assert_warm_is_cold(model, check, power):
    """Each companion of the estimate (warm-started from the fine equilibrium) converges to the
    equilibrium a cold start on the companion reaches, within the coupling tolerance."""
    from tfc.coupling.resolution import quantities

    pt = model.equilibrium(power)
    est = check.estimate(pt)
    c = model.case.coupling
    for name, comp in check.companions.items():
        for level, which in (("coarse", comp), ("middle", check.middles.get(name))):
            if which is None:
                continue
            warm = est[name][level]
            cold = quantities(_cold(which, power))
            assert abs(warm["fh_transducer_nm"] - cold["fh_transducer_nm"]) <= c.fh_tolerance * 1e9
            assert abs(warm["min_spacing_nm"] - cold["min_spacing_nm"]) <= c.fh_tolerance * 1e9
            assert abs(warm["pitch_urad"] - cold["pitch_urad"]) <= c.pitch_tolerance * 1e6
            assert 2 <= est[name]["coupling_iterations"][level] <= c.max_iterations
    return pt, est


def test_warm_companions_converge_to_the_cold_started_ones(model):
    check = GridCheck.from_case(model)
    check.jobs = 1
    _assert_warm_is_cold(model, check, 0.02)


@pytest.mark.slow
def test_warm_fe_companion_converges_to_the_cold_started_one():
    """The FE-mesh companion (a coarser body on the fine air-bearing grid) the same way."""
    body = coupled_loop(load_case("builtin:femto-tfc", {
        "solver.grid_nx": 25, "solver.grid_ny": 25, "body.overrides": {"mesh_resolution": 0.707},
        "coupling.grid_check": "body"}))
    check = GridCheck.from_case(body)
    check.jobs = 1
    assert "body" in check.companions
    _assert_warm_is_cold(body, check, 0.04)
