"""Property-based tests: random start poses and straight moves, every method and formulation.

Whatever the start pose (anywhere inside the limits, limits included) and the
move, a plan never raises and what it returns is valid: every entry inside the
limits and finite, every target it claims reached within ξ, and under AWNI no
joint reverses and at most four boom joints move at once. Examples are drawn
by hypothesis from a fixed sequence (profile "boomplan" in conftest.py: 20 per
test in CI; BOOMPLAN_HYPOTHESIS_EXAMPLES=N for a longer run).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import event, given
from hypothesis import strategies as st
from invariants import assert_plan_invariants

import boomplan
from boomplan import PlanStatus
from boomplan.solvers.closed_form import ClosedFormSolver
from boomplan.solvers.qp import QPStepSolver
from boomplan.step.problem import OPTIMALITY_TOLERANCE, StepProblem, StepStatus

BOOMS = {"pump_boom_6": boomplan.paper_boom(), "pump_boom_5": boomplan.second_boom()}
COMBINATIONS = [(m, f) for m in ("ni", "wni", "awni") for f in ("closed-form", "qp")]

unit = st.floats(min_value=0.0, max_value=1.0)


@st.composite
def moves(draw):
    """(boom, q0, path, tolerance): a start pose inside the limits and a straight move."""
    boom = BOOMS[draw(st.sampled_from(sorted(BOOMS)))]
    fractions = np.array(draw(st.lists(unit, min_size=boom.nq, max_size=boom.nq)))
    q0 = np.clip(boom.lower + fractions * (boom.upper - boom.lower), boom.lower, boom.upper)
    azimuth = draw(st.floats(-np.pi, np.pi))
    elevation = draw(st.floats(-np.pi / 2, np.pi / 2))
    direction = np.array(
        [
            np.cos(elevation) * np.cos(azimuth),
            np.cos(elevation) * np.sin(azimuth),
            np.sin(elevation),
        ]
    )
    length = draw(st.floats(0.05, 2.0))
    step = draw(st.sampled_from([0.1, 0.25]))
    tolerance = draw(st.sampled_from([1e-4, 1e-5, 1e-3]))
    delta = direction * length
    return boom, q0, boomplan.line(boom.tip_position(q0), delta, step=step), tolerance


@pytest.mark.parametrize(("method", "formulation"), COMBINATIONS)
@given(case=moves())
def test_every_plan_is_valid(method, formulation, case):
    boom, q0, path, tolerance = case
    result = boomplan.plan(
        boom, q0, path, method=method, formulation=formulation, tolerance=tolerance
    )
    event(str(result.status))
    awni = method == "awni"
    assert_plan_invariants(
        result, tolerance=tolerance, max_boom_moving=4 if awni else None, no_reversal=awni
    )
    assert len(result.steps) == result.completed_steps
    assert np.array_equal(result.q[0], q0)
    if not result.ok:
        assert result.status in (
            PlanStatus.INFEASIBLE,
            PlanStatus.SINGULAR,
            PlanStatus.NOT_CONVERGED,
        ), result.message
        assert f"stopped at sub-trajectory {result.stopped_at} of {path.n_steps}" in (
            result.message
        )
    report = boomplan.evaluate(result)
    assert np.isfinite(report.E1) and np.isfinite(report.E2)
    assert np.all(np.isfinite(report.variation_deg))


@st.composite
def step_problems(draw):
    """Random step problems: Jacobians of boom-like scale, bounds that may pin or cut joints."""
    n = draw(st.integers(4, 8))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    J = rng.normal(size=(3, n)) * draw(st.sampled_from([1.0, 20.0, 60.0]))
    error = rng.normal(size=3) * draw(st.sampled_from([1e-4, 0.01, 0.1]))
    weights = rng.uniform(0.1, 50.0, size=n)
    room = draw(st.sampled_from([1e-3, 0.01, 1.0]))
    lower = -rng.uniform(0.0, room, size=n) * (rng.random(n) < 0.8)
    upper = rng.uniform(0.0, room, size=n) * (rng.random(n) < 0.8)
    return StepProblem(J, error, weights, lower, upper)


SOLVERS = [ClosedFormSolver("wln"), ClosedFormSolver("paper"), QPStepSolver("daqp")]


@pytest.mark.parametrize("solver", SOLVERS, ids=lambda s: s.name)
@given(problem=step_problems())
def test_every_step_answer_is_checked(solver, problem):
    solution = solver.solve(problem)
    event(str(solution.status))
    assert isinstance(solution.status, StepStatus)
    if solution.ok:
        x = solution.dtheta
        assert np.all(np.isfinite(x))
        assert np.all(x >= problem.lower) and np.all(x <= problem.upper)
        assert np.linalg.norm(problem.jacobian @ x - problem.error) <= 1e-6
        assert problem.stationarity_residual(x) <= OPTIMALITY_TOLERANCE
    else:
        assert solution.dtheta is None and solution.message


def test_paper_form_without_redundancy_is_the_plain_inverse():
    # Found by test_every_step_answer_is_checked: with three free joints N = I - J⁺J is
    # rounding noise, which the literal eq. (15) solve used to amplify into a wrong step.
    from boomplan.solvers.closed_form import paper_step

    rng = np.random.default_rng(5)
    for _ in range(50):
        J = rng.normal(size=(3, 3)) * 20.0
        e = rng.normal(size=3) * 0.05
        step = paper_step(J, e, rng.uniform(0.5, 6.0, size=3))
        np.testing.assert_allclose(step, np.linalg.solve(J, e), rtol=1e-9, atol=1e-15)
