"""Arguments and output helpers shared by the CLI subcommands."""
from __future__ import annotations

import argparse
import json
import sys
from typing import Any


def add_case_argument(p: argparse.ArgumentParser, required: bool = True) -> None:
    p.add_argument("case", nargs=None if required else "?", metavar="CASE",
                   help="case TOML file or builtin:NAME (see `tfc list`)")


def add_out_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", metavar="DIR", default=None,
                   help="root directory of run records (default: ./results)")


def add_json_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="print one JSON object with the results")


def add_set_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="FIELD=VALUE",
                   help="override a case field, e.g. --set disk.rpm=7200 (TOML value syntax)")


def parse_overrides(items: list[str]) -> dict[str, Any]:
    """``["disk.rpm=7200", "heat.model='ju'"]`` → ``{"disk.rpm": 7200, "heat.model": "ju"}``."""
    from ..toml_io import parse_toml
    from ..errors import ConfigError, Problem

    out: dict[str, Any] = {}
    problems = []
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key.strip():
            problems.append(Problem("--set", f"expected FIELD=VALUE, got {item!r}", item))
            continue
        try:
            out[key.strip()] = parse_toml(f"v = {text.strip()}")["v"]
        except Exception:
            out[key.strip()] = text.strip()  # a bare word is a string
    if problems:
        raise ConfigError(problems)
    return out


def print_json(obj: Any) -> None:
    from ..io.records import _jsonable

    sys.stdout.write(json.dumps(_jsonable(obj), indent=None) + "\n")
    sys.stdout.flush()
