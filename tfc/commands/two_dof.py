"""``tfc two-dof WF.toml``: run the Ono–Yamane 2-DOF contact-slider model (spec §11).

Runs the ``two-dof`` workflow (:mod:`tfc.workflows.two_dof`, where the run record it writes is
described); with ``--json`` one JSON object (run directory + headline results) is printed.
"""
from __future__ import annotations

import argparse

NAME = "two-dof"
HELP = "run the Ono–Yamane 2-DOF contact-slider model from a workflow TOML (spec §11)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    from ._workflow import add_workflow_arguments

    add_workflow_arguments(p)


def run(args: argparse.Namespace) -> int:
    from ._workflow import run_workflow_command

    return run_workflow_command(args, NAME, _print)


def _print(result) -> None:
    h = result.headline
    print(f"two-dof run: {result.run_dir}")
    print(f"  pad FH mean {h['fh_pad_mean_nm']:.4g} nm, 3σ {h['fh_pad_3sigma_nm']:.4g} nm, "
          f"min {h['fh_pad_min_nm']:.4g} nm (t >= {h['stats_start_us']:.4g} µs)")
    print(f"  contact force mean {h['contact_force_mean_mN']:.4g} mN, peak "
          f"{h['contact_force_peak_mN']:.4g} mN (t >= {h['stats_start_us']:.4g} µs); whole run: {h['touch_downs']} touch-downs, "
          f"{h['take_offs']} take-offs")
    eq = h.get("final_equilibrium")
    if eq:
        print(f"  ended at equilibrium {h['final_equilibrium_index']} of {h['equilibria']}: pad FH "
              f"{eq['fh_pad_nm']:.4g} nm, pitch {eq['pitch_urad']:.4g} µrad ({eq['branch']}, "
              f"{'stable' if eq['stable'] else 'unstable'})")
    for k, e in enumerate(h.get("equilibria_list", [])):
        if k != h.get("final_equilibrium_index"):
            print(f"    other equilibrium {k}: pad FH {e['fh_pad_nm']:.4g} nm, pitch {e['pitch_urad']:.4g} µrad "
                  f"({e['branch']}, {'stable' if e['stable'] else 'unstable'})")
    if h.get("pad_penetration_nm", 0.0) > 0.0:
        print(f"  WARNING: the pad penetrates the disk by {h['pad_penetration_nm']:.4g} nm")
    if "check_max_dfh_nm" in h:
        print(f"  step check ({h['check_step_ns']:.4g} ns): max |ΔFH| = {h['check_max_dfh_nm']:.3g} nm")
