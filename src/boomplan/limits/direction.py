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
        # −inf / +inf where a joint is not locked that way, 0 where it is (added below).
        self._lower_free = np.where(self.forward_only, 0.0, -np.inf)
        self._upper_free = np.where(self.backward_only, 0.0, np.inf)

    def bounds(self, q: np.ndarray, q_start: np.ndarray) -> BoxBounds:
        back_to_start = q_start - q
        # min(back, 0) on the locked joints; −inf + anything stays −inf on the others.
        lower = np.minimum(back_to_start, 0.0) + self._lower_free
        upper = np.maximum(back_to_start, 0.0) + self._upper_free
        return BoxBounds(lower, upper)
