"""The step-solver registry: one entry per backend, settings owned by the backends,
the two defaults, and which solvers the Newton loop trusts to check themselves."""

from __future__ import annotations

import numpy as np
import pytest

import boomplan
from boomplan.errors import InvalidInputError, SolverUnavailableError
from boomplan.planning.newton import checks_own_answers
from boomplan.solvers.closed_form import ClosedFormSolver
from boomplan.solvers.persistent import DAQPBackend, OSQPBackend, ProxQPDenseBackend
from boomplan.solvers.qp import DEFAULT_QPSOLVERS_BACKEND, QPStepSolver
from boomplan.solvers.registry import (
    DEFAULT_QP_BACKEND,
    SOLVERS,
    make_step_solver,
    register_solver,
    solver_help,
)


def test_every_registered_solver_builds_with_its_name_and_formulation():
    assert {"daqp-native", "proxqp-persistent", "osqp-persistent", "wln", "paper", "sns"} <= set(
        SOLVERS
    )
    for name, entry in SOLVERS.items():
        solver = make_step_solver(entry.formulation, name)
        assert (solver.name, solver.formulation) == (name, entry.formulation)


def test_the_two_defaults_are_named_apart(boom, q_paper):
    assert DEFAULT_QP_BACKEND == "daqp-native" and make_step_solver("qp").name == "daqp-native"
    assert DEFAULT_QPSOLVERS_BACKEND == "daqp" and QPStepSolver().name == "daqp"
    path = boomplan.line(boom.tip_position(q_paper), delta=[0.1, 0, 0], step=0.1)
    assert boomplan.plan(boom, q_paper, path).solver == DEFAULT_QP_BACKEND


@pytest.mark.parametrize(
    ("name", "backend", "key", "value"),
    [
        ("daqp-native", DAQPBackend, "primal_tol", 1e-10),
        ("proxqp-persistent", ProxQPDenseBackend, "eps_abs", 1e-10),
        ("osqp-persistent", OSQPBackend, "eps_abs", 1e-10),
    ],
)
def test_a_backend_owns_its_settings_and_the_user_overrides_them(name, backend, key, value):
    assert backend.default_settings[key] == value
    assert make_step_solver("qp", name).settings[key] == value
    assert make_step_solver("qp", name, {key: 1e-9}).settings[key] == 1e-9


def test_one_shot_qpsolvers_settings_live_on_the_class():
    assert QPStepSolver("daqp").settings == QPStepSolver.default_settings["daqp"]
    assert QPStepSolver("daqp", {"primal_tol": 1e-9}).settings["primal_tol"] == 1e-9


def test_unknown_names_are_refused_with_the_registered_choices():
    with pytest.raises(InvalidInputError, match="'wln' or 'paper'"):
        make_step_solver("closed-form", "daqp")
    with pytest.raises(SolverUnavailableError, match="unknown QP solver"):
        make_step_solver("qp", "no-such-backend")
    with pytest.raises(InvalidInputError, match="unknown formulation"):
        register_solver("x", "magic", lambda settings: None)
    with pytest.raises(InvalidInputError, match="non-empty string"):
        register_solver("", "qp", lambda settings: None)


def test_a_backend_whose_package_is_missing_gives_the_pip_command():
    def factory(settings):
        raise ImportError("No module named 'fancyqp'")

    factory.package = "fancyqp"
    register_solver("fancy", "qp", factory)
    try:
        with pytest.raises(SolverUnavailableError, match="pip install fancyqp"):
            make_step_solver("qp", "fancy")
    finally:
        SOLVERS.pop("fancy")


def test_the_help_lists_every_registered_solver():
    text = solver_help()
    for name in SOLVERS:
        if SOLVERS[name].formulation != "sns":
            assert name in text
    assert "daqp-native (default)" in text and "wln (default)" in text


def test_which_solvers_check_their_own_answers():
    for solver in (ClosedFormSolver(), QPStepSolver(), make_step_solver("sns"), DAQPBackend()):
        assert checks_own_answers(solver)

    class Overrides(ClosedFormSolver):
        def solve(self, problem):  # does not say that it checks: checked by the Newton loop
            return super().solve(problem)

    class Wrapper:
        formulation, name = "qp", "wrapper"

        def solve(self, problem):
            return None

    assert not checks_own_answers(Overrides())
    assert not checks_own_answers(Wrapper())


def test_a_subclass_that_overrides_solve_is_checked_by_the_newton_loop(boom, q_paper):
    class Wrong(ClosedFormSolver):
        def solve(self, problem):
            solution = super().solve(problem)
            return type(solution)(
                solution.status, solution.dtheta * 2, 0.0, 0.0, self.name
            )  # says solved, but J Δθ = 2e

    path = boomplan.line(boom.tip_position(q_paper), delta=[0.1, 0, 0], step=0.1)
    result = boomplan.plan(boom, q_paper, path, method="ni", step_solver=Wrong())
    assert result.status == "solver_failed" and "fails the checks" in result.message
    assert np.array_equal(result.q, q_paper[None, :])
