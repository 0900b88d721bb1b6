"""Writing a timed trajectory out: a JointTrajectory dict, CSV, a rosbag2.

* :func:`joint_trajectory_dict`: the fields of ``trajectory_msgs/msg/JointTrajectory``
  (``header``, ``joint_names``, ``points`` with ``positions``, ``velocities``,
  ``accelerations``, ``effort`` and ``time_from_start`` as ``{sec, nanosec}``),
  plain lists and numbers, ready for JSON.
* :func:`joint_trajectory_message`: that dict as a real ROS 2 message of a
  ``rosbags`` typestore (the ``boomplan[ros]`` extra), e.g. to serialise it.
* :func:`write_rosbag`: a rosbag2 (sqlite3, format 9) with the message on one topic.

Files are written atomically: into a temporary name in the same folder, then
renamed over the target, so a reader never sees half a file.
"""

from __future__ import annotations

import contextlib
import csv
import io
import os
import shutil
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from boomplan.errors import BoomplanError, InvalidInputError
from boomplan.validation import file_path

if TYPE_CHECKING:
    from boomplan.timing.trajectory import Samples, TimedTrajectory

__all__ = [
    "joint_trajectory_dict",
    "joint_trajectory_message",
    "write_csv",
    "write_rosbag",
    "write_text_atomic",
]

#: The typestore of the messages boomplan writes (ROS 2 Humble's definitions).
ROS_DISTRIBUTION = "ROS2_HUMBLE"


def _points(trajectory: TimedTrajectory, rate_hz: float | None) -> Samples:
    return trajectory._breakpoints() if rate_hz is None else trajectory.sample(rate_hz)


def _duration(seconds: float) -> dict[str, int]:
    total = round(float(seconds) * 1e9)
    return {"sec": total // 1_000_000_000, "nanosec": total % 1_000_000_000}


def joint_trajectory_dict(
    trajectory: TimedTrajectory, rate_hz: float | None = None
) -> dict[str, Any]:
    """The trajectory as a dict with ``trajectory_msgs/msg/JointTrajectory``'s fields."""
    samples = _points(trajectory, rate_hz)
    points = [
        {
            "positions": samples.q[k].tolist(),
            "velocities": samples.qd[k].tolist(),
            "accelerations": samples.qdd[k].tolist(),
            "effort": [],
            "time_from_start": _duration(samples.t[k]),
        }
        for k in range(len(samples.t))
    ]
    return {
        "header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""},
        "joint_names": list(trajectory.joint_names),
        "points": points,
    }


def _typestore() -> Any:
    try:
        from rosbags.typesys import Stores, get_typestore
    except ImportError:
        raise BoomplanError(
            "writing ROS 2 messages needs rosbags: pip install 'boomplan[ros]'"
        ) from None
    return get_typestore(getattr(Stores, ROS_DISTRIBUTION))


def joint_trajectory_message(data: dict[str, Any], typestore: Any = None) -> Any:
    """A ``trajectory_msgs/msg/JointTrajectory`` of ``typestore`` (default: ROS 2 Humble's)."""
    store = _typestore() if typestore is None else typestore
    types = store.types
    header_type = types["std_msgs/msg/Header"]
    time_type = types["builtin_interfaces/msg/Time"]
    duration_type = types["builtin_interfaces/msg/Duration"]
    point_type = types["trajectory_msgs/msg/JointTrajectoryPoint"]
    head = data.get("header", {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""})

    def array(values: Any) -> np.ndarray:
        return np.asarray(values, dtype=np.float64)

    points = [
        point_type(
            positions=array(p["positions"]),
            velocities=array(p.get("velocities", [])),
            accelerations=array(p.get("accelerations", [])),
            effort=array(p.get("effort", [])),
            time_from_start=duration_type(**p["time_from_start"]),
        )
        for p in data["points"]
    ]
    return types["trajectory_msgs/msg/JointTrajectory"](
        header=header_type(stamp=time_type(**head["stamp"]), frame_id=head["frame_id"]),
        joint_names=list(data["joint_names"]),
        points=points,
    )


def write_text_atomic(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary file in the same folder and a rename."""
    target = Path(path)
    try:
        handle, temporary = tempfile.mkstemp(
            dir=target.parent if str(target.parent) else ".", prefix=f".{target.name}."
        )
        try:
            with os.fdopen(handle, "w", newline="") as out:
                out.write(text)
            os.replace(temporary, target)
        except BaseException:
            with contextlib.suppress(OSError):
                os.unlink(temporary)
            raise
    except OSError as error:
        raise InvalidInputError(f"cannot write {target}: {error.strerror}") from None
    return target


def write_csv(trajectory: TimedTrajectory, path: str | Path, rate_hz: float | None = None) -> Path:
    """CSV: ``t`` (s), then ``<joint>`` (rad), ``<joint>_vel`` (rad/s), ``<joint>_acc`` (rad/s²)."""
    path = file_path("path", path)
    samples = _points(trajectory, rate_hz)
    names = trajectory.joint_names
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["t", *names, *(f"{n}_vel" for n in names), *(f"{n}_acc" for n in names)])
    for k in range(len(samples.t)):
        row = [samples.t[k], *samples.q[k], *samples.qd[k], *samples.qdd[k]]
        writer.writerow([f"{v:.12g}" for v in row])
    return write_text_atomic(path, buffer.getvalue())


def write_rosbag(
    trajectory: TimedTrajectory,
    path: str | Path,
    topic: str = "/joint_trajectory",
    rate_hz: float | None = None,
) -> Path:
    """Write a rosbag2 folder at ``path`` with one JointTrajectory message on ``topic``.

    Raises:
        InvalidInputError: ``path`` exists already, or cannot be written.
        BoomplanError: rosbags is not installed (``pip install 'boomplan[ros]'``).
    """
    store = _typestore()
    from rosbags.rosbag2 import Writer

    target = Path(path)
    if target.exists():
        raise InvalidInputError(f"cannot write the rosbag {target}: it exists already")
    message = joint_trajectory_message(joint_trajectory_dict(trajectory, rate_hz), store)
    msgtype = "trajectory_msgs/msg/JointTrajectory"
    try:
        staging = Path(tempfile.mkdtemp(dir=target.parent, prefix=f".{target.name}."))
    except OSError as error:
        raise InvalidInputError(f"cannot write {target}: {error.strerror}") from None
    bag = staging / "bag"
    try:
        with Writer(bag, version=9) as writer:
            connection = writer.add_connection(topic, msgtype, typestore=store)
            writer.write(connection, 0, store.serialize_cdr(message, msgtype))
        os.replace(bag, target)
    except OSError as error:
        raise InvalidInputError(f"cannot write {target}: {error.strerror}") from None
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return target
