"""A limit on each joint's net motion over one sub-trajectory: |θ − θ_start| ≤ step_limit.

SNS's joint-speed bound at the position-step level (Flacco, De Luca & Khatib
2012): a speed limit ω_max is step_limit = ω_max·ℓ/v for sub-trajectories of
length ℓ at tip speed v.
"""

from __future__ import annotations

import numpy as np

from boomplan.errors import InvalidInputError
from boomplan.limits.limit import BoxBounds, Limit

__all__ = ["StepLimit"]


class StepLimit(Limit):
    """Bound the net motion of each joint over the sub-trajectory, rad.

    Args:
        step_limit: One positive angle for every joint, or one per joint, rad.
        joint_names: Names of the joints (for the error message), in q order.

    Raises:
        InvalidInputError: not positive finite angles, or the wrong count.
    """

    def __init__(self, step_limit: float | tuple[float, ...], joint_names: tuple[str, ...]) -> None:
        nq = len(joint_names)
        limit = np.atleast_1d(np.asarray(step_limit, dtype=float))
        if limit.size == 1:
            limit = np.full(nq, limit[0])
        if limit.shape != (nq,) or not np.all(np.isfinite(limit)) or np.any(limit <= 0):
            raise InvalidInputError(
                f"step_limit must be a positive angle in rad, or {nq} of them "
                f"(one per joint {', '.join(joint_names)}), got {step_limit}"
            )
        self.step_limit = limit.copy()

    def bounds(self, q: np.ndarray, q_start: np.ndarray) -> BoxBounds:
        moved = q - q_start
        return BoxBounds(
            np.minimum(-self.step_limit - moved, 0.0), np.maximum(self.step_limit - moved, 0.0)
        )
