"""The O(n) stationarity certificate of check_solution: sound, and used for true minimisers."""

from __future__ import annotations

import numpy as np
import pytest

from boomplan.step.problem import (
    OPTIMALITY_TOLERANCE,
    StepProblem,
    _stationary_by_multiplier,
    check_solution,
)


def _problem(rng, planar: bool) -> tuple[StepProblem, np.ndarray]:
    """A random step problem and its minimiser without active bounds (W⁻¹Jᵀ(JW⁻¹Jᵀ)⁻¹e)."""
    n = int(rng.integers(4, 10))
    J = rng.standard_normal((3, n)) * 10.0
    if planar:
        J[1] = 0.0  # a planar move: no joint moves the tip along y
    e = rng.standard_normal(3) * 0.05
    if planar:
        e[1] = 0.0
    w = rng.uniform(1.0, 10.0, n)
    JW = J / w
    x = JW.T @ np.linalg.lstsq(JW @ J.T, e, rcond=None)[0]
    lower, upper = -np.ones(n), np.ones(n)
    return StepProblem(J, e, w, lower, upper), x


@pytest.mark.parametrize("planar", [False, True])
def test_minimisers_are_certified_and_others_are_not(planar):
    rng = np.random.default_rng(7)
    for _ in range(200):
        problem, x = _problem(rng, planar)
        # The minimiser, found by an independent formula: certified without the full check.
        assert _stationary_by_multiplier(problem, x, OPTIMALITY_TOLERANCE)
        # A null-space component keeps J Δθ = e but is not the minimiser: never certified,
        # and check_solution (which then runs the full check) refuses it.
        null = np.linalg.svd(problem.jacobian)[2][-1]
        other = x + 0.05 * null
        assert not _stationary_by_multiplier(problem, other, OPTIMALITY_TOLERANCE)
        assert problem.stationarity_residual(other) > OPTIMALITY_TOLERANCE
        assert not check_solution(problem, other, "test", 0.0).ok


def test_certificate_never_accepts_what_the_full_check_refuses():
    rng = np.random.default_rng(11)
    certified = 0
    for _ in range(500):
        problem, x = _problem(rng, planar=bool(rng.integers(2)))
        candidate = x + rng.standard_normal(x.size) * 10.0 ** rng.uniform(-9, -2)
        if _stationary_by_multiplier(problem, candidate, OPTIMALITY_TOLERANCE):
            certified += 1
            assert problem.stationarity_residual(candidate) <= OPTIMALITY_TOLERANCE
    assert 0 < certified < 500  # both outcomes were exercised
