"""Figures without pyplot: a :class:`~matplotlib.figure.Figure` on its own Agg canvas.

Nothing here touches matplotlib's global state (the backend, pyplot's figure
list, rcParams), so drawing is safe from any thread and inside any program.
Files are written atomically, in the format the suffix names.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from boomplan.errors import InvalidInputError
from boomplan.io import atomic_write_bytes

__all__ = ["DPI", "figure_format", "new_figure", "save_figure"]

#: Resolution of written figures, dots per inch.
DPI = 110


def new_figure(**kwargs: Any) -> Figure:
    """A figure on its own Agg canvas; ``kwargs`` go to :class:`~matplotlib.figure.Figure`."""
    fig = Figure(**kwargs)
    FigureCanvasAgg(fig)
    return fig


def figure_format(path: str | Path) -> str:
    """The image format ``path``'s suffix names; InvalidInputError for one matplotlib lacks."""
    fmt = Path(path).suffix.lstrip(".").lower()
    supported = FigureCanvasAgg.get_supported_filetypes()
    if fmt not in supported:
        raise InvalidInputError(
            f"cannot write {path}: the suffix must be one of "
            + ", ".join(f".{s}" for s in sorted(supported))
        )
    return fmt


def save_figure(fig: Figure, path: str | Path, dpi: float = DPI) -> Path:
    """Write ``fig`` to ``path`` atomically, in the format its suffix names (png, svg, pdf, …)."""
    target = Path(path)
    fmt = figure_format(target)
    buffer = io.BytesIO()
    fig.savefig(buffer, format=fmt, dpi=dpi)
    return atomic_write_bytes(target, buffer.getvalue())
