"""Shared fixtures of the sweep tests: the ``test-wedge`` workflow and small sweep files."""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
WF_PATH = HERE / "_wf.py"
REPO = HERE.parents[1]

# register "test-wedge" in this process the same way workers do (by file path)
from tfc.workflows.plugins import import_plugins  # noqa: E402

import_plugins([str(WF_PATH)])


def wedge_sweep(h_out=(20.0, 30.0, 40.0), speeds=(5.0, 10.0), zip_fail=None,
                extra_sweep=None, **wedge) -> dict:
    """A sweep document over the test-wedge workflow (6 cases by default)."""
    doc = {
        "name": "wedge",
        "base": {"workflow": "test-wedge", "test_wedge": {"h_in_nm": 60.0, **wedge}},
        "sweep": {
            "imports": [str(WF_PATH)],
            "plots": ["load_N"],       # one plot keeps the tests quick
            "axes": [{"field": "test_wedge.h_out_nm", "values": list(h_out)},
                     {"field": "test_wedge.speed_m_s", "values": list(speeds), "label": "U_m_s"}],
        },
    }
    if zip_fail is not None:
        doc["sweep"]["zip"] = [{"axes": [
            {"field": "test_wedge.fail", "values": [f for f, _ in zip_fail]},
            {"field": "test_wedge.mu_Pa_s", "values": [m for _, m in zip_fail]}]}]
    doc["sweep"].update(extra_sweep or {})
    return doc


@pytest.fixture
def make_sweep():
    """``make_sweep(h_out=..., speeds=..., zip_fail=[(fail, mu), ...], **test_wedge_fields)``."""
    return wedge_sweep


@pytest.fixture
def wf_path() -> Path:
    return WF_PATH


@pytest.fixture(autouse=True)
def _no_crash_env(monkeypatch):
    monkeypatch.delenv("TFC_TEST_WEDGE_CRASH", raising=False)
    if str(REPO) not in sys.path:
        monkeypatch.syspath_prepend(str(REPO))
