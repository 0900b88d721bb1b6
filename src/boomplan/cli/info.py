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
    print(
        f"{'joint':<10} {'role':<6} {'lower deg':>10} {'upper deg':>10} {'J_i kg m^2':>12} "
        f"{'v deg/s':>8} {'a deg/s^2':>10} {'j deg/s^3':>10} {'effort N m':>11}"
    )
    inertia = boom.axis_inertias
    speed, accel, jerk = boom.velocity_limits, boom.acceleration_limits, boom.jerk_limits
    effort = boom.effort_limits
    for i, name in enumerate(boom.joint_names):
        role = "slew" if i == boom.slew_index else "boom"
        print(
            f"{name:<10} {role:<6} {np.degrees(boom.lower[i]):>10.2f} "
            f"{np.degrees(boom.upper[i]):>10.2f} {inertia[i]:>12.6g} "
            f"{np.degrees(speed[i]):>8.3g} {np.degrees(accel[i]):>10.3g} "
            f"{np.degrees(jerk[i]):>10.3g} {effort[i]:>11.4g}"
        )
    print(
        "speed and effort limits from the URDF; acceleration and jerk are boomplan's "
        "defaults (rated speed in 2 s, that acceleration in 0.5 s): override them with "
        "--a-max-deg / --j-max-deg"
    )
    return EXIT_OK
