"""``boomplan plan``: plan a tip path on a boom and print, or write, the result."""

from __future__ import annotations

import argparse
import csv
import io
import json
from pathlib import Path
from typing import Any

import numpy as np

from boomplan.cli.common import (
    EXIT_INCOMPLETE,
    EXIT_OK,
    add_boom_arguments,
    console,
    float_list,
    load_boom_from_args,
    number,
    whole_number,
    write_json,
)
from boomplan.errors import InvalidInputError
from boomplan.io import atomic_write_text, check_distinct, check_output_path
from boomplan.solvers.registry import solver_help
from boomplan.validation import tip_speed
from boomplan.views import animate, plot_plan, require_matplotlib

__all__ = ["register"]


def register(commands: argparse._SubParsersAction) -> None:
    p = commands.add_parser(
        "plan",
        help="plan a tip path and print a summary",
        description="Plan joint trajectories that take the boom tip along a path.",
    )
    add_boom_arguments(p)
    p.add_argument(
        "--case",
        type=whole_number,
        choices=range(1, 7),
        metavar="N",
        help="plan the paper's case N (3-6: start pose and 10 m move) on the bundled boom",
    )
    p.add_argument(
        "--start-deg",
        help="start angles in degrees, comma-separated, in joint order "
        "(e.g. 0,75,140,150,150,130,90 for slew, boom1..boom6)",
    )
    p.add_argument("--move", help="straight tip move dx,dy,dz in metres, world frame (z up)")
    p.add_argument(
        "--via",
        action="append",
        default=[],
        metavar="X,Y,Z",
        help="polyline vertex in metres, world frame (repeatable; the path is "
        "start -> via... -> start+move, or start -> via... without --move)",
    )
    p.add_argument(
        "--step-mm", type=number, default=100.0, help="sub-trajectory length, mm (default 100)"
    )
    _add_method_arguments(p)
    _add_obstacle_arguments(p)
    _add_output_arguments(p)
    _add_view_arguments(p)
    p.set_defaults(run=_run_plan)


def _add_method_arguments(p: argparse.ArgumentParser) -> None:
    """The method, its formulation and solver, and what they are tuned and timed with."""
    p.add_argument(
        "--method",
        default="awni",
        help="ni, wni or awni (default awni); baselines, not in the paper: wln, sns, minke",
    )
    p.add_argument(
        "--formulation", help="qp or closed-form (default qp); sns for --method sns (its default)"
    )
    p.add_argument(
        "--solver",
        help=f"step solver by formulation ({solver_help()})",
    )
    p.add_argument(
        "--tolerance-mm",
        type=number,
        default=0.1,
        help="Newton tolerance on the tip position, mm (default 0.1)",
    )
    p.add_argument("--threshold-deg", type=number, help="AWNI threshold margin, deg (default 5)")
    p.add_argument("--max-working", type=whole_number, help="most boom joints moving at once")
    p.add_argument(
        "--tip-speed",
        type=number,
        default=1.0,
        help="tip speed for the E1/E2 timing, m/s (default 1.0; 0.001 to 100)",
    )


def _add_obstacle_arguments(p: argparse.ArgumentParser) -> None:
    """Obstacles every section keeps clear of (QP only)."""
    p.add_argument(
        "--obstacles",
        type=Path,
        metavar="FILE",
        help="obstacles to keep every section clear of: a JSON list (YAML with PyYAML), "
        'e.g. [{"type": "box", "lower": [40, -15, 0], "upper": [60, 15, 30]}]; QP only',
    )
    p.add_argument(
        "--clearance",
        type=number,
        default=None,
        help="least distance between a section and an obstacle, m (default 0.5)",
    )


