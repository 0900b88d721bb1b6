"""The room left to each joint limit: θ_min − θ ≤ Δθ ≤ θ_max − θ."""

from __future__ import annotations

import numpy as np

from boomplan.limits.limit import BoxBounds, Limit

__all__ = ["JointRoomLimit"]


class JointRoomLimit(Limit):
    """Keep every iterate inside the joint limits [θ_min, θ_max], rad.

    The room is clamped to contain 0, so a joint that starts (within the
    configuration tolerance) outside a limit is held rather than pushed.
    """

    def __init__(self, lower: np.ndarray, upper: np.ndarray) -> None:
        self.lower = np.asarray(lower, dtype=float)
        self.upper = np.asarray(upper, dtype=float)

    def bounds(self, q: np.ndarray, q_start: np.ndarray) -> BoxBounds:
        return BoxBounds(np.minimum(self.lower - q, 0.0), np.maximum(self.upper - q, 0.0))
