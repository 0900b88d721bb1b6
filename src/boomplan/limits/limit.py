"""The limit interface: a rule that turns the state into box bounds on the step Δθ.

Each limit returns bounds (lb, ub) on Δθ, rad, with lb ≤ 0 ≤ ub (a step of zero
always satisfies every limit: the joints start inside their limits), ``-inf``/``inf``
where it does not bound a joint. Composing limits is intersecting their boxes
(:func:`compose_bounds`); since every box contains 0 the intersection is never empty.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

__all__ = ["BoxBounds", "Limit", "compose_bounds"]


class BoxBounds(NamedTuple):
    """Box bounds lb ≤ Δθ ≤ ub on a step, rad, shape (nq,) each."""

    lower: np.ndarray
    upper: np.ndarray


class Limit(ABC):
    """One rule that bounds the Newton step (see the module docstring)."""

    @abstractmethod
    def bounds(self, q: np.ndarray, q_start: np.ndarray) -> BoxBounds:
        """Bounds on Δθ at the pose ``q``, rad.

        The arrays may be kept by the limit (constant bounds): callers must not
        change them (:func:`compose_bounds` returns new ones).

        Args:
            q: Current configuration (the Newton iterate), rad.
            q_start: Configuration at the start of the sub-trajectory, rad (limits
                on the net motion of the sub-trajectory measure from it).
        """


def compose_bounds(limits: Sequence[Limit], q: np.ndarray, q_start: np.ndarray) -> BoxBounds:
    """The intersection of the limits' boxes at ``q`` (no limit: unbounded).

    The arrays returned are new (a limit may hand out arrays it keeps).
    """
    if not limits:
        return BoxBounds(np.full(q.shape, -np.inf), np.full(q.shape, np.inf))
    # This runs at every Newton iteration: no ±inf start, one maximum/minimum per limit.
    first = limits[0].bounds(q, q_start)
    lower, upper = first.lower, first.upper
    for limit in limits[1:]:
        box = limit.bounds(q, q_start)
        lower = np.maximum(lower, box.lower)
        upper = np.minimum(upper, box.upper)
    if len(limits) == 1:
        lower, upper = lower.copy(), upper.copy()
    return BoxBounds(lower, upper)
