"""Shared test fixtures and helpers of the whole suite."""
from __future__ import annotations

import json
import logging
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest


@pytest.fixture(autouse=True)
def _restore_cli_logging():
    """``tfc.cli.main`` configures the ``tfc`` and ``fem_models`` loggers (own handler, no
    propagation) and the progress reporter, as a command line should; restore them after each test
    so that later tests' ``caplog`` still sees the library's records."""
    from tfc import progress

    saved = {name: (lg.handlers[:], lg.level, lg.propagate)
             for name, lg in ((n, logging.getLogger(n)) for n in ("tfc", "fem_models"))}
    reporter = progress._reporter
    yield
    for name, (handlers, level, propagate) in saved.items():
        lg = logging.getLogger(name)
        lg.handlers[:], lg.level, lg.propagate = handlers, level, propagate
    progress.set_reporter(reporter)


@pytest.fixture
def headline_reference(monkeypatch):
    """``headline_reference(name, headline)``: the headline of a coarse run of the quick start or a shipped
    workflow against ``tests/headline_reference.json`` (tests/headline_reference.py).

    The run takes the AMG path of the FE body whatever Cholesky extra is installed (``TFC_CHOLESKY=none``,
    inherited by worker processes): the reference is of one solve path, and the direct path agrees with
    it only to the FE solver tolerance, not to the reference's 1e-6. Likewise the NumPy face fluxes
    whether numba is installed or not (``TFC_KERNELS=numpy``): the compiled ones agree with them to
    round-off (tests/airbearing/test_kernels.py), which the coupled loop's iterative solves and the
    contact dynamics carry to ~1e-6 of a few energy-audit quantities (dynamic_touchdown_femto.toml).
    """
    from headline_reference import check

    from fem_models.cholesky import BACKEND_ENV
    from tfc.airbearing.kernels import KERNELS_ENV

    monkeypatch.setenv(BACKEND_ENV, "none")
    monkeypatch.setenv(KERNELS_ENV, "numpy")

    return check


CHROMIUM = next((shutil.which(n) for n in ("chromium", "chromium-browser", "google-chrome") if shutil.which(n)), None)

CHECK_SCRIPT = """<script>
window.addEventListener('load', function () {
  var out = [];
  document.querySelectorAll('img').forEach(function (im) {
    out.push({file: im.dataset.file, w: im.naturalWidth, h: im.naturalHeight, ok: im.complete});
  });
  var pre = document.createElement('pre'); pre.id = 'imgcheck';
  pre.textContent = JSON.stringify(out); document.body.appendChild(pre);
});
</script></body>"""


def chromium_image_check(report: Path) -> list[dict]:
    """Load a copy of ``report`` (with a script that writes each image's natural size into the
    DOM) in headless Chromium and return what the script wrote."""
    with tempfile.TemporaryDirectory() as tmp:
        page = Path(tmp) / "page.html"
        page.write_text(report.read_text().replace("</body>", CHECK_SCRIPT, 1))
        cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
               "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-dev-shm-usage",
               f"--user-data-dir={tmp}/profile", "--virtual-time-budget=10000", "--dump-dom", page.as_uri()]
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    m = re.search(r'<pre id="imgcheck">(.*?)</pre>', out.stdout, re.S)
    assert m, f"no image check in the DOM (rc {out.returncode}): {out.stderr[-2000:]}"
    return json.loads(m.group(1).replace("&quot;", '"').replace("&amp;", "&"))


@pytest.fixture(scope="session")
def chromium_images():
    """:func:`chromium_image_check`, or ``None`` when no Chromium binary is installed."""
    return chromium_image_check if CHROMIUM else None
