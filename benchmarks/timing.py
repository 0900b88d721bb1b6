"""Time parameterisation: cost per 100-waypoint plan, and durations against plain TOPP-RA.

For the paper's cases 3–6 with NI, WNI and AWNI (100 sub-trajectories each) on
the bundled boom, within the default limits (0.2 rad/s, 0.1 rad/s²):

* CPU cost of :func:`boomplan.time_parameterize` (median of the repeats), with the
  default engine (TOPP-RA vectorised for box limits) and with ``engine="toppra"``
  (toppra's solver on the same blended path and grid);
* "plain TOPP-RA": toppra's ``SplineInterpolator`` (a cubic spline through the
  waypoints) with the same limits, toppra's default grid; its duration, and what
  1 kHz finite differences find on it: sign changes of the joints' motion beyond
  the plan's own ("extra reversals"), the largest acceleration over its limit, the largest
  tip distance from the planned polyline;
* the jerk-limited profile (``j_max = boom.jerk_limits``) against the unlimited one.

    python benchmarks/timing.py [--repeats 5] [--output F]

It writes ``benchmarks/results/timing.md`` (``--output``), with the date and the
machine's load average in its header; benchmarks/readme_figures.py quotes it.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from common import load_now, run_settings_table, utc_now

import boomplan
from boomplan.io import atomic_write_text
from boomplan.paper.cases import CASES
from boomplan.timing import time_parameterize


def _median_ms(call, repeats: int) -> float:
    """Median CPU time of ``call``, ms (process time: robust to other jobs on a shared machine)."""
    times = []
    for _ in range(repeats):
        start = time.process_time()
        call()
        times.append(time.process_time() - start)
    return 1000.0 * statistics.median(times)


def _polyline_distance(points: np.ndarray, vertices: np.ndarray) -> float:
    a, b = vertices[:-1], vertices[1:]
    ab = b - a
    ap = points[:, None, :] - a[None]
    t = np.clip((ap * ab).sum(axis=2) / (ab * ab).sum(axis=1), 0.0, 1.0)
    closest = a[None] + t[..., None] * ab[None]
    return float(np.linalg.norm(points[:, None, :] - closest, axis=2).min(axis=1).max())


def _sign_changes(q: np.ndarray) -> np.ndarray:
    """Sign changes of each joint's motion (steps below 1e-10 rad ignored)."""
    out = []
    for column in np.diff(q, axis=0).T:
        signs = np.sign(column[np.abs(column) > 1e-10])
        out.append(int(np.count_nonzero(np.diff(signs))))
    return np.array(out)


