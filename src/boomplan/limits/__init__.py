"""Box bounds on the Newton step Δθ, one small object per rule (in the style of mink's limits).

A :class:`~boomplan.limits.limit.Limit` turns the pose (and the pose at the start of
the sub-trajectory) into box bounds lb ≤ Δθ ≤ ub; a method composes the limits it
needs and :func:`~boomplan.limits.limit.compose_bounds` intersects them.

* :class:`JointRoomLimit`: the room left to each joint limit.
* :class:`DirectionLimit`: each joint moves one way only (net over the sub-trajectory).
* :class:`WorkingMaskLimit`: non-working (or held) joints stay still.
* :class:`StepLimit`: the net motion of each joint over a sub-trajectory (SNS).
* :class:`RateLimit`: the change of net motion between sub-trajectories (awni-smooth).
"""

from boomplan.limits.direction import DirectionLimit
from boomplan.limits.joint_room import JointRoomLimit
from boomplan.limits.limit import BoxBounds, Limit, compose_bounds
from boomplan.limits.rate import RateLimit
from boomplan.limits.step_limit import StepLimit
from boomplan.limits.working_mask import WorkingMaskLimit

__all__ = [
    "BoxBounds",
    "DirectionLimit",
    "JointRoomLimit",
    "Limit",
    "RateLimit",
    "StepLimit",
    "WorkingMaskLimit",
    "compose_bounds",
]
