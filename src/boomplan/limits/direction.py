"""The direction rule of Algorithm 1: each locked joint moves one way only.

The bound applies to the net motion of the sub-trajectory: a joint that moves
forward only may come back within the sub-trajectory, but not behind where it
started it. (Bounding each iteration instead would confine every Newton
correction to the half-plane of the first step and make the second iteration
infeasible half of the time.)
"""

from __future__ import annotations

import numpy as np

from boomplan.limits.limit import BoxBounds, Limit

__all__ = ["DirectionLimit"]


class DirectionLimit(Limit):
    """Lock joints to a direction: +1 (θ ≥ θ_start), −1 (θ ≤ θ_start), 0 free.

    Args:
        direction: +1, −1 or 0 per joint; copied, so later changes of the
            caller's array do not move the bounds of a sub-trajectory.
    """

    def __init__(self, direction: np.ndarray) -> None:
        direction = np.asarray(direction)
        self.forward_only = direction > 0
        self.backward_only = direction < 0

    def bounds(self, q: np.ndarray, q_start: np.ndarray) -> BoxBounds:
        back_to_start = q_start - q
        lower = np.where(self.forward_only, np.minimum(back_to_start, 0.0), -np.inf)
        upper = np.where(self.backward_only, np.maximum(back_to_start, 0.0), np.inf)
        return BoxBounds(lower, upper)
