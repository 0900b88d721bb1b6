"""Locked joints: plan an arm with its gripper or extra joints held at a value.

A robot often has joints the planner must not drive: the fingers of a
gripper (prismatic, one mimicking the other), a telescopic section left
retracted, a wrist held straight. ``locked_joints={name: value}`` fixes each at
its value (rad for a revolute or continuous joint, m for a prismatic one) with
Pinocchio's ``buildReducedModel``: the locked joint becomes a fixed joint, its
body is merged into its parent's, and every frame is kept, so the tip may sit
beyond a locked joint. The reduced model is what boomplan plans with and checks.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import pinocchio as pin

from boomplan.errors import InvalidInputError, UnknownJointError

__all__ = ["LockedJoints", "check_locked_joints", "lock_joints", "locked_reference"]

#: Locked joints by name, value in rad (revolute, continuous) or m (prismatic).
LockedJoints = Mapping[str, float]


def check_locked_joints(locked: object) -> dict[str, float]:
    """``locked`` as a ``{name: float}`` dict, or an InvalidInputError naming the entry at fault."""
    if locked is None:
        return {}
    if not isinstance(locked, Mapping):
        raise InvalidInputError(
            f"locked_joints must be a mapping {{joint name: value}}, got {type(locked).__name__}"
        )
    out: dict[str, float] = {}
    for name, value in locked.items():
        if not isinstance(name, str):
            raise InvalidInputError(f"locked_joints: joint names are strings, got {name!r}")
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise InvalidInputError(
                f"locked_joints[{name!r}] must be a number (rad or m), got {value!r:.60}"
            ) from None
        if isinstance(value, bool) or not math.isfinite(number):
            raise InvalidInputError(f"locked_joints[{name!r}] must be a finite number, got {value}")
        out[name] = number
    return out


def locked_reference(
    model: pin.Model, locked: LockedJoints, where: str = ""
) -> tuple[list[int], np.ndarray]:
    """Joint ids to lock and the reference configuration holding them at their values.

    Raises:
        UnknownJointError: a name is not a joint of ``model``.
        InvalidInputError: a value outside the joint's limits, or a joint of
            more than one degree of freedom.
    """
    q_ref = pin.neutral(model)
    ids = []
    joint_names = [model.names[i] for i in range(1, model.njoints)]
    for name, value in locked.items():
        if not model.existJointName(name):
            raise UnknownJointError(
                f"{where}locked joint {name!r} is not a joint of model {model.name!r} "
                f"(joints: {', '.join(joint_names)})"
            )
        joint_id = model.getJointId(name)
        joint = model.joints[joint_id]
        if joint.nv != 1 or joint.nq not in (1, 2):
            raise InvalidInputError(
                f"{where}locked joint {name!r} is a {joint.shortname()}; boomplan locks joints "
                "of one degree of freedom"
            )
        if joint.nq == 2:  # continuous: (cos θ, sin θ)
            q_ref[joint.idx_q : joint.idx_q + 2] = (math.cos(value), math.sin(value))
        else:
            lo = model.lowerPositionLimit[joint.idx_q]
            hi = model.upperPositionLimit[joint.idx_q]
            if not lo - 1e-12 <= value <= hi + 1e-12:
                raise InvalidInputError(
                    f"{where}locked joint {name!r} = {value:g} is outside its limits "
                    f"[{lo:g}, {hi:g}] (rad or m)"
                )
            q_ref[joint.idx_q] = value
        ids.append(joint_id)
    return sorted(ids), q_ref


def lock_joints(model: pin.Model, locked: LockedJoints, where: str = "") -> pin.Model:
    """A copy of ``model`` with the joints of ``locked`` fixed at their values.

    The reduced model keeps every frame; a locked joint's body is merged into
    its parent's (Pinocchio's ``buildReducedModel``). With nothing to lock, a copy.
    """
    if not locked:
        return pin.Model(model)
    ids, q_ref = locked_reference(model, locked, where)
    return pin.buildReducedModel(model, ids, q_ref)
