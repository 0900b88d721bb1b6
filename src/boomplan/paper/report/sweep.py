"""The threshold sweep of cases 1 and 2 (the paper's §5.2, Figs. 4 and 5)."""

from __future__ import annotations

import numpy as np

from boomplan.paper.published import PAPER_RECOMMENDED_THRESHOLD_DEG
from boomplan.paper.report.data import ReportData, SweepPoint, SweepSetup
from boomplan.paper.report.text import g, span, table

__all__ = ["sweep"]

_COLUMNS = (
    "Δθ_threshold (deg)",
    "first switch-off at",
    "switches (off→on@step)",
    "planned (m)",
    "E1 common (J/m)",
    "E2 common (rad/s³)",
    "peak speed common (deg/s)",
    "E1 whole (J/m)",
    "E2 whole (rad/s³)",
    "peak speed whole (deg/s)",
)


def sweep(data: ReportData) -> list[str]:
    """The set-up, one sub-section per case, and the trend over Δθ_threshold."""
    if not data.sweep:
        return []
    low, high = PAPER_RECOMMENDED_THRESHOLD_DEG
    lines = [
        "## Threshold sweep (cases 1 and 2; Figs. 4 and 5)",
        "",
        "AWNI from Θ = [70, 168, 168, 208, 178, 98]° along the paper's +Y (world +Z), with "
        "eq. (18) on the target joint only and the other weights constant at T_i; the rest "
        "of AWNI (four working joints, one direction per joint, switching past the "
        "threshold) stays on, as §5.2 studies the threshold “in the AWNI algorithm” and "
        "explains its effect by the proximal joint starting earlier. The paper: as "
        "Δθ_threshold grows from 1° to 9°, E1 rises and E2 falls (it recommends "
        f"{low:g}°–{high:g}°).",
        "",
    ]
    for c, points in data.sweep.items():
        setup = data.sweep_setup[c]
        lines += [f"### Case {c}: adaptive weight on {setup.target_joint}", ""]
        lines += [_reach_text(setup, points), ""]
        lines += table(_COLUMNS, [_row(p) for p in points])
        lines += _switch_timing(points, _table_speeds(data))
    claim = data.claim("sweep_trend")
    if claim:
        lines += [f"Trend (Spearman ρ against Δθ_threshold): {claim.reason}.", ""]
    return lines


def _table_speeds(data: ReportData) -> str:
    """The peak joint speeds of the table cases, for comparison with the sweep's."""
    speeds = [run.peak_joint_speed_deg_s for runs in data.cases.values() for run in runs.values()]
    if not speeds:
        return ""
    cases = ", ".join(str(c) for c in data.cases)
    return f" (cases {cases}: {min(speeds):.1f}–{max(speeds):.1f} deg/s)"


def _reach_text(setup: SweepSetup, points: list[SweepPoint]) -> str:
    """How many plans complete the path, and how far the boom can follow it at all."""
    reach = ", ".join(f"{k} {r.status} after {r.distance_m:.1f} m" for k, r in setup.reach.items())
    completed = sum(p.status == "completed" for p in points)
    length = float(np.linalg.norm(setup.move_m))
    text = f"{completed}/{len(points)} plans complete the {length:g} m path"
    if completed < len(points):
        text += (
            f"; the others stop after {span([p.distance_m for p in points], '.1f')} m "
            "(the paper gives no length for cases 1 and 2; the "
            f"{length:g} m are ours)"
        )
    text += f". Without AWNI's rules: {reach}."
    reach_ends = [r.status != "completed" for r in setup.reach.values()]
    reach_far = max((r.distance_m for r in setup.reach.values()), default=0.0)
    if reach_ends and all(reach_ends) and reach_far < length:
        far = max(setup.reach.values(), key=lambda r: r.distance_m)
        bend = max(abs(180.0 - a) for a in far.end_deg[1:5])
        limits = ", ".join(far.at_limit) or "no joint"
        text += (
            f" Even with all six joints the tip gets no further than {reach_far:.1f} m; "
            f"there the boom is stretched (joints 2–5 within {bend:.0f}° of straight) "
            f"with {limits} on its limit: the path leaves the reconstructed boom's "
            "workspace, so the boom, not AWNI, ends it."
        )
    return text + (
        " Every threshold is also compared on the same path: the first "
        f"{setup.common_steps} sub-trajectories, which all of them planned."
    )


def _row(p: SweepPoint) -> tuple[str, ...]:
    swaps = ", ".join(f"{s.off or '+'}→{s.on or '∅'}@{s.step}" for s in p.replacements)
    return (
        g(p.threshold_deg),
        str(p.first_switch_off_step) if p.first_switch_off_step is not None else "–",
        swaps or "–",
        f"{p.distance_m:.1f} ({p.status})",
        g(p.E1_common),
        g(p.E2_common),
        g(p.peak_joint_speed_common_deg_s),
        g(p.E1),
        g(p.E2),
        g(p.peak_joint_speed_deg_s),
    )


def _switch_timing(points: list[SweepPoint], table_speeds: str) -> list[str]:
    """When the first joint is switched off at the smallest and the largest margin."""
    first = [p.first_switch_off_step for p in points if p.first_switch_off_step]
    if not first:
        return []
    if first[-1] < first[0]:
        timing = "a wider margin switches a joint off earlier"
    elif first[-1] > first[0]:
        timing = (
            "a wider margin switches a joint off later (it starts decelerating "
            "earlier, and is switched off only once it has all but stopped)"
        )
    else:
        timing = "the margin does not move the first switch-off"
    speeds = [p.peak_joint_speed_deg_s for p in points]
    return [
        f"The first switch-off comes at sub-trajectory {first[0]} for "
        f"{points[0].threshold_deg:g}° and {first[-1]} for "
        f"{points[-1].threshold_deg:g}°: {timing} (the margin applies to all six "
        "joints, ΔΘ_threshold = V(Δθ_threshold)). Near the edge of the workspace the "
        f"joints left must move ever faster: peak joint speeds reach "
        f"{span(speeds, '.0f')} deg/s before the plans stop{table_speeds}, and those "
        "last sub-trajectories dominate the whole-plan figures.",
        "",
    ]
