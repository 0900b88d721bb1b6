"""The step-solver registry: every formulation and backend, by name, registered once.

A step solver is an object with ``name``, ``formulation`` and
``solve(problem) -> StepSolution`` (:class:`boomplan.step.StepSolver`). Each
backend registers itself with one line at the bottom of this file (or, from
outside, one call of :func:`register_solver`): its name, its formulation
(``"qp"``, ``"closed-form"`` or ``"sns"``), a factory ``settings -> solver`` and
a one-line summary (shown by ``boomplan plan --help``). The backend class
documents and owns its default settings.

Any qpsolvers backend that is not registered works by its qpsolvers name
(``"daqp"``, ``"proxqp"``, ``"quadprog"``...) through
:class:`~boomplan.solvers.qp.QPStepSolver`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from boomplan.errors import InvalidInputError, SolverUnavailableError
from boomplan.solvers.closed_form import ClosedFormSolver
from boomplan.solvers.known_settings import check_solver_settings
from boomplan.solvers.persistent import DAQPBackend, OSQPBackend, ProxQPDenseBackend
from boomplan.solvers.qp import QPStepSolver
from boomplan.solvers.sns import SNSStepSolver
from boomplan.step.problem import StepSolver
from boomplan.validation import optional_name

__all__ = [
    "CLOSED_FORM_VARIANTS",
    "DEFAULT_QP_BACKEND",
    "DEFAULT_SOLVERS",
    "FORMULATIONS",
    "SOLVERS",
    "SolverEntry",
    "as_step_solver",
    "make_step_solver",
    "register_solver",
    "solver_help",
]

#: Formulation names, with accepted aliases.
FORMULATIONS = {
    "closed-form": "closed-form",
    "closed_form": "closed-form",
    "closed": "closed-form",
    "qp": "qp",
    "sns": "sns",
}

#: The planner's default QP backend: DAQP called directly, warm-started along each
#: sub-trajectory, checked like every QP backend (it gives the steps of the qpsolvers
#: "daqp" path to 1e-11 rad on the benchmark's step problems, at about half the cost).
DEFAULT_QP_BACKEND = "daqp-native"

#: The solver each formulation uses when none is named.
DEFAULT_SOLVERS = {"qp": DEFAULT_QP_BACKEND, "closed-form": "wln", "sns": "sns"}

#: A factory: backend settings (or None) -> a step solver.
SolverFactory = Callable[[Mapping[str, Any] | None], StepSolver]


@dataclass(frozen=True)
class SolverEntry:
    """A registered step solver.

    Attributes:
        name: The name given to ``plan(solver=...)`` and ``--solver``.
        formulation: ``"qp"``, ``"closed-form"`` or ``"sns"``.
        factory: ``settings -> solver`` (may raise ImportError: the backend's
            package is missing; its ``package`` attribute, if any, names it).
        summary: One line for the CLI help.
    """

    name: str
    formulation: str
    factory: SolverFactory
    summary: str = ""


#: Every registered step solver, by name.
SOLVERS: dict[str, SolverEntry] = {}


def register_solver(
    name: str, formulation: str, factory: SolverFactory, summary: str = ""
) -> SolverEntry:
    """Register a step solver under ``name`` (replacing one of that name).

    Raises:
        InvalidInputError: unknown formulation, or a name that is not a non-empty string.
    """
    if not isinstance(name, str) or not name:
        raise InvalidInputError(f"a solver name must be a non-empty string, got {name!r}")
    key = FORMULATIONS.get(str(formulation).lower())
    if key is None:
        raise InvalidInputError(
            f"unknown formulation {formulation!r} for solver {name!r}; "
            "choose 'qp', 'closed-form' or 'sns'"
        )
    if not callable(factory):
        raise InvalidInputError(
            f"the factory of solver {name!r} must be callable (settings -> solver), got "
            f"{type(factory).__name__}"
        )
    if not isinstance(summary, str):
        raise InvalidInputError(f"summary of solver {name!r} must be a str, got {summary!r:.80}")
    entry = SolverEntry(name, key, factory, summary)
    SOLVERS[name] = entry
    return entry


def _names(formulation: str) -> list[str]:
    return [n for n, e in SOLVERS.items() if e.formulation == formulation]


def _build(entry: SolverEntry, settings: Mapping[str, Any] | None) -> StepSolver:
    try:
        made = entry.factory(settings)
    except ImportError as error:
        package = getattr(entry.factory, "package", "") or "its package"
        raise SolverUnavailableError(
            f"QP backend {entry.name!r} needs the {package} package: "
            f"pip install {package} ({error})"
        ) from None
    if not callable(getattr(made, "solve", None)) or not isinstance(
        getattr(made, "formulation", None), str
    ):
        raise InvalidInputError(
            f"the factory of step solver {entry.name!r} returned {type(made).__name__}, not a "
            "step solver (an object with formulation and solve(problem))"
        )
    return made


def make_step_solver(
    formulation: str = "qp",
    solver: str | None = None,
    settings: Mapping[str, Any] | None = None,
) -> StepSolver:
    """The step solver for a formulation and backend.

    Args:
        formulation: ``"qp"``, ``"closed-form"`` or ``"sns"`` (the SNS method's
            own step, :mod:`boomplan.solvers.sns`).
        solver: A name of :data:`SOLVERS` of that formulation (see
            :func:`solver_help`), or for ``"qp"`` any qpsolvers backend
            (``"daqp"``, ``"proxqp"``...). None: :data:`DEFAULT_SOLVERS`.
        settings: Backend settings (QP only), overriding the backend's defaults.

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
    if key == "sns" and (settings or solver not in (None, *_names("sns"))):
        raise InvalidInputError("the SNS step takes no solver or solver settings")
    if key == "closed-form" and settings:
        raise InvalidInputError("solver settings apply to the QP formulation only")
    name = solver or DEFAULT_SOLVERS[key]
    entry = SOLVERS.get(name)
    if entry is not None and entry.formulation == key:
        return _build(entry, settings)
    if key == "qp":
        check_solver_settings(str(name), settings)
        return QPStepSolver(name, settings)  # any qpsolvers backend, one problem at a time
    raise InvalidInputError(
        f"unknown {key} variant {name!r}; choose " + " or ".join(repr(n) for n in _names(key))
    )


