"""The step problem: the paper's closed form, its least-norm form and the QP, cross-checked."""

from __future__ import annotations

import numpy as np
import pytest
import qpsolvers

from boomplan.solvers.closed_form import ClosedFormSolver, paper_step, weighted_least_norm_step
from boomplan.solvers.persistent import BACKENDS
from boomplan.solvers.qp import QPStepSolver
from boomplan.solvers.registry import make_step_solver
from boomplan.step.problem import StepProblem, StepStatus

# The qpsolvers backends installed, and boomplan's persistent backends.
SOLVERS = [
    pytest.param(
        s,
        id=s,
        marks=pytest.mark.skipif(
            s not in qpsolvers.available_solvers, reason=f"{s} is not installed (optional)"
        ),
    )
    for s in ("daqp", "proxqp", "osqp", "quadprog")
] + list(BACKENDS)


def random_problem(rng, n=7, bound=1.0, fixed=()):
    J = rng.normal(size=(3, n)) * 20.0
    e = rng.normal(size=3) * 0.05
    W = rng.uniform(0.5, 6.0, size=n)
    lower, upper = -np.full(n, bound), np.full(n, bound)
    for i in fixed:
        lower[i] = upper[i] = 0.0
    return StepProblem(J, e, W, lower, upper)


def kkt_step(problem: StepProblem) -> np.ndarray:
    """Independent reference: solve the KKT system of min ½xᵀWx s.t. Jx = e on the free joints."""
    free = ~problem.fixed
    J, W = problem.jacobian[:, free], np.diag(problem.weights[free])
    n = J.shape[1]
    kkt = np.block([[W, J.T], [J, np.zeros((3, 3))]])
    x = np.zeros(problem.n)
    x[free] = np.linalg.solve(kkt, np.concatenate([np.zeros(n), problem.error]))[:n]
    return x


def test_paper_form_equals_weighted_least_norm():
    rng = np.random.default_rng(10)
    worst = 0.0
    for _ in range(200):
        p = random_problem(rng)
        a = paper_step(p.jacobian, p.error, p.weights)
        b = weighted_least_norm_step(p.jacobian, p.error, p.weights)
        worst = max(worst, float(np.max(np.abs(a - b))))
        np.testing.assert_allclose(p.jacobian @ a, p.error, atol=1e-12)
    assert worst <= 1e-12


def test_closed_form_equals_kkt_reference():
    rng = np.random.default_rng(11)
    for variant in ("wln", "paper"):
        solver = ClosedFormSolver(variant)
        for _ in range(50):
            p = random_problem(rng, fixed=(1, 2))
            solution = solver.solve(p)
            assert solution.ok
            np.testing.assert_allclose(solution.dtheta, kkt_step(p), atol=1e-12)
            assert solution.dtheta[1] == 0.0 and solution.dtheta[2] == 0.0


def test_full_weight_matrix_least_norm_equals_kkt():
    rng = np.random.default_rng(12)
    for _ in range(20):
        p = random_problem(rng)
        A = rng.normal(size=(7, 7))
        H = A @ A.T + 7 * np.eye(7)
        x = weighted_least_norm_step(p.jacobian, p.error, H)
        kkt = np.block([[H, p.jacobian.T], [p.jacobian, np.zeros((3, 3))]])
        ref = np.linalg.solve(kkt, np.concatenate([np.zeros(7), p.error]))[:7]
        np.testing.assert_allclose(x, ref, atol=1e-12)


@pytest.mark.parametrize("solver", SOLVERS)
def test_qp_equals_closed_form_without_active_bounds(solver):
    rng = np.random.default_rng(13)
    qp = make_step_solver("qp", solver)
    for _ in range(50):
        p = random_problem(rng, bound=10.0, fixed=(0,))
        reference = ClosedFormSolver().solve(p)
        solution = qp.solve(p)
        assert solution.ok, solution.message
        np.testing.assert_allclose(solution.dtheta, reference.dtheta, atol=1e-8)
        assert solution.equality_residual <= 1e-9
        assert solution.dtheta[0] == 0.0  # masked joint exactly still


