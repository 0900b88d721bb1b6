"""Physical figures beside E1: composite inertia, actuator work with gravity, speeds."""

from __future__ import annotations

from boomplan.paper.report.data import PAPER_KEYS, ReportData
from boomplan.paper.report.text import count, g, table

__all__ = ["physical"]

_COLUMNS = (
    "case",
    "method",
    "E1 (J/m)",
    "E1 composite (J/m)",
    "actuator work (J/m)",
    "peak joint speed (deg/s)",
    "switches",
    "most boom joints at once",
    "reversals",
    "max tip error (mm)",
)


def physical(data: ReportData) -> list[str]:
    """One row per plan, and the paper's ordering on the physical figures."""
    if not data.cases:
        return []
    mass_t = sum(data.boom.mass_kg) / 1000.0
    rows = [
        (
            c,
            run.label,
            g(run.E1),
            g(run.E1_composite),
            g(run.actuator_work),
            g(run.peak_joint_speed_deg_s),
            run.switches,
            run.max_moving_boom_joints,
            run.reversals,
            f"{run.max_residual_mm:.3f}",
        )
        for c, runs in data.cases.items()
        for run in runs.values()
    ]
    lines = [
        "## Physical figures beside E1",
        "",
        "E1 counts only the changes of each link's own kinetic energy and ignores gravity, "
        f"which dominates the cost of moving a {mass_t:.1f} t boom. Beside it: E1 with the "
        "configuration-dependent composite inertia M_ii(q) (CRBA diagonal) in place of J_i, "
        "and the actuator work Σ_t Σ_i |τ_i Δθ_i| per metre of path, τ from RNEA along the "
        "timed trajectory (gravity included).",
        "",
    ]
    return lines + table(_COLUMNS, rows) + _orderings(data)


def _orderings(data: ReportData) -> list[str]:
    """In how many cases AWNI < WNI < NI holds on the physical figures."""
    order_lines = []
    for metric, label in (
        ("E1_composite", "E1 with composite inertia"),
        ("actuator_work", "actuator work"),
    ):
        flags_full, flags_awni = [], []
        for runs in data.paper_cases().values():
            ni, wni, awni = (getattr(runs[k], metric) for k in PAPER_KEYS)
            flags_full.append(awni < wni < ni)
            flags_awni.append(awni < wni)
        if flags_full:
            order_lines.append(
                f"* {label}: AWNI < WNI < NI in {count(flags_full)} cases, "
                f"AWNI < WNI in {count(flags_awni)}."
            )
    if not order_lines:
        return []
    return [
        "The paper's ordering on the physical figures (not a claim of the paper):",
        "",
        *order_lines,
        "",
    ]
