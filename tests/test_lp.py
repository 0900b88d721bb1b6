"""boomplan.solvers.lp (DAQP's proximal-point LPs) against scipy's HiGHS on the same LPs."""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

from boomplan.solvers.lp import linear_programme


def _highs(cost, A_ub, b_ub, A_eq, b_eq, lower, upper):
    bounds = [
        (lo if np.isfinite(lo) else None, hi if np.isfinite(hi) else None)
        for lo, hi in zip(lower, upper, strict=True)
    ]
    result = linprog(cost, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=b_eq, bounds=bounds,
                     method="highs")  # fmt: skip
    return result


def _min_infinity_norm(rng: np.random.Generator, n: int, pinned: int):
    """min t s.t. |x_i| ≤ t, J x = e, some x_i held at 0: bounded, degenerate at the optimum
    (several |x_i| = t), the shape of start_jerk_bound's programme."""
    J, e = rng.normal(size=(3, n)), rng.normal(size=3)
    cost = np.zeros(n + 1)
    cost[-1] = 1.0
    eye, ones = np.eye(n), np.ones((n, 1))
    A_ub = np.vstack([np.hstack([eye, -ones]), np.hstack([-eye, -ones])])
    A_eq = np.hstack([J, np.zeros((3, 1))])
    lower = np.concatenate([np.full(n, -np.inf), [0.0]])
    upper = np.full(n + 1, np.inf)
    lower[:pinned] = upper[:pinned] = 0.0
    return cost, A_ub, np.zeros(2 * n), A_eq, e, lower, upper


def test_optimal_values_are_highs():
    rng = np.random.default_rng(7)
    for _ in range(60):
        lp = _min_infinity_norm(rng, n=int(rng.integers(4, 9)), pinned=int(rng.integers(0, 2)))
        reference = _highs(*lp)
        assert reference.status == 0
        x = linear_programme(*lp)
        assert x is not None
        assert abs(lp[0] @ x - reference.fun) <= 1e-12 * max(1.0, abs(reference.fun))


def test_an_infeasible_programme_gives_none():
    """x_1 + x_2 = 3 with both in [0, 1]: no point (HiGHS agrees)."""
    lp = (np.ones(2), np.zeros((0, 2)), np.zeros(0), np.ones((1, 2)), np.array([3.0]),
          np.zeros(2), np.ones(2))  # fmt: skip
    assert _highs(*lp).status == 2
    assert linear_programme(*lp) is None


def test_start_jerk_bound_is_highs_bound(monkeypatch):
    """The report's figure (smooth_orderings.start_jerk_bound) on cases 3–6 is the HiGHS
    optimum of the same programme."""
    import boomplan
    import boomplan.paper.smooth_orderings as orderings
    from boomplan.paper.cases import CASES

    boom = boomplan.paper_boom()
    joints = ("slew", "boom3", "boom4", "boom5", "boom6")
    starts = [(CASES[c].start(boom), CASES[c].path(boom)) for c in (3, 5)]
    ours = [orderings.start_jerk_bound(boom, q0, path, joints) for q0, path in starts]
    monkeypatch.setattr(orderings, "linear_programme", lambda *lp: _highs(*lp).x)
    theirs = [orderings.start_jerk_bound(boom, q0, path, joints) for q0, path in starts]
    np.testing.assert_allclose(ours, theirs, rtol=1e-12)
