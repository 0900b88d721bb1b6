"""``plot_plan``: a plan's postures in the boom's vertical plane and its joint speeds.

matplotlib's object API only (:class:`~matplotlib.figure.Figure` on an Agg
canvas, or the caller's axes): no pyplot, no backend switch, nothing global.
Reach and height in metres, speeds in deg/s against path distance in metres.
"""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.typing import ColorType

from boomplan.errors import InvalidInputError
from boomplan.metrics import DEFAULT_TIP_SPEED, motion_profile
from boomplan.result import PlanResult
from boomplan.switches import replacements
from boomplan.validation import positive_number
from boomplan.views.figure import new_figure
from boomplan.views.side_view import SideView, posture_steps, side_view

__all__ = ["draw_posture", "plot_plan"]


def draw_posture(
    ax: Axes, view: SideView, k: int, colour: ColorType, boom_joints: list[int]
) -> None:
    """Posture ``k``: the sections as a line, working joints filled, idle ones hollow."""
    pts = view.points[k]
    ax.plot(pts[:, 0], pts[:, 1], "-", color=colour, lw=1.4)
    faces = [colour if view.working[k, i] else "white" for i in boom_joints]
    ax.scatter(
        pts[boom_joints, 0],
        pts[boom_joints, 1],
        s=18,
        edgecolors=[colour],
        facecolors=faces,
        zorder=3,
    )


def _postures(ax: Axes, plan: PlanResult, view: SideView, every: float) -> None:
    shown = posture_steps(view.distance, every)
    colours = matplotlib.colormaps["viridis"](np.linspace(0.0, 0.9, max(len(shown), 1)))
    boom_joints = list(plan.boom.boom_indices)
    for colour, k in zip(colours, shown, strict=False):
        draw_posture(ax, view, k, colour, boom_joints)
    ax.plot(view.tip[:, 0], view.tip[:, 1], "r-", lw=1.5, label="tip path")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("reach (m)")
    ax.set_ylabel("height (m)")
    ax.set_title(
        f"{plan.method}, {plan.formulation}: {plan.status} "
        f"({plan.completed_steps}/{plan.n_targets}); postures every {every:g} m, dark to light",
        fontsize=10,
    )
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")


def _speeds(ax: Axes, plan: PlanResult, tip_speed: float) -> None:
    m = plan.completed_steps
    distance = plan.path.distance[: m + 1]
    if m:
        _, omega, _, _ = motion_profile(plan.q, plan.path.step_lengths[:m], tip_speed)
        mid = 0.5 * (distance[:-1] + distance[1:])
        for i, name in enumerate(plan.boom.joint_names):
            ax.plot(mid, np.degrees(omega[:, i]), label=name)
        ax.legend(fontsize=7, ncol=4, loc="best")
    for swap in replacements(plan, tip_speed):
        ax.axvline(swap["distance_m"], color="k", ls=":", lw=1)
    ax.set_xlim(0.0, max(plan.path.length, 1e-9))
    ax.set_xlabel("path distance (m)")
    ax.set_ylabel("joint speed (deg/s)")
    ax.set_title(f"joint speeds (tip at {tip_speed:g} m/s; dotted: switches)", fontsize=10)
    ax.grid(alpha=0.3)


def _caller_axes(ax: object) -> list[Axes]:
    """``ax`` as a list of one or two Axes (postures; speeds), or InvalidInputError."""
    if isinstance(ax, Axes):
        return [ax]
    items = list(ax) if isinstance(ax, Sequence) and not isinstance(ax, str | bytes) else None
    if not items or len(items) > 2 or not all(isinstance(a, Axes) for a in items):
        raise InvalidInputError(
            f"ax must be None, one matplotlib Axes or a sequence of two, got {ax!r:.80}"
        )
    return items


def plot_plan(
    plan: PlanResult,
    ax: Axes | Sequence[Axes] | None = None,
    *,
    every: float = 1.0,
    tip_speed: float = DEFAULT_TIP_SPEED,
) -> Figure:
    """Draw ``plan``: its postures and tip path in the boom's vertical plane, and its speeds.

    Args:
        plan: A plan, complete or not (only what was planned is drawn).
        ax: None for a new figure of two panels; one Axes for the postures alone;
            two Axes (postures, speeds) to draw both into the caller's figure.
        every: Path distance between two drawn postures, m.
        tip_speed: Tip speed that times the joint speeds, m/s.

    Returns:
        The figure drawn into (save it with :func:`boomplan.views.figure.save_figure`).
    """
    every = positive_number("every", every, "m")
    tip_speed = positive_number("tip_speed", tip_speed, "m/s")
    view = side_view(plan)  # checks the plan before anything is drawn
    if ax is None:
        fig = new_figure(figsize=(12, 4.8), layout="constrained")
        axes: list[Axes] = list(fig.subplots(1, 2, width_ratios=(1.25, 1)))
    else:
        axes = _caller_axes(ax)
        owner = axes[0].get_figure()
        root = owner.figure if owner is not None else None  # a subfigure's root figure
        if not isinstance(root, Figure):
            raise InvalidInputError("ax must be matplotlib Axes placed in a Figure")
        fig = root
    _postures(axes[0], plan, view, every)
    if len(axes) > 1:
        _speeds(axes[1], plan, tip_speed)
    return fig
