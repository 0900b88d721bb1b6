"""Injected solver faults: detected, never used, then a fallback or a clear stop.

Two stand-ins: a StepSolver that wraps a real one and corrupts its answers
(while claiming success), and a fake qpsolvers backend registered under the
name "faulty", so that the faults also pass through QPStepSolver's own path.
"""

from __future__ import annotations

import numpy as np
import pytest
import qpsolvers
import qpsolvers.solvers
from invariants import assert_plan_invariants

import boomplan
from boomplan import EventKind, PlanStatus
from boomplan.solvers.qp import QPStepSolver
from boomplan.step.problem import StepProblem, StepSolution, StepStatus

#: What the planner's message must say for each fault.
STEP_SOLVER_FAULTS = {
    "none": "returned NoneType, not a StepSolution",
    "not_a_solution": "returned ndarray, not a StepSolution",
    "raise": "raised RuntimeError: backend exploded",
    "nan": "non-finite step",
    "wrong_shape": "returned shape",
    "equality": "fails the checks",
    "bound": "fails the checks",
    "huge": "fails the checks",
    "not_minimiser": "not the minimiser",
}


def corrupt(fault: str, problem: StepProblem, x: np.ndarray) -> np.ndarray | None:
    """A wrong answer of kind ``fault`` to ``problem``, whose right answer is ``x``."""
    J = problem.jacobian
    if fault == "nan":
        return np.full_like(x, np.nan)
    if fault == "wrong_shape":
        return x[:-1]
    if fault == "equality":  # the tip would land 1 cm off
        return x + np.linalg.pinv(J) @ np.array([0.01, 0.0, 0.0])
    if fault == "huge":
        return x + 1e6
    # Null-space moves keep J x = e: only the bounds or the optimality check see them.
    movable = np.flatnonzero(problem.upper > problem.lower)
    null = np.zeros_like(x)
    null[movable] = np.linalg.svd(J[:, movable])[2][-1]
    # The range of t for which x + t·null stays inside the bounds.
    with np.errstate(divide="ignore", invalid="ignore"):
        a, b = (problem.lower - x) / null, (problem.upper - x) / null
    nonzero = np.abs(null) > 1e-12
    t_low = np.max(np.minimum(a, b)[nonzero])
    t_high = np.min(np.maximum(a, b)[nonzero])
    reach = t_high if t_high >= -t_low else t_low
    if fault == "bound":  # 1 mrad past the first bound met
        return x + null * (reach + np.sign(reach) * 1e-3 / np.max(np.abs(null)))
    if fault == "not_minimiser":  # inside the bounds, but not the minimum of Q
        assert abs(reach) > 1e-9, "no room for a null-space move"
        return x + null * reach / 2
    raise ValueError(fault)


class FaultyStepSolver:
    """Wraps a real step solver; from call ``after + 1`` on, answers wrongly and claims success."""

    formulation = "qp"

    def __init__(self, fault: str, after: int = 0) -> None:
        self.name = f"faulty-{fault}"
        self.fault = fault
        self.after = after
        self.calls = 0
        self.inner = QPStepSolver("daqp")

    def solve(self, problem: StepProblem):
        self.calls += 1
        good = self.inner.solve(problem)
        if self.calls <= self.after or not good.ok:
            return good
        if self.fault == "none":
            return None
        if self.fault == "not_a_solution":
            return good.dtheta
        if self.fault == "raise":
            raise RuntimeError("backend exploded")
        bad = corrupt(self.fault, problem, good.dtheta)
        return StepSolution(StepStatus.SOLVED, bad, 0.0, 0.0, self.name)


@pytest.fixture(scope="module")
def move(boom, q_paper):
    return q_paper, boomplan.line(boom.tip_position(q_paper), [0.6, 0.0, -0.3])


@pytest.mark.parametrize("method", ["wni", "awni"])
@pytest.mark.parametrize("fault", sorted(STEP_SOLVER_FAULTS))
def test_step_solver_fault_without_fallback_stops_cleanly(boom, move, fault, method):
    q0, path = move
    faulty = FaultyStepSolver(fault, after=4)  # sub-trajectories 1-2 use good answers
    result = boomplan.plan(boom, q0, path, method=method, step_solver=faulty)
    assert result.status is PlanStatus.SOLVER_FAILED
    assert STEP_SOLVER_FAULTS[fault] in result.message
    assert f"stopped at sub-trajectory {result.stopped_at} of {path.n_steps}" in result.message
    assert 1 <= result.completed_steps < path.n_steps
    assert_plan_invariants(result, no_reversal=method == "awni")
    # What was planned before the fault is what the good solver plans.
    good = boomplan.plan(boom, q0, path, method=method, formulation="qp", solver="daqp")
    np.testing.assert_array_equal(result.q, good.q[: len(result.q)])


