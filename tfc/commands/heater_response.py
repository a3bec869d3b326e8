"""``tfc heater-response``: heater transient: temperature, protrusion and FH vs time, frequency response."""
from __future__ import annotations

import argparse

from ._workflow import add_workflow_arguments, run_workflow_command

NAME = "heater-response"
HELP = "heater transient: temperature, protrusion and FH vs time, settle times, frequency response"


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_workflow_arguments(p, cml=False)


def run(args: argparse.Namespace) -> int:
    return run_workflow_command(args, NAME)
