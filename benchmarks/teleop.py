"""The tip controller's cycle time beside pink's solve_ik on the same cycles, in one run.

A 60 s synthetic joystick session on the bundled boom from the paper's pose
(steps, stops, direct reversals, a command into a wall and one that folds the
boom into its joint limits) is replayed at 100 Hz through
``boomplan.TipController`` (AWNI, pump budget, the wall as an obstacle). At every
cycle, interleaved, pink's ``solve_ik`` (position-only FrameTask towards
p + v_cmd·dt, ConfigurationLimit, VelocityLimit, DAQP) is timed at the same
configuration; pink enforces fewer rules (no acceleration limits, no working-set
rule, no budget, no obstacles). Both timings include the kinematics. The
session is replayed ``--repeats`` times (fresh controllers; the same cycles)
and each cycle's fastest replay is kept, wall clock and thread CPU time, so
that a shared machine's other work disturbs the figures less.

    python benchmarks/teleop.py [--duration 60] [--repeats 3] [--output F]

It writes ``benchmarks/results/teleop.md`` (``--output``).
"""

from __future__ import annotations

import argparse
import os
import time
from collections import Counter
from pathlib import Path

import numpy as np
from common import command_line, header, load_average, markdown_table

import boomplan
from boomplan.io import atomic_write_text

#: (start s, end s, command m/s): the session's segments; the rest is "stop".
SEGMENTS = (
    (1.0, 8.0, (0.5, 0.0, 0.0)),  # +X into the wall: slows and stops before the clearance
    (10.0, 16.0, (0.0, 0.0, 0.4)),  # up
    (17.0, 22.0, (0.0, 0.0, -0.4)),  # down (after a stop)
    (22.0, 26.0, (0.0, 0.0, 0.4)),  # up again: a direct reversal
    (28.0, 34.0, (0.0, 0.5, 0.0)),  # sideways (slew)
    (34.0, 38.0, (0.0, -0.5, 0.0)),  # direct reversal
    (40.0, 52.0, (-0.8, 0.0, -0.3)),  # in and down, long: into the joint limits
    (54.0, 60.0, (0.3, 0.2, 0.3)),  # diagonal, with joystick noise
)


def start_pose(boom: boomplan.BoomModel) -> np.ndarray:
    """The paper's pose of §5.3."""
    return boom.q_from_degrees(slew=0, boom=[75, 140, 150, 150, 130, 90])


def wall() -> list[boomplan.Obstacle]:
    """A building face 1.6 m beyond the boom's front (joint 6 at x ≈ 34.1 m, radius 0.3 m)."""
    return [boomplan.Box([36.0, -20.0, -10.0], [45.0, 20.0, 30.0], name="wall")]


def session(
    duration: float = 60.0, rate_hz: float = 100.0, seed: int = 1
) -> tuple[np.ndarray, np.ndarray]:
    """Times (s) and commands (m/s) of the synthetic joystick session, one sample per cycle.

    Within each segment the command carries a hand's tremor: on every axis an
    Ornstein-Uhlenbeck process (time constant 0.5 s) with a standard deviation of
    1 % of the segment's speed, well within the controller's 5° direction tolerance.
    """
    rng = np.random.default_rng(seed)
    times = np.arange(round(duration * rate_hz)) / rate_hz
    commands = np.zeros((len(times), 3))
    dt, tau = 1.0 / rate_hz, 0.5
    decay = np.exp(-dt / tau)
    for start, end, command in SEGMENTS:
        inside = np.flatnonzero((times >= start) & (times < end))
        v = np.array(command)
        sigma = 0.01 * np.linalg.norm(v)
        noise = np.zeros(3)
        for k in inside:
            noise = decay * noise + sigma * np.sqrt(1 - decay**2) * rng.normal(size=3)
            commands[k] = v + noise
    return times, commands


def controller(boom: boomplan.BoomModel, **options) -> boomplan.TipController:
    return boomplan.TipController(
        boom, start_pose(boom), obstacles=wall(), clearance=0.5, **options
    )


def _pink(boom):
    import pink
    from pink.limits import ConfigurationLimit, VelocityLimit
    from pink.tasks import FrameTask

    model = boom.pinocchio_model
    task = FrameTask(boom.tip_frame, position_cost=1.0, orientation_cost=0.0)
    limits = [ConfigurationLimit(model), VelocityLimit(model)]
    configuration = pink.Configuration(model, model.createData(), start_pose(boom))

    def cycle(q: np.ndarray, v: np.ndarray, dt: float) -> None:
        configuration.update(q)
        target = configuration.get_transform_frame_to_world(boom.tip_frame).copy()
        target.translation = target.translation + v * dt
        task.set_target(target)
        pink.solve_ik(configuration, [task], dt, solver="daqp", limits=limits)

    return cycle


