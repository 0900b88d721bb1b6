"""The solver benchmark's verdict (benchmarks/judging.py), one check at a time.

In the manner of qpbenchmark's result checks: every test perturbs exactly one
thing (the status, the equality residual, a bound, the distance from the
reference) and asserts the verdict and the reason. The perturbations of the
recorded test set move the reference along the null space of J, where the cost
changes only to second order: a cost comparison cannot see them.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCHMARKS))
try:
    import step_problems
    from judging import ATOL, RTOL, Status, judge, status_from_text
finally:
    sys.path.remove(str(BENCHMARKS))

from boomplan.step import StepProblem, check_solution  # noqa: E402

#: The acceptance rule the benchmark used before: |f − f*| ≤ 1e-6 f* + 1e-12, f = ΔθᵀWΔθ.
OLD_RTOL, OLD_FLOOR = 1e-6, 1e-12


def old_judge_accepts(step: StepProblem, x: np.ndarray, reference: np.ndarray) -> bool:
    equality, violation = step.residuals(x)
    best = step.cost(reference)
    return (
        equality <= 1e-6
        and violation <= 1e-8
        and abs(step.cost(x) - best) <= OLD_RTOL * best + OLD_FLOOR
    )


@pytest.fixture(scope="module")
def records():
    return step_problems.load()


def null_direction(step: StepProblem) -> np.ndarray:
    """A unit (∞-norm) direction n with J n = 0 that leaves fixed joints still."""
    free = ~step.fixed
    basis = scipy.linalg.null_space(step.jacobian[:, free])
    n = np.zeros(step.n)
    n[free] = basis[:, 0]
    return n / np.max(np.abs(n))


def interior(record) -> bool:
    """A feasible reference with no bound active and a free joint to move."""
    step = record.step
    return (
        record.feasible
        and record.active_bounds == 0
        and np.count_nonzero(~step.fixed) > step.jacobian.shape[0]
        and np.max(np.abs(record.reference)) > 0.0
    )


# ----------------------------------------------------------------------------- recorded set
def test_every_reference_succeeds(records):
    for r in records:
        if r.feasible:
            assert judge(r.step, r.reference, Status.SOLVED, r.reference) == (True, ""), r.index


def test_null_space_moves_inside_the_old_cost_tolerance_fail(records):
    """The issue's audit: moves the old rule accepted, off by ~1e-3 relative, must fail."""
    moved = 0
    for r in filter(interior, records):
        step, ref = r.step, r.reference
        n = null_direction(step)
        # ΔQ = t² nᵀWn (the first-order term vanishes at the optimum): 90 % of the old margin.
        curvature = float(n @ (step.weight_matrix @ n))
        t = np.sqrt(0.9 * (OLD_RTOL * step.cost(ref) + OLD_FLOOR) / curvature)
        x = ref + t * n
        if step.residuals(x)[1] > 0.0:
            x = ref - t * n  # the other way, if this one leaves a bound
        if not old_judge_accepts(step, x, ref):
            continue
        moved += 1
        ok, why = judge(step, ref, Status.SOLVED, x)
        assert not ok, (r.index, t)
        assert why in ("not stationary", "off the reference")
    assert moved > 1000  # the audit found 1944 such problems


def test_a_move_the_planner_accepts_but_off_the_reference_fails(records):
    """10× the distance tolerance: check_solution passes, the reference test catches it."""
    caught = 0
    for r in filter(interior, records):
        step, ref = r.step, r.reference
        x = ref + 10.0 * (ATOL + RTOL * np.max(np.abs(ref))) * null_direction(step)
        if not check_solution(step, x, "test", 0.0).ok:
            continue  # tiny steps: the planner's stationarity test already rejects it
        caught += 1
        assert judge(step, ref, Status.SOLVED, x) == (False, "off the reference"), r.index
    assert caught > 100


def test_a_move_inside_the_distance_tolerance_succeeds(records):
    for r in filter(interior, records):
        step, ref = r.step, r.reference
        x = ref + 0.5 * RTOL * np.max(np.abs(ref)) * null_direction(step)
        assert judge(step, ref, Status.SOLVED, x) == (True, ""), r.index


def test_infeasible_problems_need_an_infeasible_status(records):
    infeasible = [r for r in records if not r.feasible]
    assert infeasible
    r = infeasible[0]
    assert judge(r.step, None, Status.INFEASIBLE, None) == (True, "")
    assert judge(r.step, None, Status.SOLVED, np.zeros(r.step.n)) == (
        False,
        "claims a solution of an infeasible problem",
    )
    assert judge(r.step, None, Status.ITERATION_LIMIT, None) == (False, "iteration limit")
    assert judge(r.step, None, Status.TIME_LIMIT, None) == (False, "time limit")
    assert judge(r.step, None, Status.FAILED, None) == (False, "infeasibility not detected")


