"""Argument checks shared by the public calls: every fault becomes an InvalidInputError.

Python's own conversions (``float("x")``, ``int(None)``, ``np.asarray([object()])``)
raise ValueError or TypeError with messages that do not say which argument was
wrong; these helpers convert and check in one step and name the argument.
"""

from __future__ import annotations

import numbers
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from boomplan.errors import InvalidInputError

__all__ = [
    "MAX_TIP_SPEED",
    "MIN_THRESHOLD",
    "MIN_TIP_SPEED",
    "boolean",
    "finite_array",
    "integer",
    "names",
    "optional_name",
    "positive_number",
    "threshold",
    "tip_speed",
]

#: Smallest Δθ_threshold of eq. (18), rad. Below it the weight's denominator
#: (θ_boundary − θ) is at rounding level: weights overflow or vanish.
MIN_THRESHOLD = 1e-6

#: Range of the tip speed v of the E1/E2 timing, m/s. A pump boom's tip moves at
#: well under 1 m/s; outside [1 mm/s, 100 m/s] the timing is not a boom's, and
#: E2 (∝ v³) or the step time overflow to infinity in the JSON.
MIN_TIP_SPEED = 1e-3
MAX_TIP_SPEED = 100.0


def positive_number(name: str, value: Any, unit: str = "") -> float:
    """``value`` as a finite float > 0."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = None
    if isinstance(value, bool) or number is None or not (np.isfinite(number) and number > 0):
        raise InvalidInputError(
            f"{name} must be a positive number{f' in {unit}' if unit else ''}, got {value!r}"
        )
    return number


def file_path(name: str, value: Any) -> Path:
    """``value`` as a Path: a non-empty str or ``os.PathLike`` of str (not bytes)."""
    path = None
    if isinstance(value, str | os.PathLike) and not isinstance(value, bytes):
        try:
            path = Path(value)
        except TypeError:  # an os.PathLike that gives bytes
            path = None
    if path is None or str(value) == "":
        raise InvalidInputError(
            f"{name} must be a file path (str or os.PathLike), got {value!r:.80}"
        )
    return path


def integer(name: str, value: Any, minimum: int, maximum: int | None = None) -> int:
    """``value`` as an int within [minimum, maximum] (an integral float such as 5.0 is accepted)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InvalidInputError(f"{name} must be an integer, got {value!r}")
    number = float(value)
    if not (np.isfinite(number) and number.is_integer()):
        raise InvalidInputError(f"{name} must be an integer, got {value!r}")
    result = value if isinstance(value, int) else int(number)
    if result < minimum or (maximum is not None and result > maximum):
        span = f"at least {minimum}" if maximum is None else f"between {minimum} and {maximum}"
        raise InvalidInputError(f"{name} must be {span}, got {result}")
    return result


def finite_array(name: str, value: Any, shape: tuple[int, ...] | None = None) -> np.ndarray:
    """``value`` as a float array of ``shape`` with finite entries (a copy)."""
    if value is None or isinstance(value, str | bytes):
        raise InvalidInputError(f"{name} must be numbers, got {value!r:.80}")
    if np.iscomplexobj(value):
        raise InvalidInputError(f"{name} must be real numbers, got complex values")
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be numbers, got {value!r:.80}") from None
    if shape is not None and array.shape != shape:
        raise InvalidInputError(f"{name} must have shape {shape}, got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise InvalidInputError(f"{name} must be finite, got {array.tolist()!r:.120}")
    return array


def names(name: str, value: str | Sequence[str] | None) -> tuple[str, ...] | None:
    """Joint names: one string or a sequence of strings (None stays None)."""
    if value is None:
        return None
    items = (value,) if isinstance(value, str) else value
    try:
        result = tuple(items)
    except TypeError:
        raise InvalidInputError(f"{name} must be joint names, got {value!r}") from None
    if not all(isinstance(item, str) for item in result):
        raise InvalidInputError(f"{name} must be joint names (strings), got {value!r}")
    return result


def tip_speed(name: str, value: Any) -> float:
    """``value`` as a tip speed in m/s within [:data:`MIN_TIP_SPEED`, :data:`MAX_TIP_SPEED`]."""
    speed = positive_number(name, value, "m/s")
    if not MIN_TIP_SPEED <= speed <= MAX_TIP_SPEED:
        raise InvalidInputError(
            f"{name} must be between {MIN_TIP_SPEED:g} and {MAX_TIP_SPEED:g} m/s, got {speed:g}"
        )
    return speed


def boolean(name: str, value: Any) -> bool:
    """``value`` if it is a bool (``"False"`` or 0 are refused, not read as truthy)."""
    if not isinstance(value, bool | np.bool_):
        raise InvalidInputError(f"{name} must be True or False, got {value!r:.80}")
    return bool(value)


def threshold(name: str, value: Any, ranges: np.ndarray, joints: Sequence[str]) -> float:
    """Δθ_threshold (rad) above :data:`MIN_THRESHOLD` and below half of every joint range.

    Args:
        ranges: Joint ranges θ_max − θ_min (rad) of the joints it applies to.
        joints: Their names, for the message.
    """
    margin = positive_number(name, value, "rad")
    if margin <= MIN_THRESHOLD:
        raise InvalidInputError(
            f"{name} must be above {MIN_THRESHOLD:g} rad, got {margin:g} rad "
            "(eq. 18's weights would overflow)"
        )
    narrowest = int(np.argmin(ranges))
    if 2.0 * margin >= ranges[narrowest]:
        raise InvalidInputError(
            f"{name} {np.degrees(margin):.4g} deg leaves joint {joints[narrowest]} (range "
            f"{np.degrees(ranges[narrowest]):.4g} deg) no working range; it must be below "
            "half of every boom joint's range"
        )
    return margin


def optional_name(name: str, value: Any) -> str | None:
    """``value`` if it is a string or None (a formulation, a solver name)."""
    if value is not None and not isinstance(value, str):
        raise InvalidInputError(f"{name} must be a name (a string) or None, got {value!r:.80}")
    return value
