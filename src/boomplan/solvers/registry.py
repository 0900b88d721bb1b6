"""The step-solver registry: every formulation and backend, by name.

:func:`make_step_solver` turns a formulation (``"qp"``, ``"closed-form"``,
``"sns"``) and a backend name into a step solver: an object with ``name``,
``formulation`` and ``solve(problem) -> StepSolution``
(:class:`boomplan.step.StepSolver`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from boomplan.errors import InvalidInputError, SolverUnavailableError
from boomplan.solvers.closed_form import ClosedFormSolver
from boomplan.solvers.known_settings import check_solver_settings
from boomplan.solvers.persistent import BACKENDS, DEFAULT_QP_BACKEND, make_backend
from boomplan.solvers.qp import QPStepSolver
from boomplan.solvers.sns import SNSStepSolver
from boomplan.step.problem import StepSolver
from boomplan.validation import optional_name

__all__ = ["CLOSED_FORM_VARIANTS", "FORMULATIONS", "as_step_solver", "make_step_solver"]

#: Formulation names, with accepted aliases.
FORMULATIONS = {
    "closed-form": "closed-form",
    "closed_form": "closed-form",
    "closed": "closed-form",
    "qp": "qp",
    "sns": "sns",
}

#: Closed-form variants (a fallback named so is a closed-form solver).
CLOSED_FORM_VARIANTS = ("wln", "paper")


def make_step_solver(
    formulation: str = "qp",
    solver: str | None = None,
    settings: Mapping[str, Any] | None = None,
) -> StepSolver:
    """The step solver for a formulation and backend.

    Args:
        formulation: ``"qp"``, ``"closed-form"`` or ``"sns"`` (the SNS method's
            own step, :mod:`boomplan.solvers.sns`).
        solver: For ``"qp"``, a persistent backend of :data:`boomplan.solvers.persistent.BACKENDS`
            (``"daqp-native"``, the default, ``"proxqp-persistent"``,
            ``"osqp-persistent"``) or any qpsolvers backend (``"daqp"``, ``"proxqp"``...); for
            ``"closed-form"``, ``"wln"`` (default) or ``"paper"``; for ``"sns"``, ``"sns"``.
        settings: Backend settings (QP only).

    Raises:
        InvalidInputError: unknown formulation or closed-form variant.
        SolverUnavailableError: unknown or missing QP backend (with the pip command).
    """
    optional_name("formulation", formulation)
    if solver is not None and not isinstance(solver, str):
        raise SolverUnavailableError(f"unknown QP solver {solver!r:.80}; name a backend")
    if settings is not None and not isinstance(settings, Mapping):
        raise InvalidInputError(f"solver settings must be a mapping, got {settings!r:.80}")
    key = FORMULATIONS.get(str(formulation).lower())
    if key is None:
        raise InvalidInputError(
            f"unknown formulation {formulation!r}; choose 'qp', 'closed-form' or 'sns'"
        )
    if key == "sns":
        if settings or solver not in (None, "sns"):
            raise InvalidInputError("the SNS step takes no solver or solver settings")
        return SNSStepSolver()
    if key == "closed-form":
        if settings:
            raise InvalidInputError("solver settings apply to the QP formulation only")
        return ClosedFormSolver(solver or "wln")
    name = solver or DEFAULT_QP_BACKEND
    if name in BACKENDS:
        return make_backend(name, settings)
    check_solver_settings(str(name), settings)
    return QPStepSolver(name, settings)


def as_step_solver(candidate: Any, what: str) -> StepSolver:
    """A step solver given by object, or (fallback) by name: a QP backend, 'wln' or 'paper'."""
    if isinstance(candidate, str):
        formulation = "closed-form" if candidate in CLOSED_FORM_VARIANTS else "qp"
        return make_step_solver(formulation, candidate)
    if not (
        callable(getattr(candidate, "solve", None))
        and isinstance(getattr(candidate, "name", None), str)
        and isinstance(getattr(candidate, "formulation", None), str)
    ):
        raise InvalidInputError(
            f"{what} must be a step solver (an object with solve(problem), name and "
            f"formulation, e.g. boomplan.make_step_solver(...)), got {type(candidate).__name__}"
        )
    return candidate
