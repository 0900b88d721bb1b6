"""The step problem's optional linear cost term c (awni-smooth's inertia-weighted smoothness).

Every QP backend is held to an independent answer: the KKT system of the equality-
constrained problem solved by numpy where no bound is active, and, where bounds are
active, the KKT conditions with the multipliers' signs (bounds' multipliers by least
squares, independently of the solver) plus SciPy's SLSQP as a second method.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.optimize import minimize

import boomplan
from boomplan.errors import InvalidInputError
from boomplan.paper.cases import paper_case
from boomplan.solvers.closed_form import ClosedFormSolver
from boomplan.solvers.persistent import make_backend
from boomplan.solvers.qp import QPStepSolver
from boomplan.solvers.sns import SNSStepSolver
from boomplan.step.problem import StepProblem, check_solution

N = 7
ONE_SHOT = ("daqp", "proxqp", "osqp", "quadprog")
PERSISTENT = ("daqp-native", "proxqp-persistent", "osqp-persistent")


def _problem(seed: int, bound: float = 10.0) -> StepProblem:
    """A random problem with a dense SPD H = diag(w) + A Aᵀ and a linear term."""
    rng = np.random.default_rng(seed)
    J = rng.normal(size=(3, N))
    A = rng.normal(size=(N, N))
    H = np.diag(rng.uniform(1.0, 6.0, N)) + A @ A.T / N
    c = rng.normal(size=N)
    e = 0.5 * rng.normal(size=3)
    return StepProblem(J, e, H, np.full(N, -bound), np.full(N, bound), linear=c)


def _kkt(problem: StepProblem) -> np.ndarray:
    """[H Jᵀ; J 0][x; λ] = [−c; e] by numpy (no bound active)."""
    assert problem.linear is not None
    H, J = problem.weights, problem.jacobian
    K = np.block([[H, J.T], [J, np.zeros((3, 3))]])
    return np.linalg.solve(K, np.concatenate([-problem.linear, problem.error]))[:N]


def _solver(name: str):
    if name == "quadprog":  # the GPL extra, outside the test extra: CI has none
        pytest.importorskip("quadprog")
    return QPStepSolver(name) if name in ONE_SHOT else make_backend(name)


@pytest.mark.parametrize("name", ONE_SHOT + PERSISTENT)
def test_backend_solves_the_linear_term_like_the_kkt_system(name):
    solver = _solver(name)
    for seed in range(3):  # the persistent backends: a set-up, then two updates
        problem = _problem(seed)
        solution = solver.solve(problem)
        assert solution.ok, solution.message
        np.testing.assert_allclose(solution.dtheta, _kkt(problem), atol=1e-7)
    # A persistent backend that kept the old c would be caught by the check and repeated
    # cold: count that as a fault here.
    assert getattr(solver, "cold_retries", 0) == 0


def _kkt_with_bounds_holds(problem: StepProblem, x: np.ndarray) -> bool:
    """Hx + c + Jᵀλ − μ_lo + μ_up = 0 with μ ≥ 0 on the bounds x sits on (numpy lstsq)."""
    assert problem.linear is not None
    on_lower = np.flatnonzero(x <= problem.lower + 1e-9)
    on_upper = np.flatnonzero(x >= problem.upper - 1e-9)
    columns = [problem.jacobian.T]
    columns += [-np.eye(N)[:, on_lower], np.eye(N)[:, on_upper]]
    M = np.hstack(columns)
    gradient = problem.weights @ x + problem.linear
    multipliers, *_ = np.linalg.lstsq(M, -gradient, rcond=None)
    residual = np.linalg.norm(M @ multipliers + gradient) / np.linalg.norm(gradient)
    bounds_mu = multipliers[3:]
    return bool(residual < 1e-6 and np.all(bounds_mu >= -1e-6))


@pytest.mark.parametrize("name", ONE_SHOT + PERSISTENT)
def test_backend_with_active_bounds_meets_kkt_and_slsqp(name):
    solver = _solver(name)
    for seed in range(3):
        free = _problem(seed)
        reach = np.abs(_kkt(free)).max()
        problem = StepProblem(
            free.jacobian,
            free.error,
            free.weights,
            np.full(N, -0.6 * reach),
            np.full(N, 0.6 * reach),
            linear=free.linear,
        )
        solution = solver.solve(problem)
        assert solution.ok, solution.message
        x = solution.dtheta
        assert np.any(np.isclose(np.abs(x), 0.6 * reach)), "the test needs an active bound"
        assert _kkt_with_bounds_holds(problem, x)
        np.testing.assert_allclose(x, _slsqp(problem), atol=1e-5)
    assert getattr(solver, "cold_retries", 0) == 0  # the updates carried the new c


def _slsqp(problem: StepProblem) -> np.ndarray:
    """The minimiser by SciPy's SLSQP (a second method)."""
    H, c, J, e = problem.weights, problem.linear, problem.jacobian, problem.error
    assert c is not None
    reference = minimize(
        lambda y: 0.5 * y @ H @ y + c @ y,
        np.zeros(N),
        jac=lambda y: H @ y + c,
        constraints=[{"type": "eq", "fun": lambda y: J @ y - e}],
        bounds=list(zip(problem.lower, problem.upper, strict=True)),
        method="SLSQP",
        options={"ftol": 1e-14, "maxiter": 500},
    )
    return reference.x


