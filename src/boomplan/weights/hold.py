"""The one rule that holds a joint at its boundary instead of weighting it (AWNI and WLN).

Both eq. (18) (AWNI) and Chan & Dubey's 1 + |∂H/∂θ| (WLN) give a joint a weight
that goes to infinity at the limit it moves towards. Close to it the weight is
of no use to the step (the joint can move at most the tiny distance left), and a
spread of weights of 1e12 makes QP backends report a feasible problem
infeasible. So a joint moving towards its boundary is held still (weight +inf,
which the policies turn into lb = ub = 0) when

* it is within :data:`~boomplan.tolerances.ON_BOUNDARY` of the boundary, or
* its weight factor (weight over the constant part) would exceed
  :data:`~boomplan.tolerances.MAX_WEIGHT_FACTOR`.
"""

from __future__ import annotations

import numpy as np

from boomplan.tolerances import MAX_WEIGHT_FACTOR, ON_BOUNDARY

__all__ = ["hold_near_boundary"]


def hold_near_boundary(
    factor: np.ndarray, distance: np.ndarray, towards: np.ndarray | bool = True
) -> np.ndarray:
    """``factor`` with +inf where a joint is to be held at its boundary.

    Args:
        factor: The boundary weight factor of each joint (dimensionless, ≥ 1 near
            the boundary; may already be +inf or nan on the boundary).
        distance: Distance of each joint from the boundary it moves towards, rad.
        towards: Where the joint moves towards that boundary (only those are held).

    Returns:
        The factors, +inf for the held joints.
    """
    with np.errstate(invalid="ignore"):
        held = (np.asarray(distance) <= ON_BOUNDARY) | ~(np.asarray(factor) <= MAX_WEIGHT_FACTOR)
    return np.where(held & towards, np.inf, factor)
