"""The O(n) stationarity certificate of check_solution: sound, and used for true minimisers."""

from __future__ import annotations

import numpy as np
import pytest

from boomplan.step.problem import (
    OPTIMALITY_TOLERANCE,
    StepProblem,
    _stationary_by_multiplier,
    _stationary_with,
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


def _true_multipliers(problem: StepProblem) -> np.ndarray:
    """λ with W x + Jᵀλ = 0 at the minimiser, by least squares on the KKT rows (independent)."""
    x = _minimiser(problem)
    return np.linalg.lstsq(problem.jacobian.T, -problem.weights * x, rcond=None)[0]


def _minimiser(problem: StepProblem) -> np.ndarray:
    # The KKT system [[W, Jᵀ], [J, 0]] [x; λ] = [0; e], solved whole (a third formula).
    n, J = problem.n, problem.jacobian
    K = np.block([[np.diag(problem.weights), J.T], [J, np.zeros((3, 3))]])
    return np.linalg.lstsq(K, np.concatenate([np.zeros(n), problem.error]), rcond=None)[0][:n]


def test_a_solvers_multipliers_certify_only_a_stationary_step():
    rng = np.random.default_rng(5)
    for _ in range(200):
        problem, x = _problem(rng, planar=False)
        lam = _true_multipliers(problem)
        assert _stationary_with(problem, x, lam, OPTIMALITY_TOLERANCE)
        other = x + 0.05 * np.linalg.svd(problem.jacobian)[2][-1]
        # The right λ of the minimiser does not make a step off the minimiser stationary.
        assert not _stationary_with(problem, other, lam, OPTIMALITY_TOLERANCE)
        assert not check_solution(problem, other, "test", 0.0, multipliers=lam).ok


@pytest.mark.parametrize("bad", ["nan", "zeros", "wrong sign", "wrong shape"])
def test_wrong_multipliers_only_cost_time(bad):
    """A backend's λ is a hint: a wrong one never accepts a wrong step nor refuses a right one."""
    rng = np.random.default_rng(3)
    for _ in range(50):
        problem, x = _problem(rng, planar=bool(rng.integers(2)))
        lam = _true_multipliers(problem)
        lam = {
            "nan": np.full(3, np.nan),
            "zeros": np.zeros(3),
            "wrong sign": -lam,
            "wrong shape": np.zeros(4),
        }[bad]
        if bad != "zeros" or np.any(x):
            assert not _stationary_with(problem, x, lam, OPTIMALITY_TOLERANCE)
        assert check_solution(problem, x, "test", 0.0, multipliers=lam).ok
        other = x + 0.05 * np.linalg.svd(problem.jacobian)[2][-1]
        assert not check_solution(problem, other, "test", 0.0, multipliers=lam).ok


def test_the_daqp_backend_hands_its_multipliers_to_the_check():
    pytest.importorskip("daqp")
    from boomplan.solvers.persistent import DAQPBackend

    rng = np.random.default_rng(9)
    backend = DAQPBackend()
    for _ in range(20):
        problem, x = _problem(rng, planar=False)
        solution = backend.solve(problem)
        assert solution.ok
        np.testing.assert_allclose(solution.dtheta, x, atol=1e-9)
        np.testing.assert_allclose(backend.multipliers(), _true_multipliers(problem), rtol=1e-6)
