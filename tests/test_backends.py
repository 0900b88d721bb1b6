"""The persistent QP backends: selection by name, warm starts, and answers equal to a reference.

The closed-form cross-checks of test_cross_check.py and the bound / infeasibility
tests of test_step.py run on these backends too (they are in those files'
SOLVERS). Here: what is particular to keeping a solver alive between problems.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sparse

import boomplan
from boomplan.paper.cases import CASES
from boomplan.solvers.closed_form import ClosedFormSolver
from boomplan.solvers.persistent import BACKENDS, DAQPBackend, make_backend
from boomplan.solvers.registry import DEFAULT_QP_BACKEND, make_step_solver
from boomplan.step.problem import StepProblem, StepStatus

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


def free_problem(rng, n=7, zero_columns=()):
    """A step problem whose bounds are far away (so the optimum is the closed form)."""
    J = rng.normal(size=(3, n)) * 20.0
    for j in zero_columns:
        J[:2, j] = 0.0  # zeros that a sparse pattern built from this J would drop
    return StepProblem(
        J, rng.normal(size=3) * 0.05, rng.uniform(0.5, 6.0, n), -np.ones(n), np.ones(n)
    )


def test_backends_are_step_solvers_selectable_by_name(boom, q_paper):
    for name in BACKENDS:
        solver = make_step_solver("qp", name)
        assert solver.name == name and solver.formulation == "qp"
        path = boomplan.line(boom.tip_position(q_paper), [1.0, 0.0, 0.0])
        result = boomplan.plan(boom, q_paper, path, solver=name)
        assert result.ok and result.solver == name
    assert make_step_solver("qp").name == DEFAULT_QP_BACKEND
    result = boomplan.plan(boom, q_paper, path, fallback="proxqp-persistent")
    assert result.settings["fallback"] == "proxqp-persistent"


def test_bad_backend_names_and_settings_are_clear_errors():
    with pytest.raises(boomplan.SolverUnavailableError, match="choose one of"):
        make_backend("daqp-persistent")
    with pytest.raises(boomplan.InvalidInputError, match="unknown ProxQP settings"):
        make_step_solver("qp", "proxqp-persistent", {"eps_absolute": 1e-9})


@pytest.mark.parametrize("name", list(BACKENDS))
def test_zeros_that_come_and_go_and_size_changes(name):
    """Warm-started along problems whose zeros move and whose size changes, every step is exact.

    The first problem has zero Jacobian entries: a CSC pattern taken from it
    would lack them (the hazard OSQPBackend's dense pattern avoids), and the
    next problems fill them in. The size then changes and changes back.
    """
    rng = np.random.default_rng(40)
    first = free_problem(rng, zero_columns=(0, 3))
    assert sparse.csc_matrix(first.jacobian).nnz < first.jacobian.size
    problems = [first] + [free_problem(rng) for _ in range(5)]
    problems += [free_problem(rng, n=4) for _ in range(3)] + [free_problem(rng) for _ in range(3)]
    backend = make_backend(name)
    closed = ClosedFormSolver()
    for problem in problems:
        solution = backend.solve(problem)
        assert solution.ok, solution.message
        np.testing.assert_allclose(solution.dtheta, closed.solve(problem).dtheta, atol=1e-9)


def test_osqp_update_of_the_wrong_length_is_refused():
    rng = np.random.default_rng(41)
    backend = make_backend("osqp-persistent")
    backend.raw_solve(free_problem(rng))
    with pytest.raises(RuntimeError, match="pattern"):
        backend._update(free_problem(rng, n=5))  # raw_solve would set up again; _update must not


def test_warm_and_cold_plans_are_the_same(boom):
    case = CASES[3]
    plans = [
        boomplan.plan(
            boom,
            case.start(boom),
            case.path(boom),
            method="awni",
            step_solver=make_backend(name, warm_start=warm),
        )
        for name in BACKENDS
        for warm in (True, False)
    ]
    for plan in plans:
        assert plan.ok
        np.testing.assert_allclose(plan.q, plans[0].q, atol=1e-7)


def test_a_failed_warm_solve_is_repeated_cold():
    class Flaky(DAQPBackend):
        """Distrusts its first warm-started answer."""

        refused = False

        def _consistent(self, x):
            if self._warm and not self.refused:
                self.refused = True
                return False
            return True

    rng = np.random.default_rng(42)
    backend = Flaky()
    problems = [free_problem(rng) for _ in range(3)]
    solutions = [backend.solve(p) for p in problems]
    assert backend.refused and backend.cold_retries == 1
    for problem, solution in zip(problems, solutions, strict=True):
        assert solution.ok
        np.testing.assert_allclose(
            solution.dtheta, ClosedFormSolver().solve(problem).dtheta, atol=1e-9
        )


def recorded_problems():
    sys.path.insert(0, str(BENCHMARKS))
    try:
        import step_problems
    finally:
        sys.path.remove(str(BENCHMARKS))
    return step_problems.load()


def test_proxqp_answer_with_wrong_sign_multipliers_is_not_used():
    """Warm-started along these plans back to back, proxsuite 0.8.0 reports "solved" at
    sub-trajectory 3 of case 3 with a box multiplier of the wrong sign and a step
    6.5e-4 rad from the optimum; the backend must refuse it and re-solve cold."""
    records = recorded_problems()
    order = [
        "case 1 AWNI-QP threshold 5 deg",
        "cases 1/2 WNI-QP",
        "case 2 AWNI-QP threshold 5 deg",
        "cases 1/2 WNI-QP",
        "case 3 AWNI-QP",
    ]
    backend = make_backend("proxqp-persistent")
    for plan in order:
        for record in (r for r in records if r.plan == plan):
            solution = backend.solve(record.step)
            if record.feasible:
                assert solution.ok, solution.message
                np.testing.assert_allclose(solution.dtheta, record.reference, atol=1e-8)


@pytest.mark.parametrize("name", list(BACKENDS))
def test_backends_match_the_reference_on_the_recorded_step_problems(name):
    """The benchmark's test set (every QP of benchmarks/data/step_problems.npz, warm-started).

    The reference is an active-set answer verified by its KKT conditions. A
    warm-started ProxQP was seen to return a step 3.7 % above the optimal cost
    here (6.5e-4 rad off); the backend refuses such answers and re-solves cold.
    OSQP, a first-order method, hits its iteration limit on a few problems (it
    then reports a failure, never a wrong step) and is good to a relative 2e-7
    on the largest steps (0.19 rad), hence rtol = 1e-6 beside atol = 1e-8.
    """
    records = recorded_problems()
    backend = make_backend(name)
    sequence = None
    failed = 0
    for record in records:
        if record.sequence != sequence:
            sequence = record.sequence
            backend.reset()
        solution = backend.solve(record.step)
        if record.feasible:
            if solution.status is StepStatus.SOLVER_FAILED and name == "osqp-persistent":
                failed += 1
                continue
            assert solution.ok, f"{record.plan}, k = {record.k}: {solution.message}"
            np.testing.assert_allclose(solution.dtheta, record.reference, rtol=1e-6, atol=1e-8)
        else:
            assert solution.status is StepStatus.INFEASIBLE
    assert failed <= 5


def test_daqp_native_refusing_the_data_is_not_a_solver_failure(boom5):
    # Found by the property tests: every joint but boom5 on its lower limit. The
    # working set's bounds and J Δθ = e are degenerate; DAQP's set-up refuses them
    # (exit flag -6). That is the problem's fault, not the solver's: the status must
    # be what qpsolvers' DAQP gives, never solver_failed.
    q0 = boom5.lower.copy()
    q0[5] = np.radians(60.0)
    q0[0] += 1e-12 * (boom5.upper[0] - boom5.lower[0])  # the slew a hair off its limit
    path = boomplan.line(boom5.tip_position(q0), [1.0, 0.0, 0.0])
    native = boomplan.plan(boom5, q0, path, "awni", "qp", "daqp-native")
    reference = boomplan.plan(boom5, q0, path, "awni", "qp", "daqp")
    assert native.status is not boomplan.PlanStatus.SOLVER_FAILED, native.message
    assert native.status is reference.status


@pytest.mark.parametrize("solver", ["daqp", "daqp-native"])
def test_joint_a_hair_from_its_limit_is_held_not_weighted_to_1e11(boom5, solver):
    # Found by the long property run: boom4 4e-12 rad from its lower limit, moving towards
    # it. Eq. (18) gave it a weight of 8e10 beside weights of 0.08, and DAQP then called the
    # (feasible) step problem infeasible. Within weights.ON_BOUNDARY of its boundary a joint
    # is held instead; the move must plan like it does with the other solvers.
    q0 = np.array([boom5.lower[0], boom5.lower[1], boom5.upper[2], 2.13802833, 4.276e-12, 0.0])
    path = boomplan.line(boom5.tip_position(q0), [-0.9899925, 0.14112, 0.0])
    result = boomplan.plan(boom5, q0, path, "awni", "qp", solver)
    assert result.ok, result.message
    # ProxQP (a required dependency; quadprog is an optional extra) as the other solver.
    assert result.status is boomplan.plan(boom5, q0, path, "awni", "qp", "proxqp").status