def plain_toppra(plan: boomplan.PlanResult) -> dict[str, float]:
    """toppra through a cubic spline of the waypoints (its SplineInterpolator), checked at 1 kHz."""
    import toppra
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    boom = plan.boom
    s = plan.path.distance[: plan.completed_steps + 1]
    path = toppra.SplineInterpolator(s, plan.q)
    v, a = boom.velocity_limits, boom.acceleration_limits
    instance = algo.TOPPRA(
        [
            constraint.JointVelocityConstraint(np.column_stack([-v, v])),
            constraint.JointAccelerationConstraint(np.column_stack([-a, a])),
        ],
        path,
        solver_wrapper="seidel",
        parametrizer="ParametrizeConstAccel",
    )
    start = time.process_time()
    trajectory = instance.compute_trajectory(0, 0)
    cost = time.process_time() - start
    duration = float(trajectory.duration)
    t = np.arange(0.0, duration, 1e-3)
    q = trajectory(t)
    acc = np.diff(q, n=2, axis=0) / 1e-6
    backwards = int((_sign_changes(q) - _sign_changes(plan.q)).clip(min=0).sum())
    tips = np.array([boom.tip_position(x) for x in q[::5]])
    return {
        "duration": duration,
        "cost_ms": 1000.0 * cost,
        "backward_samples": backwards,
        "acc_over": float(np.max(np.abs(acc) / a)),
        "tip_mm": 1000.0 * _polyline_distance(tips, plan.tip),
    }


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--cases", default="3,4,5,6")
    parser.add_argument(
        "--output",
        default=str(Path(__file__).resolve().parent / "results" / "timing.md"),
        help="results file to write ('' to write none)",
    )
    args = parser.parse_args(argv)
    started, load_before = utc_now(), load_now()
    boom = boomplan.paper_boom()
    rows = []
    table = [
        "| case | method | ours ms | toppra engine ms | plain ms | ours s | plain s | ratio "
        "| extra reversals | plain acc. over limit | plain tip mm | jerk-limited s |",
        "| ---: | --- |" + " ---: |" * 10,
    ]
    print(
        f"{'case':>4} {'method':<6} {'ours ms':>8} {'toppra-eng ms':>13} {'plain ms':>9} "
        f"{'ours s':>7} {'plain s':>8} {'ratio':>6} {'extra rev':>10} {'plain acc':>9} "
        f"{'plain tip mm':>12} {'jerk s':>7}"
    )
    for c in (int(x) for x in args.cases.split(",")):
        case = CASES[c]
        for method in ("ni", "wni", "awni"):
            plan = boomplan.plan(
                boom, case.start(boom), case.path(boom), method=method, formulation="closed-form"
            )
            ours = time_parameterize(plan)
            cost = _median_ms(lambda p=plan: time_parameterize(p), args.repeats)
            cost_toppra = _median_ms(
                lambda p=plan: time_parameterize(p, engine="toppra"), max(1, args.repeats // 2)
            )
            plain = plain_toppra(plan)
            jerk = time_parameterize(plan, j_max=boom.jerk_limits).duration
            ratio = ours.duration / plain["duration"]
            rows.append((cost, cost_toppra, ratio, jerk / ours.duration))
            print(
                f"{c:>4} {method:<6} {cost:>8.1f} {cost_toppra:>13.1f} {plain['cost_ms']:>9.1f} "
                f"{ours.duration:>7.2f} {plain['duration']:>8.2f} {ratio:>6.3f} "
                f"{plain['backward_samples']:>10d} {plain['acc_over']:>9.2f} "
                f"{plain['tip_mm']:>12.2f} {jerk:>7.1f}"
            )
            table.append(
                f"| {c} | {method} | {cost:.1f} | {cost_toppra:.1f} | {plain['cost_ms']:.1f} | "
                f"{ours.duration:.2f} | {plain['duration']:.2f} | {ratio:.3f} | "
                f"{plain['backward_samples']} | {plain['acc_over']:.2f} | {plain['tip_mm']:.2f} "
                f"| {jerk:.1f} |"
            )
    costs, toppra_costs, ratios, jerk_ratios = (np.array(x) for x in zip(*rows, strict=True))
    summary = [
        f"cost per 100-waypoint plan: median {np.median(costs):.1f} ms "
        f"(max {costs.max():.1f}; target <= 20 ms); toppra's solver on the same path: median "
        f"{np.median(toppra_costs):.1f} ms",
        f"duration / plain TOPP-RA's: median {np.median(ratios):.3f} "
        f"(range {ratios.min():.3f}-{ratios.max():.3f})",
        f"jerk-limited / unlimited duration: median {np.median(jerk_ratios):.1f} "
        f"(range {jerk_ratios.min():.1f}-{jerk_ratios.max():.1f})",
    ]
    print()
    print("\n".join(summary))
    if args.output:
        settings = run_settings_table(
            started,
            load_before,
            [
                ("repeats", f"{args.repeats} (CPU time, medians)"),
                ("command", f"`python benchmarks/timing.py --repeats {args.repeats}`"),
            ],
        )
        text = (
            "# Time parameterisation (benchmarks/timing.py)\n\n"
            "Written by benchmarks/timing.py; do not edit. CPU times (process time) on a "
            "shared machine: the load average says how shared.\n\n"
            + settings
            + "\n\n## Per plan\n\n"
            + "\n".join(table)
            + "\n\n## Summary\n\n"
            + "\n".join(f"* {line}" for line in summary)
            + "\n"
        )
        atomic_write_text(Path(args.output), text)
        print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