def _replay(boom: boomplan.BoomModel, duration: float) -> dict[str, np.ndarray]:
    """One replay of the session: per cycle our step and pink's solve_ik, interleaved.

    Times in ms: wall clock (perf_counter) and this thread's CPU time (thread_time).
    """
    ctrl = controller(boom)
    _times, commands = session(duration, 1.0 / ctrl.dt)
    pink_cycle = _pink(boom)
    out = {key: np.empty(len(commands)) for key in ("ours", "pink", "ours_cpu", "pink_cpu")}
    statuses = []
    for k, v in enumerate(commands):
        q = ctrl.q
        c0, t0 = time.thread_time_ns(), time.perf_counter_ns()
        step = ctrl.step(v)
        t1, c1 = time.perf_counter_ns(), time.thread_time_ns()
        pink_cycle(q, v, ctrl.dt)
        t2, c2 = time.perf_counter_ns(), time.thread_time_ns()
        out["ours"][k], out["pink"][k] = (t1 - t0) / 1e6, (t2 - t1) / 1e6
        out["ours_cpu"][k], out["pink_cpu"][k] = (c1 - c0) / 1e6, (c2 - c1) / 1e6
        statuses.append(step.status.value)
    out["statuses"] = np.array(statuses)
    out["cycle_counts"] = np.array(ctrl.cycle_counts)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=60.0, help="session length, s")
    parser.add_argument(
        "--repeats", type=int, default=3, help="replays; per cycle the fastest is kept"
    )
    parser.add_argument(
        "--output",
        default=str(Path(__file__).resolve().parent / "results" / "teleop.md"),
        help="results file to write ('' to write none)",
    )
    args = parser.parse_args(argv)
    boom = boomplan.paper_boom()
    load_start = load_average()
    runs = [_replay(boom, args.duration) for _ in range(max(1, args.repeats))]
    # The session is deterministic: every replay runs the same cycles. The fastest of
    # each cycle's replays is the least disturbed by the machine's other work.
    best = {
        k: np.min([r[k] for r in runs], axis=0) for k in ("ours", "pink", "ours_cpu", "pink_cpu")
    }
    statuses = Counter(runs[0]["statuses"].tolist())
    rows = []
    for name, key in (("boomplan TipController", "ours"), ("pink solve_ik", "pink")):
        for clock, suffix in (("wall", ""), ("CPU", "_cpu")):
            t = best[key + suffix]
            rows.append(
                [
                    name,
                    clock,
                    f"{np.median(t):.4f}",
                    f"{np.percentile(t, 99):.4f}",
                    f"{t.max():.4f}",
                ]
            )
    ratio = np.median(best["ours"]) / np.median(best["pink"])
    ratio_cpu = np.median(best["ours_cpu"]) / np.median(best["pink_cpu"])
    moving = len(best["ours"]) - statuses["idle"]
    compiled_cycles = int(runs[0]["cycle_counts"][0])
    summary = [
        f"median ratio ours / pink: {ratio:.2f} (wall), {ratio_cpu:.2f} (CPU)",
        f"statuses: {dict(statuses)}",
        # The wording readme_figures.py reads (block teleop-fallback).
        f"fallback (accel_limited): {statuses['accel_limited'] / moving:.1%} of moving cycles"
        " (the QP's slack form)",
        (
            f"cycles in the compiled step (boomplan._control_kernel): {compiled_cycles} of"
            f" {len(best['ours'])}, the rest in Python"
            if compiled_cycles
            else "compiled step off (BOOMPLAN_KERNEL=0, or not built): every cycle in Python"
        ),
        f"load average at the end: {load_average()} on {os.cpu_count()} CPUs",
    ]
    n = len(best["ours"])
    output = "\n".join(
        [
            f"{n} cycles at 100 Hz ({args.duration:g} s session), "
            f"fastest of {len(runs)} replays, ms:",
            markdown_table(["", "clock", "median", "p99", "max"], rows),
            *summary,
        ]
    )
    print(output)
    if args.output:
        text = header(
            "Tip controller cycle time beside pink (benchmarks/teleop.py)",
            command_line("teleop", argv),
            {
                "session": f"{args.duration:g} s at 100 Hz, {n} cycles (see the script)",
                "replays": f"{len(runs)}; per cycle the fastest replay is kept",
                "targets (issue 15)": "median ≤ 0.1 ms, p99 ≤ 0.3 ms, no slower than pink",
            },
            load_start,
        )
        text += (
            "\nThe script's output, verbatim (both timings include the kinematics; pink"
            " enforces no acceleration limits, working set, budget or obstacles):\n\n```\n"
            + output
            + "\n```\n"
        )
        atomic_write_text(Path(args.output), text)
        print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
