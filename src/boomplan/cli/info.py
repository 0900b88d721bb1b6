"""``boomplan info``: a boom's joints, limits and inertias."""

from __future__ import annotations

import argparse

import numpy as np

from boomplan.cli.common import EXIT_OK, add_boom_arguments, load_boom_from_args

__all__ = ["register"]


def register(commands: argparse._SubParsersAction) -> None:
    p = commands.add_parser("info", help="show a boom's joints, limits and inertias")
    add_boom_arguments(p)
    p.set_defaults(run=_run_info)


def _run_info(args: argparse.Namespace) -> int:
    boom = load_boom_from_args(args)
    print(
        f"{boom.name}: {boom.nq} joints, tip frame {boom.tip_frame!r}"
        + (f", from {boom.source}" if boom.source else "")
    )
    print(f"{'joint':<10} {'role':<6} {'lower deg':>10} {'upper deg':>10} {'J_i kg m^2':>12}")
    inertia = boom.axis_inertias
    for i, name in enumerate(boom.joint_names):
        role = "slew" if i == boom.slew_index else "boom"
        print(
            f"{name:<10} {role:<6} {np.degrees(boom.lower[i]):>10.2f} "
            f"{np.degrees(boom.upper[i]):>10.2f} {inertia[i]:>12.6g}"
        )
    return EXIT_OK
