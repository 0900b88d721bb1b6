"""The list of figures written beside the report, with a caption per kind."""

from __future__ import annotations

from boomplan.paper.report.data import ReportData

__all__ = ["CAPTIONS", "figures"]

#: A caption per kind of figure (:func:`boomplan.paper.plots.write_figures`).
CAPTIONS = {
    "postures": "Boom postures every metre of path (Fig. 6); filled joints work.",
    "joints": "Joint angles and speeds against path distance; dotted lines are switches.",
    "energy": "E1 and E2 per case and method, ours beside the paper's (Figs. 7, 8).",
    "sweep": "E1 and E2 against Δθ_threshold (Figs. 4, 5).",
    "breakdown": "Where E1 and E2 accumulate; the kinetic energy E1 counts, along the path.",
    "ramps": (
        "AWNI-smooth (beyond the paper) beside AWNI-QP: boom joint speeds with the switch "
        "windows shaded (ramp up, ramp down, the stall rule's window)."
    ),
}


def figures(data: ReportData) -> list[str]:
    """Every figure as a markdown image, grouped by kind; nothing without figures."""
    if not any(data.figures.values()):
        return []
    lines = ["## Figures", ""]
    for kind, names in data.figures.items():
        if not names:
            continue
        lines += [f"{CAPTIONS.get(kind, kind)}", ""]
        lines += [f"![{name}]({name})" for name in names] + [""]
    return lines
