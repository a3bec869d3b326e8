"""Regenerate ``tests/headline_reference.json`` (see tests/headline_reference.py): reruns the tests that
fly the quick start and each shipped workflow at coarse settings, recording their headlines::

    python tests/regenerate_headlines.py [extra pytest arguments]

Run it when the physics changes on purpose, review the diff of the JSON, and say so in the commit.
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from headline_reference import REFERENCE, SOURCES, UPDATE_ENV  # noqa: E402


def main(argv: list[str]) -> int:
    env = {**os.environ, UPDATE_ENV: "1"}
    nodes = sorted(set(SOURCES.values()))
    rc = subprocess.call([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *nodes, *argv],
                         cwd=ROOT, env=env)
    print(f"{REFERENCE.relative_to(ROOT)}: {'written' if rc == 0 else 'NOT complete (a test failed)'}")
    return rc


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
