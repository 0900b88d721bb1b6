"""The controller's obstacle damper rows, on its own kinematics, with coal called only as needed.

Per cycle the rows are those of :class:`boomplan.obstacles.ClearanceField` (same
distances, same velocity-damper form, same reuse rule), computed for a control
loop: from the controller's Pinocchio Data after its one kinematics call (the
section end points and ``data.J``), with one coal transform per section and one
distance result per pair set up once, and with coal asked only about the pairs
that can be within the band:

* a pair's distance changes by no more than its section's points move (it is
  1-Lipschitz), and a point of a rigid section moves no more than the farther of
  its end points plus the section's radius times its rotation (≤ Σ|Δq_i|); so a
  pair measured at d_ref is still beyond the band while d_ref minus that motion is;
* the rows of the last measurement are reused, shifted to q (h_ref − G (q − q_ref)),
  while no point of the sections they concern has moved more than
  :data:`~boomplan.obstacles.clearance.REUSE_MOTION` (the field's rule, which
  costs at most twice that of the safety margin).

Units: m, rad; h in m (the controller scales it by ξ / dt).
"""

from __future__ import annotations

import math

import coal
import numpy as np
import pinocchio as pin

from boomplan.model.boom import BoomModel
from boomplan.obstacles import ClearanceField, Proximity
from boomplan.obstacles.clearance import REUSE_MOTION

__all__ = ["DamperRows"]

_Z = np.array([0.0, 0.0, 1.0])


