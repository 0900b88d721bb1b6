"""Time a plan: the fastest motion along its path within every joint's limits.

:func:`time_parameterize` turns a plan's waypoints into a motion a boom
controller can run:

1. The waypoints are joined into a :class:`~boomplan.timing.path.BlendedPath`
   (straight lines in joint space, smooth monotone blends: see that module for
   why), parameterised by the planned tip's arc length s, m. The path is cut at
   the corners of a polyline tip path: the tip cannot turn a corner without
   stopping, so each straight piece is timed from rest to rest.
2. **Without a jerk limit**: TOPP-RA (toppra, Pham & Pham 2018) gives the
   time-optimal ṡ(s) under |q̇_i| ≤ v_i and |q̈_i| ≤ a_i, with q̇ = q' ṡ and
   q̈ = q' s̈ + q'' ṡ². The grid holds the waypoints, the blends' ends and
   their quarter points, and toppra's interpolation scheme enforces the limits
   at both ends of every grid interval.
3. **With a jerk limit**: a jerk-limited rest-to-rest profile of s (ruckig),
   with bounds on ṡ, s̈, s⃛ chosen so that every joint's speed, acceleration and
   jerk stay within limits anywhere on the path (bounds on |q'|, |q''|, |q'''|
   from the path). Conservative: the whole piece moves at the pace its hardest
   blend allows.
4. **Check**: the motion is sampled densely (every grid interval at several
   points) with the exact derivatives; should a limit be exceeded between grid
   points, time is stretched uniformly by the smallest factor that restores it
   (speeds scale by 1/c, accelerations 1/c², jerks 1/c³; the path is unchanged).
"""

from __future__ import annotations

import itertools

import numpy as np

from boomplan.errors import BoomplanError, InvalidInputError
from boomplan.result import PlanResult
from boomplan.timing.limits import JointLimits, LimitSpec, resolve_limits
from boomplan.timing.path import BlendedPath, fit_blends
from boomplan.timing.profile import PathProfile
from boomplan.timing.reachability import controllable_profile
from boomplan.timing.trajectory import TimedSegment, TimedTrajectory
from boomplan.validation import positive_number

__all__ = ["TimingError", "time_parameterize"]

#: Limits are aimed at this fraction of their value, so that rounding stays inside.
LIMIT_MARGIN = 0.999

#: Samples per grid interval in the check of step 4.
CHECK_SAMPLES = 6


class TimingError(BoomplanError):
    """The timing itself failed (toppra or ruckig found no profile)."""


