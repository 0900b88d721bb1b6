"""AWNI's direction × boundary readings: distance from Table 2, invariants, cost (issue 11).

Reads ``awni_readings`` of the JSON (:mod:`boomplan.paper.readings`): the table of
readings, each row's default and why it was chosen
(:func:`boomplan.paper.readings.recommended`, with the cost criterion's change of
2026-12-16), and any closer reading the speed target rules out.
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
    reference = _find(document, document.get("previous_default", document["cost_reference"]))
    assert default is not None and reference is not None
    text = f"**{row}: {_name(default)}**"
    if chosen is None:
        return text + ". No reading keeps every invariant and pink / AWNI-QP ≥ the aim."
    text += (
        " (the rule's choice)."
        if chosen is default
        else f"; the rule now picks **{_name(chosen)}** (the default stays, decided on 2026-12-16: "
        "under it case 3 no longer switches boom6 to boom2, the paper's claim 4, and a "
        "move from a pose a hair off a limit that first-step completes stops at once)."
    )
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
            f" Without the speed target **{_name(near)}** would be closer "
            f"({_figures(near, row)}, {ratio:.2f}× the default's iterations)."
        )
    return text


def _speeds(document: dict[str, Any], reference: dict[str, Any]) -> str:
    """Each row's pink / AWNI-QP per reading, measured or estimated (*)."""
    rows = []
    for row, by_reading in document.get("speed_ratio", {}).items():
        parts = [
            f"{name} {f['ratio']:.1f}×{'' if f['measured'] else '*'}"
            for name, f in by_reading.items()
        ]
        rows.append(f"{row}: " + ", ".join(parts))
    return "(" + "; ".join(rows) + ")" if rows else f"(no figures for {_name(reference)})"


def _measured(document: dict[str, Any]) -> str:
    """The measured ratios (AWNI row), e.g. "12.4× for first-step + direction"."""
    by_reading = document.get("speed_ratio", {}).get("AWNI", {})
    measured = [f"{f['ratio']:.1f}× for {n}" for n, f in by_reading.items() if f["measured"]]
    return " and ".join(measured) or "(not measured)"


def _choice(document: dict[str, Any]) -> list[str]:
    """The paragraphs on the defaults: the rule, then each row's outcome."""
    reference = _find(document, document["cost_reference"])
    assert reference is not None
    previous = _find(document, document.get("previous_default", document["cost_reference"]))
    assert previous is not None
    rule = (
        "**Defaults (issue 11).** The rule, per row: of the readings that keep every "
        "invariant (≤ 4 boom joints, no reversal, no limit crossed, every target within "
        "the tolerance) and the method's own targets, and that keep issue 14's aim, pink / "
        f"AWNI-QP ≥ {g(document['speed_target'])}× (its requirement is 3×), the closest to "
        "Table 2. The targets: AWNI "
        "completes each of the seeded unseen "
        "moves that start with joints on their limits (a boom resting on its stops) that "
        "the other boundary rule completes (awni-smooth shares its eq. (18) weights); "
        "AWNI-smooth keeps its jerk target on cases 3–6 and the unseen moves. With "
        "`nearest`, a joint resting on the limit behind it has an infinite eq. (18) "
        "weight and is held, so it can never leave that limit: the plan fails where "
        "`direction` completes it. "
        f"The cost criterion changed on 2026-12-16. Until then a reading could cost no more "
        f"Newton iterations than {_name(previous)}, the default then, because issue 14's "
        "figure stood at 3.08× and left no room for a second plan of the path. With the "
        "compiled policy runs merged, one interleaved run of benchmarks/speed.py measured "
        f"pink / AWNI-QP at {_measured(document)}, so the criterion became issue 14's own "
        "target. Per row and reading "
        f"{_speeds(document, reference)}, ratios marked * are estimated: the measured "
        f"{_name(reference)} figure scaled by the row's Newton iterations, the pre-plan's "
        "included. That estimate is conservative: it puts AWNI's pre-plan + direction at "
        "6.4×, and the run measured 9.5×. Every reading stays available per plan "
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
        "motion, per move, in one unlocked run of the whole path: an extra plan); boundary: "
        "`direction` (the limit the locked direction moves towards) or `nearest` (the nearer "
        "limit). "
        "Distance: |total variation − Table 2's AWNI row| over boom1…boom6, mean over joints "
        "and cases 3–6, and the largest single gap (AWNI-smooth, beyond the paper, is measured "
        "against the same AWNI row); E1/E2 and jerk at equal tip speed; plan time and "
        "Newton iterations summed over cases 3–6, the pre-plan's included.",
        "",
        *table(_COLUMNS, _rows(document)),
    ]
    return [*lines, *_choice(document), ""]
