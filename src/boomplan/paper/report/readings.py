"""AWNI's direction × boundary readings: distance from Table 2, invariants, cost (issue 11).

Reads ``awni_readings`` of the JSON (:mod:`boomplan.paper.readings`): the table of
readings, the default and why it was chosen (:func:`boomplan.paper.readings.recommended`),
and the closer but costlier reading.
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


def _find(document: dict[str, Any], key: dict[str, str] | None) -> dict[str, Any] | None:
    if key is None:
        return None
    wanted = (key["direction_rule"], key["boundary_rule"])
    return next(
        r for r in document["readings"] if (r["direction_rule"], r["boundary_rule"]) == wanted
    )


def _distances(reading: dict[str, Any]) -> str:
    return ", ".join(
        f"{key} {m['mean_distance_deg']:.2f}°" for key, m in reading["methods"].items()
    )


def _iterations(reading: dict[str, Any]) -> int:
    return sum(m["newton_iterations"] for m in reading["methods"].values())


def _energy(chosen: dict[str, Any], reference: dict[str, Any]) -> str:
    """E1 and E2 of the chosen reading against the reference's, per row and case: the
    rule weighs the Table 2 distance, not the energy figures, so say how they moved."""
    parts = []
    for key, m in chosen["methods"].items():
        old = reference["methods"].get(key)
        if old is None:
            continue
        for figure in ("E1", "E2"):
            new_values = [c[figure] for c in m["cases"].values()]
            old_values = [c[figure] for c in old["cases"].values()]
            parts.append(
                f"{key} {figure} {', '.join(g(v) for v in new_values)} "
                f"(was {', '.join(g(v) for v in old_values)})"
            )
    return (
        "The rule weighs the distance from Table 2, not E1/E2: at equal tip speed, cases "
        "3–6, " + "; ".join(parts) + "."
    )


def _choice(document: dict[str, Any]) -> str:
    """The paragraph on the default: which reading, by which rule, and what it gave up."""
    default = _find(document, document["default"])
    chosen = _find(document, document.get("recommended"))
    near = _find(document, document.get("closest"))
    reference = _find(document, document.get("cost_reference"))
    assert default is not None
    text = f"**Default: {_name(default)}** (issue 11). "
    if chosen is None or reference is None:
        return text + "No reading keeps every invariant within the cost bound in every case."
    same = " (the default)" if chosen is default else f"; the default is {_name(default)}"
    text += (
        "The rule: of the readings that keep every invariant (≤ 4 boom joints, no reversal, "
        "no limit crossed, every target within the tolerance) and cost no more Newton "
        f"iterations than {_name(reference)} (the default before, with which issue 14's "
        "speed target, pink / AWNI-QP ≥ 3×, was met at 3.08×: no room for a second plan), "
        f"the closest to Table 2 (mean over the rows): **{_name(chosen)}**{same}, "
        f"{_distances(chosen)} ({_name(reference)}: {_distances(reference)}), "
        f"{_iterations(chosen)} Newton iterations ({_name(reference)}: "
        f"{_iterations(reference)})."
    )
    if chosen is not reference:
        text += f" {_energy(chosen, reference)}"
    if near is not None and near is not chosen:
        text += (
            f" Without the cost bound **{_name(near)}** would be closer ({_distances(near)}) "
            f"but costs {_iterations(near)} Newton iterations, "
            f"{_iterations(near) / _iterations(chosen):.2f}× the default's: its pre-plan is a "
            "second plan of the whole path. A cheaper pre-plan (targets 1 m apart, or a 1 cm "
            "Newton tolerance) gives the same directions in cases 3–6 but not in every unseen "
            "move (benchmarks/results/preplan.md), so it is not the same reading at less cost."
        )
    return text + " Every reading stays available per plan (`direction_rule=`, `boundary_rule=`)."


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
    return [*lines, _choice(document), ""]
