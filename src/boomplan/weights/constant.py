"""Constant joint weights: NI's unit weights and WNI's proximal-heavy ones (§3, §5.3).

The constant weights grow from the tip to the base because the proximal
sections are the heavy ones; they are also eq. (18)'s T_i (AWNI) and the
optional factor of WLN's ``proximal_weights``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from boomplan.errors import InvalidInputError
from boomplan.model.boom import BoomModel
from boomplan.validation import finite_array, positive_number

__all__ = [
    "PAPER_CONSTANT_WEIGHTS",
    "check_boom_weights",
    "constant_weights",
    "default_weights",
]

#: The paper's constant weights for boom1…boom6 (§5.3), also its T of eq. (18).
PAPER_CONSTANT_WEIGHTS = (6.0, 5.0, 4.0, 3.0, 2.0, 1.0)


def default_weights(n_boom: int) -> tuple[float, ...]:
    """The paper's constant weights for six sections; n…1 for n sections."""
    if n_boom == len(PAPER_CONSTANT_WEIGHTS):
        return PAPER_CONSTANT_WEIGHTS
    return tuple(float(n_boom - i) for i in range(n_boom))


def check_boom_weights(boom: BoomModel, weights: Sequence[float] | np.ndarray) -> np.ndarray:
    """``weights`` as one positive finite number per boom joint (base to tip).

    Raises:
        InvalidInputError: wrong count, not finite, or not positive; the message
            names the boom joints.
    """
    n_boom = len(boom.boom_indices)
    values = finite_array("weights", weights)
    if values.shape != (n_boom,) or not np.all(np.isfinite(values)) or np.any(values <= 0):
        raise InvalidInputError(
            f"weights must be {n_boom} positive numbers (one per boom joint "
            f"{', '.join(boom.boom_joint_names)}), got {list(np.atleast_1d(values))}"
        )
    return values


def constant_weights(
    boom: BoomModel, weights: Sequence[float] | np.ndarray, slew_weight: float | None = None
) -> np.ndarray:
    """T per joint in q order: checked ``weights`` on the boom joints and ``slew_weight``
    (None: the first boom joint's) on the slew, dimensionless.

    Raises:
        InvalidInputError: weights that :func:`check_boom_weights` refuses, or a
            slew weight that is not a positive number.
    """
    T_boom = check_boom_weights(boom, weights)
    T = np.ones(boom.nq)
    T[list(boom.boom_indices)] = T_boom
    if boom.slew_index is not None:
        slew = T_boom[0] if slew_weight is None else slew_weight
        T[boom.slew_index] = positive_number("slew_weight", slew)
    return T