class DamperRows:
    """Rows G q̇ ≤ h for the section–obstacle pairs within the band (module docstring).

    Args:
        boom: The boom.
        field: The clearance field (obstacles, safe distance and band).
        max_rows: The most rows returned (the tightest, least h).
    """

    def __init__(self, boom: BoomModel, field: ClearanceField, max_rows: int) -> None:
        self.field = field
        self.max_rows = max_rows
        model = boom.pinocchio_model
        data = model.createData()
        pin.forwardKinematics(model, data, pin.neutral(model))
        segments = boom.section_frames.segments(model, data)
        lengths = np.linalg.norm(segments[:, 1] - segments[:, 0], axis=1)
        radii = np.array(boom.section_radii)
        self._capsules = [coal.Capsule(r, L) for r, L in zip(radii, lengths, strict=True)]
        self._placements = [coal.Transform3s() for _ in radii]
        self._shapes = [obstacle.coal_shape() for obstacle in field.obstacles]
        self._request = coal.DistanceRequest()
        self._result = coal.DistanceResult()
        self._radius = float(radii.max())
        self._joints = boom.section_frames.joint_ids
        self._tip = boom.section_frames.tip_id
        n_sections = len(radii)
        # _carried[k, j]: joint column j does not move section k (it lies beyond it).
        last = [model.joints[j].idx_v for j in self._joints]
        self._carried = np.array([[c > k for c in range(model.nv)] for k in last])
        self._within = field.safe_distance + field.band
        self._points = np.zeros((n_sections + 1, 3))
        self._diff = np.zeros((n_sections + 1, 3))
        self._motion = np.zeros(n_sections)
        # The last measurement: q, end points, each pair's distance (inf: not measured).
        self._q_ref: np.ndarray | None = None
        self._points_ref = np.zeros_like(self._points)
        self._distance_ref = np.full((n_sections, len(field.obstacles)), -np.inf)
        self._rows: tuple[np.ndarray, np.ndarray, list[Proximity]] = (
            np.empty((0, model.nv)),
            np.empty(0),
            [],
        )
        self._sections: np.ndarray = np.zeros(0, dtype=int)
        self._covered = np.zeros(self._distance_ref.shape, dtype=bool)
        self._watch: list[int] = []  # end points of the rows' sections
        self._room_others = -np.inf
        # lever_i: no point of the boom is farther than this from joint i's axis, m
        # (the sections beyond it stretched end to end, the largest radius, and for the
        # slew its offset from the base).
        lever = np.zeros(model.nv)
        for i, index in enumerate(boom.boom_indices):
            lever[index] = lengths[i:].sum() + self._radius
        if boom.slew_index is not None:
            lever[boom.slew_index] = lengths.sum() + self._radius + np.abs(segments).max()
        self._lever = lever
        #: Measurements made (coal called), for the compiled step's copy of the rows.
        self.measurements = 0

    def rows(self, q: np.ndarray, data: pin.Data) -> tuple[np.ndarray, np.ndarray, list[Proximity]]:
        """(G, h, pairs) at ``q``; ``data`` holds computeJointJacobians at q and the tip frame."""
        if self._q_ref is not None:
            shift = q - self._q_ref
            # First the joint-space bound: no point moves more than Σ|Δq_i| · lever_i.
            rough = float(np.abs(shift) @ self._lever)
            if rough < self._room_others:  # no pair beyond the band can have reached it
                G, h, pairs = self._rows
                if rough <= REUSE_MOTION or self._rows_still_valid(data, shift):
                    return G, h - G @ shift, pairs
        points = self._points
        for k, j in enumerate(self._joints):
            points[k] = data.oMi[j].translation
        points[-1] = data.oMf[self._tip].translation
        if self._q_ref is not None:
            motion = self._section_motion(float(np.abs(shift).sum()))
            G, h, pairs = self._rows
            moved = float(motion[self._sections].max()) if len(self._sections) else 0.0
            if moved <= REUSE_MOTION and self._others_clear(motion):
                return G, h - G @ shift, pairs
        return self._measure(q, data)

    def _rows_still_valid(self, data: pin.Data, shift: np.ndarray) -> bool:
        """Whether the rows' own sections moved at most REUSE_MOTION (their end points only)."""
        points, ref = self._points, self._points_ref
        moved = 0.0
        for k in self._watch:
            M = data.oMf[self._tip] if k == len(self._joints) else data.oMi[self._joints[k]]
            points[k] = M.translation
            d = points[k] - ref[k]
            moved = max(moved, float(d @ d))
        return math.sqrt(moved) + self._radius * float(np.abs(shift).sum()) <= REUSE_MOTION

    def _section_motion(self, rotation: float) -> np.ndarray:
        """Most any point of each section has moved since the last measurement, m."""
        np.subtract(self._points, self._points_ref, out=self._diff)
        ends = np.sqrt((self._diff * self._diff).sum(axis=1))
        np.maximum(ends[:-1], ends[1:], out=self._motion)
        self._motion += self._radius * rotation
        return self._motion

    def _others_clear(self, motion: np.ndarray) -> bool:
        """Whether no pair measured beyond the band can have come within it."""
        lower = self._distance_ref - motion[:, None]
        lower[self._covered] = np.inf
        return bool((lower > self._within).all())

    def _measure(
        self, q: np.ndarray, data: pin.Data
    ) -> tuple[np.ndarray, np.ndarray, list[Proximity]]:
        """Fresh rows: coal for every pair that can be within the band."""
        self.measurements += 1
        points, first = self._points, self._q_ref is None
        if not first:
            motion = self._section_motion(float(np.abs(q - self._q_ref).sum()))
            lower = self._distance_ref - motion[:, None]
        pairs: list[Proximity] = []
        for k in range(len(self._capsules)):
            a, b = points[k], points[k + 1]
            placement = None
            for j, (shape, where) in enumerate(self._shapes):
                if not first and lower[k, j] > self._within:
                    self._distance_ref[k, j] = lower[k, j]  # still a valid lower bound
                    continue
                if placement is None:
                    placement = self._placements[k]
                    placement.setRotation(pin.Quaternion.FromTwoVectors(_Z, b - a).matrix())
                    placement.setTranslation((a + b) * 0.5)
                result = self._result
                result.clear()
                distance = coal.distance(
                    self._capsules[k], placement, shape, where, self._request, result
                )
                self._distance_ref[k, j] = distance
                if distance <= self._within:
                    pairs.append(
                        Proximity(
                            k, j, distance, result.getNearestPoint1(), np.array(result.normal)
                        )
                    )
        self._q_ref = q.copy()
        self._points_ref[:] = points
        # Every pair within the band is covered by the rows (a duplicate by the row it
        # repeats): reuse watches their sections' motion.
        self._covered[:] = False
        for p in pairs:
            self._covered[p.section, p.obstacle] = True
        self._sections = np.array(sorted({p.section for p in pairs}), dtype=int)
        self._watch = sorted({int(k) + e for k in self._sections for e in (0, 1)})
        # How far the pairs beyond the band are from it (their lower bounds), m.
        others = self._distance_ref[~self._covered]
        self._room_others = float(others.min(initial=np.inf)) - self._within
        self._rows = self._linearise(pairs, data)
        return self._rows

    def _linearise(
        self, pairs: list[Proximity], data: pin.Data
    ) -> tuple[np.ndarray, np.ndarray, list[Proximity]]:
        """G, h of the pairs (the field's formula: n·J_p = n·J_v + (p × n)·J_ω), tightest first."""
        if not pairs:
            return self._rows[0][:0], np.empty(0), []
        pairs = _distinct(pairs)
        if len(pairs) > self.max_rows:
            pairs = sorted(pairs, key=lambda p: p.distance)[: self.max_rows]
        points = np.array([p.point for p in pairs])
        normals = np.array([p.normal for p in pairs])
        J = data.J
        (px, py, pz), (nx, ny, nz) = points.T, normals.T
        moments = np.empty_like(points)  # p × n, row by row (np.cross is slower for 3-vectors)
        moments[:, 0] = py * nz - pz * ny
        moments[:, 1] = pz * nx - px * nz
        moments[:, 2] = px * ny - py * nx
        G = normals @ J[:3] + moments @ J[3:]
        G[self._carried[[p.section for p in pairs]]] = 0.0
        h = np.array([p.distance for p in pairs]) - self.field.safe_distance
        return G, h, pairs


def _distinct(pairs: list[Proximity]) -> list[Proximity]:
    """Drop a pair whose witness point and normal repeat an earlier one's (within 1 mm).

    Two sections meet at a joint: near an obstacle both report that joint as their
    witness point, and their rows coincide. DAQP cannot tell such a pair of
    identical active rows from an infeasible problem. The lower section's row
    (fewer joints) is kept.
    """
    keep: list[Proximity] = []
    for p in pairs:
        if not any(
            o.obstacle == p.obstacle
            and float(np.abs(o.point - p.point).max()) < 1e-3
            and float(o.normal @ p.normal) > 1.0 - 1e-6
            for o in keep
        ):
            keep.append(p)
    return keep