def _add_output_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--csv",
        type=Path,
        help="write the joint trajectory as CSV (deg per waypoint; with --timed: t in s "
        "and rad, rad/s, rad/s^2)",
    )
    p.add_argument("--json", type=Path, help="write the summary as JSON")
    g = p.add_argument_group("timed motion (boomplan.time_parameterize)")
    g.add_argument(
        "--timed",
        action="store_true",
        help="time the plan within the joint limits (from rest to rest)",
    )
    limit = "one value for every joint or one per joint, comma-separated"
    g.add_argument("--v-max-deg", help=f"joint speed limits, deg/s ({limit}; default: URDF)")
    g.add_argument(
        "--a-max-deg", help=f"joint acceleration limits, deg/s^2 ({limit}; default: v / 2 s)"
    )
    g.add_argument("--j-max-deg", help=f"joint jerk limits, deg/s^3 ({limit}; default: none)")
    g.add_argument("--tip-speed-max", type=float, help="largest tip speed, m/s (default: none)")
    g.add_argument(
        "--trajectory-json",
        type=Path,
        metavar="FILE",
        help="with --timed: write a trajectory_msgs/JointTrajectory as JSON",
    )
    g.add_argument(
        "--rate-hz", type=float, help="with --timed: export points at this rate (default: grid)"
    )


def _add_view_arguments(p: argparse.ArgumentParser) -> None:
    """--plot and --gif: pictures of the plan (matplotlib, the boomplan[plots] extra)."""
    p.add_argument(
        "--plot",
        type=Path,
        metavar="FILE.png",
        help="draw the postures every metre and the joint speeds (png, svg or pdf)",
    )
    p.add_argument(
        "--gif",
        type=Path,
        metavar="FILE.gif",
        help="write the motion as an animation (.gif; .mp4 needs ffmpeg)",
    )


def _check_views(args: argparse.Namespace) -> None:
    """Refuse a picture that cannot be written before planning, not after."""
    if args.plot is None and args.gif is None:
        return
    require_matplotlib("--plot and --gif")
    if args.plot is not None:
        from boomplan.views.figure import figure_format

        figure_format(args.plot)
    if args.gif is not None:
        from boomplan.views.animation import movie_writer

        movie_writer(args.gif)


def _write_views(args: argparse.Namespace, result) -> None:
    """The pictures asked for (after the CSV/JSON: a plan is worth keeping without them)."""
    if args.plot is not None:
        from boomplan.views.figure import save_figure

        save_figure(plot_plan(result, tip_speed=args.tip_speed), args.plot)
    if args.gif is not None:
        animate(result, args.gif)


def _build_path(args: argparse.Namespace, boom, q0):
    from boomplan.paper.cases import paper_case
    from boomplan.paths import line, polyline

    step = args.step_mm / 1000.0
    if args.case is not None and args.move is None and not args.via:
        return paper_case(args.case).path(boom, step=step)
    start = boom.tip_position(q0)
    vias = [np.array(float_list(v, "--via", 3)) for v in args.via]
    if args.move is None and not vias:
        raise InvalidInputError("give --move dx,dy,dz (m), --via points, or --case N")
    if args.move is not None and not vias:
        return line(start, float_list(args.move, "--move", 3), step=step)
    points = [start, *vias]
    if args.move is not None:
        points.append(start + np.array(float_list(args.move, "--move", 3)))
    return polyline(points, step=step)


