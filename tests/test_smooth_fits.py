"""awni-smooth's quick feasibility test (methods.smooth._fits) against the exact LP.

``_fits`` decides whether the rate box needs the widening LP at all; a True must be a
real point of the box solving J Δθ = e (else awni-smooth would skip a widening it needs),
and it should find one wherever one is easy to find (else the LP runs for nothing)."""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

from boomplan.methods.smooth import _FIT_SLACK, _fits, _saturated_fit


def _feasible(J, e, lower, upper) -> bool:
    """Exact: some Δθ in [lower, upper] with J Δθ = e (HiGHS)."""
    result = linprog(
        np.zeros(J.shape[1]),
        A_eq=J,
        b_eq=e,
        bounds=list(zip(lower, upper, strict=True)),
        method="highs",
    )
    return result.status == 0


def _problems(seed: int, count: int):
    """Random boom-like step problems: a 3 × 7 Jacobian, a small target step, weights
    1…6, and boxes from loose to tight (some joints pinned, some boxes excluding 0)."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        J = rng.normal(size=(3, 7)) * rng.uniform(1.0, 30.0, size=7)
        e = rng.normal(size=3) * 0.05
        w = rng.uniform(1.0, 6.0, size=7)
        centre = rng.normal(size=7) * 0.002
        half = rng.uniform(0.0, 0.01, size=7) * (rng.random(7) > 0.1)  # ~10 % pinned
        yield J, e, w, centre - half, centre + half


def _first_candidate(J, e, w, lower, upper) -> bool:
    """The test's first candidate alone (the weighted least-norm step with its passes)."""
    free = upper - lower > 0.0
    base = np.where(free, 0.0, 0.5 * (lower + upper))
    return not np.any(lower > upper) and _saturated_fit(
        J, e, w, base, free, lower, upper, _FIT_SLACK
    )


def test_a_fit_is_a_point_of_the_box_that_reaches_the_target():
    found = first = feasible_boxes = 0
    for J, e, w, lower, upper in _problems(seed=3, count=400):
        feasible = _feasible(J, e, lower, upper)
        feasible_boxes += feasible
        if _fits(J, e, w, lower, upper):
            assert feasible  # never a fit where no step exists
            found += 1
        first += _first_candidate(J, e, w, lower, upper)
    # Here 305 of the 400 boxes hold a step; the weighted least-norm step alone (the
    # test's first pass, all it did before the saturation passes) lies inside 93 of
    # them; with the passes the first candidate finds 293, and with the second (the
    # box's own scale from its midpoint) the test finds all 305.
    assert feasible_boxes > 250
    assert found >= 0.95 * feasible_boxes
    assert found > first


def test_tight_rate_boxes_fit_in_their_own_scale():
    """awni-smooth's rate boxes are narrow (a few mrad) around the previous motion, with
    AWNI's weights (1…6) far from the box's scale: the weighted step leaves such a box
    where a point of it still reaches e. The second candidate finds those."""
    rng = np.random.default_rng(11)
    missed_by_first = 0
    for _ in range(200):
        J = rng.normal(size=(3, 7)) * rng.uniform(1.0, 30.0, size=7)
        centre = rng.normal(size=7) * 0.01
        half = rng.uniform(0.0005, 0.002, size=7)
        inside = centre + rng.uniform(-0.9, 0.9, size=7) * half  # a point of the box
        e = J @ inside
        w = rng.choice([0.1, 1.0, 6.0], size=7)
        lower, upper = centre - half, centre + half
        assert _fits(J, e, w, lower, upper)
        missed_by_first += not _first_candidate(J, e, w, lower, upper)
    assert missed_by_first > 20  # the case the second candidate is for


def test_the_saturation_passes_find_what_the_first_pass_misses():
    """A box where the least-norm step leaves it but holding that joint at its bound and
    re-solving the rest lands inside: the first pass alone says no, the test says yes."""
    J = np.array([[1.0, 1.0, 0.0, 0.0], [0.0, 1.0, 1.0, 0.0], [0.0, 0.0, 1.0, 1.0]])
    e = np.array([1.0, 0.0, 0.0])
    w = np.ones(4)
    # Least-norm step: (0.75, 0.25, -0.25, 0.25); joint 2 may not go below -0.1.
    lower = np.array([-2.0, -2.0, -0.1, -2.0])
    upper = np.full(4, 2.0)
    step = J.T @ np.linalg.solve(J @ J.T, e)
    assert step[2] < lower[2]
    assert _fits(J, e, w, lower, upper)
    assert _feasible(J, e, lower, upper)
    # Pinned the other way (joint 2 held at +0.5 and joint 3 at 0): no point exists.
    lower2, upper2 = lower.copy(), upper.copy()
    lower2[1] = upper2[1] = 3.0
    lower2[3] = upper2[3] = 0.0
    assert not _feasible(J, e, lower2, upper2)
    assert not _fits(J, e, w, lower2, upper2)


def _planar_problems(seed: int, count: int):
    """Boom-like step problems: a slew column and five pitch columns whose x and y rows
    are proportional (a boom's pitch joints move the tip in one vertical plane), tight
    boxes (some joints pinned). Once the slew is held at a bound, the free pitch joints
    span only that plane: a 3 × 3 solve of theirs is singular up to rounding."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        phi = rng.uniform(0.0, 2.0 * np.pi)
        u = np.array([np.cos(phi), np.sin(phi)])
        J = np.zeros((3, 6))
        J[:2, 0] = rng.uniform(2.0, 30.0) * np.array([-u[1], u[0]])
        J[:2, 1:] = np.outer(u, rng.normal(size=5) * 10.0)
        J[2, 1:] = rng.normal(size=5) * 5.0
        centre = rng.normal(size=6) * 0.001
        half = rng.uniform(0.0, 0.001, size=6) * (rng.random(6) > 0.2)
        e = J @ (centre + rng.uniform(-1.5, 1.5, size=6) * half)
        w = rng.choice([0.05, 0.4, 1.0, 3.0, 5.0], size=6)
        yield J, e, w, centre - half, centre + half


def test_no_fit_from_a_singular_free_set():
    # Before the residual check, 57 of these 600 boxes (of the 293 with no step) got a
    # True from a step inside the box that missed e by up to ~1e-3 m: awni-smooth then
    # skipped the widening it needed (a fuzzed plan stopped 2 targets early).
    found = feasible_boxes = 0
    for J, e, w, lower, upper in _planar_problems(seed=1, count=600):
        feasible = _feasible(J, e, lower, upper)
        feasible_boxes += feasible
        if _fits(J, e, w, lower, upper):
            assert feasible
            found += 1
    assert feasible_boxes > 200 and found >= 0.8 * feasible_boxes


def test_no_fit_from_an_infinite_box():
    # An unbounded joint: the second candidate's midpoint and weight 1/half-width² are
    # NaN and 0, its step NaN, which no comparison with the bounds ever rejected.
    J = np.array([[1.0, 0.0, 0.0, 1.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]])
    e = np.array([0.0, 5.0, 0.0])  # joint 1 alone reaches y, and only to 0.01
    w = np.ones(4)
    lower, upper = np.full(4, -0.01), np.full(4, 0.01)
    for lo, hi in ((-np.inf, np.inf), (-np.inf, 0.01), (-0.01, np.inf)):
        lower[0], upper[0] = lo, hi
        assert not _feasible(J, e, lower, upper)
        with np.errstate(all="ignore"):
            assert not _fits(J, e, w, lower, upper)
