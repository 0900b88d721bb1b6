"""Joint weights of the loss Q = Σ W_i Δθ_i² (Liu et al. 2023, eq. (10)).

Constant weights (WNI) grow from the tip to the base because the proximal
sections are the heavy ones. The adaptive weights of AWNI, eq. (18), add a
factor that grows as a joint nears the boundary it is moving towards:

    W_i = (T_i + S_i) · (θ_boundary,i − θ_threshold,i) / (θ_boundary,i − θ_original,i)

with θ_threshold,i = θ_boundary,i − Δθ_threshold (measured towards the joint's
interior). Far from the boundary the factor is small; at the threshold it is 1
(W_i = T_i + S_i); at the boundary it is infinite, so the joint stops.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from boomplan.tolerances import ON_BOUNDARY
from boomplan.weights.constant import PAPER_CONSTANT_WEIGHTS
from boomplan.weights.hold import hold_near_boundary

__all__ = [
    "ON_BOUNDARY",
    "PAPER_CONSTANT_WEIGHTS",
    "adaptive_weights",
    "boundary_towards",
    "threshold_towards",
]

# ON_BOUNDARY: boomplan.tolerances; the hold rule it feeds: boomplan.weights.hold.

#: Angles, rad: one joint's (a float, for the switching test after every
#: sub-trajectory) or an array of them; the result has the same form.
Angles = float | np.floating | np.ndarray
#: +1, −1 or 0 per joint (one int, or an array).
Directions = int | np.integer | np.ndarray


def boundary_towards(q: Angles, lower: Angles, upper: Angles, direction: Directions) -> Any:
    """The limit each joint is moving towards, rad.

    Args:
        q: Joint angles, rad.
        lower, upper: Joint limits, rad.
        direction: +1, −1, or 0 when the direction is not yet known; for 0 the
            nearer limit is taken.
    """
    if not isinstance(q, np.ndarray) and not isinstance(direction, np.ndarray):
        # One joint (the switching test after every sub-trajectory): no array round trip.
        if direction > 0:
            return upper
        if direction < 0:
            return lower
        return upper if upper - q <= q - lower else lower
    nearer = np.where(upper - q <= q - lower, upper, lower)
    return np.where(direction > 0, upper, np.where(direction < 0, lower, nearer))


def threshold_towards(
    q: Angles, lower: Angles, upper: Angles, direction: Directions, margin: Angles
) -> Any:
    """θ_threshold = θ_boundary − Δθ_threshold, taken inwards from the boundary, rad."""
    boundary = boundary_towards(q, lower, upper, direction)
    if not isinstance(boundary, np.ndarray):
        return boundary + (-1.0 if boundary == upper else 1.0) * margin
    inwards = np.where(boundary == upper, -1.0, 1.0)
    return boundary + inwards * margin


def adaptive_weights(
    T: np.ndarray,
    S: np.ndarray,
    q_original: np.ndarray,
    boundary: np.ndarray,
    threshold: np.ndarray,
) -> np.ndarray:
    """Adaptive weights of eq. (18).

    Args:
        T: Constant weight parameters T_i (dimensionless).
        S: State parameters S_i (> 0 while the joint accelerates or decelerates).
        q_original: θ_original, the joint angles at the start of the
            sub-trajectory, rad.
        boundary: θ_boundary, the limit in each joint's direction of motion, rad.
        threshold: θ_threshold, rad.

    Returns:
        W_i; +inf for a joint held at its boundary (it cannot move on; the rule
        shared with WLN, :func:`boomplan.weights.hold.hold_near_boundary`).
    """
    span = np.abs(boundary - threshold)
    distance = np.abs(boundary - q_original)
    away = distance > ON_BOUNDARY
    factor = np.where(away, span / np.where(away, distance, 1.0), np.inf)
    factor = hold_near_boundary(factor, distance)
    return (np.asarray(T, dtype=float) + np.asarray(S, dtype=float)) * factor
