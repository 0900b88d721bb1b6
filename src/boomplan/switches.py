"""A plan's joint switches after the start, paired as replacements (one joint off, one on),
and the ramp windows around them (awni-smooth).

Read from :attr:`boomplan.PlanResult.events`; used by the reproduction's JSON and
report, its figures and the views. Speeds in deg/s, distances in metres.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from boomplan.metrics import DEFAULT_TIP_SPEED
from boomplan.result import Event, EventKind, PlanResult

__all__ = ["ramp_windows", "replacements"]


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


def ramp_windows(result: PlanResult, ramp_steps: int | None = None) -> list[dict[str, Any]]:
    """The sub-trajectories in which a joint ramps up after a switch-on or down before a
    switch-off (the windows where awni-smooth lets a working joint be slow or still).

    * ``"up"``: from the first sub-trajectory the joint works in after its switch-on
      (at the start too: the initial working set ramps up from rest), through
      ``ramp_steps`` more (the window of eq. (18)'s S_i; default: the plan's
      ``ramp_steps`` setting, else 3).
    * ``"down"``: from the sub-trajectory in which it passed its threshold
      (a ``threshold`` event) through the one it was switched off after (or the
      plan's last).
    * ``"stall"``: the ``stall_steps`` sub-trajectories a joint stood still before
      the stall rule switched it off (an event whose detail starts "stalled").

    Each window: ``joint``, ``kind``, ``first``/``last`` (sub-trajectories, 1-based,
    inclusive) and ``start_m``/``end_m`` (path distance, m).
    """
    ramp = int(result.settings.get("ramp_steps", 3) if ramp_steps is None else ramp_steps)
    stall = int(result.settings.get("stall_steps") or 0)
    m = result.completed_steps
    windows: list[tuple[str, str, int, int]] = []
    crossed: dict[str, int] = {}
    for e in result.events:
        if e.joint is None or e.step < 0 or e.step > m:
            continue
        if e.kind is EventKind.SWITCH_ON:
            works_now = e.step > 0 and e.joint in result.steps[e.step - 1].working
            first = e.step if works_now else e.step + 1
            if first <= m:
                windows.append((e.joint, "up", first, min(first + ramp, m)))
        elif e.kind is EventKind.THRESHOLD:
            crossed.setdefault(e.joint, e.step)
        elif e.kind is EventKind.SWITCH_OFF and e.joint in crossed:
            windows.append((e.joint, "down", crossed.pop(e.joint), e.step))
        elif e.kind is EventKind.SWITCH_OFF and stall and e.detail.startswith("stalled"):
            windows.append((e.joint, "stall", max(e.step - stall + 1, 1), e.step))
    windows += [(joint, "down", k, m) for joint, k in crossed.items()]
    distance = result.path.distance
    return [
        {
            "joint": joint,
            "kind": kind,
            "first": first,
            "last": last,
            "start_m": float(distance[first - 1]),
            "end_m": float(distance[last]),
        }
        for joint, kind, first, last in sorted(windows, key=lambda w: (w[2], w[0]))
    ]