def _run_plan(args: argparse.Namespace) -> int:
    from boomplan.metrics import evaluate
    from boomplan.paper.cases import paper_case
    from boomplan.planning.planner import plan

    if not args.timed:
        # Timing flags without --timed would be silently ignored.
        for flag in _TIMED_ONLY:
            if getattr(args, flag.lstrip("-").replace("-", "_")) is not None:
                raise InvalidInputError(f"{flag} needs --timed")
    if args.case is not None and args.urdf is not None:
        raise InvalidInputError("--case plans the bundled boom; do not combine it with --urdf")
    _check_views(args)
    _check_outputs(args)
    tip_speed("--tip-speed", args.tip_speed)
    boom = load_boom_from_args(args)
    if args.start_deg is not None:
        q0 = boom.q_from_degrees_vector(float_list(args.start_deg, "--start-deg"))
    elif args.case is not None:
        q0 = paper_case(args.case).start(boom)
    else:
        raise InvalidInputError("give --start-deg (one angle per joint, degrees) or --case N")
    path = _build_path(args, boom, q0)
    limits = _timing_limits(args, boom) if args.timed else None  # bad limits fail before planning
    options: dict[str, Any] = {}
    if args.threshold_deg is not None:
        options["threshold"] = float(np.radians(args.threshold_deg))
    if args.max_working is not None:
        options["max_working"] = args.max_working
    if args.obstacles is not None:
        from boomplan.obstacles import load_obstacles

        options["obstacles"] = load_obstacles(args.obstacles)
        if args.clearance is not None:
            options["clearance"] = args.clearance
    elif args.clearance is not None:
        raise InvalidInputError("--clearance needs --obstacles FILE")
    result = plan(
        boom,
        q0,
        path,
        method=args.method,
        formulation=args.formulation,
        solver=args.solver,
        tolerance=args.tolerance_mm / 1000.0,
        **options,
    )
    evaluation = evaluate(result, tip_speed=args.tip_speed)
    # The files first: a closed or full stdout must not cost them (issue 13).
    timed_summary, timed_lines = (
        (None, []) if limits is None else _timed_outputs(args, result, limits)
    )
    if args.csv is not None and not args.timed:
        _write_csv(args.csv, result)
    if args.json is not None:
        extra = {} if timed_summary is None else {"timed": timed_summary}
        write_json(args.json, {**result.summary(), "evaluation": evaluation.as_dict(), **extra})
    _write_views(args, result)
    console.say(_summary_text(result, evaluation))
    for line in timed_lines:
        console.say(line)
    return EXIT_OK if result.ok else EXIT_INCOMPLETE


def _check_outputs(args: argparse.Namespace) -> None:
    """Refuse, before planning, outputs that cannot be written or that collide."""
    outputs = {
        "--csv": args.csv,
        "--json": args.json,
        "--trajectory-json": getattr(args, "trajectory_json", None),
        "--plot": getattr(args, "plot", None),
        "--gif": getattr(args, "gif", None),
    }
    for flag, path in outputs.items():
        if path is not None:
            check_output_path(path, flag)
    check_distinct({"--urdf": args.urdf, **outputs})


#: Flags that only mean something with --timed.
_TIMED_ONLY = (
    "--trajectory-json", "--rate-hz", "--v-max-deg", "--a-max-deg", "--j-max-deg",
    "--tip-speed-max",
)  # fmt: skip


def _degree_limits(
    text: str | None, what: str, names: tuple[str, ...]
) -> list[float] | float | None:
    """A --x-max-deg value in rad units: one number or one per joint."""
    if text is None:
        return None
    given = float_list(text, what)
    for k, v in enumerate(given):
        if not (np.isfinite(v) and v > 0):
            # Named in the user's unit, before the conversion to rad.
            joint = f" (joint {names[k]})" if len(given) == len(names) > 1 else ""
            raise InvalidInputError(f"{what} must be positive numbers of degrees, got {v:g}{joint}")
    values = [float(np.radians(v)) for v in given]
    return values[0] if len(values) == 1 else values


def _timing_limits(args: argparse.Namespace, boom):
    from boomplan.timing.limits import resolve_limits
    from boomplan.validation import positive_number

    if args.tip_speed_max is not None:
        positive_number("--tip-speed-max", args.tip_speed_max, "m/s")
    if args.rate_hz is not None:
        positive_number("--rate-hz", args.rate_hz, "Hz")
    return resolve_limits(
        boom,
        v_max=_degree_limits(args.v_max_deg, "--v-max-deg", boom.joint_names),
        a_max=_degree_limits(args.a_max_deg, "--a-max-deg", boom.joint_names),
        j_max=_degree_limits(args.j_max_deg, "--j-max-deg", boom.joint_names),
    )


