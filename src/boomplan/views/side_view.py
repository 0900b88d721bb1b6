"""A plan as a side view: each posture in the boom's vertical plane (reach, height).

Pure numpy (no matplotlib), so it can be tested and reused without the plots
extra. Reach is the horizontal distance from the slew axis along the boom's
own vertical plane at that posture (negative behind the axis); height is world
z. Metres.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from boomplan.errors import InvalidInputError
from boomplan.postures import joint_points
from boomplan.result import PlanResult

__all__ = ["SideView", "posture_steps", "side_view"]


@dataclass(frozen=True)
class SideView:
    """The planned part of a plan in the boom's vertical plane.

    Attributes:
        points: Joint origins and tip per posture, (m + 1, nq + 1, 2): reach, height (m).
        tip: The tip per posture, (m + 1, 2), m.
        distance: Path distance of each posture, (m + 1,), m.
        working: Per posture, whether each joint worked in the sub-trajectory that
            ended there (the first sub-trajectory's for the start), (m + 1, nq).
    """

    points: np.ndarray
    tip: np.ndarray
    distance: np.ndarray
    working: np.ndarray


def _plane_direction(points: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """Unit horizontal direction of the boom's vertical plane, pointing towards the tip."""
    offsets = points[:, :2] - axis
    tip = offsets[-1]
    if np.linalg.norm(tip) > 1e-9:
        return tip / np.linalg.norm(tip)
    far = offsets[np.argmax(np.linalg.norm(offsets, axis=1))]
    norm = np.linalg.norm(far)
    return far / norm if norm > 1e-9 else np.array([1.0, 0.0])


def side_view(plan: PlanResult) -> SideView:
    """Every planned posture of ``plan`` (a partial plan too) in the boom's vertical plane."""
    if not isinstance(plan, PlanResult):
        raise InvalidInputError(f"plan must be a PlanResult, got {type(plan).__name__}")
    boom = plan.boom
    m = plan.completed_steps
    first = joint_points(boom, plan.q[0])
    # The slew axis passes through the slew joint; without one, through the first joint.
    axis_index = boom.slew_index if boom.slew_index is not None else 0
    axis = first[axis_index, :2]
    points = np.empty((m + 1, boom.nq + 1, 2))
    for k in range(m + 1):
        p = first if k == 0 else joint_points(boom, plan.q[k])
        u = _plane_direction(p, axis)
        points[k, :, 0] = (p[:, :2] - axis) @ u
        points[k, :, 1] = p[:, 2]
    working = np.zeros((m + 1, boom.nq), dtype=bool)
    for k in range(m + 1):
        if plan.steps:
            names = plan.steps[max(k, 1) - 1].working
            working[k] = [n in names for n in boom.joint_names]
    return SideView(points, points[:, -1, :], plan.path.distance[: m + 1], working)


def posture_steps(distance: np.ndarray, every: float) -> list[int]:
    """Postures to draw: the first at or past each multiple of ``every`` m, and the last."""
    if len(distance) == 0:
        return []
    marks = np.arange(0.0, distance[-1] + 1e-9, every)
    steps = {int(np.searchsorted(distance, d - 1e-9)) for d in marks}
    return sorted(steps | {0, len(distance) - 1})
