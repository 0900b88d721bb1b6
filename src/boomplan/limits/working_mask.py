"""The working-joint mask: joints that do not work (or are held) stay still, lb = ub = 0."""

from __future__ import annotations

import numpy as np

from boomplan.limits.limit import BoxBounds, Limit

__all__ = ["WorkingMaskLimit"]


class WorkingMaskLimit(Limit):
    """Hold the joints of ``fixed`` still (Δθ_i = 0); leave the others free.

    Args:
        fixed: Boolean mask per joint; copied.
    """

    def __init__(self, fixed: np.ndarray) -> None:
        self.fixed = np.array(fixed, dtype=bool)
        # Constant over the sub-trajectory: computed once.
        self._box = BoxBounds(np.where(self.fixed, 0.0, -np.inf), np.where(self.fixed, 0.0, np.inf))

    def bounds(self, q: np.ndarray, q_start: np.ndarray) -> BoxBounds:
        return self._box
