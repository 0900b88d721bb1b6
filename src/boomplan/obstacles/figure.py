"""A side view (world x–z) of planned postures with the obstacles drawn.

Uses matplotlib's object API (``Figure`` + the Agg canvas): no pyplot state, no
backend switch. matplotlib is the optional ``plots`` extra. Distances in metres.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from boomplan.obstacles.shapes import Box, Capsule, HalfSpace, Obstacle

if TYPE_CHECKING:
    from boomplan.result import PlanResult

__all__ = ["draw_obstacles", "write_postures_figure"]


def draw_obstacles(ax: Any, obstacles: Sequence[Obstacle], xlim: tuple[float, float]) -> None:
    """Draw the obstacles' x–z outlines on ``ax`` (capsules along y as circles)."""
    from matplotlib.patches import Circle, Rectangle

    for obstacle in obstacles:
        label = getattr(obstacle, "name", None) or type(obstacle).__name__
        if isinstance(obstacle, Box):
            (x0, _, z0), (x1, _, z1) = obstacle.lower, obstacle.upper
            ax.add_patch(Rectangle((x0, z0), x1 - x0, z1 - z0, color="0.75", zorder=0))
            ax.text(x0 + 0.5, min(z1, 24.0) - 0.5, label, fontsize=8, va="top")
        elif isinstance(obstacle, Capsule):
            (ax_, _, az), (bx, _, bz) = obstacle.a, obstacle.b
            if np.hypot(bx - ax_, bz - az) < 1e-9:  # seen end on: a circle
                shown = max(obstacle.radius, 0.25)  # a 5 cm line is invisible at this scale
                ax.add_patch(Circle((ax_, az), shown, color="tab:red", zorder=3))
                ax.text(ax_ + 0.8, az + 0.8, label, fontsize=8, color="tab:red")
            else:
                ax.plot([ax_, bx], [az, bz], color="tab:red", lw=2)
        elif isinstance(obstacle, HalfSpace) and abs(obstacle.normal[2]) > 0.999:
            height = obstacle.offset / obstacle.normal[2]
            ax.axhspan(height - 3.0, height, color="0.85", zorder=0)


def _draw_plan(ax: Any, result: PlanResult, every: int) -> None:
    boom = result.boom
    for k in range(0, len(result.q), every):
        segments = boom.section_segments(result.q[k])
        xs = np.r_[segments[:, 0, 0], segments[-1, 1, 0]]
        zs = np.r_[segments[:, 0, 2], segments[-1, 1, 2]]
        ax.plot(xs, zs, color="tab:blue", lw=1.0, alpha=0.35 + 0.65 * k / len(result.q))
    ax.plot(result.tip[:, 0], result.tip[:, 2], color="k", lw=1.5)


def write_postures_figure(
    path: str | Path,
    panels: Sequence[tuple[str, PlanResult]],
    obstacles: Sequence[Obstacle],
    every: int = 10,
) -> Path:
    """Write side views of ``panels`` ((title, plan) pairs) with ``obstacles`` to a PNG.

    Every ``every``-th posture is drawn (darker later), the tip path in black.
    The file is written atomically (a temporary file in the same folder, then renamed).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    path = Path(path)
    figure = Figure(figsize=(5.0 * len(panels), 4.0), layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.subplots(1, len(panels), squeeze=False)[0]
    for ax, (title, result) in zip(axes, panels, strict=True):
        draw_obstacles(ax, obstacles, (-5.0, 60.0))
        _draw_plan(ax, result, every)
        ax.set_title(f"{title}: {result.status}", fontsize=9)
        ax.set_xlim(-3, 50)
        ax.set_ylim(-1, 26)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("z (m)")
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=".png")
    os.close(handle)
    try:
        figure.savefig(temporary, dpi=110)
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return path
