"""Cartesian tip paths, cut into sub-trajectory targets.

The paper plans a path as a sequence of sub-trajectories (§5.3): each starts at
the current pose and ends at the next target point of the tip, 100 mm further
along the path. A :class:`TipPath` holds those target points in the world frame
(metres), starting with the start point itself.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from boomplan.errors import InvalidInputError
from boomplan.tolerances import MIN_SEGMENT, PATH_CUT_ROUNDING, PATH_REMAINDER
from boomplan.validation import finite_array, integer, positive_number

__all__ = ["DEFAULT_STEP", "TipPath", "line", "polyline"]

#: Default sub-trajectory length, m (the paper's 100 mm).
DEFAULT_STEP = 0.1

# MIN_SEGMENT (the shortest segment accepted, m), PATH_CUT_ROUNDING and
# PATH_REMAINDER: boomplan.tolerances.

#: Most sub-trajectories of a path (1 km at 10 mm): bounds memory and planning time.
MAX_SUB_TRAJECTORIES = 100_000


@dataclass(frozen=True)
class TipPath:
    """Target points of the tip along a path, world frame, m.

    Attributes:
        points: Array (N+1, 3): ``points[0]`` is the start, ``points[k]`` the
            target of sub-trajectory k (k = 1…N).
        corners: Indices into ``points`` of the polyline's vertices (start and
            end included), so that a corner is always a target.
    """

    points: np.ndarray
    corners: tuple[int, ...]

    def __post_init__(self) -> None:
        # Checked here too, for paths built directly rather than by line()/polyline().
        points = finite_array("path points", self.points)
        if points.ndim != 2 or points.shape[1] != 3 or len(points) == 0:
            raise InvalidInputError(
                f"path points must be an array (N+1, 3) of x, y, z in m, got shape {points.shape}"
            )
        steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
        if np.any(steps <= 0.0):
            k = int(np.flatnonzero(steps <= 0.0)[0]) + 1
            raise InvalidInputError(f"path sub-trajectory {k} has zero length (a repeated point)")
        try:
            corners = tuple(integer("path corner", c, 0) for c in self.corners)
        except TypeError:  # not iterable
            raise InvalidInputError(
                f"path corners must be point indices, got {self.corners!r:.80}"
            ) from None
        if any(not 0 <= c < len(points) for c in corners):
            raise InvalidInputError(f"path corners {corners} must index the {len(points)} points")
        points.flags.writeable = False
        object.__setattr__(self, "points", points)
        object.__setattr__(self, "corners", corners)

    def __getstate__(self) -> dict[str, Any]:
        """The fields only: the cached turns, lengths and distances (functools.
        cached_property, in the instance dict) are recomputed where they are read, so a
        path sent to a worker (plan_many) does not carry them."""
        return {"points": self.points, "corners": self.corners}

    def __setstate__(self, state: dict[str, Any]) -> None:
        # Unpickled arrays are writeable: the points (and so the caches built from them,
        # shared by every reader) stay read-only, as __post_init__ made them.
        points = np.asarray(state["points"], dtype=float)
        points.flags.writeable = False
        object.__setattr__(self, "points", points)
        object.__setattr__(self, "corners", tuple(state["corners"]))

    @property
    def start(self) -> np.ndarray:
        """The start point, m."""
        return self.points[0]

    @property
    def n_steps(self) -> int:
        """Number of sub-trajectories N."""
        return len(self.points) - 1

    @property
    def step_lengths(self) -> np.ndarray:
        """Length of each sub-trajectory, m, shape (N,) (read-only)."""
        return self._step_lengths

    @functools.cached_property
    def _step_lengths(self) -> np.ndarray:
        # Once per path, as distance and length: a plan reads them after every step.
        lengths = np.linalg.norm(np.diff(self.points, axis=0), axis=1)
        lengths.flags.writeable = False
        return lengths

    @property
    def length(self) -> float:
        """Total path length Z, m (the divisor of eq. (16))."""
        return self._length

    @functools.cached_property
    def _length(self) -> float:
        return float(self.step_lengths.sum())

    @property
    def distance(self) -> np.ndarray:
        """Path distance of every point from the start, m, shape (N+1,) (read-only)."""
        return self._distance

    @functools.cached_property
    def _distance(self) -> np.ndarray:
        # Once per path: a plan's progress callback reads it after every sub-trajectory.
        distance = np.concatenate([[0.0], np.cumsum(self.step_lengths)])
        distance.flags.writeable = False
        return distance

    def turn_at(self, corner: int) -> float:
        """Angle (rad, 0…π) by which the path turns at point ``corner``: between the
        directions of the sub-trajectories into and out of it (0 at the start and end)."""
        if not 0 < corner < self.n_steps:
            return 0.0
        return float(self._turns[corner])

    @functools.cached_property
    def _turns(self) -> np.ndarray:
        """The turn at every point, rad, shape (N+1,), computed once for the whole path (a
        planner asks at every vertex; a finely sampled curve has one per sub-trajectory)."""
        turns = np.zeros(len(self.points))
        if len(self.points) > 2:
            steps = np.diff(self.points, axis=0)
            into, out = steps[:-1], steps[1:]
            scale = np.linalg.norm(into, axis=1) * np.linalg.norm(out, axis=1)
            dot = np.einsum("ij,ij->i", into, out)
            cosine = np.divide(dot, scale, out=np.ones_like(dot), where=scale > 0.0)
            turns[1:-1] = np.arccos(np.clip(cosine, -1.0, 1.0))
        return turns

    def turning_corners(self, min_turn: float) -> tuple[int, ...]:
        """The inner vertices (indices into ``points``) where the path turns by more
        than ``min_turn`` rad; none on a straight line."""
        return tuple(c for c in self.corners if self.turn_at(c) > min_turn)

    def truncated(self, n_steps: int) -> TipPath:
        """The first ``n_steps`` sub-trajectories of this path."""
        n = max(0, min(n_steps, self.n_steps))
        return TipPath(self.points[: n + 1].copy(), tuple(c for c in self.corners if c <= n))


def _as_point(value: Sequence[float] | np.ndarray, what: str) -> np.ndarray:
    arr = finite_array(what, value)
    if arr.shape != (3,):
        raise InvalidInputError(f"{what} must be 3 numbers (x, y, z in m), got shape {arr.shape}")
    return arr


def _check_step(step: float) -> float:
    return positive_number("path step", step, "m")


def polyline(points: Sequence[Sequence[float]] | np.ndarray, step: float = DEFAULT_STEP) -> TipPath:
    """A path through ``points`` (world frame, m), cut into pieces of ``step`` m.

    Each segment is cut into equal pieces of ``step``; the last piece of a
    segment may be shorter. Every vertex is a target.

    Raises:
        InvalidInputError: fewer than two points, a non-finite coordinate, a
            zero-length segment or a non-positive step.
    """
    step = _check_step(step)
    try:
        vertices = [_as_point(p, f"point {i}") for i, p in enumerate(points)]
    except TypeError:  # not iterable
        raise InvalidInputError(
            f"points must be a sequence of (x, y, z) in m, got {points!r:.80}"
        ) from None
    if len(vertices) < 2:
        raise InvalidInputError("a path needs at least two points")
    total = sum(float(np.linalg.norm(b - a)) for a, b in itertools.pairwise(vertices))
    if total / step > MAX_SUB_TRAJECTORIES:
        raise InvalidInputError(
            f"a {total:.6g} m path in steps of {step:g} m has more than {MAX_SUB_TRAJECTORIES} "
            "sub-trajectories; use a longer step"
        )
    targets = [vertices[0][np.newaxis]]  # blocks of rows: the start, then each segment's
    corners = [0]
    count = 1
    for i, (a, b) in enumerate(itertools.pairwise(vertices)):
        length = float(np.linalg.norm(b - a))
        if length < MIN_SEGMENT:
            size = "zero length" if length == 0.0 else f"a length of {length:.3g} m"
            raise InvalidInputError(
                f"path segment {i} (point {i} to {i + 1}) has {size}, below the shortest "
                f"segment of {MIN_SEGMENT:g} m; drop the repeated point"
            )
        pieces = int(np.floor(length / step + PATH_CUT_ROUNDING))
        distances = step * np.arange(1, pieces + 1, dtype=float)
        if length - pieces * step > PATH_REMAINDER * max(1.0, length):
            distances = np.append(distances, length)
        distances[-1] = length  # end exactly on the vertex
        direction = (b - a) / length
        # Row k is a + d_k · direction, as one row at a time (the same products and sums).
        targets.append(a + np.multiply.outer(distances, direction))
        count += len(distances)
        corners.append(count - 1)
    return TipPath(np.concatenate(targets), tuple(corners))


def line(
    start: Sequence[float] | np.ndarray,
    delta: Sequence[float] | np.ndarray,
    step: float = DEFAULT_STEP,
) -> TipPath:
    """A straight move of the tip by ``delta`` (m, world frame) from ``start``.

    Example: ``line(boom.tip_position(q0), delta=[10.0, 0, 0])`` is the
    paper's case 3, 10 m along +X in 100 sub-trajectories of 0.1 m.
    """
    origin = _as_point(start, "start")
    move = _as_point(delta, "move")
    return polyline(np.array([origin, origin + move]), step=step)
