"""Command traces in, joint trajectories out: replaying a recorded joystick session.

* :func:`read_command_trace`: a CSV with a header ``t, vx, vy, vz`` (s, m/s, world
  frame), one command per row, times strictly increasing.
* :func:`replay`: runs a :class:`~boomplan.control.TipController` over the trace at
  its own rate, holding each command until the next one's time (zero-order hold).
* :class:`ControlTrace`: the cycles' results as arrays; :meth:`ControlTrace.write_csv`
  (time in s, angles in rad, velocities in rad/s) and
  :meth:`ControlTrace.joint_trajectory_dict` with the field names of ROS 2's
  ``trajectory_msgs/msg/JointTrajectory`` (``joint_names``, ``points`` with
  ``positions``, ``velocities``, ``accelerations``, ``time_from_start``
  ``{sec, nanosec}``).

Files are written atomically: a temporary file in the same folder, renamed over
the target, so that a reader never sees half a file.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from boomplan.control.controller import ControlStep, TipController
from boomplan.errors import InvalidInputError
from boomplan.io import atomic_write_text as write_text_atomic

__all__ = ["ControlTrace", "read_command_trace", "replay"]

_COLUMNS = ("t", "vx", "vy", "vz")


def read_command_trace(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Times (s, shape (N,)) and tip-velocity commands (m/s, (N, 3)) from a CSV file.

    Raises:
        InvalidInputError: naming the file and line of a missing column, a bad
            number or a time that does not increase.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as error:
        raise InvalidInputError(f"cannot read the command trace {path}: {error}") from None
    rows = csv.reader(io.StringIO(text))
    header = [h.strip().lower() for h in next(rows, [])]
    missing = [c for c in _COLUMNS if c not in header]
    if missing:
        raise InvalidInputError(
            f"{path}: line 1: the header must name the columns t, vx, vy, vz; "
            f"missing {', '.join(missing)}"
        )
    index = [header.index(c) for c in _COLUMNS]
    data: list[list[float]] = []
    for line, row in enumerate(rows, start=2):
        if not row or all(not cell.strip() for cell in row):
            continue
        try:
            values = [float(row[i]) for i in index]
        except (IndexError, ValueError):
            raise InvalidInputError(
                f"{path}: line {line}: expected numbers t, vx, vy, vz, got {row!r:.80}"
            ) from None
        if not all(math.isfinite(v) for v in values):
            raise InvalidInputError(f"{path}: line {line}: numbers must be finite, got {row!r:.80}")
        if data and values[0] <= data[-1][0]:
            raise InvalidInputError(f"{path}: line {line}: time {values[0]} s does not increase")
        data.append(values)
    if not data:
        raise InvalidInputError(f"{path}: the command trace has no rows")
    array = np.array(data)
    if array[0, 0] < 0:
        raise InvalidInputError(f"{path}: line 2: time {array[0, 0]} s is negative")
    return array[:, 0], array[:, 1:]


@dataclass
class ControlTrace:
    """A replayed session: row 0 is the start (at rest), row k the end of cycle k.

    Attributes:
        joint_names: Joints, in ``q`` order.
        time: s, (N+1,).
        q: rad, (N+1, nq). velocity: rad/s. acceleration: rad/s².
        tip_velocity, command: m/s, (N+1, 3) (row 0: zero).
        scale: (N+1,). flow: m³/s. move: (N+1,) ints. working: boom sections moving.
        status, reason: per cycle (row 0: 'start', '').
        events: (cycle, text) of every move start, threshold crossing and switch.
    """

    joint_names: tuple[str, ...]
    time: np.ndarray
    q: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    tip_velocity: np.ndarray
    command: np.ndarray
    scale: np.ndarray
    flow: np.ndarray
    move: np.ndarray
    status: list[str]
    reason: list[str]
    events: list[tuple[int, str]]

    def summary(self) -> dict[str, Any]:
        """Counts of the statuses, and the largest figures (for the command line and JSON)."""
        speeds = np.linalg.norm(self.tip_velocity, axis=1)
        return {
            "cycles": len(self.time) - 1,
            "duration_s": float(self.time[-1]),
            "moves": int(self.move.max(initial=0)),
            "status_counts": dict(Counter(self.status[1:])),
            "max_tip_speed_m_s": float(speeds.max(initial=0.0)),
            "max_flow_l_min": float(self.flow.max(initial=0.0) * 60e3),
            "events": len(self.events),
        }

    def joint_trajectory_dict(self) -> dict[str, Any]:
        """The trajectory with ``trajectory_msgs/msg/JointTrajectory``'s fields (SI, rad)."""
        points = []
        for k, t in enumerate(self.time):
            total = round(float(t) * 1e9)
            points.append(
                {
                    "positions": [float(x) for x in self.q[k]],
                    "velocities": [float(x) for x in self.velocity[k]],
                    "accelerations": [float(x) for x in self.acceleration[k]],
                    "effort": [],
                    "time_from_start": {
                        "sec": total // 1_000_000_000,
                        "nanosec": total % 1_000_000_000,
                    },
                }
            )
        return {
            "header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""},
            "joint_names": list(self.joint_names),
            "points": points,
        }

    def write_json(self, path: str | Path) -> None:
        """The JointTrajectory dict as JSON (atomic)."""
        write_text_atomic(path, json.dumps(self.joint_trajectory_dict()) + "\n")

    def write_csv(self, path: str | Path) -> None:
        """time_s, the joint angles (rad), velocities (rad/s), tip velocity, status (atomic)."""
        out = io.StringIO()
        writer = csv.writer(out, lineterminator="\n")
        names = self.joint_names
        writer.writerow(
            [
                "time_s",
                *[f"{n}_rad" for n in names],
                *[f"{n}_rad_s" for n in names],
                "tip_vx_m_s",
                "tip_vy_m_s",
                "tip_vz_m_s",
                "scale",
                "status",
            ]
        )
        for k, t in enumerate(self.time):
            writer.writerow(
                [
                    f"{t:.6f}",
                    *[repr(float(x)) for x in self.q[k]],
                    *[repr(float(x)) for x in self.velocity[k]],
                    *[repr(float(x)) for x in self.tip_velocity[k]],
                    repr(float(self.scale[k])),
                    self.status[k],
                ]
            )
        write_text_atomic(path, out.getvalue())