@pytest.mark.parametrize("solver", SOLVERS)
def test_qp_respects_active_bounds_and_beats_closed_form_saturation(solver):
    rng = np.random.default_rng(14)
    qp = make_step_solver("qp", solver)
    checked = 0
    for _ in range(200):
        p = random_problem(rng, bound=0.004)
        solution = qp.solve(p)
        if not solution.ok:
            continue
        checked += 1
        assert np.all(solution.dtheta >= p.lower) and np.all(solution.dtheta <= p.upper)
        assert p.residuals(solution.dtheta)[0] <= 1e-6
        saturated = ClosedFormSolver().solve(p)
        if saturated.ok:  # the QP is the optimum; the saturation rule is only feasible
            assert p.cost(solution.dtheta) <= p.cost(saturated.dtheta) * (1 + 1e-6) + 1e-15
    assert checked > 20


def test_closed_form_saturation_never_leaves_bounds():
    rng = np.random.default_rng(15)
    solver = ClosedFormSolver()
    solved = 0
    for _ in range(300):
        p = random_problem(rng, bound=0.003)
        solution = solver.solve(p)
        if solution.ok:
            solved += 1
            assert np.all(solution.dtheta >= p.lower) and np.all(solution.dtheta <= p.upper)
            np.testing.assert_allclose(p.jacobian @ solution.dtheta, p.error, atol=1e-9)
        else:
            assert solution.status in (StepStatus.INFEASIBLE, StepStatus.SINGULAR)
            assert solution.dtheta is None and solution.message
    assert solved > 30


def test_singular_jacobian_is_reported_not_solved():
    # A fully stretched planar chain: every column is perpendicular to the line.
    J = np.zeros((3, 4))
    J[2, :] = [40.0, 30.0, 20.0, 10.0]
    J[1, 0] = 40.0  # the slew moves the tip sideways
    p = StepProblem(J, np.array([0.1, 0.0, 0.0]), np.ones(4), -np.ones(4), np.ones(4))
    solvers = [ClosedFormSolver("wln"), ClosedFormSolver("paper"), QPStepSolver("daqp")]
    for solver in solvers + [make_step_solver("qp", name) for name in BACKENDS]:
        solution = solver.solve(p)
        assert solution.status is StepStatus.SINGULAR
        assert solution.dtheta is None and "singular" in solution.message


@pytest.mark.parametrize("solver", SOLVERS)
def test_infeasible_bounds_are_reported(solver):
    rng = np.random.default_rng(16)
    J = rng.normal(size=(3, 7)) * 20.0
    J[2] = np.abs(J[2]) + 1.0  # every joint, moving forward, raises the tip
    # Forward-only joints cannot lower the tip: no step reaches e.
    p = StepProblem(J, np.array([0.0, 0.0, -0.01]), np.ones(7), np.zeros(7), np.ones(7))
    solution = make_step_solver("qp", solver).solve(p)
    assert solution.status is StepStatus.INFEASIBLE, solution.message
    assert solution.dtheta is None
    assert ClosedFormSolver().solve(p).status is StepStatus.INFEASIBLE


def test_closed_form_saturation_holds_each_joint_at_the_bound_it_crossed():
    """WNI's closed form saturates a joint at the bound it would leave (§4.2); held there,
    the others solve the rest. With one joint pushed below its lower bound, the answer
    must hold it at that lower bound, which the brute-force optimum over that face confirms."""
    J = np.array([[1.0, 1.0, 0.0, 0.0], [0.0, 1.0, 1.0, 0.0], [0.0, 0.0, 1.0, 1.0]])
    e = np.array([-0.3, 0.0, 0.0])
    W = np.ones(4)
    lower, upper = np.array([-0.05, -1.0, -1.0, -1.0]), np.array([0.05, 1.0, 1.0, 1.0])
    problem = StepProblem(J, e, W, lower, upper)
    free = weighted_least_norm_step(J, e, W)
    assert free[0] < lower[0]  # unbounded, joint 0 would go below its lower bound
    solution = ClosedFormSolver("wln").solve(problem)
    assert solution.ok
    assert solution.dtheta[0] == lower[0]
    # Held at −0.05, joints 1–3 are fixed by J (3 equations, 3 unknowns): solve directly.
    rest = np.linalg.solve(J[:, 1:], e - J[:, 0] * lower[0])
    np.testing.assert_allclose(solution.dtheta[1:], rest, atol=1e-12)
