"""Small linear programmes through DAQP's proximal-point mode, for the report's bounds.

    minimise cᵀx   subject to   A_ub x ≤ b_ub,   A_eq x = b_eq,   lower ≤ x ≤ upper

DAQP solves an LP as a short sequence of QPs with the proximal term ½ε‖x − x_k‖²
(``eps_prox``), which ends at an exact optimum of the LP (tests/test_lp.py checks the
optimal values against scipy's HiGHS to ~1e-12 relative). Used where the answer is a
figure of the report (:func:`boomplan.paper.smooth_orderings.start_jerk_bound`): the
reproduction then does not import scipy.optimize (~0.6 s CPU, once per process). The
LPs whose answers steer a plan (awni-smooth's widening, the obstacle rows' feasibility)
stay on HiGHS through scipy.
"""

from __future__ import annotations

import numpy as np

__all__ = ["linear_programme"]

#: DAQP's proximal weight ε for LPs (the objective's scale is the caller's: ε = 1 suits
#: costs and variables of order one).
_PROXIMAL_WEIGHT = 1.0
#: DAQP's infinity (DAQP_INF): a bound at ±this is absent.
_DAQP_INFINITY = 1e30
#: An answer whose constraints are off by more than this (relative to the data) is refused.
_FEASIBILITY_TOLERANCE = 1e-9
#: DAQP's exit flag of an optimal solution.
_OPTIMAL = 1
#: DAQP's ``sense`` of an equality row.
_EQUALITY = 5


def linear_programme(
    cost: np.ndarray,
    A_ub: np.ndarray,
    b_ub: np.ndarray,
    A_eq: np.ndarray,
    b_eq: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
) -> np.ndarray | None:
    """A minimiser of the LP above, or None when DAQP finds none or its answer fails the
    check of every constraint (± :data:`_FEASIBILITY_TOLERANCE`, relative). Infinite
    bounds (±inf) are absent bounds."""
    import daqp  # a core dependency (the default backend's solver)

    n = cost.size
    rows = np.vstack([A_ub, A_eq])
    upper_all = np.concatenate([upper, b_ub, b_eq])
    lower_all = np.concatenate([lower, np.full(b_ub.size, -np.inf), b_eq])
    upper_all = np.minimum(upper_all, _DAQP_INFINITY)
    lower_all = np.maximum(lower_all, -_DAQP_INFINITY)
    sense = np.zeros(upper_all.size, dtype=np.intc)
    sense[n + b_ub.size :] = _EQUALITY
    x, _, flag, _ = daqp.solve(
        np.zeros((n, n)), np.asarray(cost, dtype=float), rows, upper_all, lower_all, sense,
        eps_prox=_PROXIMAL_WEIGHT,
    )  # fmt: skip
    if flag != _OPTIMAL or not np.all(np.isfinite(x)):
        return None
    scale = 1.0 + float(np.abs(rows).max(initial=0.0)) * float(np.abs(x).max(initial=0.0))
    slack = _FEASIBILITY_TOLERANCE * scale
    ok = (
        np.all(x >= lower - slack)
        and np.all(x <= upper + slack)
        and np.all(A_ub @ x <= b_ub + slack)
        and np.all(np.abs(A_eq @ x - b_eq) <= slack)
    )
    return x if ok else None
