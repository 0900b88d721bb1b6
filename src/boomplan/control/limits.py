"""Joint speed and acceleration limits of the tip controller, and the viable speed bound.

* **Speed**: the URDF's ``<limit velocity=...>`` (rad/s), read by Pinocchio
  (``model.velocityLimit``); the bundled booms give 0.2 rad/s for every joint.
* **Acceleration** is not part of URDF. The default is the rated speed reached
  from rest in :data:`DEFAULT_ACCELERATION_TIME` (2 s), i.e. a = v / 2 s
  (0.1 rad/s² on the bundled booms): our choice for a 40–60 m hydraulic boom,
  not a manufacturer's figure. Pass ``a_max=`` to override it.

:func:`joint_rate_limits` is the one place the controller reads them: the model's
``BoomModel.velocity_limits`` and ``BoomModel.acceleration_limits`` (:mod:`boomplan.timing.limits`).

The position limits enter as a *viable* speed bound (:func:`viable_speed`): the
largest speed from which the joint can still stop before its limit while
decelerating at a_max, cycle by cycle (explicit Euler, q ← q + q̇ dt). A speed
within it now leaves a speed within it next cycle after braking by a_max·dt,
so the position, speed and acceleration bounds can never contradict each other.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from boomplan.errors import InvalidInputError
from boomplan.model.boom import BoomModel
from boomplan.timing.limits import DEFAULT_ACCELERATION_TIME

__all__ = ["DEFAULT_ACCELERATION_TIME", "joint_rate_limits", "viable_speed"]


def _per_joint(boom: BoomModel, value: float | Sequence[float] | np.ndarray, what: str, unit: str):
    values = np.broadcast_to(np.asarray(value, dtype=float), (boom.nq,)).copy()
    for name, v in zip(boom.joint_names, values, strict=True):
        if not (np.isfinite(v) and v > 0):
            raise InvalidInputError(
                f"{what} of joint {name} must be a positive number in {unit}, got {v}"
            )
    return values


def joint_rate_limits(
    boom: BoomModel,
    v_max: float | Sequence[float] | np.ndarray | None = None,
    a_max: float | Sequence[float] | np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Speed (rad/s) and acceleration (rad/s²) limit of each joint, in ``q`` order.

    Args:
        boom: The boom.
        v_max: One value or one per joint; None: the model's (URDF ``velocity=``).
        a_max: One value or one per joint; None: v_max / :data:`DEFAULT_ACCELERATION_TIME`.

    Raises:
        InvalidInputError: a value is not a positive finite number, or the wrong count.
    """
    try:
        speeds = boom.velocity_limits if v_max is None else v_max
        v = _per_joint(boom, speeds, "speed limit", "rad/s")
        if a_max is None:
            # The model's default: v / 2 s, computed from its own speeds (boomplan.timing.limits);
            # with v_max given, the same rule applies to the given speeds.
            a_max = boom.acceleration_limits if v_max is None else v / DEFAULT_ACCELERATION_TIME
        a = _per_joint(boom, a_max, "acceleration limit", "rad/s²")
    except ValueError as error:
        if isinstance(error, InvalidInputError):
            raise
        raise InvalidInputError(
            f"limits must be one number or {boom.nq} (one per joint: {', '.join(boom.joint_names)})"
        ) from None
    return v, a


def viable_speed(room: np.ndarray, a_dt: np.ndarray, dt: float, out: np.ndarray) -> np.ndarray:
    """Largest speed towards a limit ``room`` rad away from which the joint can still stop, rad/s.

    Braking by a·dt per cycle from speed v covers D(v) = dt Σ_{j≥0} max(0, v − j a dt)
    (the current cycle included). With k the largest integer with
    a dt² k(k+1)/2 ≤ room, D(v) = room gives v = room / (dt (k+1)) + a dt k / 2.
    D(v) ≤ room is kept from one cycle to the next by braking at a dt, and implies
    v dt ≤ room, so the limit itself is never passed.

    Args:
        room: Distance to the limit, rad (≥ 0), shape (n,).
        a_dt: a_max·dt per joint, rad/s.
        dt: Cycle time, s.
        out: Array the result is written into (shape (n,)).
    """
    np.maximum(room, 0.0, out=out)
    k = np.floor((np.sqrt(1.0 + 8.0 * out / (a_dt * dt)) - 1.0) / 2.0)
    out /= dt * (k + 1.0)
    out += a_dt * k / 2.0
    return out