def _timed_outputs(args: argparse.Namespace, result, limits) -> tuple[dict[str, Any], list[str]]:
    """Time the plan, write --csv/--trajectory-json; the JSON summary and the lines to print."""
    from boomplan.timing import time_parameterize
    from boomplan.timing.evaluate import evaluate_timed

    if result.completed_steps < 1:
        raise InvalidInputError("--timed: the plan stopped before its first sub-trajectory")
    timed = time_parameterize(
        result,
        v_max=limits.velocity,
        a_max=limits.acceleration,
        j_max=limits.jerk,
        tip_speed_max=args.tip_speed_max,
    )
    ev = evaluate_timed(timed)
    lines = [
        "",
        (
            f"timed       {timed.duration:.3f} s ({timed.message}); E1 {ev.E1:.4g} J/m, "
            f"E2 {ev.E2:.4g} rad/s^3 with the real time steps"
        ),
        (
            f"            actuator work {ev.actuator_work:.4g} J/m, peak hydraulic power "
            f"{ev.peak_power / 1000:.4g} kW; most of a limit used: speed "
            f"{100 * ev.speed_use.max():.1f} %, "
            f"acceleration {100 * ev.acceleration_use.max():.1f} %"
            + ("" if ev.jerk_use is None else f", jerk {100 * ev.jerk_use.max():.1f} %")
        ),
    ]
    if args.csv is not None:
        timed.to_csv(args.csv, rate_hz=args.rate_hz)
    if args.trajectory_json is not None:
        from boomplan.timing.export import write_text_atomic

        message = timed.to_joint_trajectory(rate_hz=args.rate_hz)
        write_text_atomic(args.trajectory_json, json.dumps(message, indent=1) + "\n")
    return {**timed.summary(), "evaluation": ev.as_dict()}, lines


def _summary_text(result, evaluation) -> str:
    names = result.joint_names
    width = max(len(n) for n in names)
    lines = [
        f"boom        {result.boom.name} ({result.boom.nq} joints)",
        f"method      {result.method}, {result.formulation} ({result.solver})",
        f"status      {result.status}: {result.message}",
        f"steps       {result.completed_steps}/{result.n_targets} sub-trajectories, "
        f"{result.distance:.3f} of {result.path.length:.3f} m, "
        f"{int(result.iterations.sum())} Newton iterations, "
        f"max residual {1000 * result.residuals.max(initial=0.0):.4f} mm",
        f"E1          {evaluation.E1:.4g} J/m   (eq. 16; composite-inertia "
        f"{evaluation.E1_composite:.4g} J/m)",
        f"E2          {evaluation.E2:.4g} rad/s^3 (eq. 17)",
        f"work        {evaluation.actuator_work:.4g} J/m actuator work (gravity included)",
        f"joints used {', '.join(evaluation.joints_used) or 'none'}; at most "
        f"{evaluation.max_moving_boom_joints} boom joints at once; "
        f"{evaluation.switches} switches",
        f"time        {1000 * result.planning_time:.1f} ms planning",
        "",
        f"{'joint':<{width}}  {'start deg':>10}  {'end deg':>10}  {'travel deg':>10}",
    ]
    for i, name in enumerate(names):
        lines.append(
            f"{name:<{width}}  {result.q_degrees[0, i]:>10.3f}  {result.q_degrees[-1, i]:>10.3f}  "
            f"{evaluation.variation_deg[i]:>10.3f}"
        )
    switches = [e for e in result.events if e.kind in ("switch_on", "switch_off") and e.step > 0]
    if switches:
        lines.append("")
        lines.append("switches:")
        for e in switches:
            lines.append(f"  sub-trajectory {e.step}: {e.kind} {e.joint} ({e.detail})")
    return "\n".join(lines)


def _write_csv(path: Path, result) -> None:
    """The joint trajectory in degrees, one row per target, written atomically."""
    buffer = io.StringIO(newline="")
    writer = csv.writer(buffer)
    writer.writerow(
        [
            "step",
            "distance_m",
            "tip_x_m",
            "tip_y_m",
            "tip_z_m",
            *[f"{n}_deg" for n in result.joint_names],
        ]
    )
    distance = result.path.distance
    for k, (q, tip) in enumerate(zip(result.q_degrees, result.tip, strict=True)):
        writer.writerow(
            [k, f"{distance[k]:.6f}", *(f"{v:.9f}" for v in tip), *(f"{v:.9f}" for v in q)]
        )
    atomic_write_text(path, buffer.getvalue())
