"""The pre-plan direction rule: each joint's direction from an unlocked run of the whole path.

The paper fixes each joint's direction of motion (Algorithm 1) without saying
from what. boomplan's default reads it from the first weighted step towards the
first target (:mod:`boomplan.methods.paper`); ``direction_rule="pre-plan"`` instead
plans the whole path once with the same method and ``lock_directions=False``, and
locks each joint to the sign of its net motion over that run (0, free, for a joint
that did not move by more than ``LOCK_EPSILON``). The pre-plan uses the same
formulation and solver; if it stops early, the motion up to there counts.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from boomplan.tolerances import LOCK_EPSILON

__all__ = ["preplan_directions", "resolve_direction_rule"]


def preplan_directions(
    plan: Callable[..., Any],
    boom: Any,
    q0: np.ndarray,
    path: Any,
    method: Any,
    **plan_arguments: Any,
) -> tuple[int, ...]:
    """+1/−1/0 per joint: the sign of its net motion in an unlocked ``plan`` of ``path``
    (``plan`` is :func:`boomplan.plan`, handed in so that this module does not import
    the planner that imports it)."""
    arguments = {**plan_arguments, "lock_directions": False, "direction_rule": "first-step"}
    arguments.pop("directions", None)
    arguments.pop("callback", None)
    unlocked = plan(boom, q0, path, method, **arguments)
    motion = unlocked.q[-1] - unlocked.q[0]
    return tuple(int(np.sign(m)) if abs(m) > LOCK_EPSILON else 0 for m in motion)


def resolve_direction_rule(
    plan: Callable[..., Any],
    boom: Any,
    q0: np.ndarray,
    path: Any,
    method: Any,
    options: dict[str, Any],
    **planning: Any,
) -> dict[str, Any]:
    """Method ``options`` of :func:`boomplan.plan` with ``direction_rule="pre-plan"`` resolved
    into ``directions`` (unchanged for any other rule, or with directions given);
    ``planning`` are the plan's other arguments (formulation, solver, tolerance, …)."""
    if options.get("direction_rule") != "pre-plan" or options.get("directions") is not None:
        return options
    directions = preplan_directions(plan, boom, q0, path, method, **planning, **options)
    return {**options, "directions": directions}
