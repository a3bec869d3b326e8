"""``tfc dynamics WF.toml``: partial-contact slider dynamics fed by protrusion profiles (spec §8.4, §9).

Runs the ``dynamics`` workflow (:mod:`tfc.workflows.dynamics`, where the run record it writes is
described); ``--json`` prints one object (run directory + headline).
"""
from __future__ import annotations

import argparse

NAME = "dynamics"
HELP = "partial-contact slider dynamics with thermal protrusion from a workflow TOML (spec §8.4, §9)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    from ._workflow import add_workflow_arguments

    add_workflow_arguments(p)


def run(args: argparse.Namespace) -> int:
    from ._workflow import run_workflow_command

    return run_workflow_command(args, NAME, _print)


def _print(result) -> None:
    h = result.headline
    print(f"dynamics run: {result.run_dir}")
    print(f"  transducer FH mean {h['fh_transducer_mean_nm']:.4g} nm, 3σ {h['fh_transducer_3sigma_nm']:.4g} nm,"
          f" min spacing {h['min_spacing_min_nm']:.4g} nm (t >= {h['stats_start_us']:.4g} µs)")
    print(f"  contact force mean {h['contact_force_mean_mN']:.4g} mN, peak {h['contact_force_max_mN']:.4g} mN;"
          f" {h['steps']} steps at {h['steps_per_s']:.3g} steps/s")
