"""An alternative working set a policy offers when a sub-trajectory cannot be reached.

The planner never touches a policy's state: it asks
:meth:`~boomplan.methods.registry.Policy.alternatives` for :class:`Alternative` objects,
lets the policy switch to one (``try_alternative``), and then either keeps it
(``keep_alternative``) or, when none reaches the target, has the policy go back to
where it was (``drop_alternatives``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from boomplan.result import Event

__all__ = ["Alternative"]


@dataclass(frozen=True)
class Alternative:
    """One alternative of a policy.

    Attributes:
        description: What changes, e.g. ``"swap boom3 for boom2"`` (goes into the events).
        events: The events recorded if the alternative is kept.
        state: The policy's own state for it (opaque to the planner).
    """

    description: str
    events: tuple[Event, ...]
    state: Any = None
