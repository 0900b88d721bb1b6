"""Joint speed, acceleration and jerk limits for timed motion.

* **Speed**: the URDF's ``<limit velocity=...>`` (rad/s), read by Pinocchio
  (``model.velocityLimit``); the bundled booms give 0.2 rad/s for every joint.
* **Effort**: the URDF's ``<limit effort=...>`` (N·m), ``model.effortLimit``.
* **Acceleration and jerk** are not part of URDF. boomplan's defaults follow
  from the speed limit: a joint reaches its rated speed from rest in
  :data:`DEFAULT_ACCELERATION_TIME` (2 s), and its acceleration limit in
  :data:`DEFAULT_JERK_TIME` (0.5 s), i.e. a = v / 2 s and j = a / 0.5 s
  (0.1 rad/s² and 0.2 rad/s³ on the bundled booms). These are our choice for
  a 40–60 m hydraulic boom, not a manufacturer's figure: override them per
  call (``a_max=``, ``j_max=``) and per joint (a mapping by joint name).

Every limit given to a call is one positive number (all joints), one per joint
(in ``q`` order) or a mapping ``{joint name: value}`` that overrides the
model's value for the joints it names. Units: rad/s, rad/s², rad/s³.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from boomplan.errors import InvalidInputError

if TYPE_CHECKING:
    from boomplan.model.boom import BoomModel

__all__ = [
    "DEFAULT_ACCELERATION_TIME",
    "DEFAULT_JERK_TIME",
    "JointLimits",
    "LimitSpec",
    "default_acceleration_limits",
    "default_jerk_limits",
    "resolve_limit",
    "resolve_limits",
]

#: Time a joint takes to reach its rated speed from rest at the default acceleration, s.
DEFAULT_ACCELERATION_TIME = 2.0

#: Time a joint takes to reach its acceleration limit at the default jerk, s.
DEFAULT_JERK_TIME = 0.5

#: What a call accepts for a limit: None (the model's), one number, one per joint, or by name.
LimitSpec = None | float | Sequence[float] | np.ndarray | Mapping[str, float]


def default_acceleration_limits(velocity_limits: np.ndarray) -> np.ndarray:
    """Default acceleration limits, rad/s²: rated speed reached in 2 s."""
    return np.asarray(velocity_limits, dtype=float) / DEFAULT_ACCELERATION_TIME


def default_jerk_limits(velocity_limits: np.ndarray) -> np.ndarray:
    """Default jerk limits, rad/s³: the default acceleration reached in 0.5 s."""
    return default_acceleration_limits(velocity_limits) / DEFAULT_JERK_TIME


def _check(values: np.ndarray, names: Sequence[str], what: str, unit: str) -> np.ndarray:
    for name, value in zip(names, values, strict=True):
        if not (np.isfinite(value) and value > 0):
            raise InvalidInputError(
                f"{what} of joint {name} must be a positive number in {unit}, got {value}"
            )
    return values


def resolve_limit(
    spec: LimitSpec, default: np.ndarray, names: Sequence[str], what: str, unit: str
) -> np.ndarray:
    """One limit per joint from ``spec`` (see the module docstring), checked > 0 and finite.

    Raises:
        InvalidInputError: naming the joint whose limit is ≤ 0, NaN or infinite,
            a joint name that is not the boom's, or a wrong number of values.
    """
    n = len(names)
    values = np.array(default, dtype=float).reshape(n)
    if spec is None:
        return _check(values, names, what, unit)
    if isinstance(spec, Mapping):
        for name, value in spec.items():
            if name not in names:
                raise InvalidInputError(
                    f"{what}: no joint {name!r}; the joints are {', '.join(names)}"
                )
            values[list(names).index(name)] = _number(value, f"{what} of joint {name}")
        return _check(values, names, what, unit)
    if isinstance(spec, str):
        raise InvalidInputError(f"{what} must be numbers in {unit}, got {spec!r}")
    try:
        given = np.array(spec, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{what} must be numbers in {unit}, got {spec!r:.80}") from None
    if given.ndim == 0:
        values[:] = given
    elif given.shape == (n,):
        values = given
    else:
        raise InvalidInputError(
            f"{what} must be one number or {n} (one per joint: {', '.join(names)}), "
            f"got {given.size}"
        )
    return _check(values, names, what, unit)


def _number(value: object, what: str) -> float:
    try:
        return float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InvalidInputError(f"{what} must be a number, got {value!r:.80}") from None


@dataclass(frozen=True)
class JointLimits:
    """The limits one timing runs within (per joint, ``q`` order).

    Attributes:
        velocity: rad/s. acceleration: rad/s². jerk: rad/s³, or None (not limited).
        joint_names: Order of the arrays.
    """

    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray | None
    joint_names: tuple[str, ...]

    def as_dict(self) -> dict[str, object]:
        """JSON-ready limits, by joint, in rad units."""
        return {
            "joint_names": list(self.joint_names),
            "velocity_rad_s": self.velocity.tolist(),
            "acceleration_rad_s2": self.acceleration.tolist(),
            "jerk_rad_s3": None if self.jerk is None else self.jerk.tolist(),
        }


def resolve_limits(
    boom: BoomModel, v_max: LimitSpec = None, a_max: LimitSpec = None, j_max: LimitSpec = None
) -> JointLimits:
    """The limits of a timing on ``boom``: the model's, overridden by the call's.

    ``j_max=None`` leaves jerk unlimited (the profile is then piecewise
    constant in acceleration); pass ``boom.jerk_limits`` for the defaults.
    """
    names = boom.joint_names
    velocity = resolve_limit(v_max, boom.velocity_limits, names, "speed limit", "rad/s")
    acceleration = resolve_limit(
        a_max, boom.acceleration_limits, names, "acceleration limit", "rad/s^2"
    )
    jerk = (
        None
        if j_max is None
        else resolve_limit(j_max, boom.jerk_limits, names, "jerk limit", "rad/s^3")
    )
    return JointLimits(velocity, acceleration, jerk, names)
