"""Number formats and markdown tables shared by the report's sections."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

__all__ = ["count", "f1", "g", "listed", "percent_span", "ratio", "span", "table"]


def g(value: float | None, digits: int = 3) -> str:
    """``value`` to ``digits`` significant digits; "–" for None or a non-finite float."""
    if value is None or (isinstance(value, float) and not np.isfinite(value)):
        return "–"
    return f"{value:.{digits}g}"


def f1(value: float) -> str:
    """One decimal (angles in degrees)."""
    return f"{value:.1f}"


def table(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> list[str]:
    """A markdown table and the blank line after it."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return [*lines, ""]


def ratio(a: float, b: float) -> float | None:
    """a / b, or None for b = 0."""
    return a / b if b else None


def count(flags: Sequence[bool]) -> str:
    """``k/n``: how many of ``flags`` hold."""
    return f"{sum(flags)}/{len(flags)}"


def span(values: Sequence[float], spec: str) -> str:
    """``a–b`` of the smallest and largest value, or one value when they print alike."""
    low, high = format(min(values), spec), format(max(values), spec)
    return low if low == high else f"{low}–{high}"


def percent_span(values: Sequence[float]) -> str:
    """:func:`span` of shares as percentages; "–" for none."""
    return span(values, ".0%") if values else "–"


def listed(values: Iterable[float]) -> str:
    """Values with two decimals, comma-separated."""
    return ", ".join(f"{v:.2f}" for v in values)
