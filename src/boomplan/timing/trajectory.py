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

from collections.abc import Sequence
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
    #: (path, profile, peaks of |q̇|, |q̈| (, |q⃛|) per joint at the profile's
    #: ``check_times``) as the timing's check found them, or None; evaluate_timed
    #: reuses the peaks while path and profile are still these very objects.
    _checked: tuple[BlendedPath, PathProfile, tuple[np.ndarray, ...]] | None = field(
        default=None, repr=False, compare=False
    )

    def _current_checked_peaks(self) -> tuple[np.ndarray, ...] | None:
        """The check's peaks (see ``_checked``) if they are this segment's, else None."""
        if self._checked is None:
            return None
        path, profile, peaks = self._checked
        return peaks if path is self.path and profile is self.profile else None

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
        for seg, sel in self._split(tt):
            s, values = _motion(seg, tt[sel] - seg.start_time, (0, 1, 2, 3))
            where = slice(None) if len(s) == len(tt) else sel  # one segment: all of them
            s_out[where] = s
            for array, value in zip(out, values, strict=True):
                array[where] = value
        return Samples(tt, s_out, *out)

    def _split(self, tt: np.ndarray) -> list[tuple[TimedSegment, np.ndarray]]:
        """The segments instants ``tt`` (in [0, duration]) fall in, with their masks."""
        ends = np.array([seg.end_time for seg in self.segments])
        which = np.minimum(np.searchsorted(ends, tt, side="left"), len(self.segments) - 1)
        pairs = [(seg, which == k) for k, seg in enumerate(self.segments)]
        return [(seg, sel) for seg, sel in pairs if sel.any()]

    def _peaks(self, times: np.ndarray, orders: Sequence[int]) -> list[np.ndarray]:
        """Largest |d^k q / dt^k| of each joint over ``times`` (s), for each k in ``orders``.

        The maxima of :meth:`at`'s ``qd``, ``qdd``, ``qddd`` (k = 1, 2, 3; rad/s…),
        the same values, without forming the other samples.
        """
        tt = np.clip(finite_array("times", times).reshape(-1), 0.0, self.duration)
        found = [np.zeros(self.boom.nq) for _ in orders]
        for seg, sel in self._split(tt):
            values = _motion(seg, tt[sel] - seg.start_time, orders)[1]
            found = [
                np.maximum(f, np.abs(v).max(axis=0)) for f, v in zip(found, values, strict=True)
            ]
        return found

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


def _motion(
    seg: TimedSegment, local: np.ndarray, orders: Sequence[int]
) -> tuple[np.ndarray, list[np.ndarray]]:
    """s (m) and the joints' k-th time derivatives (k in ``orders``, 0–3) at segment times.

    q̇ = q' ṡ, q̈ = q' s̈ + q'' ṡ², q⃛ = q' s⃛ + 3 q'' ṡ s̈ + q‴ ṡ³ (chain rule).
    """
    s, sd, sdd, sddd = seg.profile.evaluate(local)
    path_orders = sorted(({0} & set(orders)) | set(range(1, max(orders) + 1)))
    d = dict(zip(path_orders, seg.path.derivatives(s, path_orders), strict=True))
    values = []
    for order in orders:
        if order == 0:
            values.append(d[0])
        elif order == 1:
            values.append(d[1] * sd[:, None])
        elif order == 2:
            values.append(d[1] * sdd[:, None] + d[2] * (sd**2)[:, None])
        else:
            values.append(
                d[1] * sddd[:, None] + 3 * d[2] * (sd * sdd)[:, None] + d[3] * (sd**3)[:, None]
            )
    return s, values


def _invert(profile: PathProfile, targets: np.ndarray) -> np.ndarray:
    """Times at which s(t) = ``targets`` (bisection on the monotone s(t)).

    Sixty halvings at most; it stops early once an iteration changes nothing
    (every bracket is down to adjacent doubles), which is where it would stay
    (looked for from the 40th on: a bracket of the duration needs ~52 halvings
    to get there). Each step evaluates s(t) as :meth:`PathProfile.evaluate` does
    (the same operations, on coefficients gathered at once); its clip to
    [s_0, s_end] is left out where every target lies within (s_0, s_end], as
    it then changes no comparison with them.
    """
    t, last = profile.t, len(profile.sdd) - 1
    coefficients = np.stack([profile.s[:-1], profile.sd[:-1], 0.5 * profile.sdd])
    cubic = bool(profile.jerk.any())  # TOPP-RA's pieces have none: j τ³ / 6 adds zero
    s_first, s_end = profile.s[0], profile.s[-1]
    clip = not (len(targets) == 0 or (s_first < targets.min() and targets.max() <= s_end))
    lo = np.zeros(len(targets))
    hi = np.full(len(targets), profile.duration)
    for step in range(60):
        mid = 0.5 * (lo + hi)
        i = np.minimum(np.maximum(np.searchsorted(t, mid, side="right") - 1, 0), last)
        tau = mid - t.take(i)
        s0, v0, half_a = coefficients.take(i, axis=1)
        s = s0 + v0 * tau + half_a * tau**2
        if cubic:
            s = s + profile.jerk.take(i) * tau**3 / 6.0
        if clip:
            s = np.minimum(np.maximum(s, s_first), s_end)
        below = s < targets
        new_lo = np.where(below, mid, lo)
        new_hi = np.where(below, hi, mid)
        if step >= 40 and np.array_equal(new_lo, lo) and np.array_equal(new_hi, hi):
            break
        lo, hi = new_lo, new_hi
    return 0.5 * (lo + hi)
