"""``boomplan teleop``: replay a recorded tip-velocity command trace through the tip controller."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from boomplan.cli.common import EXIT_OK, add_boom_arguments, float_list, load_boom_from_args
from boomplan.errors import InvalidInputError

__all__ = ["register"]

#: The paper's pose of §5.3 (deg): the default start on the bundled boom.
DEFAULT_START_DEG = "0,75,140,150,150,130,90"


def register(commands: argparse._SubParsersAction) -> None:
    p = commands.add_parser(
        "teleop",
        help="replay a tip-velocity command trace through the one-lever tip controller",
        description="Replay a command trace (CSV: t, vx, vy, vz in s and m/s) through "
        "boomplan.TipController and write the joint trajectory.",
    )
    add_boom_arguments(p)
    p.add_argument("--trace", type=Path, required=True, help="command trace CSV (t, vx, vy, vz)")
    p.add_argument(
        "--start-deg", help=f"start angles, deg, in joint order (default {DEFAULT_START_DEG})"
    )
    p.add_argument("--rate-hz", type=float, default=100.0, help="control rate, Hz (default 100)")
    p.add_argument("--method", default="awni", help="awni (default), wni or ni")
    p.add_argument(
        "--max-working",
        type=int,
        help="most boom sections working (default 4, or all the boom has if fewer)",
    )
    p.add_argument(
        "--pump-flow-lpm", type=float, help="pump flow, L/min (default 200; 'inf' for none)"
    )
    p.add_argument(
        "--tip-speed-cap",
        choices=("none", "asme"),
        default="none",
        help="asme: the ASME B30.27 tip speeds (0.91 / 3.05 / slew 1.52 m/s)",
    )
    p.add_argument("--obstacles", type=Path, help="obstacles JSON (as for boomplan plan)")
    p.add_argument("--clearance", type=float, help="with --obstacles: clearance, m (default 0.5)")
    p.add_argument("--csv", type=Path, help="write the trajectory: time (s), angles (rad), ...")
    p.add_argument("--json", type=Path, help="write a trajectory_msgs/JointTrajectory as JSON")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from boomplan.control import TipController
    from boomplan.control.trace import read_command_trace, replay
    from boomplan.obstacles import load_obstacles

    boom = load_boom_from_args(args)
    start = args.start_deg
    if start is None:
        if args.urdf is not None:
            raise InvalidInputError("--start-deg is required with --urdf")
        start = DEFAULT_START_DEG
    q0 = boom.q_from_degrees_vector(float_list(start, "--start-deg", boom.nq))
    times, commands = read_command_trace(args.trace)
    flow = None
    if args.pump_flow_lpm is not None:
        flow = math.inf if math.isinf(args.pump_flow_lpm) else args.pump_flow_lpm / 60e3
    if args.clearance is not None and args.obstacles is None:
        raise InvalidInputError("--clearance needs --obstacles")  # would be ignored
    obstacles = load_obstacles(args.obstacles) if args.obstacles is not None else ()
    extra: dict[str, Any] = {} if args.clearance is None else {"clearance": args.clearance}
    if args.max_working is not None:  # else TipController's default (at most all sections)
        extra["max_working"] = args.max_working
    controller = TipController(
        boom,
        q0,
        method=args.method,
        rate_hz=args.rate_hz,
        pump_flow=flow,
        tip_speed_cap=None if args.tip_speed_cap == "none" else "asme",
        obstacles=obstacles,
        **extra,
    )
    trace = replay(controller, times, commands)
    summary = trace.summary()
    print(
        f"teleop: {summary['cycles']} cycles ({summary['duration_s']:.2f} s) "
        f"at {args.rate_hz:g} Hz, "
        f"{summary['moves']} moves, {summary['events']} events"
    )
    for status, count in sorted(summary["status_counts"].items()):
        print(f"  {status:15s} {count}")
    print(
        f"  max tip speed {summary['max_tip_speed_m_s']:.3f} m/s, "
        f"max flow {summary['max_flow_l_min']:.1f} L/min"
    )
    if args.csv is not None:
        trace.write_csv(args.csv)
    if args.json is not None:
        trace.write_json(args.json)
    return EXIT_OK
