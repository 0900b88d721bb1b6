"""AWNI's direction × boundary readings: distance from Table 2, invariants, cost (issue 11).

Reads ``awni_readings`` of the JSON (:mod:`boomplan.paper.readings`). The default is
stated as it is; the reading the figures favour is stated as pending, not adopted.
"""

from __future__ import annotations

from typing import Any

from boomplan.paper.report.data import ReportData
from boomplan.paper.report.text import g, table

__all__ = ["readings"]

_COLUMNS = (
    "direction rule",
    "boundary (eq. 18)",
    "row",
    "Table 2 distance mean / max (deg)",
    "most boom joints",
    "reversals",
    "limits crossed",
    "max tip error (mm)",
    "E1 (J/m) cases 3–6",
    "E2 (rad/s³) cases 3–6",
    "plan time (ms)",
    "Newton iterations",
)


def _name(reading: dict[str, Any]) -> str:
    return f"{reading['direction_rule']} + {reading['boundary_rule']}"


def _rows(document: dict[str, Any]) -> list[tuple[Any, ...]]:
    rows = []
    for reading in document["readings"]:
        mark = " (default)" if reading["default"] else ""
        for key, m in reading["methods"].items():
            cases = m["cases"].values()
            rows.append(
                (
                    reading["direction_rule"] + mark,
                    reading["boundary_rule"],
                    key,
                    f"{m['mean_distance_deg']:.2f} / {m['max_distance_deg']:.1f}",
                    m["max_moving_boom_joints"],
                    m["reversals"],
                    m["limits_crossed"],
                    f"{m['max_residual_mm']:.4f}",
                    ", ".join(g(c["E1"]) for c in cases),
                    ", ".join(g(c["E2"]) for c in cases),
                    f"{m['plan_time_ms']:.0f}",
                    m["newton_iterations"],
                )
            )
    return rows


def _cost(document: dict[str, Any], best: dict[str, Any]) -> str:
    """Newton iterations of the favoured reading against the default's, per row."""
    default = next(r for r in document["readings"] if r["default"])
    ratios = [
        f"{key} {m['newton_iterations'] / default['methods'][key]['newton_iterations']:.2f}×"
        for key, m in best["methods"].items()
        if default["methods"].get(key, {}).get("newton_iterations")
    ]
    return ", ".join(ratios) or "–"


def readings(data: ReportData) -> list[str]:
    """The section (empty when the reproduction did not run AWNI on Table 2's cases)."""
    document = data.readings
    if not document or not document.get("readings"):
        return []
    lines = [
        "## AWNI's direction and boundary readings (issue 11)",
        "",
        "The paper locks each joint's direction (Algorithm 1) without saying from what, and "
        "names θ_boundary in eq. (18) without saying which limit. Directions: `first-step` "
        "(the sign of the first weighted step) or `pre-plan` (the sign of each joint's net "
        "motion in an unlocked run of the whole path, an extra plan); boundary: `direction` "
        "(the limit the locked direction moves towards) or `nearest` (the nearer limit). "
        "Distance: |total variation − Table 2's AWNI row| over boom1…boom6, mean over joints "
        "and cases 3–6, and the largest single gap (AWNI-smooth, beyond the paper, is measured "
        "against the same AWNI row); E1/E2 at equal tip speed; plan time and "
        "Newton iterations summed over cases 3–6, the pre-plan's included.",
        "",
        *table(_COLUMNS, _rows(document)),
    ]
    default = document["default"]
    best = document.get("recommended")
    text = f"**Default: {default['direction_rule']} + {default['boundary_rule']}**, unchanged. "
    if best is None:
        text += "No reading keeps every invariant in every case."
    else:
        chosen = next(
            r
            for r in document["readings"]
            if (r["direction_rule"], r["boundary_rule"])
            == (best["direction_rule"], best["boundary_rule"])
        )
        text += (
            f"Of the readings that keep every invariant (≤ 4 boom joints, no reversal, no "
            f"limit crossed, every target within the tolerance), **{_name(chosen)}** is "
            "closest to Table 2 (mean over the rows). Making it the default is **pending**, "
            "not decided: it would change every pinned AWNI figure of this report (the stored "
            "reproduction), and a pre-plan costs a second plan "
            f"(Newton iterations {_cost(document, chosen)} the default's), against issue 14's "
            "speed target. Choose it per plan with `direction_rule=` and `boundary_rule=`."
        )
    return [*lines, text, ""]
