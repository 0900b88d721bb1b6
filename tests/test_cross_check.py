"""Along the paper's WNI paths (cases 3–6), the QP step equals the closed-form step.

Every Newton iteration of the closed-form WNI plan is recorded, and its step
problem is solved again by each QP backend. WNI keeps every joint well inside
its limits on these paths, so no bound is active and the two formulations must
agree to solver precision.
"""

from __future__ import annotations

import numpy as np
import pytest
import qpsolvers

import boomplan
from boomplan.paper.cases import CASES
from boomplan.solvers.closed_form import ClosedFormSolver
from boomplan.solvers.persistent import BACKENDS
from boomplan.solvers.registry import make_step_solver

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


class Recorder:
    """A step solver that records every problem it is given."""

    formulation = "closed-form"
    name = "wln"

    def __init__(self) -> None:
        self.inner = ClosedFormSolver("wln")
        self.problems = []

    def solve(self, problem):
        self.problems.append(problem)
        return self.inner.solve(problem)


@pytest.fixture(scope="module")
def wni_step_problems(boom):
    recorded = {}
    for number in (3, 4, 5, 6):
        case = CASES[number]
        recorder = Recorder()
        result = boomplan.plan(
            boom, case.start(boom), case.path(boom), method="wni", step_solver=recorder
        )
        assert result.ok, result.message
        recorded[number] = recorder.problems
    return recorded


@pytest.mark.parametrize("solver", SOLVERS)
def test_qp_step_equals_closed_form_along_wni_paths(wni_step_problems, solver):
    qp = make_step_solver("qp", solver)
    closed = ClosedFormSolver("wln")
    paper = ClosedFormSolver("paper")
    worst = 0.0
    count = 0
    for problems in wni_step_problems.values():
        assert len(problems) >= 100
        for problem in problems:
            reference = closed.solve(problem)
            # No bound active: the step is strictly inside the limit room.
            assert np.all(reference.dtheta > problem.lower) and np.all(
                reference.dtheta < problem.upper
            )
            solution = qp.solve(problem)
            assert solution.ok, solution.message
            worst = max(worst, float(np.max(np.abs(solution.dtheta - reference.dtheta))))
            literal = paper.solve(problem)
            np.testing.assert_allclose(literal.dtheta, reference.dtheta, atol=1e-12)
            count += 1
    assert count >= 400
    assert worst <= 1e-8, f"{solver}: max |Δθ_QP − Δθ_closed| = {worst:.3g} rad"


@pytest.mark.parametrize("number", [3, 4, 5, 6])
def test_whole_plans_agree_between_formulations(boom, number):
    case = CASES[number]
    for method in ("wni", "awni"):
        closed = boomplan.plan(
            boom, case.start(boom), case.path(boom), method=method, formulation="closed-form"
        )
        qp = boomplan.plan(boom, case.start(boom), case.path(boom), method=method, formulation="qp")
        assert closed.status == qp.status
        n = min(len(closed.q), len(qp.q))
        # Each step agrees to ~1e-12; differences accumulate only through the Newton
        # tolerance, which the plans share.
        np.testing.assert_allclose(closed.q[:n], qp.q[:n], atol=1e-7)
