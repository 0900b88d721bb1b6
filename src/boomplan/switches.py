"""A plan's joint switches after the start, paired as replacements (one joint off, one on).

Read from :attr:`boomplan.PlanResult.events`; used by the reproduction's JSON and
report, its figures and the views. Speeds in deg/s, distances in metres.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from boomplan.metrics import DEFAULT_TIP_SPEED
from boomplan.result import Event, EventKind, PlanResult

__all__ = ["replacements"]


def replacements(result: PlanResult, tip_speed: float = DEFAULT_TIP_SPEED) -> list[dict[str, Any]]:
    """Switches after the start as (step, off, on): a joint off and one on at one step.

    ``off`` is None for a joint added, ``on`` None for a joint retired without
    a replacement; ``off_speed_deg_s`` is the speed of the joint switched off
    in sub-trajectory ``step`` (timed at ``tip_speed``, m/s), ``off_on_limit``
    whether it stood on a joint limit then.
    """
    out: list[dict[str, Any]] = []
    pending: list[dict[str, Any]] = []
    distance = result.path.distance
    for e in result.events:
        if e.step <= 0 or e.kind not in (EventKind.SWITCH_ON, EventKind.SWITCH_OFF):
            continue
        pending = [p for p in pending if p["step"] == e.step]
        if e.kind is EventKind.SWITCH_OFF:
            item = {"step": e.step, "distance_m": float(distance[e.step]), "off": e.joint}
            item["on"] = None
            item.update(_off_speed(result, e, tip_speed))
            out.append(item)
            pending.append(item)
        elif pending:
            named = [p for p in pending if e.detail == f"replaces {p['off']}"]
            match = named[0] if named else pending[0]
            pending.remove(match)
            match["on"] = e.joint
        else:
            out.append(
                {"step": e.step, "distance_m": float(distance[e.step]), "off": None, "on": e.joint}
            )
    return out


def _off_speed(result: PlanResult, event: Event, tip_speed: float) -> dict[str, Any]:
    """Speed (deg/s) of the joint switched off in the last sub-trajectory it worked in, and
    whether it stood on a limit; empty when it never moved in the plan."""
    if event.step > result.completed_steps or event.joint is None:
        return {}
    # k for a switch after sub-trajectory k, k − 1 for one made to reach k.
    k = event.step if event.joint in result.steps[event.step - 1].working else event.step - 1
    if k < 1:
        return {}
    boom = result.boom
    i = boom.index(event.joint)
    dt = result.path.step_lengths[k - 1] / tip_speed
    step = result.q[k, i] - result.q[k - 1, i]
    angle = result.q[k, i]
    return {
        "off_speed_deg_s": float(np.degrees(abs(step) / dt)),
        "off_on_limit": bool(min(abs(angle - boom.lower[i]), abs(angle - boom.upper[i])) <= 1e-9),
    }
