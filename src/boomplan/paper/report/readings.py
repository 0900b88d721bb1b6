"""AWNI's direction × boundary readings: distance from Table 2, invariants, cost (issue 11).

Reads ``awni_readings`` of the JSON (:mod:`boomplan.paper.readings`): the table of
readings, each row's default and why it was chosen
(:func:`boomplan.paper.readings.recommended`), and the closer but costlier reading.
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
    "jerk target (cases 3–6, unseen moves)",
    "limit-start moves completed (missed where the other boundary completes)",
    "E1 (J/m) cases 3–6",
    "E2 (rad/s³) cases 3–6",
    "plan time (ms)",
    "Newton iterations",
)


def _name(reading: dict[str, Any]) -> str:
    return f"{reading['direction_rule']} + {reading['boundary_rule']}"


def _jerk(m: dict[str, Any]) -> str:
    """AWNI-smooth's jerk target: where it fails, or that it holds ("–" for AWNI)."""
    moves = m.get("unseen_moves")
    if moves is None:
        return "–"
    runs = {**{f"case {c}": f for c, f in m["cases"].items()}, **moves}
    failed = [
        f"{name} ({f['jerk_after']:.3g} > {f['jerk_start']:.3g})"
        for name, f in runs.items()
        if f["jerk_after"] > f["jerk_start"]
    ]
    return "holds" if not failed else "fails: " + ", ".join(failed)


def _limits(m: dict[str, Any]) -> str:
    starts = m.get("limit_starts")
    if starts is None:
        return "–"
    missed = starts["missed_where_the_other_boundary_completes"]
    return f"{len(starts['completed'])} of {starts['moves']} ({len(missed)})"


def _misses(m: dict[str, Any]) -> list[str]:
    """Which of the row's own targets a reading misses."""
    out = []
    if _jerk(m).startswith("fails"):
        out.append("the jerk target (peak jerk after the start transient above the start's)")
    starts = m.get("limit_starts", {}).get("missed_where_the_other_boundary_completes")
    if starts:
        out.append(f"{len(starts)} limit-start move(s) that the other boundary rule completes")
    return out


def _rows(document: dict[str, Any]) -> list[tuple[Any, ...]]:
    rows = []
    for reading in document["readings"]:
        for key, m in reading["methods"].items():
            cases = m["cases"].values()
            mark = " (default)" if key in reading["default_for"] else ""
            rows.append(
                (
                    reading["direction_rule"],
                    reading["boundary_rule"],
                    key + mark,
                    f"{m['mean_distance_deg']:.2f} / {m['max_distance_deg']:.1f}",
                    m["max_moving_boom_joints"],
                    m["reversals"],
                    m["limits_crossed"],
                    f"{m['max_residual_mm']:.4f}",
                    _jerk(m),
                    _limits(m),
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


def _figures(reading: dict[str, Any], row: str) -> str:
    m = reading["methods"][row]
    return f"{m['mean_distance_deg']:.2f}°, {m['newton_iterations']} Newton iterations"


def _energy(chosen: dict[str, Any], reference: dict[str, Any], row: str) -> str:
    """E1 and E2 of the chosen reading against the reference's: the rule weighs the
    Table 2 distance, not the energy figures, so say how they moved."""
    parts = []
    for figure in ("E1", "E2"):
        new = [g(c[figure]) for c in chosen["methods"][row]["cases"].values()]
        old = [g(c[figure]) for c in reference["methods"][row]["cases"].values()]
        parts.append(f"{figure} {', '.join(new)} (was {', '.join(old)})")
    return (
        "The rule weighs the distance from Table 2, not E1/E2: at equal tip speed, cases "
        "3–6, " + "; ".join(parts) + "."
    )


def _row_choice(document: dict[str, Any], row: str) -> str:
    """The sentences on one row's default: which reading, what it gave up."""
    default = _find(document, document["default"][row])
    chosen = _find(document, document["recommended"].get(row))
    near = _find(document, document["closest"].get(row))
    reference = _find(document, document["cost_reference"])
    assert default is not None and reference is not None
    text = f"**{row}: {_name(default)}**"
    if chosen is None:
        return text + ". No reading keeps every invariant within the cost bound."
    text += " (the rule's choice)." if chosen is default else f"; the rule picks {_name(chosen)}."
    if chosen is not reference:
        text += (
            f" {_figures(chosen, row)}, against {_figures(reference, row)} for "
            f"{_name(reference)}. {_energy(chosen, reference, row)}"
        )
    for r in document["readings"]:
        misses = _misses(r["methods"][row])
        if misses:
            text += f" {_name(r)} misses {' and '.join(misses)}, so does not qualify."
    if near is not None and near is not chosen:
        ratio = (
            near["methods"][row]["newton_iterations"] / chosen["methods"][row]["newton_iterations"]
        )
        text += (
            f" Without the cost bound **{_name(near)}** would be closer "
            f"({_figures(near, row)}, {ratio:.2f}× the default's): its pre-plan is a second "
            "plan of the whole path."
        )
    return text


def _choice(document: dict[str, Any]) -> list[str]:
    """The paragraphs on the defaults: the rule, then each row's outcome."""
    reference = _find(document, document["cost_reference"])
    assert reference is not None
    rule = (
        "**Defaults (issue 11).** The rule, per row: of the readings that keep every "
        "invariant (≤ 4 boom joints, no reversal, no limit crossed, every target within "
        "the tolerance) and the method's own targets, and that cost no more Newton "
        f"iterations than {_name(reference)} (the default, with which issue 14's speed "
        "target, pink / AWNI-QP ≥ 3×, was met at 3.08× when the rule was set: then no room "
        "for a second plan; the compiled policy runs since merged leave room, so this "
        "bound is the one to revisit), the closest to Table 2. The targets: AWNI "
        "completes each of the seeded unseen "
        "moves that start with joints on their limits (a boom resting on its stops) that "
        "the other boundary rule completes (awni-smooth shares its eq. (18) weights); "
        "AWNI-smooth keeps its jerk target on cases 3–6 and the unseen moves. With "
        "`nearest`, a joint resting on the limit behind it has an infinite eq. (18) "
        "weight and is held, so it can never leave that limit: the plan fails where "
        "`direction` completes it. A cheaper pre-plan does not "
        "bring the pre-plan readings within the cost bound (benchmarks/results/preplan.md): "
        "stopping its Newton iterations at 1 cm gives the same directions as the full "
        "pre-plan for AWNI-QP in cases 3–6 and in every unseen move sampled, but still costs "
        "half a plan; visiting targets 1 m apart costs a tenth but locks other directions in "
        "about one unseen move in eight. Every reading stays available per plan "
        "(`direction_rule=`, `boundary_rule=`)."
    )
    return [rule, "", *(f"* {_row_choice(document, row)}" for row in document["default"])]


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
        "against the same AWNI row); E1/E2 and jerk at equal tip speed; plan time and "
        "Newton iterations summed over cases 3–6, the pre-plan's included.",
        "",
        *table(_COLUMNS, _rows(document)),
    ]
    return [*lines, *_choice(document), ""]