# ----------------------------------------------------------------------------- synthetic
@pytest.fixture
def small():
    """n = 4, J = [I₃ | 0]: x* = (e, 0), joint 3 on its lower bound 0 (J's zero column)."""
    J = np.hstack([np.eye(3), np.zeros((3, 1))])
    e = np.array([0.01, -0.02, 0.005])
    step = StepProblem(J, e, np.ones(4), np.array([-1.0, -1.0, -1.0, 0.0]), np.ones(4))
    return step, np.array([0.01, -0.02, 0.005, 0.0])


def test_reference_of_the_small_problem_succeeds(small):
    step, ref = small
    assert judge(step, ref, Status.SOLVED, ref) == (True, "")


@pytest.mark.parametrize(
    ("status", "why"),
    [
        (Status.INFEASIBLE, "reported infeasible"),
        (Status.TIME_LIMIT, "time limit"),
        (Status.ITERATION_LIMIT, "iteration limit"),
        (Status.FAILED, "no solution found"),
    ],
)
def test_the_right_answer_without_a_solved_status_fails(small, status, why):
    step, ref = small
    assert judge(step, ref, status, ref) == (False, why)


def test_equality_residual_fails(small):
    step, ref = small
    assert judge(step, ref, Status.SOLVED, ref + np.array([2e-6, 0, 0, 0])) == (
        False,
        "equality residual",
    )
    # Inside the planner's 1e-6 m but 1e-7 rad off: the reference test still catches it.
    assert judge(step, ref, Status.SOLVED, ref + np.array([1e-7, 0, 0, 0]))[0] is False


def test_bound_violation_fails(small):
    step, ref = small
    x = ref + np.array([0, 0, 0, -1e-7])  # J x unchanged: only the bound is broken
    assert judge(step, ref, Status.SOLVED, x) == (False, "bound violation")


def test_a_stationarity_violation_fails(small):
    step, ref = small
    x = ref + np.array([0, 0, 0, 1e-3])  # joint 3 off its bound: feasible, not optimal
    assert judge(step, ref, Status.SOLVED, x) == (False, "not stationary")


@pytest.mark.parametrize("x", [None, np.zeros(3), np.array([np.nan, 0, 0, 0])])
def test_missing_or_malformed_answers_fail(small, x):
    step, ref = small
    ok, why = judge(step, ref, Status.SOLVED, x)
    assert not ok and why in ("no solution found", "malformed solution")


# ----------------------------------------------------------------------------- statuses
@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("primal infeasible", Status.INFEASIBLE),  # OSQP, QPALM
        ("QPSolverOutput.PROXQP_PRIMAL_INFEASIBLE", Status.INFEASIBLE),
        ("Status.PIQP_PRIMAL_INFEASIBLE", Status.INFEASIBLE),
        ("PrimalInfeasible", Status.INFEASIBLE),  # Clarabel
        ("Infeasible", Status.INFEASIBLE),  # HiGHS, DAQP's exit flag -1
        ("SCS returned -2: INFEASIBLE (primal infeasible, dual unbounded)", Status.INFEASIBLE),
        ("constraints are inconsistent, no solution", Status.INFEASIBLE),  # quadprog
        ("dual infeasible", Status.FAILED),
        ("DualInfeasible", Status.FAILED),
        ("unbounded", Status.FAILED),
        ("maximum iterations reached", Status.ITERATION_LIMIT),
        ("QPSolverOutput.PROXQP_MAX_ITER_REACHED", Status.ITERATION_LIMIT),
        ("iteration limit", Status.ITERATION_LIMIT),
        ("MaxIterations", Status.ITERATION_LIMIT),
        ("Time limit reached", Status.TIME_LIMIT),
        ("MaxTime", Status.TIME_LIMIT),
        ("unknown", Status.FAILED),  # CVXOPT, which does not detect infeasibility
        ("", Status.FAILED),
    ],
)
def test_solver_statuses_are_normalised(text, expected):
    assert status_from_text(False, text) is expected


def test_found_means_solved_whatever_the_text():
    assert status_from_text(True, "primal infeasible") is Status.SOLVED


# ----------------------------------------------------------------------------- reading statuses
@pytest.mark.parametrize("backend_name", ["daqp-native", "proxqp-persistent", "osqp-persistent"])
def test_persistent_backends_statuses_are_read(records, backend_name):
    """Solved on a feasible problem, infeasible on an infeasible one: the solver's own word."""
    sys.path.insert(0, str(BENCHMARKS))
    try:
        from solver_status import StatusReader
    finally:
        sys.path.remove(str(BENCHMARKS))
    from boomplan.solvers.persistent import make_backend

    backend = make_backend(backend_name, warm_start=False)
    reader = StatusReader(backend_name, backend)
    feasible = next(r for r in records if r.feasible)
    infeasible = next(r for r in records if not r.feasible)
    for record, expected in ((feasible, Status.SOLVED), (infeasible, Status.INFEASIBLE)):
        backend.reset()
        with reader.reading() as read:
            found, x = backend.raw_solve(record.step)
        status = read(found, None)
        assert status is expected, (backend_name, record.index, status)
        ok, why = judge(record.step, record.reference, status, x)
        assert ok, why
