"""The report's sections in order, and the file."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from boomplan.io import atomic_write_text
from boomplan.paper.report.accumulation import accumulation
from boomplan.paper.report.data import ReportData
from boomplan.paper.report.figures import figures
from boomplan.paper.report.header import header, verdicts
from boomplan.paper.report.physical import physical
from boomplan.paper.report.readings import readings
from boomplan.paper.report.setup import differences
from boomplan.paper.report.sweep import sweep
from boomplan.paper.report.tables import table2, table3
from boomplan.paper.smooth_orderings import smooth_section
from boomplan.paper.timed import timed_section

__all__ = ["SECTIONS", "Section", "render_report", "write_report"]

#: A section: the report's data in, markdown lines out (none to leave the section out).
Section = Callable[[ReportData], list[str]]


def timed(data: ReportData) -> list[str]:
    """The second reading, equal actuator limits (:mod:`boomplan.paper.timed`)."""
    return timed_section(data.timed)


def smooth(data: ReportData) -> list[str]:
    """AWNI-smooth's orderings (:mod:`boomplan.paper.smooth_orderings`, beyond the paper)."""
    return smooth_section(data.smooth)


#: The sections, in the order they appear in REPORT.md.
SECTIONS: tuple[Section, ...] = (
    header,
    verdicts,
    table2,
    table3,
    physical,
    accumulation,
    readings,
    sweep,
    timed,
    smooth,
    differences,
    figures,
)


def render_report(
    data: Mapping[str, Any] | ReportData, figures: Mapping[str, list[str]] | None = None
) -> str:
    """The report's markdown for a reproduction's JSON document (or its :class:`ReportData`).

    ``figures`` (PNG names by kind) replace those of a :class:`ReportData` when given.
    """
    if not isinstance(data, ReportData):
        data = ReportData.from_dict(data, figures)
    elif figures is not None:
        data = ReportData(**{**vars(data), "figures": dict(figures)})
    lines = [line for section in SECTIONS for line in section(data)]
    return "\n".join(lines).rstrip() + "\n"


def write_report(
    data: Mapping[str, Any] | ReportData,
    out_dir: str | Path,
    figures: Mapping[str, list[str]] | None = None,
) -> Path:
    """Write ``out_dir/REPORT.md`` atomically; returns its path."""
    return atomic_write_text(Path(out_dir) / "REPORT.md", render_report(data, figures))
