"""Tables 2 and 3 of the paper, ours beside the published figures, and the QP check."""

from __future__ import annotations

import numpy as np

from boomplan.paper.published import PAPER_E1_J_PER_M, PAPER_E2_RAD_S3, PAPER_VARIATION_DEG
from boomplan.paper.report.data import ReportData, Run
from boomplan.paper.report.text import f1, g, ratio, table

__all__ = ["table2", "table3"]


def table2(data: ReportData) -> list[str]:
    """Table 2: the angle each joint travels, deg."""
    if not data.cases:
        return []
    rows = []
    for c, runs in data.cases.items():
        for key, run in runs.items():
            rows.append((c, run.label, "ours", *(f1(v) for v in run.variation_deg)))
            paper = PAPER_VARIATION_DEG.get(c, {}).get(key)
            if paper is not None:
                rows.append((c, key, "paper", *(f1(v) for v in paper)))
    lines = [
        "## Table 2: joint angle variation (deg)",
        "",
        "Total angle travelled by each joint, Σ|Δθ| over the path (the slew does not move "
        "in these in-plane cases).",
        "",
    ]
    return lines + table(
        ("case", "method", "", "joint 1", "joint 2", "joint 3", "joint 4", "joint 5", "joint 6"),
        rows,
    )


def table3(data: ReportData) -> list[str]:
    """Table 3: E1 and E2, the ratios to AWNI, and closed form against QP."""
    if not data.cases:
        return []
    rows = [
        (
            c,
            run.label,
            g(run.E1),
            g(PAPER_E1_J_PER_M.get(c, {}).get(key)),
            g(run.E2),
            g(PAPER_E2_RAD_S3.get(c, {}).get(key)),
            f"{run.status} ({run.completed_steps}/{run.n_targets})",
        )
        for c, runs in data.cases.items()
        for key, run in runs.items()
    ]
    lines = [
        "## Table 3: E1 and E2",
        "",
        "E1 of eq. (16) in J/m (J_i: each link's own inertia about its joint), E2 of eq. (17) "
        "in rad/s³.",
        "",
    ]
    header = ("case", "method", "E1 ours (J/m)", "E1 paper", "E2 ours (rad/s³)")
    lines += table((*header, "E2 paper (rad/s³)", "status"), rows)
    return lines + _ratios(data) + _qp_agreement(data)


def _ratios(data: ReportData) -> list[str]:
    """NI/AWNI and WNI/AWNI of E1 and E2, ours and the paper's."""
    rows = []
    for c, runs in data.paper_cases().items():
        cells: list[str] = [str(c)]
        for metric, paper in (("E1", PAPER_E1_J_PER_M), ("E2", PAPER_E2_RAD_S3)):
            for num in ("NI", "WNI"):
                cells.append(g(ratio(getattr(runs[num], metric), getattr(runs["AWNI"], metric))))
                p = paper.get(c)
                cells.append(g(ratio(p[num], p["AWNI"]) if p else None))
        rows.append(cells)
    if not rows:
        return []
    header = ["case"]
    for metric in ("E1", "E2"):
        for num in ("NI", "WNI"):
            header += [f"{metric} {num}/AWNI ours", "paper"]
    return [
        "### Ratios to AWNI (a ratio above 1 means AWNI is lower, as the paper claims)",
        "",
        *table(header, rows),
    ]


def _difference(a: Run, b: Run) -> tuple[float, float]:
    """Largest relative difference of E1, E2 and actuator work; of a joint's travel (deg)."""
    rel = max(
        abs(getattr(a, m) - getattr(b, m)) / max(abs(getattr(a, m)), 1e-300)
        for m in ("E1", "E2", "actuator_work")
    )
    travel = float(np.max(np.abs(np.subtract(a.variation_deg, b.variation_deg))))
    return rel, travel


def _qp_agreement(data: ReportData) -> list[str]:
    """How far the QP columns lie from the closed form they solve."""
    diffs = [
        _difference(runs[closed], runs[qp])
        for runs in data.cases.values()
        for closed, qp in (("WNI", "WNI-QP"), ("AWNI", "AWNI-QP"))
        if closed in runs and qp in runs
    ]
    if not diffs:
        return []
    rel = max(d[0] for d in diffs)
    travel = max(d[1] for d in diffs)
    return [
        f"Closed form against QP (DAQP), over {len(diffs)} plans: largest relative difference "
        f"of E1, E2 and actuator work {rel:.1e}, largest difference of a joint's travel "
        f"{travel:.1e}°.",
        "",
    ]
