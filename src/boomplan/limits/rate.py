"""A rate bound on the change of each joint's motion between sub-trajectories.

With sub-trajectories of duration Δt (length / tip speed), the net motion
d_k,i = θ_i,k − θ_i,k−1 of joint i is its mean speed times Δt, so bounding the
change of motion from one sub-trajectory to the next,

    |d_k,i − d_k−1,i| ≤ ā_i Δt²,

bounds its mean acceleration by ā_i (rad/s²). On the Newton step Δθ taken from
the iterate θ with θ_start the pose at the start of the sub-trajectory, this is
the box c − r ≤ Δθ ≤ c + r with c = d_k−1 − (θ − θ_start) and r = ā Δt².

Unlike the other limits, this box need not contain Δθ = 0 (a joint moving at
speed must keep moving): intersected with the joint room, the direction and the
working mask it can be empty, and the task may not be reachable within it. The
awni-smooth policy (:mod:`boomplan.methods.smooth`) widens it by the least factor
β ≥ 1 that keeps the step feasible and records that as a task-scaling event.
"""

from __future__ import annotations

import numpy as np

from boomplan.limits.limit import BoxBounds, Limit

__all__ = ["RateLimit"]


class RateLimit(Limit):
    """Bound the change of net motion from the previous sub-trajectory, rad.

    Args:
        previous: d_k−1, the net motion of each joint over the previous
            sub-trajectory, rad (copied).
        rate: r_i = ā_i Δt² per joint, rad; ``inf`` leaves a joint unbounded.
        widen: β ≥ 1, the factor the bound is widened by (1: the bound as given).
    """

    def __init__(self, previous: np.ndarray, rate: np.ndarray, widen: float = 1.0) -> None:
        self.previous = np.array(previous, dtype=float)
        self.rate = np.asarray(rate, dtype=float) * float(widen)

    def centre(self, q: np.ndarray, q_start: np.ndarray) -> np.ndarray:
        """c = d_k−1 − (θ − θ_start): the step that repeats the previous motion, rad."""
        return self.previous - (q - q_start)

    def bounds(self, q: np.ndarray, q_start: np.ndarray) -> BoxBounds:
        c = self.centre(q, q_start)
        return BoxBounds(c - self.rate, c + self.rate)
