"""Why a plan stopped: facts about the pose at the stop, added to the plan's message.

The step solvers say what failed (infeasible bounds, a singular Jacobian, a
solver fault); these hints say what about the boom explains it, in terms of
the machine: the tip on the slew axis, a joint on its limit, a pose near a
singularity (e.g. fully stretched), a target beyond the boom's reach, and for
AWNI which joints were working and which had been switched off.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from boomplan.methods.paper import WorkingSetPolicy
from boomplan.result import Event, EventKind
from boomplan.step.problem import StepStatus
from boomplan.tolerances import NEAR_AXIS_RADIUS, NEAR_SINGULAR_CONDITION, ON_LIMIT

#: Stops where the bounds (direction locks among them) left no step that reaches the target.
_BOUND_STOPS = (StepStatus.INFEASIBLE, StepStatus.NOT_CONVERGED, StepStatus.DIVERGED)

__all__ = [
    "NEAR_AXIS_RADIUS",
    "NEAR_SINGULAR_CONDITION",
    "direction_conflict_text",
    "explain_stop",
    "lock_conflict_events",
    "reach_bound",
]


def direction_conflict_text(boom, conflicts: list[tuple[int, int]]) -> str:
    """The locked joints the step towards the target needs the other way, in words."""
    needed = ", ".join(
        f"{boom.joint_names[i]} {'increasing' if sign > 0 else 'decreasing'}"
        for i, sign in conflicts
    )
    return f"the unbounded weighted step towards the target needs {needed}, against the locks"


# NEAR_AXIS_RADIUS (m) and NEAR_SINGULAR_CONDITION: boomplan.tolerances.


def reach_bound(boom) -> tuple[np.ndarray, float]:
    """(origin, bound): the tip is never farther than ``bound`` m from ``origin``.

    ``origin`` is the world position of the first actuated joint (fixed, as
    nothing moves it) and ``bound`` the sum of the offsets between the joints
    that follow and to the tip frame: the length of the boom stretched out.
    """
    model = boom.pinocchio_model
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    origin = data.oMi[1].translation.copy()
    bound = sum(
        float(np.linalg.norm(model.jointPlacements[j].translation)) for j in range(2, model.njoints)
    )
    tip = model.frames[model.getFrameId(boom.tip_frame)]
    return origin, bound + float(np.linalg.norm(tip.placement.translation))


def lock_conflict_events(policy, q: np.ndarray, target: np.ndarray, outcome, k: int) -> list:
    """One ``infeasible_step`` event per locked working joint that the step towards the
    unreached target ``target`` needs to move the other way (AWNI; [] otherwise)."""
    if not isinstance(policy, WorkingSetPolicy) or outcome.status not in _BOUND_STOPS:
        return []
    names = policy.boom.joint_names
    return [
        Event(
            k, EventKind.INFEASIBLE_STEP, names[i],
            f"the step towards the target needs it {'increasing' if sign > 0 else 'decreasing'}"
            f", against its locked direction; idle joints to switch in: "
            f"{', '.join(names[j] for j in policy.idle_joints()) or 'none'}",
        )
        for i, sign in policy.direction_conflicts(q, target)
    ]  # fmt: skip


def explain_stop(
    policy, q: np.ndarray, target: np.ndarray, status: StepStatus | None = None
) -> list[str]:
    """Hints about the pose ``q`` (rad) at which the target ``target`` (m) was not reached.

    With ``status`` infeasible or not converged (the bounds left no step, or only
    steps that stall), an AWNI hint also names the locked joints the unbounded
    step needs to move the other way, and whether an idle joint was left.
    """
    boom = policy.boom
    hints: list[str] = []
    origin, bound = reach_bound(boom)
    distance = float(np.linalg.norm(target - origin))
    if distance > bound:
        hints.append(
            f"the target is {distance:.3f} m from joint {boom.joint_names[0]}, beyond the "
            f"boom's reach ({bound:.3f} m stretched out)"
        )
    tip, jacobian = boom.tip_kinematics(q)
    if boom.slew_index is not None:
        radius = min(float(np.hypot(*(p - origin)[:2])) for p in (tip, target))
        if radius < NEAR_AXIS_RADIUS:
            hints.append(
                f"the tip is {radius:.3g} m from the slew axis, where turning the slew hardly "
                "moves it (the slew's column of J vanishes on the axis)"
            )
    singular_values = np.linalg.svd(jacobian, compute_uv=False)
    condition = np.inf if singular_values[-1] <= 0 else singular_values[0] / singular_values[-1]
    if condition > NEAR_SINGULAR_CONDITION:
        hints.append(
            f"the pose is near-singular (condition number of J {condition:.3g}; e.g. the boom "
            "stretched out or folded flat, or the tip on the slew axis)"
        )
    on_limit = []
    for i, name in enumerate(boom.joint_names):
        for bound_value, side in ((boom.lower[i], "lower"), (boom.upper[i], "upper")):
            if abs(q[i] - bound_value) <= ON_LIMIT:
                on_limit.append(f"{name} at its {side} limit ({np.degrees(bound_value):.4g} deg)")
    if on_limit:
        hints.append("; ".join(on_limit))
    if isinstance(policy, WorkingSetPolicy) and policy.switching:  # AWNI's working-set rules
        state = policy.state
        working = [n for n, w in zip(boom.joint_names, state.working, strict=True) if w]
        retired = [n for n, r in zip(boom.joint_names, state.retired, strict=True) if r]
        hint = f"working joints {', '.join(working)}"
        if retired:
            hint += f"; switched off past their thresholds: {', '.join(retired)}"
        if policy.settings.lock_directions:
            locked = [
                f"{name} {'increasing' if d > 0 else 'decreasing'}"
                for name, d, w in zip(boom.joint_names, state.direction, state.working, strict=True)
                if w and d != 0
            ]
            if locked:
                hint += f"; each moves one way only: {', '.join(locked)}"
            conflicts = policy.direction_conflicts(q, target) if status in _BOUND_STOPS else []
            if conflicts and not policy.idle_joints():
                # The cause in full when switching could not help (with an idle joint
                # left, the conflicts are the plan's events: pinned messages stay as they were).
                hint += (
                    f"; {direction_conflict_text(boom, conflicts)}; no idle joint left to switch in"
                )
        hints.append(hint)
    return hints
