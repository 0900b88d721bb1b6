"""Chan & Dubey's joint-limit weights of the weighted least-norm method (WLN, not the paper's).

T. F. Chan and R. V. Dubey, "A weighted least-norm solution based scheme for
avoiding joint limits for redundant joint manipulators", IEEE Trans. Robotics
and Automation 11(2):286–292, 1995. With the performance criterion

    H(θ) = Σ_i (θ_max,i − θ_min,i)² / (4 (θ_max,i − θ_i)(θ_i − θ_min,i))

(1 at mid-range, ∞ at a limit), joint i gets the weight w_i = 1 + |∂H/∂θ_i|
while |∂H/∂θ_i| grows (the joint moves towards a limit) and w_i = 1 otherwise.
A growing joint close to its limit is held instead (+inf): the rule shared with
AWNI's eq. (18), :func:`boomplan.weights.hold.hold_near_boundary` (issue 13: a
weight of ~1e12 within 1e-5 rad of a limit made DAQP fail).
"""

from __future__ import annotations

import numpy as np

from boomplan.weights.hold import hold_near_boundary

__all__ = ["limit_criterion", "limit_criterion_gradient", "wln_weights"]


def limit_criterion(q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> float:
    """Chan & Dubey's H(θ) = Σ (θ_max − θ_min)² / (4 (θ_max − θ)(θ − θ_min)), dimensionless."""
    span = upper - lower
    return float(np.sum(span**2 / (4.0 * (upper - q) * (q - lower))))


def limit_criterion_gradient(q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """∂H/∂θ_i = (θ_max − θ_min)² (2θ − θ_max − θ_min) / (4 (θ_max − θ)² (θ − θ_min)²), 1/rad.

    ±inf on a limit (the sign of the side); 0 at mid-range.
    """
    span = upper - lower
    with np.errstate(divide="ignore", invalid="ignore"):
        gradient = span**2 * (2.0 * q - upper - lower) / (4.0 * (upper - q) ** 2 * (q - lower) ** 2)
    on_limit = (q <= lower) | (q >= upper)
    return np.where(on_limit, np.where(q >= upper, np.inf, -np.inf), gradient)


def wln_weights(
    q: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    growing: np.ndarray,
    magnitude: np.ndarray | None = None,
) -> np.ndarray:
    """Chan & Dubey's weights: 1 + |∂H/∂θ_i| where ``growing``, else 1.

    A growing joint is moving towards the nearer limit (H is convex in each θ_i,
    smallest at mid-range); it is held (+inf) by the shared boundary rule.
    ``magnitude``: |∂H/∂θ| at ``q`` if the caller has it (1/rad), else computed here.
    """
    if magnitude is None:
        magnitude = np.abs(limit_criterion_gradient(q, lower, upper))
    distance = np.minimum(upper - q, q - lower)
    held = hold_near_boundary(1.0 + magnitude, distance, growing)
    return np.where(growing, held, 1.0)
