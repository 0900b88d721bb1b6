"""Command line: ``boomplan plan``, ``info``, ``reproduce`` (also ``python -m boomplan``).

Angles and lengths on the command line are in degrees and millimetres where the
flag says so (``--start-deg``, ``--step-mm``); moves are in metres.

Exit codes: 0 the plan completed; 1 the plan could not be completed (the
summary says where and why, and the files hold what was planned); 2 bad input
or usage. Errors are one line on stderr, never a traceback.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from boomplan.errors import BoomplanError, InvalidInputError
from boomplan.paper.experiments import add_reproduce_parser

__all__ = ["EXIT_BAD_INPUT", "EXIT_INCOMPLETE", "EXIT_OK", "main"]

EXIT_OK = 0
EXIT_INCOMPLETE = 1
EXIT_BAD_INPUT = 2


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error message and exit code 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def _floats(text: str, what: str, count: int | None = None) -> list[float]:
    try:
        values = [float(v) for v in text.replace(" ", "").split(",") if v != ""]
    except ValueError:
        raise InvalidInputError(f"{what}: expected comma-separated numbers, got {text!r}") from None
    if count is not None and len(values) != count:
        raise InvalidInputError(f"{what}: expected {count} numbers, got {len(values)} in {text!r}")
    if not all(np.isfinite(values)):
        raise InvalidInputError(f"{what}: numbers must be finite, got {text!r}")
    return values


# --------------------------------------------------------------------- plan
def _add_boom_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--urdf", type=Path, help="boom URDF file (default: the bundled pump_boom_6)"
    )
    parser.add_argument("--tip", default="tip", help="tip frame name (default: tip)")
    parser.add_argument(
        "--slew",
        default="slew",
        help="slew joint name, or 'none' for a boom without one (default: slew)",
    )


def _load(args: argparse.Namespace):
    from boomplan.model.boom import bundled_urdf, load_boom

    slew = None if str(args.slew).lower() == "none" else args.slew
    # --tip and --slew apply to the bundled boom too, rather than being ignored.
    urdf = bundled_urdf("pump_boom_6") if args.urdf is None else args.urdf
    return load_boom(urdf, tip=args.tip, slew=slew)


def _add_plan_parser(commands: argparse._SubParsersAction) -> None:
    p = commands.add_parser(
        "plan",
        help="plan a tip path and print a summary",
        description="Plan joint trajectories that take the boom tip along a path.",
    )
    _add_boom_arguments(p)
    p.add_argument(
        "--case",
        type=int,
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
        "--step-mm", type=float, default=100.0, help="sub-trajectory length, mm (default 100)"
    )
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
        help="QP backend (daqp-native, proxqp-persistent, osqp-persistent, or a qpsolvers "
        "name: daqp, proxqp, osqp, quadprog, ...; default daqp-native) "
        "or closed-form variant (wln, paper; default wln)",
    )
    p.add_argument(
        "--tolerance-mm",
        type=float,
        default=0.1,
        help="Newton tolerance on the tip position, mm (default 0.1)",
    )
    p.add_argument("--threshold-deg", type=float, help="AWNI threshold margin, deg (default 5)")
    p.add_argument("--max-working", type=int, help="most boom joints moving at once")
    p.add_argument(
        "--tip-speed",
        type=float,
        default=1.0,
        help="tip speed for the E1/E2 timing, m/s (default 1.0)",
    )
    p.add_argument("--csv", type=Path, help="write the joint trajectory (deg) as CSV")
    p.add_argument("--json", type=Path, help="write the summary as JSON")
    p.set_defaults(run=_run_plan)


def _build_path(args: argparse.Namespace, boom, q0):
    from boomplan.paper.cases import paper_case
    from boomplan.paths import line, polyline

    step = args.step_mm / 1000.0
    if args.case is not None and args.move is None and not args.via:
        return paper_case(args.case).path(boom, step=step)
    start = boom.tip_position(q0)
    vias = [np.array(_floats(v, "--via", 3)) for v in args.via]
    if args.move is None and not vias:
        raise InvalidInputError("give --move dx,dy,dz (m), --via points, or --case N")
    if args.move is not None and not vias:
        return line(start, _floats(args.move, "--move", 3), step=step)
    points = [start, *vias]
    if args.move is not None:
        points.append(start + np.array(_floats(args.move, "--move", 3)))
    return polyline(points, step=step)


def _run_plan(args: argparse.Namespace) -> int:
    from boomplan.metrics import evaluate
    from boomplan.paper.cases import paper_case
    from boomplan.planning.planner import plan

    if args.case is not None and args.urdf is not None:
        raise InvalidInputError("--case plans the bundled boom; do not combine it with --urdf")
    boom = _load(args)
    if args.start_deg is not None:
        q0 = boom.q_from_degrees_vector(_floats(args.start_deg, "--start-deg"))
    elif args.case is not None:
        q0 = paper_case(args.case).start(boom)
    else:
        raise InvalidInputError("give --start-deg (one angle per joint, degrees) or --case N")
    path = _build_path(args, boom, q0)
    options: dict[str, Any] = {}
    if args.threshold_deg is not None:
        options["threshold"] = float(np.radians(args.threshold_deg))
    if args.max_working is not None:
        options["max_working"] = args.max_working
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
    print(_summary_text(result, evaluation))
    if args.csv is not None:
        _write_csv(args.csv, result)
    if args.json is not None:
        _write_json(args.json, {**result.summary(), "evaluation": evaluation.as_dict()})
    return EXIT_OK if result.ok else EXIT_INCOMPLETE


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
    try:
        with path.open("w", newline="") as handle:
            writer = csv.writer(handle)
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
    except OSError as error:
        raise InvalidInputError(f"cannot write {path}: {error.strerror}") from None


def _write_json(path: Path, payload: dict) -> None:
    try:
        path.write_text(json.dumps(payload, indent=2) + "\n")
    except OSError as error:
        raise InvalidInputError(f"cannot write {path}: {error.strerror}") from None


# --------------------------------------------------------------------- info
def _add_info_parser(commands: argparse._SubParsersAction) -> None:
    p = commands.add_parser("info", help="show a boom's joints, limits and inertias")
    _add_boom_arguments(p)
    p.set_defaults(run=_run_info)


def _run_info(args: argparse.Namespace) -> int:
    boom = _load(args)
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


#: Sub-command registrars; other modules add theirs (e.g. ``reproduce``).
COMMANDS: list[Callable[[argparse._SubParsersAction], None]] = [
    _add_plan_parser,
    _add_info_parser,
    add_reproduce_parser,
]


def build_parser() -> argparse.ArgumentParser:
    """The ``boomplan`` argument parser."""
    from boomplan import __version__

    parser = _Parser(prog="boomplan", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"boomplan {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for register in COMMANDS:
        register(commands)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``boomplan`` command; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except BoomplanError as error:
        print(f"boomplan: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("boomplan: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
