"""``tfc dynamic-touchdown WF.toml``: heater-power sweep of partial-contact dynamics on the coupled
protrusion; the dynamic touch-down power beside the static one (tfc.workflows.dynamic_touchdown)."""
from __future__ import annotations

import argparse

from ._workflow import add_workflow_arguments, run_workflow_command

NAME = "dynamic-touchdown"
HELP = "touch-down from the dynamics: partial-contact runs at each heater power on the coupled protrusion"


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_workflow_arguments(p)


def run(args: argparse.Namespace) -> int:
    return run_workflow_command(args, NAME, _print)


def _print(result) -> None:
    h = result.headline

    def mw(v):
        return "—" if v is None else f"{v:.2f} mW"

    print(f"dynamic touch-down run: {result.run_dir}")
    print(f"  static touch-down {mw(h['static_touchdown_power_mW'])} ({h['static_criterion']}), "
          f"dynamic touch-down {mw(h['dynamic_touchdown_power_mW'])} (by {h['dynamic_touchdown_reported_by']})")
    for r in h["rows"]:
        if r.get("status") == "ok":
            print(f"  {r['power_mW']:7.2f} mW: FH {r['fh_transducer_mean_nm']:.3f} nm ± {r['fh_transducer_3sigma_nm']:.3f}"
                  f" (3σ), contact {r['contact_force_mean_mN']:.4g} mN, {100 * r['contact_time_fraction']:.0f} % "
                  f"in contact")
        else:
            print(f"  {r['power_mW']:7.2f} mW: {r.get('status')}: {r.get('error')}")