def as_step_solver(candidate: Any, what: str) -> StepSolver:
    """A step solver given by object, or (fallback) by name: a registered or qpsolvers name."""
    if isinstance(candidate, str):
        entry = SOLVERS.get(candidate)
        return make_step_solver(entry.formulation if entry else "qp", candidate)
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


def solver_help() -> str:
    """The registered solvers by formulation, with their defaults (for ``--solver``)."""
    parts = []
    for key in ("qp", "closed-form"):
        names = ", ".join(
            n + (" (default)" if n == DEFAULT_SOLVERS[key] else "") for n in _names(key)
        )
        parts.append(
            f"{key}: {names}"
            + (", or any qpsolvers name (daqp, proxqp, ...)" if key == "qp" else "")
        )
    return "; ".join(parts)


def _closed_form(variant: str) -> SolverFactory:
    def factory(settings: Mapping[str, Any] | None) -> StepSolver:
        return ClosedFormSolver(variant)

    return factory


def _persistent(backend: type) -> SolverFactory:
    def factory(settings: Mapping[str, Any] | None) -> StepSolver:
        return backend(settings)

    factory.package = backend.package  # type: ignore[attr-defined]
    return factory


# One line per backend: name, formulation, factory, summary.
register_solver("daqp-native", "qp", _persistent(DAQPBackend), "DAQP called directly, warm-started")
register_solver(
    "proxqp-persistent", "qp", _persistent(ProxQPDenseBackend), "ProxQP dense, warm-started"
)
register_solver(
    "osqp-persistent", "qp", _persistent(OSQPBackend), "OSQP, fixed pattern, warm-started"
)
register_solver("wln", "closed-form", _closed_form("wln"), "W⁻¹Jᵀ(JW⁻¹Jᵀ)⁻¹e, one 3 × 3 solve")
register_solver("paper", "closed-form", _closed_form("paper"), "eqs. (8)–(15) literally")
register_solver("sns", "sns", lambda settings: SNSStepSolver(), "saturation in the null space")

#: Closed-form variants registered at import (a fallback named so is a closed-form solver).
CLOSED_FORM_VARIANTS = tuple(_names("closed-form"))
