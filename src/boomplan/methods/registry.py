"""Planner methods by name: the paper's NI/WNI/AWNI and the baselines WLN/SNS/MinKE.

:func:`boomplan.plan` looks a method up here, builds its policy and checks that
the chosen step formulation suits it. A policy is any object with the hooks of
:class:`Policy`; :class:`boomplan.methods.paper.WorkingSetPolicy` (the paper's
methods) and the policies of :mod:`boomplan.methods.baselines` are the ones provided.

Adding a method is one file in ``methods/`` (its settings and policy) and one
:func:`register_method` line at the bottom of this file (or one call from outside).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace
from typing import Any, Protocol

import numpy as np

from boomplan.errors import InvalidInputError
from boomplan.methods.alternative import Alternative
from boomplan.methods.baselines import (
    MinKEPolicy,
    MinKESettings,
    SNSPolicy,
    SNSSettings,
    WLNPolicy,
    WLNSettings,
    baseline_settings,
)
from boomplan.methods.paper import MethodSettings, WorkingSetPolicy, method_settings
from boomplan.methods.smooth import SmoothPolicy, SmoothSettings, smooth_settings
from boomplan.model.boom import BoomModel
from boomplan.result import Event
from boomplan.step.problem import StepProblem, StepSolver

__all__ = [
    "BASELINE_METHODS",
    "METHOD_SPECS",
    "MethodEntry",
    "Policy",
    "check_step_solver",
    "make_policy",
    "method_spec",
    "register_method",
]


class Policy(Protocol):
    """What the planner asks of a method (see :mod:`boomplan.planning.planner`)."""

    #: The method's settings: ``name`` and ``as_dict()`` go into the result.
    settings: Any

    @property
    def working_names(self) -> tuple[str, ...]: ...

    @property
    def weights(self) -> np.ndarray: ...

    def start(self, q0: np.ndarray, first_target: np.ndarray) -> list[Event]: ...

    def begin_target(self, k: int, q: np.ndarray) -> None: ...

    def build_problem(
        self, q: np.ndarray, jacobian: np.ndarray, error: np.ndarray
    ) -> StepProblem: ...

    def end_target(
        self, k: int, q_before: np.ndarray, q_after: np.ndarray, next_target: np.ndarray | None
    ) -> list[Event]: ...

    def alternatives(self, k: int, q: np.ndarray, target: np.ndarray) -> Iterator[Alternative]:
        """Other working sets to try at sub-trajectory k, in order of preference."""
        ...

    def try_alternative(self, alternative: Alternative) -> None:
        """Switch to ``alternative`` (the planner then runs ``begin_target`` again)."""
        ...

    def keep_alternative(self) -> None:
        """The alternative tried last reached the target: keep it."""
        ...

    def drop_alternatives(self) -> None:
        """None reached the target: go back to the state before the first was tried."""
        ...


@dataclass(frozen=True)
class MethodEntry:
    """A registered planner method.

    Attributes:
        name: Key shown in results ("AWNI", "MinKE", ...); looked up in any case.
        settings: ``(method, **options) -> settings`` (a key or a settings object).
        policy: ``(boom, settings) -> Policy``.
        settings_type: Class of the method's settings objects.
        formulations: Step formulations the method takes.
        default_formulation: Used when :func:`boomplan.plan` gets none.
        closed_form_variants: Closed-form variants the method takes.
        paper: Part of Liu et al. (2023); False for the baselines.
        formulation_hint: Added to the error for a formulation the method does not take.
    """

    name: str
    settings: Callable[..., Any]
    policy: Callable[[BoomModel, Any], Policy]
    settings_type: type
    formulations: tuple[str, ...] = ("closed-form", "qp")
    default_formulation: str = "qp"
    closed_form_variants: tuple[str, ...] = ("wln", "paper")
    paper: bool = True
    formulation_hint: str = ""


#: Every method, by its result name.
METHOD_SPECS: dict[str, MethodEntry] = {}


def register_method(entry: MethodEntry) -> MethodEntry:
    """Register a planner method under ``entry.name`` (replacing one of that name)."""
    if not isinstance(entry, MethodEntry):
        raise InvalidInputError(f"register_method takes a MethodEntry, got {type(entry).__name__}")
    METHOD_SPECS[entry.name] = entry
    return entry


def baseline_entry(name: str, base: Any, policy: Callable, **kwargs: Any) -> MethodEntry:
    """The entry of a method whose settings are a frozen dataclass like ``base``
    (options checked by :func:`~boomplan.methods.baselines.baseline_settings`)."""

    def settings(method: Any, **options: Any) -> Any:
        return baseline_settings(method if isinstance(method, type(base)) else base, **options)

    return MethodEntry(name, settings, policy, type(base), paper=False, **kwargs)


def method_spec(method: str | Any) -> MethodEntry:
    """The method named ``method`` (any case), or the one a settings object belongs to."""
    if isinstance(method, str):
        for name, spec in METHOD_SPECS.items():
            if name.lower() == method.lower():
                return spec
        raise InvalidInputError(
            f"unknown method {method!r}; choose one of {', '.join(METHOD_SPECS)}"
        )
    matching = [s for s in METHOD_SPECS.values() if isinstance(method, s.settings_type)]
    for spec in matching:
        if spec.name == getattr(method, "name", None):
            return spec
    if matching:  # e.g. MethodSettings("custom", ...): any of the paper's methods
        return matching[0]
    raise InvalidInputError(
        f"method must be a name ({', '.join(METHOD_SPECS)}) or method settings, "
        f"got {type(method).__name__}"
    )


def make_policy(boom: BoomModel, method: str | Any, **options: Any) -> Policy:
    """The policy of ``method`` with ``options`` on ``boom``."""
    spec = method_spec(method)
    settings = spec.settings(method, **options)
    n_boom = len(boom.boom_indices)
    default_cap = getattr(settings, "max_working", None)
    if "max_working" not in options and isinstance(default_cap, int) and default_cap > n_boom:
        # The default cap (AWNI: four, the paper's) cannot exceed the boom's joints.
        settings = replace(settings, max_working=n_boom)
    return spec.policy(boom, settings)


def check_step_solver(method: str | Any, solver: StepSolver) -> None:
    """Refuse a step solver whose formulation (or closed-form variant) the method does not take."""
    spec = method_spec(method)
    name = spec.name
    if solver.formulation not in spec.formulations:
        raise InvalidInputError(
            f"method {name} takes formulation {' or '.join(repr(f) for f in spec.formulations)}, "
            f"not {solver.formulation!r}" + spec.formulation_hint
        )
    if solver.formulation == "closed-form" and solver.name not in spec.closed_form_variants:
        raise InvalidInputError(
            f"method {name} takes the closed-form variant "
            f"{' or '.join(repr(v) for v in spec.closed_form_variants)}, not {solver.name!r} "
            "(the paper's variant takes diagonal weights only)"
        )


_SNS_HINT = " (SNS is its own step algorithm: leave the formulation out or give 'sns')"
_WLN = ("wln",)

# One line per method: name, settings, policy, settings type, formulations.
register_method(MethodEntry("NI", method_settings, WorkingSetPolicy, MethodSettings))
register_method(MethodEntry("WNI", method_settings, WorkingSetPolicy, MethodSettings))
register_method(MethodEntry("AWNI", method_settings, WorkingSetPolicy, MethodSettings))
register_method(baseline_entry("WLN", WLNSettings(), WLNPolicy))
register_method(
    baseline_entry(
        "SNS",
        SNSSettings(),
        SNSPolicy,
        formulations=("sns",),
        default_formulation="sns",
        closed_form_variants=(),
        formulation_hint=_SNS_HINT,
    )
)
# The paper's closed-form variant takes diagonal weights only; M is a full matrix.
register_method(
    baseline_entry("MinKE", MinKESettings(), MinKEPolicy, closed_form_variants=("wln",))
)

#: The methods that are not the paper's (registered here).
BASELINE_METHODS = tuple(name for name, spec in METHOD_SPECS.items() if not spec.paper)

# Beyond the paper but not a baseline: AWNI with ramped switches (QP only).
register_method(
    MethodEntry("AWNI-smooth", smooth_settings, SmoothPolicy, SmoothSettings, formulations=("qp",),
                closed_form_variants=(), paper=False, formulation_hint=" (its rate bounds and "
                "their widening need the QP formulation; the closed form has no equivalent)")
)  # fmt: skip