def time_parameterize(
    plan: PlanResult,
    *,
    v_max: LimitSpec = None,
    a_max: LimitSpec = None,
    j_max: LimitSpec = None,
    tip_speed_max: float | None = None,
    engine: str = "reachability",
) -> TimedTrajectory:
    """The time-optimal (or, with ``j_max``, jerk-limited) motion along a plan.

    Args:
        plan: A plan; one that stopped early is timed up to where it stopped
            (the trajectory's ``message`` says so).
        v_max: Joint speed limits, rad/s (default: the URDF's ``velocity=``).
        a_max: Joint acceleration limits, rad/s² (default: ``boom.acceleration_limits``).
        j_max: Joint jerk limits, rad/s³; None: no jerk limit (TOPP-RA).
        tip_speed_max: Largest tip speed along the path, m/s (None: no limit).
        engine: ``"reachability"`` (the default: TOPP-RA vectorised for box
            limits, :mod:`boomplan.timing.reachability`) or ``"toppra"`` (the
            same problem through toppra's own solver, about 10× slower).
        Each limit is one number, one per joint, or ``{joint: value}``.

    Returns:
        A :class:`TimedTrajectory` that starts and ends at rest.

    Raises:
        InvalidInputError: a limit ≤ 0, NaN or of the wrong length (naming the
            joint), fewer than two waypoints, or not a plan.
        TimingError: toppra or ruckig found no profile (not expected).
    """
    if not isinstance(plan, PlanResult):
        raise InvalidInputError(f"time_parameterize needs a PlanResult, got {type(plan).__name__}")
    limits = resolve_limits(plan.boom, v_max, a_max, j_max)
    if not isinstance(engine, str) or engine not in ("reachability", "toppra"):
        raise InvalidInputError(f"engine must be 'reachability' or 'toppra', got {engine!r}")
    tip_cap = None if tip_speed_max is None else positive_number("tip_speed_max", tip_speed_max)
    m = plan.completed_steps
    if m < 1:
        raise InvalidInputError(
            f"a timing needs at least two waypoints; the plan has 1 ({plan.status}: {plan.message})"
        )
    s_all = plan.path.distance[: m + 1]
    cuts = sorted({0, m, *(c for c in plan.path.corners if 0 < c < m)})

    def piece(a: int, b: int) -> BlendedPath:
        return fit_blends(
            s_all[a : b + 1], plan.q[a : b + 1], plan.tip[a : b + 1], plan.boom.tip_position
        )

    if limits.jerk is not None:
        cuts = sorted({*cuts, *_hard_waypoints(cuts, piece, limits)})
    segments = []
    offset = 0.0
    for a, b in itertools.pairwise(cuts):
        path = piece(a, b)
        profile, peaks = _profile(path, limits, tip_cap, engine)
        checked = None if peaks is None else (path, profile, peaks)
        segments.append(TimedSegment(path, profile, offset, a, _checked=checked))
        offset += profile.duration
    message = (
        "the whole plan is timed"
        if plan.ok
        else f"timed up to waypoint {m} of {plan.n_targets}, where the plan stopped "
        f"({plan.status}: {plan.message})"
    )
    return TimedTrajectory(
        boom=plan.boom,
        segments=tuple(segments),
        limits=limits,
        tip_speed_max=tip_cap,
        complete=plan.ok,
        message=message,
        plan_method=plan.method,
    )


def _profile(
    path: BlendedPath, limits: JointLimits, tip_cap: float | None, engine: str
) -> tuple[PathProfile, tuple[np.ndarray, ...] | None]:
    """The timing of one rest-to-rest piece, checked and stretched if need be.

    Also returns the check's peaks of the joints' derivatives (see :func:`_excess`)
    when they are those of the returned profile (None once it is stretched).
    """
    if limits.jerk is None and engine == "toppra":
        profile = _topp(path, limits, tip_cap)
    elif limits.jerk is None:
        grid = _grid(path)
        d1, d2 = path.derivatives(grid, (1, 2))
        sd = controllable_profile(
            d1,
            d2,
            grid,
            LIMIT_MARGIN * limits.velocity,
            LIMIT_MARGIN * limits.acceleration,
            None if tip_cap is None else LIMIT_MARGIN * tip_cap,
        )
        profile = PathProfile.from_topp(grid, sd)
    else:
        profile = _jerk_limited(path, limits, tip_cap)
    factor, peaks = _excess(path, profile, limits)
    if factor > 1.0:
        return profile.scaled(factor * (1.0 + 1e-9)), None
    return profile, peaks


#: A jerk-limited piece stops at a waypoint whose blend alone would hold it below this
#: fraction of the median waypoint's pace (a joint switching off and another on).
HARD_BLEND_FRACTION = 0.3


def _hard_waypoints(cuts: list[int], piece, limits: JointLimits) -> list[int]:
    """Waypoints where a jerk-limited motion is better off stopping.

    The jerk-limited profile holds one pace over a rest-to-rest piece, set by its
    hardest blend (d²q/ds² and d³q/ds³ grow as 1/b and 1/b²). Where one blend would
    slow the whole piece below :data:`HARD_BLEND_FRACTION` of the median blend's
    pace, stopping there costs less: the path then passes that waypoint exactly, at rest.
    """
    assert limits.jerk is not None
    out: list[int] = []
    for a, b in itertools.pairwise(cuts):
        path = piece(a, b)
        if len(path.jumps) < 3:
            continue
        width = path.half_width[:, None]
        second = np.abs(path.jumps) * 0.75 / width  # each blend's peak second and third derivative
        third = np.abs(path.jumps) * 1.5 / width**2
        with np.errstate(divide="ignore"):
            pace = np.minimum(
                np.min(np.sqrt(limits.acceleration / (2.0 * second)), axis=1),
                np.min(np.cbrt(limits.jerk / (4.0 * third)), axis=1),
            )
        slow = np.flatnonzero(pace < HARD_BLEND_FRACTION * np.median(pace))
        out.extend(int(a + 1 + k) for k in slow)
    return out


