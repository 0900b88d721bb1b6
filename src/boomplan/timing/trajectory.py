"""A timed joint trajectory: what a boom controller runs.

A :class:`TimedTrajectory` is continuous: the plan's path (a
:class:`~boomplan.timing.path.BlendedPath` per straight piece of the tip path)
and, for each piece, the path position over time (a
:class:`~boomplan.timing.profile.PathProfile`). ``t``, ``q``, ``qd`` and ``qdd``
are its values at the profile's breakpoints (the TOPP-RA grid: the waypoints,
the blends' ends and quarter points); :meth:`TimedTrajectory.sample` evaluates
it at any rate. Units: s, rad, rad/s, rad/s², rad/s³.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from boomplan.timing.limits import JointLimits
from boomplan.timing.path import BlendedPath
from boomplan.timing.profile import PathProfile
from boomplan.validation import finite_array, positive_number

if TYPE_CHECKING:
    from boomplan.model.boom import BoomModel

__all__ = ["Samples", "TimedSegment", "TimedTrajectory"]


@dataclass(frozen=True)
class TimedSegment:
    """One rest-to-rest piece: its path, its profile, when it starts (s), its first waypoint."""

    path: BlendedPath
    profile: PathProfile
    start_time: float
    first_waypoint: int

    @property
    def end_time(self) -> float:
        return self.start_time + self.profile.duration


@dataclass(frozen=True)
class Samples:
    """The trajectory at given instants.

    Attributes:
        t: Times from the start, s, (K,). s: Path position (planned tip arc length), m.
        q, qd, qdd, qddd: Joint angle, speed, acceleration, jerk, rad…, (K, n).
    """

    t: np.ndarray
    s: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    qddd: np.ndarray


@dataclass(frozen=True)
class TimedTrajectory:
    """A plan timed within joint limits (see :func:`boomplan.time_parameterize`).

    Attributes:
        boom: The boom. segments: Rest-to-rest pieces, in order.
        limits: The joint limits it was timed within. tip_speed_max: m/s or None.
        complete: False when the plan stopped early (then only its planned part is timed).
        message: Says whether the whole plan is timed, or up to where.
        plan_method: The plan's method key.
    """

    boom: BoomModel
    segments: tuple[TimedSegment, ...]
    limits: JointLimits
    tip_speed_max: float | None
    complete: bool
    message: str
    plan_method: str = ""
    _knots: Samples | None = field(default=None, repr=False, compare=False)

    # ----------------------------------------------------------------- basics
    @property
    def joint_names(self) -> tuple[str, ...]:
        return self.boom.joint_names

    @property
    def duration(self) -> float:
        """Total motion time, s."""
        return float(self.segments[-1].end_time)

    @property
    def waypoints(self) -> np.ndarray:
        """The plan's joint waypoints this trajectory follows, rad, (M+1, n)."""
        parts = [self.segments[0].path.q] + [seg.path.q[1:] for seg in self.segments[1:]]
        return np.vstack(parts)

    @property
    def waypoint_times(self) -> np.ndarray:
        """The instant the path parameter passes each waypoint, s, (M+1,)."""
        times = [np.array([0.0])]
        for seg in self.segments:
            prof = seg.profile
            # s(t) is monotone: invert it on the profile's breakpoints, then refine.
            times.append(seg.start_time + _invert(prof, seg.path.s[1:]))
        return np.concatenate(times)

    def _breakpoints(self) -> Samples:
        if self._knots is None:
            t = np.unique(np.concatenate([seg.start_time + seg.profile.t for seg in self.segments]))
            object.__setattr__(self, "_knots", self.at(t))
        assert self._knots is not None
        return self._knots

    @property
    def t(self) -> np.ndarray:
        """Times of the breakpoints, s."""
        return self._breakpoints().t

    @property
    def q(self) -> np.ndarray:
        """Joint angles at the breakpoints, rad, (K, n)."""
        return self._breakpoints().q

    @property
    def qd(self) -> np.ndarray:
        """Joint speeds at the breakpoints, rad/s, (K, n)."""
        return self._breakpoints().qd

    @property
    def qdd(self) -> np.ndarray:
        """Joint accelerations at the breakpoints, rad/s², (K, n)."""
        return self._breakpoints().qdd

    # ------------------------------------------------------------- evaluation
    def at(self, times: np.ndarray | list[float]) -> Samples:
        """The trajectory at ``times`` (s from the start; clipped to [0, duration])."""
        tt = np.clip(finite_array("times", times).reshape(-1), 0.0, self.duration)
        n = self.boom.nq
        out = [np.empty((len(tt), n)) for _ in range(4)]
        s_out = np.empty(len(tt))
        ends = np.array([seg.end_time for seg in self.segments])
        which = np.minimum(np.searchsorted(ends, tt, side="left"), len(self.segments) - 1)
        for k, seg in enumerate(self.segments):
            sel = which == k
            if not sel.any():
                continue
            s, sd, sdd, sddd = seg.profile.evaluate(tt[sel] - seg.start_time)
            d1, d2, d3 = seg.path(s, 1), seg.path(s, 2), seg.path(s, 3)
            s_out[sel] = s
            out[0][sel] = seg.path(s, 0)
            out[1][sel] = d1 * sd[:, None]
            out[2][sel] = d1 * sdd[:, None] + d2 * (sd**2)[:, None]
            out[3][sel] = d1 * sddd[:, None] + 3 * d2 * (sd * sdd)[:, None] + d3 * (sd**3)[:, None]
        return Samples(tt, s_out, *out)

    def sample(self, rate_hz: float) -> Samples:
        """Uniform samples at ``rate_hz`` from 0 to the end (the end included)."""
        rate = positive_number("rate_hz", rate_hz, "Hz")
        count = int(np.floor(self.duration * rate + 1e-9))
        times = np.arange(count + 1) / rate
        if times[-1] < self.duration - 1e-12:
            times = np.append(times, self.duration)
        return self.at(times)

    # ---------------------------------------------------------------- export
    def to_joint_trajectory(self, rate_hz: float | None = None) -> dict[str, Any]:
        """A dict with the fields of ``trajectory_msgs/msg/JointTrajectory``.

        Points at the breakpoints (or at ``rate_hz``), each with ``positions``,
        ``velocities``, ``accelerations`` (rad, rad/s, rad/s²), empty ``effort``
        and ``time_from_start`` as ``{"sec", "nanosec"}``.
        """
        from boomplan.timing.export import joint_trajectory_dict

        return joint_trajectory_dict(self, rate_hz)

    def to_csv(self, path: str | Path, rate_hz: float | None = None) -> Path:
        """Write ``t`` (s) and each joint's angle, speed and acceleration (rad…) as CSV."""
        from boomplan.timing.export import write_csv

        return write_csv(self, path, rate_hz)

    def write_rosbag(
        self, path: str | Path, topic: str = "/joint_trajectory", rate_hz: float | None = None
    ) -> Path:
        """Write a rosbag2 holding one JointTrajectory message (needs ``boomplan[ros]``)."""
        from boomplan.timing.export import write_rosbag

        return write_rosbag(self, path, topic=topic, rate_hz=rate_hz)

    def summary(self) -> dict[str, Any]:
        """JSON-ready facts (no arrays)."""
        return {
            "duration_s": self.duration,
            "complete": self.complete,
            "message": self.message,
            "segments": len(self.segments),
            "limits": self.limits.as_dict(),
            "tip_speed_max_m_s": self.tip_speed_max,
        }


def _invert(profile: PathProfile, targets: np.ndarray) -> np.ndarray:
    """Times at which s(t) = ``targets`` (bisection on the monotone s(t))."""
    lo = np.zeros(len(targets))
    hi = np.full(len(targets), profile.duration)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        s = profile.evaluate(mid)[0]
        below = s < targets
        lo = np.where(below, mid, lo)
        hi = np.where(below, hi, mid)
    return 0.5 * (lo + hi)
