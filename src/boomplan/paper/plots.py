"""Figures of a reproduction (PNG), after the paper's Figs. 4–8.

Drawn with matplotlib's object API (:class:`matplotlib.figure.Figure` on an Agg
canvas): no pyplot, so the user's backend and pyplot's figure list are never
touched. matplotlib is the optional ``boomplan[plots]`` extra; importing this
module without it raises ImportError, which
:func:`boomplan.paper.experiments.write_outputs` reports in one line.


Files:

* ``postures_case<N>.png`` (Fig. 6): the boom every n-th sub-trajectory, per
  method; working joints filled, idle joints hollow.
* ``fig7_E1.png``, ``fig8_E2.png`` (Figs. 7, 8): E1 and E2 per case and
  method, ours beside the paper's (log scale; the paper's E1 is in other units).
* ``fig4_sweep_E1.png``, ``fig5_sweep_E2.png`` (Figs. 4, 5): the threshold sweep.
* ``joints_case<N>.png``: joint angles and speeds against path distance, with
  the switching events marked.
* ``breakdown.png``, ``kinetic_energy.png``: where E1 and E2 accumulate.
* ``ramps_case<N>.png`` (with an AWNI-smooth row, beyond the paper): the boom
  joints' speeds of AWNI-QP and AWNI-smooth, with the switch windows shaded
  (:func:`boomplan.switches.ramp_windows`: ramp up, ramp down, stall rule).

Distances are in metres, angles in degrees, speeds in deg/s.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from boomplan.metrics import motion_profile
from boomplan.paper.published import PAPER_E1_J_PER_M, PAPER_E2_RAD_S3, PAPER_TABLE_METHODS
from boomplan.postures import joint_points
from boomplan.switches import ramp_windows, replacements
from boomplan.views.figure import new_figure, save_figure

if TYPE_CHECKING:
    from boomplan.paper.experiments import CaseRun, Reproduction
    from boomplan.result import PlanResult

__all__ = ["POSTURE_EVERY", "write_figures"]

#: Sub-trajectories between two drawn postures (10 × 0.1 m = every metre).
POSTURE_EVERY = 10


def _save(fig: Figure, out: Path, name: str) -> str:
    save_figure(fig, out / name)
    return name


def _grid(n: int, ncols: int = 3) -> tuple[int, int]:
    cols = min(n, ncols)
    return (n + cols - 1) // cols, cols


def _postures(case: int, runs: dict[str, CaseRun], out: Path) -> str:
    rows, cols = _grid(len(runs))
    fig = new_figure(figsize=(4.4 * cols, 3.0 * rows))
    axes = fig.subplots(rows, cols, squeeze=False)
    for ax, (key, run) in zip(axes.flat, runs.items(), strict=False):
        result = run.result
        boom = result.boom
        m = result.completed_steps
        shown = sorted(set(range(0, m + 1, POSTURE_EVERY)) | {m})
        colours = matplotlib.colormaps["viridis"](np.linspace(0.0, 0.9, len(shown)))
        for colour, k in zip(colours, shown, strict=True):
            pts = joint_points(boom, result.q[k])
            working = result.steps[max(k, 1) - 1].working if result.steps else ()
            ax.plot(pts[:, 0], pts[:, 2], "-", color=colour, lw=1.2)
            idx = list(boom.boom_indices)
            filled = np.array([boom.joint_names[i] in working for i in idx])
            ax.scatter(
                pts[idx, 0],
                pts[idx, 2],
                s=16,
                edgecolors=[colour],
                facecolors=[colour if f else "white" for f in filled],
                zorder=3,
            )
        ax.plot(result.tip[:, 0], result.tip[:, 2], "r-", lw=1.5, label="tip path")
        ax.set_title(f"case {case}, {key}: {result.status}", fontsize=10)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("z (m)")
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(runs) :]:
        ax.axis("off")
    fig.suptitle(
        f"Case {case}: postures every {POSTURE_EVERY} sub-trajectories "
        "(filled joints work, hollow ones are idle)",
        fontsize=11,
    )
    fig.tight_layout()
    return _save(fig, out, f"postures_case{case}.png")


def _switch_lines(ax: Axes, result: PlanResult) -> None:
    for swap in replacements(result):
        ax.axvline(swap["distance_m"], color="k", ls=":", lw=1)
        label = f"{swap['off'] or '+'}→{swap['on'] or '∅'}"
        ax.annotate(
            label,
            (swap["distance_m"], 1.0),
            xycoords=("data", "axes fraction"),
            fontsize=7,
            ha="right",
            va="top",
            rotation=90,
        )


def _joints(case: int, runs: dict[str, CaseRun], out: Path) -> str:
    fig = new_figure(figsize=(11, 2.6 * len(runs)))
    axes = fig.subplots(len(runs), 2, squeeze=False)
    for row, (key, run) in enumerate(runs.items()):
        result = run.result
        boom = result.boom
        m = result.completed_steps
        distance = result.path.distance[: m + 1]
        if m:
            _, omega, _, _ = motion_profile(result.q, result.path.step_lengths[:m])
        else:
            omega = np.zeros((0, boom.nq))
        mid = 0.5 * (distance[:-1] + distance[1:])
        for i in boom.boom_indices:
            name = boom.joint_names[i]
            axes[row, 0].plot(distance, np.degrees(result.q[:, i]), label=name)
            axes[row, 1].plot(mid, np.degrees(omega[:, i]), label=name)
        for ax in axes[row]:
            _switch_lines(ax, result)
            ax.grid(alpha=0.3)
        axes[row, 0].set_ylabel(f"{key}\nangle (deg)")
        axes[row, 1].set_ylabel("speed (deg/s)")
    axes[0, 0].set_title(f"Case {case}: joint angles")
    axes[0, 1].set_title("joint speeds (tip at 1 m/s, from rest)")
    axes[0, 1].legend(fontsize=7, ncol=3, loc="best")
    for ax in axes[-1]:
        ax.set_xlabel("path distance (m)")
    fig.tight_layout()
    return _save(fig, out, f"joints_case{case}.png")


#: Shading of the switch windows by kind (:func:`boomplan.switches.ramp_windows`).
_WINDOW_COLOURS = {"up": "tab:green", "down": "tab:orange", "stall": "tab:gray"}

#: The rows of the switch-window figure, when the reproduction has them.
_RAMP_ROWS = ("AWNI-QP", "AWNI-smooth")


def _ramps(case: int, runs: dict[str, CaseRun], out: Path) -> str:
    """Boom joint speeds with the switch windows shaded, AWNI-QP above AWNI-smooth."""
    keys = [key for key in _RAMP_ROWS if key in runs]
    fig = new_figure(figsize=(11, 2.9 * len(keys)))
    axes = fig.subplots(len(keys), 1, squeeze=False)[:, 0]
    for ax, key in zip(axes, keys, strict=True):
        result = runs[key].result
        boom, m = result.boom, result.completed_steps
        distance = result.path.distance[: m + 1]
        if m:
            _, omega, _, _ = motion_profile(result.q, result.path.step_lengths[:m])
            for i in boom.boom_indices:
                ax.step(distance[1:], np.degrees(omega[:, i]), where="pre",
                        label=boom.joint_names[i])  # fmt: skip
        shaded: set[tuple[str, int, int]] = set()
        for window in ramp_windows(result):
            span = (window["kind"], window["first"], window["last"])
            if span not in shaded:  # joints sharing a window (the start) shade it once
                shaded.add(span)
                ax.axvspan(window["start_m"], window["end_m"], alpha=0.18, lw=0,
                           color=_WINDOW_COLOURS[window["kind"]])  # fmt: skip
            if window["first"] == 1:
                continue  # the start from rest: every initial joint ramps up, unlabelled
            ax.annotate(
                f"{window['joint']} {window['kind']}",
                (window["start_m"], 0.02),
                xycoords=("data", "axes fraction"),
                fontsize=7,
                rotation=90,
                va="bottom",
            )
        _switch_lines(ax, result)
        ax.set_ylabel(f"{key}\nspeed (deg/s)")
        ax.grid(alpha=0.3)
    axes[0].set_title(
        f"Case {case}: boom joint speeds (tip at 1 m/s, from rest); shaded: ramp up "
        "(green; at the start, from rest), ramp down (orange), stall rule (grey)",
        fontsize=10,
    )
    axes[0].legend(fontsize=7, ncol=6, loc="best")
    axes[-1].set_xlabel("path distance (m)")
    fig.tight_layout()
    return _save(fig, out, f"ramps_case{case}.png")


def _bars(ax: Axes, values: dict[int, dict[str, float]], methods: list[str]) -> None:
    cases = sorted(values)
    width = 0.8 / max(len(methods), 1)
    x = np.arange(len(cases))
    for j, key in enumerate(methods):
        heights = [values[c].get(key, np.nan) for c in cases]
        ax.bar(x + (j - (len(methods) - 1) / 2) * width, heights, width, label=key)
    ax.set_xticks(x, [f"case {c}" for c in cases])
    ax.set_yscale("log")
    ax.grid(axis="y", alpha=0.3)


def _energy(
    repro: Reproduction,
    metric: str,
    unit: str,
    paper: dict[int, dict[str, float]],
    out: Path,
    name: str,
) -> str:
    ours = {
        c: {k: getattr(r.evaluation, metric) for k, r in runs.items()}
        for c, runs in repro.table.items()
    }
    methods = list(next(iter(repro.table.values())).keys()) if repro.table else []
    fig = new_figure(figsize=(12, 4.2))
    a, b = fig.subplots(1, 2)
    _bars(a, ours, methods)
    a.set_title(f"{metric}, ours ({unit})")
    a.legend(fontsize=8)
    _bars(b, {c: paper[c] for c in ours if c in paper}, list(PAPER_TABLE_METHODS))
    b.set_title(f"{metric}, the paper's Table 3 ({unit} as printed)")
    b.legend(fontsize=8)
    fig.tight_layout()
    return _save(fig, out, name)


def _sweep(repro: Reproduction, metric: str, unit: str, out: Path, name: str) -> str:
    fig = new_figure(figsize=(12, 4.2))
    a, b = fig.subplots(1, 2)
    for case, points in repro.sweep.items():
        d = [p.threshold_deg for p in points]
        common = [getattr(p.common, metric) if p.common else np.nan for p in points]
        whole = [getattr(p.run.evaluation, metric) for p in points]
        steps = points[0].common_steps if points else 0
        a.plot(d, common, "o-", label=f"case {case} (first {steps} sub-trajectories)")
        b.plot(d, whole, "s--", label=f"case {case} (each plan until it stops)")
    for ax, title in ((a, "common prefix (same path for all)"), (b, "whole plan")):
        ax.set_xlabel("Δθ_threshold (deg)")
        ax.set_ylabel(f"{metric} ({unit})")
        ax.set_yscale("log")
        ax.set_title(f"{metric} against Δθ_threshold: {title}", fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    return _save(fig, out, name)


def _breakdown(repro: Reproduction, out: Path) -> str:
    labels, parts1, parts2 = [], [], []
    for case, runs in repro.table.items():
        for key, run in runs.items():
            labels.append(f"{case}\n{key}")
            p = run.parts
            parts1.append((p.E1_start_up, p.E1_switching, p.E1_along_path))
            parts2.append((p.E2_start_up, p.E2_switching, p.E2_along_path))
    fig = new_figure(figsize=(max(8, 0.55 * len(labels) + 2), 7.5))
    axes = fig.subplots(2, 1)
    names = ("start from rest", "switching", "along the path")
    x = np.arange(len(labels))
    for ax, parts, title in (
        (axes[0], np.array(parts1), "E1 (J/m)"),
        (axes[1], np.array(parts2), "E2 (rad/s³), joint that sets E2"),
    ):
        bottom = np.zeros(len(labels))
        for j, name in enumerate(names):
            if len(parts):
                ax.bar(x, parts[:, j], 0.7, bottom=bottom, label=name)
                bottom += parts[:, j]
        ax.set_xticks(x, labels, fontsize=7)
        ax.set_title(f"Where {title} accumulates")
        ax.grid(axis="y", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    return _save(fig, out, "breakdown.png")


def _kinetic(repro: Reproduction, out: Path) -> str:
    rows, cols = _grid(len(repro.table), 2)
    fig = new_figure(figsize=(6 * cols, 3.6 * rows))
    axes = fig.subplots(rows, cols, squeeze=False)
    for ax, (case, runs) in zip(axes.flat, repro.table.items(), strict=False):
        for key, run in runs.items():
            result = run.result
            m = result.completed_steps
            mid = 0.5 * (result.path.distance[:m] + result.path.distance[1 : m + 1])
            style = "--" if key.endswith("-QP") else "-"  # QP columns lie on the closed form
            ax.plot(mid, run.parts.kinetic_energy, style, label=key)
        ax.set_title(f"case {case}: Σ ½ J_i ω_i² (the kinetic energy E1 counts)", fontsize=10)
        ax.set_xlabel("path distance (m)")
        ax.set_ylabel("J")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(repro.table) :]:
        ax.axis("off")
    fig.tight_layout()
    return _save(fig, out, "kinetic_energy.png")


def write_figures(repro: Reproduction, out: str | Path) -> dict[str, list[str]]:
    """Write every figure of ``repro`` into ``out``; file names by kind."""
    out = Path(out)
    files: dict[str, list[str]] = {"postures": [], "joints": [], "energy": [], "sweep": []}
    for case, runs in repro.table.items():
        files["postures"].append(_postures(case, runs, out))
        files["joints"].append(_joints(case, runs, out))
        if "AWNI-smooth" in runs:
            files.setdefault("ramps", []).append(_ramps(case, runs, out))
    if repro.table:
        files["energy"].append(_energy(repro, "E1", "J/m", PAPER_E1_J_PER_M, out, "fig7_E1.png"))
        files["energy"].append(_energy(repro, "E2", "rad/s³", PAPER_E2_RAD_S3, out, "fig8_E2.png"))
        files["breakdown"] = [_breakdown(repro, out), _kinetic(repro, out)]
    if repro.sweep:
        files["sweep"].append(_sweep(repro, "E1", "J/m", out, "fig4_sweep_E1.png"))
        files["sweep"].append(_sweep(repro, "E2", "rad/s³", out, "fig5_sweep_E2.png"))
    return files