def _grid(path: BlendedPath) -> np.ndarray:
    """Waypoints, blend ends and the blends' quarter points."""
    b = path.half_width
    inner = path.s[1:-1]
    points = [path.s, inner - b, inner - 0.5 * b, inner + 0.5 * b, inner + b]
    grid = np.unique(np.concatenate(points))
    # Drop points closer than a micrometre (equal blend ends of neighbouring waypoints).
    keep = np.concatenate([[True], np.diff(grid) > 1e-6])
    keep[-1] = True
    grid = grid[keep]
    if len(grid) >= 2 and grid[-1] - grid[-2] <= 1e-6:
        grid = np.delete(grid, -2)
    return grid


class _WithArc(BlendedPath):
    """The path with s itself as one more coordinate, to bound the tip's speed along it."""

    def __init__(self, path: BlendedPath) -> None:
        self.__dict__.update(path.__dict__)

    @property
    def dof(self) -> int:
        return int(self.q.shape[1]) + 1

    def _evaluate(self, ss: np.ndarray, order: int) -> np.ndarray:
        out = super()._evaluate(ss, order)
        extra = np.clip(ss, self.s[0], self.s[-1]) if order == 0 else np.full(len(ss), order == 1)
        return np.column_stack([out, np.asarray(extra, dtype=float)])


def _topp(path: BlendedPath, limits: JointLimits, tip_cap: float | None) -> PathProfile:
    import toppra
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    v = LIMIT_MARGIN * limits.velocity
    a = LIMIT_MARGIN * limits.acceleration
    geometric: BlendedPath = path
    if tip_cap is not None:
        geometric = _WithArc(path)
        v = np.append(v, LIMIT_MARGIN * tip_cap)
        a = np.append(a, 1e12)  # no bound on the path acceleration itself
    grid = _grid(path)
    instance = algo.TOPPRA(
        [
            constraint.JointVelocityConstraint(np.column_stack([-v, v])),
            constraint.JointAccelerationConstraint(
                np.column_stack([-a, a]), toppra.constraint.DiscretizationType.Interpolation
            ),
        ],
        geometric,
        gridpoints=grid,
        solver_wrapper="seidel",
    )
    _sdd, sd, _v, _k = instance.compute_parameterization(0.0, 0.0, return_data=True)
    if sd is None or not np.all(np.isfinite(sd)):
        raise TimingError(
            f"TOPP-RA found no timing for the path from s = {path.s[0]:.3f} m to {path.s[-1]:.3f} m"
        )
    sd = np.asarray(sd, dtype=float)
    sd[0] = sd[-1] = 0.0
    return PathProfile.from_topp(grid, sd)


def _jerk_limited(path: BlendedPath, limits: JointLimits, tip_cap: float | None) -> PathProfile:
    """A ruckig rest-to-rest profile of s whose bounds hold every joint within its limits.

    With p1, p2, p3 the largest |q'|, |q''|, |q'''| of a joint on the path:
    |q̇| ≤ p1 V, |q̈| ≤ p1 A + p2 V², |q⃛| ≤ p1 J + 3 p2 V A + p3 V³. For a trial
    of V (a fraction of the speed-limited one) the largest A and J follow; the
    trial with the shortest ruckig profile is kept.
    """
    from ruckig import InputParameter, Result, Ruckig, Trajectory

    assert limits.jerk is not None
    p1, p2, p3 = path.bounds()
    v, a, j = (LIMIT_MARGIN * x for x in (limits.velocity, limits.acceleration, limits.jerk))
    tiny = 1e-12
    moving = p1 > tiny
    v_cap = float(np.min(v[moving] / p1[moving])) if moving.any() else 1.0
    if tip_cap is not None:
        v_cap = min(v_cap, tip_cap)
    length = path.tip_arc()
    best: PathProfile | None = None
    for fraction in np.geomspace(1.0, 1e-3, 40):
        V = v_cap * fraction
        room_a = a - p2 * V**2
        if np.any(room_a <= 0):
            continue
        A = float(np.min(np.where(moving, room_a / np.maximum(p1, tiny), np.inf)))
        room_j = j - 3.0 * p2 * V * A - p3 * V**3
        if np.any(room_j <= 0):
            A *= 0.5
            room_j = j - 3.0 * p2 * V * A - p3 * V**3
            if np.any(room_j <= 0):
                continue
        J = float(np.min(np.where(moving, room_j / np.maximum(p1, tiny), np.inf)))
        if not (np.isfinite(A) and np.isfinite(J)):
            A, J = min(A, 1e6), min(J, 1e6)
        inp = InputParameter(1)
        inp.current_position, inp.target_position = [0.0], [length]
        inp.current_velocity = inp.current_acceleration = [0.0]
        inp.target_velocity = inp.target_acceleration = [0.0]
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = [V], [A], [J]
        trajectory = Trajectory(1)
        if Ruckig(1).calculate(inp, trajectory) not in (Result.Working, Result.Finished):
            continue
        if best is None or trajectory.duration < best.duration:
            best = _from_ruckig(trajectory, float(path.s[0]))
    if best is None:
        raise TimingError(
            f"ruckig found no jerk-limited timing for the path from s = {path.s[0]:.3f} m"
        )
    return best


