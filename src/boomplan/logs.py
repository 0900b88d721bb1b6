"""boomplan's log: what a plan did, on the standard ``logging`` logger ``"boomplan"``.

The library never prints and never configures logging: it only emits records
on ``logging.getLogger("boomplan")`` (which carries a ``NullHandler``, so
nothing appears unless the application configures logging). A plan's events
(:class:`boomplan.Event`) are logged once, when the plan returns, from
:func:`log_plan`:

* INFO: joint switches (on, off, working-set changes), direction locks,
  thresholds crossed, stops, and one summary line per plan;
* DEBUG: saturations, task scaling, infeasible steps that were retried,
  solver failures and fallbacks.

Show them with, e.g., ``logging.basicConfig(level=logging.INFO)``.
"""

from __future__ import annotations

import logging

from boomplan.result import EventKind, PlanResult

__all__ = ["LOGGER", "log_plan"]

#: The library's logger. Its NullHandler is the only handler boomplan adds.
LOGGER = logging.getLogger("boomplan")
LOGGER.addHandler(logging.NullHandler())

#: Level of each event kind (others: DEBUG).
_INFO_KINDS = frozenset(
    {
        EventKind.SWITCH_ON,
        EventKind.SWITCH_OFF,
        EventKind.WORKING_SET_CHANGE,
        EventKind.DIRECTION_LOCK,
        EventKind.THRESHOLD,
        EventKind.STOP,
    }
)


def log_plan(result: PlanResult) -> None:
    """Log every event of ``result``, then a summary line (INFO)."""
    if not LOGGER.isEnabledFor(logging.INFO):
        return
    name = result.boom.name
    for event in result.events:
        level = logging.INFO if event.kind in _INFO_KINDS else logging.DEBUG
        if LOGGER.isEnabledFor(level):
            joint = f" {event.joint}" if event.joint else ""
            LOGGER.log(
                level,
                "%s %s k=%d %s%s: %s",
                result.method,
                name,
                event.step,
                event.kind.value,
                joint,
                event.detail,
                extra={"boomplan_event": event},
            )
    LOGGER.info(
        "%s %s: %s after %d of %d sub-trajectories (%.3f s): %s",
        result.method,
        name,
        result.status.value,
        result.completed_steps,
        result.path.n_steps,
        result.planning_time,
        result.message,
    )