def test_stationarity_check_includes_the_linear_term():
    """The minimiser without c is refused for the problem with c; the one with c passes."""
    problem = _problem(4)
    without = StepProblem(
        problem.jacobian, problem.error, problem.weights, problem.lower, problem.upper
    )
    wrong = _kkt(replace(problem, linear=np.zeros(N)))
    assert not check_solution(problem, wrong, "test", 0.0).ok
    assert check_solution(without, wrong, "test", 0.0).ok
    assert check_solution(problem, _kkt(problem), "test", 0.0).ok


def test_closed_form_and_sns_refuse_a_linear_term():
    problem = _problem(5)
    for solver in (ClosedFormSolver("wln"), ClosedFormSolver("paper"), SNSStepSolver()):
        with pytest.raises(InvalidInputError, match="linear"):
            solver.solve(replace_weights_diagonal(problem))


def replace_weights_diagonal(problem: StepProblem) -> StepProblem:
    """The same problem with diagonal weights (so only the linear term is at fault)."""
    return StepProblem(
        problem.jacobian,
        problem.error,
        np.diag(problem.weights).copy(),
        problem.lower,
        problem.upper,
        linear=problem.linear,
    )


def _inertia_change(boom, plan) -> float:
    """Σ_k (d_k − d̂_k)ᵀ M(θ_k) (d_k − d̂_k), d̂_k = d_k−1 Δt_k/Δt_k−1, from plan.q (CRBA)."""
    motion = np.diff(plan.q, axis=0)
    lengths = plan.path.step_lengths[: len(motion)]
    total = 0.0
    for k in range(1, len(motion)):
        change = motion[k] - motion[k - 1] * (lengths[k] / lengths[k - 1])
        total += change @ boom.mass_matrix(plan.q[k]) @ change
    return total


def test_smoothness_term_reduces_the_inertia_weighted_change_of_motion(boom):
    case = paper_case(3)
    q0, path = case.start(boom), case.path(boom)
    off = boomplan.plan(boom, q0, path, method="awni-smooth", smoothness=0.0)
    on = boomplan.plan(boom, q0, path, method="awni-smooth")
    assert off.ok and on.ok
    assert on.settings["smoothness"] == 1.0 and off.settings["smoothness"] == 0.0
    assert _inertia_change(boom, on) < 0.5 * _inertia_change(boom, off)


def test_smoothness_option_is_checked(boom):
    case = paper_case(3)
    for bad in (-1.0, "a", True):
        with pytest.raises(InvalidInputError, match="smoothness"):
            boomplan.plan(boom, case.start(boom), case.path(boom), method="awni-smooth",
                          smoothness=bad)  # fmt: skip