def _from_ruckig(trajectory, s0: float) -> PathProfile:
    """The seven phases of a one-axis ruckig profile as a :class:`PathProfile`."""
    profile = trajectory.profiles[0][0]
    durations = np.asarray(profile.t, dtype=float)
    keep = durations > 0
    t = np.concatenate([[0.0], np.cumsum(durations[keep])])
    s = s0 + np.asarray(profile.p, dtype=float)[np.concatenate([[True], keep])]
    sd = np.asarray(profile.v, dtype=float)[np.concatenate([[True], keep])]
    sdd = np.asarray(profile.a, dtype=float)[:-1][keep]
    jerk = np.asarray(profile.j, dtype=float)[keep]
    return PathProfile(t, s, sd, sdd, jerk)


def check_times(profile: PathProfile, waypoints: int) -> np.ndarray:
    """Where a profile is checked: every piece at several points, and uniform points."""
    fractions = np.linspace(0.0, 1.0, CHECK_SAMPLES + 1)
    times = (profile.t[:-1, None] + np.diff(profile.t)[:, None] * fractions[None, :]).ravel()
    # A ruckig profile has few pieces: the uniform points cover the path between them.
    uniform = np.linspace(0.0, profile.duration, 4 * CHECK_SAMPLES * waypoints + 1)
    return np.concatenate([times, uniform])


def _excess(
    path: BlendedPath, profile: PathProfile, limits: JointLimits
) -> tuple[float, tuple[np.ndarray, ...]]:
    """Smallest time stretch c ≥ 1 that keeps every sampled joint within its limits.

    Also returns the sampled peaks of |q̇|, |q̈| (and, jerk-limited, |q⃛|) of each
    joint, rad/s…: c is max(1, max |q̇|/v, √(max |q̈|/a), ∛(max |q⃛|/j)).
    """
    s, sd, sdd, sddd = profile.evaluate(check_times(profile, len(path.s)))
    orders = (1, 2) if limits.jerk is None else (1, 2, 3)
    d1, d2, *d3 = path.derivatives(s, orders)
    qd = d1 * sd[:, None]
    qdd = d1 * sdd[:, None] + d2 * (sd**2)[:, None]
    peaks = [np.abs(qd).max(axis=0), np.abs(qdd).max(axis=0)]
    # Dividing the peaks by a limit > 0 is monotone: the same maxima as of |q̇|/v.
    factor = max(1.0, float(np.max(peaks[0] / limits.velocity)))
    factor = max(factor, float(np.sqrt(np.max(peaks[1] / limits.acceleration))))
    if limits.jerk is not None:
        qddd = d1 * sddd[:, None] + 3.0 * d2 * (sd * sdd)[:, None] + d3[0] * (sd**3)[:, None]
        peaks.append(np.abs(qddd).max(axis=0))
        factor = max(factor, float(np.cbrt(np.max(peaks[2] / limits.jerk))))
    return factor, tuple(peaks)
