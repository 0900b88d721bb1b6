"""Clearance between the boom's sections and the obstacles, as inequality rows of the step QP.

For a section–obstacle pair at (surface-to-surface) distance d, with witness
point p on the section and unit normal n from the section towards the obstacle
(both from coal), moving the joints by Δθ changes d by −n·J_p Δθ to first
order, J_p the world-aligned Jacobian of p (Pinocchio). Keeping

    d − n·J_p Δθ ≥ d_safe,   i.e.   n·J_p Δθ ≤ ξ (d − d_safe),   ξ = 1,

is the velocity-damper row of Faverjon & Tournassoud (1987) (Kanoun et al. 2011)
with d_safe = clearance + :data:`SAFETY_MARGIN`; it is added at every Newton
iteration for every pair whose distance is within :data:`ACTIVATION_BAND` of
d_safe. The section radius and a capsule obstacle's radius are inside d (coal
measures between the surfaces), so the row is the issue's
n·(p + J_p Δθ) ≥ clearance + r_section + r_obstacle on the section axis.
The margin absorbs the linearisation error; :meth:`ClearanceField.motion_violation`
re-checks each planned sub-trajectory, at its end pose and along its interpolated
motion, against the clearance itself.

A :class:`ClearanceField` belongs to one plan: it holds its own Pinocchio Data and
coal objects (never shared between threads); the boom model is only read.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import coal
import numpy as np
import pinocchio as pin

from boomplan.errors import InvalidInputError
from boomplan.model.boom import BoomModel
from boomplan.obstacles.shapes import HalfSpace, Obstacle, rotation_to_z
from boomplan.solvers.qp import out_of_reach
from boomplan.step.problem import StepProblem

__all__ = [
    "ACTIVATION_BAND",
    "DEFAULT_CLEARANCE",
    "MOTION_SAMPLES",
    "REUSE_MOTION",
    "SAFETY_MARGIN",
    "ClearanceField",
    "Proximity",
]

#: Default clearance between a section's surface and an obstacle's, m.
DEFAULT_CLEARANCE = 0.5

#: Distance beyond d_safe within which a pair gets a row, m. A 0.1 m sub-trajectory
#: moves no point of the boom by more than a few decimetres (the paper's paths: at
#: most 0.3 m), so pairs farther off cannot reach d_safe before the next Newton
#: iteration re-linearises; a pair that did would be caught by the re-check.
ACTIVATION_BAND = 1.0

#: Added to the clearance in the rows, m: covers the first-order error of the row
#: over a Newton step and the sag of the interpolated motion between two poses.
SAFETY_MARGIN = 0.02

#: Most a point of the boom may have moved (bounded by Σ|Δθ_i| · reach_i) since the
#: last fresh linearisation for the rows to be reused, m (see :meth:`ClearanceField.rows`).
REUSE_MOTION = 0.005

#: Poses per sub-trajectory at which the re-check measures the clearance: the
#: interpolated motion at s = 1/2 and the planned pose (s = 1). Over a 0.1 m
#: sub-trajectory the joints turn by tenths of a degree, so the interpolated
#: motion departs from the chord between samples by far less than the margin.
MOTION_SAMPLES = 2

ProblemBuilder = Callable[[np.ndarray, np.ndarray, np.ndarray], StepProblem]


@dataclass(frozen=True)
class Proximity:
    """A section–obstacle pair and how close they are.

    Attributes:
        section: Index of the boom section (0 = the one boom1 drives).
        obstacle: Index of the obstacle in the plan's list.
        distance: Surface-to-surface distance, m (< 0: they intersect).
        point: Witness point on the section's surface, world frame, m.
        normal: Unit vector from the section towards the obstacle.
    """

    section: int
    obstacle: int
    distance: float
    point: np.ndarray
    normal: np.ndarray


class ClearanceField:
    """The obstacles of one plan, measured against the boom's section capsules.

    Args:
        boom: The boom (read only).
        obstacles: :class:`~boomplan.obstacles.shapes.Obstacle` instances, world frame.
        clearance: Smallest allowed surface-to-surface distance, m (≥ 0).
        band: Activation band, m (see :data:`ACTIVATION_BAND`).
        margin: Safety margin of the rows, m (see :data:`SAFETY_MARGIN`).

    Raises:
        InvalidInputError: an entry is not an obstacle, or a number is invalid.
    """

    def __init__(
        self,
        boom: BoomModel,
        obstacles: Sequence[Obstacle],
        clearance: float = DEFAULT_CLEARANCE,
        band: float = ACTIVATION_BAND,
        margin: float = SAFETY_MARGIN,
    ) -> None:
        if isinstance(obstacles, Obstacle) or not isinstance(obstacles, Sequence):
            raise InvalidInputError(
                f"obstacles must be a list of obstacles, got {type(obstacles).__name__}"
            )
        for i, obstacle in enumerate(obstacles):
            if not isinstance(obstacle, Obstacle):
                raise InvalidInputError(
                    f"obstacles[{i}] is a {type(obstacle).__name__}, not an obstacle "
                    "(boomplan.Ground, Box, Capsule or HalfSpace)"
                )
        for what, value in (("clearance", clearance), ("band", band), ("margin", margin)):
            if isinstance(value, bool) or not (isinstance(value, int | float) and value >= 0):
                raise InvalidInputError(f"{what} must be a number ≥ 0 in m, got {value!r}")
            if not math.isfinite(value):
                raise InvalidInputError(f"{what} must be finite, got {value!r}")
        self.boom = boom
        self.obstacles = tuple(obstacles)
        self.clearance = float(clearance)
        self.safe_distance = float(clearance) + float(margin)
        self.band = float(band)
        self._model = boom.pinocchio_model
        self._data = self._model.createData()  # this plan's own: never shared
        self._frames = boom.section_frames
        self._radii = np.array(boom.section_radii)
        pin.forwardKinematics(self._model, self._data, pin.neutral(self._model))
        segments = self._frames.segments(self._model, self._data)
        lengths = np.linalg.norm(segments[:, 1] - segments[:, 0], axis=1)
        self._capsules = [coal.Capsule(r, L) for r, L in zip(self._radii, lengths, strict=True)]
        self._shapes = [obstacle.coal_shape() for obstacle in self.obstacles]
        bounds = [obstacle.bounds() for obstacle in self.obstacles]
        # Unbounded sides at ±1e30 m: the gaps below stay finite (no inf − inf).
        self._lower = np.maximum(np.array([lo for lo, _ in bounds]).reshape(-1, 3), -1e30)
        self._upper = np.minimum(np.array([hi for _, hi in bounds]).reshape(-1, 3), 1e30)
        planes = [(i, o) for i, o in enumerate(self.obstacles) if isinstance(o, HalfSpace)]
        self._plane_index = np.array([i for i, _ in planes], dtype=int)
        self._plane_normals = np.array([o.normal for _, o in planes]).reshape(-1, 3)
        self._plane_offsets = np.array([o.offset for _, o in planes])
        self._request = coal.DistanceRequest()
        # Reach of each joint: no point of the boom is farther from joint i's axis than
        # the sections it carries are long (+ radius), so |Δθ_i| · reach_i bounds how far
        # a rotation of joint i moves any point of any section.
        reach = np.zeros(self._model.nq)
        for i, index in enumerate(boom.boom_indices):
            reach[index] = lengths[i:].sum() + self._radii.max()
        if boom.slew_index is not None:
            reach[boom.slew_index] = lengths.sum() + self._radii.max() + np.abs(segments).max()
        self._reach = reach
        # _carried[i, j]: joint j is not between the base and section i (does not move it).
        columns = [model_column for model_column in range(self._model.nv)]
        last = [self._model.joints[j].idx_v for j in self._frames.joint_ids]
        self._carried = np.array([[c > k for c in columns] for k in last])
        #: The last fresh linearisation: (q, G, h, pairs, least distance in m).
        self._linearisation: (
            tuple[np.ndarray, np.ndarray, np.ndarray, list[Proximity], float] | None
        ) = None
        #: The last step problem given rows, and the pair of each row (for the blocked stop).
        self.last_rows: tuple[StepProblem, list[Proximity]] | None = None

    # ----------------------------------------------------------------- queries
    def proximities(self, q: np.ndarray, within: float, kinematics: bool = True) -> list[Proximity]:
        """Every pair whose distance is at most ``within`` m, at ``q`` (coal distances).

        A broad phase skips pairs whose bounding boxes (half-spaces: exact plane
        distances of the segment's end points) are farther apart than ``within``.
        ``kinematics=False``: forward kinematics has already been run on this
        field's Data at ``q``.
        """
        if kinematics:
            pin.forwardKinematics(self._model, self._data, q)
        segments = self._frames.segments(self._model, self._data)
        candidates = self._lower_bounds(segments) <= within
        found = []
        for i in np.flatnonzero(candidates.any(axis=1)):
            a, b = segments[i]
            placement = coal.Transform3s(rotation_to_z(b - a), (a + b) / 2)
            for j in np.flatnonzero(candidates[i]):
                shape, where = self._shapes[j]
                result = coal.DistanceResult()
                distance = coal.distance(
                    self._capsules[i], placement, shape, where, self._request, result
                )
                if distance <= within:
                    normal = np.array(result.normal)
                    found.append(
                        Proximity(
                            int(i), int(j), float(distance), result.getNearestPoint1(), normal
                        )
                    )
        return found

    def _lower_bounds(self, segments: np.ndarray) -> np.ndarray:
        """A lower bound on every section–obstacle distance, m, shape (sections, obstacles)."""
        radius = self._radii[:, None]
        seg_lo = segments.min(axis=1) - radius  # (n, 3)
        seg_hi = segments.max(axis=1) + radius
        gap = np.maximum(
            self._lower[None, :, :] - seg_hi[:, None, :], seg_lo[:, None, :] - self._upper[None]
        )
        gap = np.maximum(gap, 0.0)
        bound = np.sqrt((gap * gap).sum(axis=2))
        if self._plane_index.size:
            # Exact for a half-space: the lower end point's height above the plane.
            heights = segments @ self._plane_normals.T - self._plane_offsets  # (n, 2, planes)
            bound[:, self._plane_index] = heights.min(axis=1) - radius
        return bound

    def nearest(self, q: np.ndarray) -> Proximity | None:
        """The closest pair at ``q`` within the activation band, or None."""
        found = self.proximities(q, self.safe_distance + self.band)
        return min(found, key=lambda p: p.distance) if found else None

    # -------------------------------------------------------------------- rows
    def rows(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, list[Proximity]]:
        """Inequality rows G Δθ ≤ h at ``q`` (see the module docstring), and their pairs.

        G is (m, nq) in m/rad, h (m,) in m; m = 0 when no pair is within the band.
        While no point of the boom can have moved more than :data:`REUSE_MOTION`
        since the last fresh linearisation at q_ref (Newton's corrections within a
        sub-trajectory), that linearisation is reused, shifted to ``q``:
        G (Δθ + q − q_ref) ≤ h_ref. The distance is 1-Lipschitz in the points'
        motion, so this costs at most 2 × REUSE_MOTION of the margin.
        """
        if self._linearisation is not None:
            q_ref, G, h, pairs, _ = self._linearisation
            shift = q - q_ref
            if float(np.abs(shift) @ self._reach) <= REUSE_MOTION:
                return G, h - G @ shift, pairs
        q_ref, G, h, pairs, _ = self._linearise(q)
        return G, h, pairs

    def _linearise(
        self, q: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[Proximity], float]:
        """Fresh rows at ``q`` (coal distances, Pinocchio Jacobians), kept for reuse.

        Returns (q, G, h, pairs, least distance); the least distance is
        safe + band when no pair is within the band (every pair is farther).
        """
        model, data = self._model, self._data
        pin.computeJointJacobians(model, data, q)  # also runs forward kinematics
        pairs = self.proximities(q, self.safe_distance + self.band, kinematics=False)
        if pairs:
            # data.J holds the joints' spatial velocities in the world frame, about the
            # world origin: p moves at v + ω × p, so n·J_p = n·J_v + (p × n)·J_ω. A point
            # of section i moves only with the joints up to its own (a serial chain):
            # the other columns are zeroed.
            J = data.J
            points = np.array([p.point for p in pairs])
            normals = np.array([p.normal for p in pairs])
            (px, py, pz), (nx, ny, nz) = points.T, normals.T
            moments = np.column_stack((py * nz - pz * ny, pz * nx - px * nz, px * ny - py * nx))
            G = normals @ J[:3] + moments @ J[3:]  # moments = p × n, row by row
            G[self._carried[[p.section for p in pairs]]] = 0.0
            h = np.array([p.distance for p in pairs]) - self.safe_distance
        else:
            G, h = np.empty((0, model.nv)), np.empty(0)
        nearest = min((p.distance for p in pairs), default=self.safe_distance + self.band)
        self._linearisation = (np.array(q), G, h, pairs, nearest)
        return self._linearisation

    def constrain(self, build_problem: ProblemBuilder) -> ProblemBuilder:
        """``build_problem`` with this field's rows added to every step problem."""

        def build(q: np.ndarray, jacobian: np.ndarray, error: np.ndarray) -> StepProblem:
            problem = build_problem(q, jacobian, error)
            G, h, pairs = self.rows(q)
            if not pairs:
                return problem
            problem = replace(problem, inequality_matrix=G, inequality_bound=h)
            self.last_rows = (problem, pairs)
            return problem

        return build

    def blocking_pair(self) -> Proximity | None:
        """The pair whose row blocks the last step problem, if the rows are what block it.

        The last step problem that had rows is solved again without them (a bounded
        least-squares fit of J Δθ = e): when a step then exists, the obstacles are
        what made the target unreachable, and the pair of the tightest row (least
        room h) is returned; otherwise the bounds block it anyway and None is returned.
        """
        if self.last_rows is None:
            return None
        problem, pairs = self.last_rows
        free = replace(problem, inequality_matrix=None, inequality_bound=None)
        if out_of_reach(free, 1e-9):
            return None
        assert problem.inequality_bound is not None
        return pairs[int(np.argmin(problem.inequality_bound))]

    def settings(self) -> dict[str, object]:
        """What a plan records of its obstacles (in :attr:`PlanResult.settings`)."""
        return {
            "clearance_m": self.clearance,
            "safety_margin_m": self.safe_distance - self.clearance,
            "activation_band_m": self.band,
            "obstacles": [obstacle.as_dict() for obstacle in self.obstacles],
        }

    # ------------------------------------------------------------------ checks
    def check_start(self, q0: np.ndarray) -> None:
        """Raise InvalidInputError when ``q0`` is already within the clearance of an obstacle."""
        close = self.proximities(q0, self.clearance)
        if close:
            pair = min(close, key=lambda p: p.distance)
            raise InvalidInputError(
                f"the start configuration is already within the clearance: {self.pair_text(pair)}"
            )

    def motion_violation(
        self, q_from: np.ndarray, q_to: np.ndarray
    ) -> tuple[float, Proximity] | None:
        """(s, pair) of the first sample of the motion q_from → q_to closer than the clearance.

        The motion is sampled at s = 1/MOTION_SAMPLES … 1 of the joint-space
        interpolation (the start pose is the previous sub-trajectory's end, checked
        then). An intermediate sample that the last fresh distances prove clear (least
        distance minus the most any point can have moved since) is skipped; the end
        pose is always measured afresh, and that linearisation serves the next
        sub-trajectory's first Newton step.
        """
        for s in np.arange(1, MOTION_SAMPLES) / MOTION_SAMPLES:
            q = q_from + s * (q_to - q_from)
            if self._proven_clear(q):
                continue
            close = self.proximities(q, self.clearance)
            if close:
                return float(s), min(close, key=lambda p: p.distance)
        if self._proven_clear(q_to):
            return None
        pairs = self._linearise(q_to)[3]
        close = [p for p in pairs if p.distance <= self.clearance]
        if close:
            return 1.0, min(close, key=lambda p: p.distance)
        return None

    def _proven_clear(self, q: np.ndarray) -> bool:
        """Whether the last fresh distances prove every pair clear at ``q``.

        A distance changes by no more than its points move (it is 1-Lipschitz), and
        no point moves more than Σ|q_i − q_ref,i| · reach_i; so the least distance
        at q_ref minus that bound is a lower bound at ``q``.
        """
        if self._linearisation is None:
            return False
        q_ref, _, _, _, nearest = self._linearisation
        return nearest - float(np.abs(q - q_ref) @ self._reach) > self.clearance

    def pair_text(self, pair: Proximity) -> str:
        """The pair in words: which section, which obstacle, how close."""
        joint = self.boom.boom_joint_names[pair.section]
        obstacle = self.obstacles[pair.obstacle]
        return (
            f"section {pair.section + 1} (driven by {joint}) is {pair.distance:.3f} m from "
            f"obstacle {pair.obstacle + 1}, {obstacle.label} (clearance {self.clearance:g} m)"
        )