def replay(
    controller: TipController,
    times: np.ndarray,
    commands: np.ndarray,
    duration: float | None = None,
) -> ControlTrace:
    """Run ``controller`` over a command trace (zero-order hold) from its current state.

    Args:
        controller: A fresh controller (its time is the trace's t = 0).
        times: Command times, s, increasing. commands: m/s, (N, 3).
        duration: How long to run, s (default: the last command's time).
    """
    times, commands = np.asarray(times, dtype=float), np.asarray(commands, dtype=float)
    end = float(times[-1]) if duration is None else float(duration)
    cycles = round(end / controller.dt)
    nq = controller.boom.nq
    steps: list[ControlStep] = []
    q0 = controller.q
    j = -1
    zero = np.zeros(3)
    for k in range(cycles):
        t = k * controller.dt
        while j + 1 < len(times) and times[j + 1] <= t + 1e-12:
            j += 1
        steps.append(controller.step(commands[j] if j >= 0 else zero))

    def stack(values: list[np.ndarray], first: np.ndarray) -> np.ndarray:
        return np.vstack([first, *values]) if values else first[None, :]

    return ControlTrace(
        joint_names=controller.boom.joint_names,
        time=np.array([0.0, *[s.time for s in steps]]),
        q=stack([s.q for s in steps], q0),
        velocity=stack([s.velocity for s in steps], np.zeros(nq)),
        acceleration=stack([s.acceleration for s in steps], np.zeros(nq)),
        tip_velocity=stack([s.tip_velocity for s in steps], zero),
        command=stack([s.command for s in steps], zero),
        scale=np.array([0.0, *[s.scale for s in steps]]),
        flow=np.array([0.0, *[s.flow for s in steps]]),
        move=np.array([0, *[s.move for s in steps]]),
        status=["start", *[s.status.value for s in steps]],
        reason=["", *[s.reason for s in steps]],
        events=[(k + 1, e) for k, s in enumerate(steps) for e in s.events],
    )
