"""The tip controller's cycle time beside pink's solve_ik on the same cycles, in one run.

A 60 s synthetic joystick session on the bundled boom from the paper's pose
(steps, stops, direct reversals, a command into a wall and one that folds the
boom into its joint limits) is replayed at 100 Hz through
``boomplan.TipController`` (AWNI, pump budget, the wall as an obstacle). At every
cycle, interleaved, pink's ``solve_ik`` (position-only FrameTask towards
p + v_cmd·dt, ConfigurationLimit, VelocityLimit, DAQP) is timed at the same
configuration; pink enforces fewer rules (no acceleration limits, no working-set
rule, no budget, no obstacles). Both timings include the kinematics.

    python benchmarks/teleop.py [--duration 60]
"""

from __future__ import annotations

import argparse
import os
import time
from collections import Counter

import numpy as np

import boomplan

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


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=60.0, help="session length, s")
    args = parser.parse_args(argv)
    boom = boomplan.paper_boom()
    ctrl = controller(boom)
    times, commands = session(args.duration, 1.0 / ctrl.dt)
    pink_cycle = _pink(boom)
    ours, theirs, statuses = [], [], Counter()
    for v in commands:
        q = ctrl.q
        t0 = time.perf_counter_ns()
        step = ctrl.step(v)
        t1 = time.perf_counter_ns()
        pink_cycle(q, v, ctrl.dt)
        t2 = time.perf_counter_ns()
        ours.append(t1 - t0)
        theirs.append(t2 - t1)
        statuses[step.status.value] += 1
    ours_ms, theirs_ms = np.array(ours) / 1e6, np.array(theirs) / 1e6
    print(
        f"{len(times)} cycles at {1 / ctrl.dt:g} Hz ({args.duration:g} s session), per cycle in ms:"
    )
    print(f"{'':24s} {'median':>8s} {'p99':>8s} {'max':>8s}")
    for name, t in (("boomplan TipController", ours_ms), ("pink solve_ik", theirs_ms)):
        print(f"{name:24s} {np.median(t):8.4f} {np.percentile(t, 99):8.4f} {t.max():8.4f}")
    print(f"median ratio ours / pink: {np.median(ours_ms) / np.median(theirs_ms):.2f}")
    moving = len(times) - statuses["idle"]
    print("statuses:", dict(statuses))
    print(f"fallback (accel_limited): {statuses['accel_limited'] / moving:.1%} of moving cycles")
    print(f"load average at the end: {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
