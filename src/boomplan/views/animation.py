"""``animate``: a plan as a moving side view, written as GIF (Pillow) or MP4 (ffmpeg).

One frame per ``stride`` sub-trajectories; at the default 0.1 m sub-trajectories
and ``fps=10`` the film runs in real time for a tip at 1 m/s. Drawn with
matplotlib's object API (no pyplot, no backend switch); the file is written to
a temp file beside the target and moved into place when complete.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.animation import AbstractMovieWriter, FFMpegWriter, PillowWriter, writers
from matplotlib.axes import Axes

from boomplan.errors import BoomplanError, InvalidInputError
from boomplan.io import atomic_path
from boomplan.result import PlanResult
from boomplan.validation import file_path, integer
from boomplan.views.figure import DPI, new_figure
from boomplan.views.side_view import SideView, side_view

__all__ = ["animate", "frame_steps", "movie_writer"]

_COLOUR = "tab:blue"


def frame_steps(completed_steps: int, stride: int) -> list[int]:
    """Postures shown, one per frame: every ``stride``-th and the last one planned."""
    return sorted(set(range(0, completed_steps + 1, stride)) | {completed_steps})


def movie_writer(path: Path, fps: int = 10) -> AbstractMovieWriter:
    """The writer for ``path``'s suffix: Pillow for .gif, ffmpeg for .mp4 (if installed)."""
    suffix = path.suffix.lower()
    if suffix == ".gif":
        return PillowWriter(fps=fps)
    if suffix == ".mp4":
        if not writers.is_available("ffmpeg"):
            raise BoomplanError(
                f"cannot write {path}: an .mp4 needs the ffmpeg program on PATH "
                "(e.g. apt install ffmpeg); write a .gif instead"
            )
        return FFMpegWriter(fps=fps)
    raise InvalidInputError(f"cannot write {path}: the suffix must be .gif or .mp4")


def _limits(ax: Axes, view: SideView) -> None:
    """Axes that hold every posture, so the frames do not jump."""
    pts = view.points.reshape(-1, 2)
    low, high = pts.min(axis=0), pts.max(axis=0)
    pad = 0.05 * float(np.max(high - low)) + 0.5
    ax.set_xlim(low[0] - pad, high[0] + pad)
    ax.set_ylim(low[1] - pad, high[1] + pad)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("reach (m)")
    ax.set_ylabel("height (m)")
    ax.grid(alpha=0.3)


class _Frame:
    """The artists of one frame, drawn once and moved from posture to posture."""

    def __init__(self, ax: Axes, view: SideView, boom_joints: list[int]) -> None:
        self.view, self.joints = view, boom_joints
        ax.plot(view.tip[:, 0], view.tip[:, 1], "r:", lw=1)
        (self.trace,) = ax.plot([], [], "r-", lw=1.8, label="tip path")
        (self.sections,) = ax.plot([], [], "-", color=_COLOUR, lw=2.0)
        self.marks = ax.scatter([], [], s=28, edgecolors=_COLOUR, zorder=3)
        ax.legend(fontsize=8, loc="best")

    def show(self, k: int) -> None:
        pts = self.view.points[k]
        self.trace.set_data(self.view.tip[: k + 1, 0], self.view.tip[: k + 1, 1])
        self.sections.set_data(pts[:, 0], pts[:, 1])
        self.marks.set_offsets(pts[self.joints])
        self.marks.set_facecolor(
            [_COLOUR if self.view.working[k, i] else "white" for i in self.joints]
        )


def animate(
    plan: PlanResult, path: str | Path, *, fps: int = 10, stride: int = 1, dpi: float = DPI
) -> Path:
    """Write ``plan`` (complete or not) as an animation of its postures to ``path``.

    Args:
        plan: The plan; only what was planned is shown.
        path: ``*.gif`` (Pillow, always available) or ``*.mp4`` (needs ffmpeg).
        fps: Frames per second (≥ 1).
        stride: Sub-trajectories per frame (≥ 1).
        dpi: Resolution, dots per inch (the figure is 8 × 5 inches).

    Returns:
        The path written.

    Raises:
        InvalidInputError: another suffix, or a bad ``fps``/``stride``.
        BoomplanError: an .mp4 without ffmpeg.
    """
    if not isinstance(plan, PlanResult):
        raise InvalidInputError(f"plan must be a PlanResult, got {type(plan).__name__}")
    target = file_path("path", path)
    fps = integer("fps", fps, 1)
    stride = integer("stride", stride, 1)
    writer = movie_writer(target, fps)
    view = side_view(plan)
    fig = new_figure(figsize=(8, 5))
    ax = fig.add_subplot()
    _limits(ax, view)
    fig.tight_layout()  # once: a layout engine would redo it on every frame
    frame = _Frame(ax, view, list(plan.boom.boom_indices))
    with atomic_path(target) as temp, writer.saving(fig, str(temp), dpi):
        for k in frame_steps(plan.completed_steps, stride):
            frame.show(k)
            ax.set_title(
                f"{plan.method}: {view.distance[k]:.1f} of {plan.path.length:.1f} m "
                f"(sub-trajectory {k}/{plan.n_targets}); filled joints work",
                fontsize=10,
            )
            writer.grab_frame()
    return target
