"""The pre-plan direction rule: each joint's direction per move, from an unlocked run of the path.

The paper fixes each joint's direction of motion (Algorithm 1) without saying
from what. ``direction_rule="first-step"`` reads it from the first weighted step
towards the move's first target (:mod:`boomplan.methods.paper`);
``direction_rule="pre-plan"`` (AWNI's default since issue 11) instead plans the whole
path once with the same method and ``lock_directions=False``, and locks each joint,
in each move, to the sign of its net motion over that move in the unlocked run (0,
free, for a joint that did not move by more than ``LOCK_EPSILON``). A move is the
path between the vertices that start a new move (``corner_new_move``: a turn by more
than ``corner_angle``); a straight line is one move. One unlocked run serves every
move: its poses at the corners' targets split it. The pre-plan uses the same
formulation and solver; if it stops early, the motion up to there counts (moves it
did not reach get free directions).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from itertools import pairwise
from typing import Any

import numpy as np

from boomplan.tolerances import LOCK_EPSILON

__all__ = ["move_bounds", "preplan_directions", "preplan_move_directions", "resolve_direction_rule"]


def move_bounds(path: Any, corners: Sequence[int]) -> list[tuple[int, int]]:
    """(first, last) target index of each move of ``path`` split at ``corners``."""
    cuts = [0, *sorted(c for c in corners if 0 < c < path.n_steps), path.n_steps]
    return list(pairwise(cuts))


def _signs(motion: np.ndarray) -> tuple[int, ...]:
    return tuple(int(np.sign(m)) if abs(m) > LOCK_EPSILON else 0 for m in motion)


def preplan_move_directions(
    plan: Callable[..., Any],
    boom: Any,
    q0: np.ndarray,
    path: Any,
    method: Any,
    corners: Sequence[int] = (),
    **plan_arguments: Any,
) -> tuple[tuple[int, ...], ...]:
    """+1/−1/0 per joint for each move between ``corners`` (target indices): the sign of
    its net motion over the move in one unlocked ``plan`` of ``path`` (``plan`` is
    :func:`boomplan.plan`, handed in so that this module does not import the planner
    that imports it)."""
    arguments = {**plan_arguments, "lock_directions": False, "direction_rule": "first-step"}
    for key in ("directions", "move_directions", "callback"):
        arguments.pop(key, None)
    unlocked = plan(boom, q0, path, method, **arguments)
    last = len(unlocked.q) - 1  # the run's last pose (it may have stopped early)
    return tuple(
        _signs(unlocked.q[min(b, last)] - unlocked.q[min(a, last)])
        for a, b in move_bounds(path, corners)
    )


def preplan_directions(
    plan: Callable[..., Any],
    boom: Any,
    q0: np.ndarray,
    path: Any,
    method: Any,
    **plan_arguments: Any,
) -> tuple[int, ...]:
    """+1/−1/0 per joint: the sign of its net motion over the whole unlocked ``plan`` of
    ``path`` (one move: :func:`preplan_move_directions` without corners)."""
    return preplan_move_directions(plan, boom, q0, path, method, (), **plan_arguments)[0]


def _settings(method: Any, options: dict[str, Any]) -> Any:
    from boomplan.methods.registry import method_spec  # the registry imports the planner's kin

    return method_spec(method).settings(method, **options)


def resolve_direction_rule(
    plan: Callable[..., Any],
    boom: Any,
    q0: np.ndarray,
    path: Any,
    method: Any,
    options: dict[str, Any],
    **planning: Any,
) -> dict[str, Any]:
    """Method ``options`` of :func:`boomplan.plan` with the ``"pre-plan"`` direction rule
    (given, or the method's default) resolved into ``move_directions``; unchanged for
    any other rule, with directions unlocked, or with directions given. ``planning`` are
    the plan's other arguments (formulation, solver, tolerance, …)."""
    settings = _settings(method, dict(options))
    if (
        getattr(settings, "direction_rule", None) != "pre-plan"
        or not getattr(settings, "lock_directions", False)
        or settings.directions is not None
        or settings.move_directions is not None
    ):
        return options
    corners = path.turning_corners(settings.corner_angle) if settings.corner_new_move else ()
    moves = preplan_move_directions(plan, boom, q0, path, method, corners, **planning, **options)
    return {**options, "move_directions": moves}
