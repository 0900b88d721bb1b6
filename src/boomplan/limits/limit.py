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

        Args:
            q: Current configuration (the Newton iterate), rad.
            q_start: Configuration at the start of the sub-trajectory, rad (limits
                on the net motion of the sub-trajectory measure from it).
        """


def compose_bounds(limits: Sequence[Limit], q: np.ndarray, q_start: np.ndarray) -> BoxBounds:
    """The intersection of the limits' boxes at ``q`` (no limit: unbounded)."""
    lower = np.full(q.shape, -np.inf)
    upper = np.full(q.shape, np.inf)
    for limit in limits:
        box = limit.bounds(q, q_start)
        lower = np.maximum(lower, box.lower)
        upper = np.minimum(upper, box.upper)
    return BoxBounds(lower, upper)
