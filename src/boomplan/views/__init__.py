"""Pictures of a plan: :func:`plot_plan` (a figure) and :func:`animate` (GIF or MP4).

matplotlib is the optional ``boomplan[plots]`` extra and is imported only when
a picture is drawn, never by ``import boomplan``; without it these calls raise
:class:`boomplan.BoomplanError` saying what to install. Modules: ``side_view``
(postures in the boom's vertical plane, numpy only), ``figure`` (figures
without pyplot, atomic saving), ``plot``
(:func:`plot_plan`) and ``animation`` (:func:`animate`; a module named
``animate`` would shadow the function once imported).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from boomplan.errors import BoomplanError
from boomplan.metrics import DEFAULT_TIP_SPEED
from boomplan.result import PlanResult

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["animate", "plot_plan", "require_matplotlib"]


def require_matplotlib(what: str) -> None:
    """Raise :class:`BoomplanError` naming ``what`` needs matplotlib, if it is missing."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise BoomplanError(f"{what} needs matplotlib: pip install 'boomplan[plots]'") from None


def plot_plan(
    plan: PlanResult,
    ax: Axes | Sequence[Axes] | None = None,
    *,
    every: float = 1.0,
    tip_speed: float = DEFAULT_TIP_SPEED,
) -> Figure:
    """Draw a plan's postures (every ``every`` m) and tip path in the boom's vertical plane,
    and its joint speeds over the path; see :func:`boomplan.views.plot.plot_plan`."""
    require_matplotlib("plot_plan")
    from boomplan.views.plot import plot_plan as draw

    return draw(plan, ax, every=every, tip_speed=tip_speed)


def animate(
    plan: PlanResult, path: str | Path, *, fps: int = 10, stride: int = 1, dpi: float = 110
) -> Path:
    """Write a plan as an animation, ``*.gif`` or ``*.mp4`` (ffmpeg); see
    :func:`boomplan.views.animation.animate`."""
    require_matplotlib("animate")
    from boomplan.views.animation import animate as film

    return film(plan, path, fps=fps, stride=stride, dpi=dpi)