@pytest.mark.parametrize("fallback", ["daqp", "wln"])
@pytest.mark.parametrize("fault", sorted(STEP_SOLVER_FAULTS))
def test_step_solver_fault_with_fallback_completes_with_the_fallback(boom, move, fault, fallback):
    q0, path = move
    faulty = FaultyStepSolver(fault)  # every answer is wrong
    result = boomplan.plan(boom, q0, path, method="awni", step_solver=faulty, fallback=fallback)
    assert result.ok, result.message
    assert_plan_invariants(result, max_boom_moving=4, no_reversal=True)
    failures = result.events_of(EventKind.SOLVER_FAILURE)
    assert len(failures) == path.n_steps and STEP_SOLVER_FAULTS[fault] in failures[0].detail
    assert len(result.events_of(EventKind.FALLBACK)) == path.n_steps
    # The primary fails at its first solve of every target, so the fallback plans it all:
    # the same plan as the fallback alone, bit for bit.
    alone = boomplan.plan(
        boom,
        q0,
        path,
        method="awni",
        formulation="closed-form" if fallback == "wln" else "qp",
        solver=fallback,
    )
    np.testing.assert_array_equal(result.q, alone.q)


def test_a_failing_fallback_is_reported_with_both_failures(boom, move):
    q0, path = move
    result = boomplan.plan(
        boom,
        q0,
        path,
        method="wni",
        step_solver=FaultyStepSolver("nan"),
        fallback=FaultyStepSolver("raise"),
    )
    assert result.status is PlanStatus.SOLVER_FAILED and result.completed_steps == 0
    assert "faulty-nan failed" in result.message and "faulty-raise" in result.message
    assert "backend exploded" in result.message


def test_infeasible_and_singular_steps_do_not_trigger_the_fallback(boom, q_paper):
    # A target beyond the reach is infeasible or singular, not a solver fault: the
    # fallback is not asked (it would fail the same way).
    path = boomplan.line(boom.tip_position(q_paper), [40.0, 0, 0])
    result = boomplan.plan(boom, q_paper, path, method="wni", fallback="wln")
    assert result.status in (PlanStatus.INFEASIBLE, PlanStatus.SINGULAR)
    assert not result.events_of(EventKind.FALLBACK)
    assert not result.events_of(EventKind.SOLVER_FAILURE)


# ----------------------------------------------------------------------------- fake backend
#: What the fake "faulty" qpsolvers backend does, and the reason the plan must give.
BACKEND_FAULTS = {
    "raise": "faulty raised RuntimeError: backend exploded",
    "nan": "non-finite step",
    "equality": "fails the checks",
    "bound": "fails the checks",
    "huge": "fails the checks",
    "not_minimiser": "not the minimiser",
    "not_found": "found no solution although a feasible step exists",
    "found_without_x": "solver returned no solution",
}


@pytest.fixture
def faulty_backend(monkeypatch):
    """Register a qpsolvers backend "faulty" whose mode the test sets."""
    state = {"fault": None, "calls": 0}

    def solve(problem, initvals=None, verbose=False, **kwargs):
        state["calls"] += 1
        good = qpsolvers.solvers.solve_function["daqp"](problem, initvals, verbose)
        fault = state["fault"]
        if fault is None:
            return good
        if fault == "raise":
            raise RuntimeError("backend exploded")
        if fault == "not_found":
            return qpsolvers.Solution(problem)  # found stays None
        bad = qpsolvers.Solution(problem)
        bad.found = True
        if fault == "found_without_x":
            return bad
        step = StepProblem(problem.A, problem.b, np.diag(problem.P), problem.lb, problem.ub)
        bad.x = corrupt(fault, step, good.x)
        return bad

    monkeypatch.setitem(qpsolvers.solvers.solve_function, "faulty", solve)
    monkeypatch.setattr(qpsolvers, "available_solvers", [*qpsolvers.available_solvers, "faulty"])
    return state


@pytest.mark.parametrize("fault", sorted(BACKEND_FAULTS))
def test_faulty_qp_backend_is_caught_by_the_qp_step_solver(boom, move, faulty_backend, fault):
    q0, path = move
    faulty_backend["fault"] = fault
    result = boomplan.plan(boom, q0, path, method="awni", formulation="qp", solver="faulty")
    assert result.status is PlanStatus.SOLVER_FAILED and result.completed_steps == 0
    assert BACKEND_FAULTS[fault] in result.message
    assert np.array_equal(result.q, q0[None, :])  # nothing of the wrong step was kept
    with_fallback = boomplan.plan(boom, q0, path, method="awni", solver="faulty", fallback="proxqp")
    assert with_fallback.ok, with_fallback.message
    assert_plan_invariants(with_fallback, max_boom_moving=4, no_reversal=True)
    assert faulty_backend["calls"] > 0


def test_the_fake_backend_gives_correct_plans_when_it_is_not_faulty(boom, move, faulty_backend):
    # The harness itself: with no fault the "faulty" backend is daqp.
    q0, path = move
    result = boomplan.plan(boom, q0, path, method="awni", solver="faulty")
    reference = boomplan.plan(boom, q0, path, method="awni", solver="daqp")
    assert result.ok and np.array_equal(result.q, reference.q)
