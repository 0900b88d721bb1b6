"""Would a cheaper pre-plan give the same directions as the full one? (issue 11)

``direction_rule="pre-plan"`` (:mod:`boomplan.methods.directions`) locks each joint to
the sign of its net motion in an unlocked run of the whole path: a second plan (AWNI,
cases 3–6: 1486 Newton iterations with ``boundary_rule="nearest"`` against 743 for the
default first-step + nearest), which issue 14's speed target cannot afford. Only the
signs are used, so two cheaper pre-plans are tried here
and compared, move by move, with the full one (every target, the plan's 0.1 mm
tolerance):

* **1 m targets**: the same line through the path's own targets about 1 m apart
  (:func:`coarse_path`: the first target at or beyond each metre, corners, the end);
* **1 cm tolerance**: every target, the Newton iterations stopped at 1 cm.

Moves: the paper's cases 3–6 on the bundled ``pump_boom_6``, and unseen moves on both
bundled booms: random start poses inside the limits (15° from each, slew anywhere;
seeded) × straight 5 m lines along ±X, ±Y and ±Z, kept when the full unlocked
pre-plan reaches the end (a feasible move). Methods: AWNI-QP and awni-smooth (AWNI in
the closed form takes the same steps as AWNI-QP where no bound is active; in cases 3–6
its pre-plans agree with AWNI-QP's). A move agrees when every joint's sign (+1/−1/0) is
the same (equal directions give the same locked plan); each disagreement is listed with
the joints' net motion in the full pre-plan. The parameters (1 m, 1 cm) are round
values, not fitted to anything.

Usage: ``python benchmarks/preplan.py [--starts 50] [--output FILE]``
(writes ``benchmarks/results/preplan.md``).
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import numpy as np
from common import RESULTS, command_line, header, load_average, markdown_table, write_report

import boomplan
from boomplan.paper.cases import CASES
from boomplan.paths import TipPath
from boomplan.tolerances import LOCK_EPSILON

METHODS = (("AWNI-QP", "awni", "qp"), ("awni-smooth", "awni-smooth", "qp"))
#: The cheap pre-plans: name → (target spacing m or None for every target, tolerance m).
VARIANTS = {"1 m targets": (1.0, 1e-4), "1 cm tolerance": (None, 1e-2)}
FULL = (None, 1e-4)
DIRECTIONS = {
    "+X": (1, 0, 0), "-X": (-1, 0, 0), "+Y": (0, 1, 0),
    "-Y": (0, -1, 0), "+Z": (0, 0, 1), "-Z": (0, 0, -1),
}  # fmt: skip
LENGTH = 5.0  # m, of each unseen move
MARGIN = np.radians(15.0)


def coarse_path(path: TipPath, step: float | None) -> TipPath:
    """The targets of ``path`` about ``step`` m apart: the first at or beyond each
    multiple of ``step``, every corner and the end (``None``: ``path`` itself)."""
    if step is None:
        return path
    distance = path.distance
    keep = {0, path.n_steps, *path.corners}
    keep.update(np.searchsorted(distance, np.arange(step, distance[-1], step)).tolist())
    kept = sorted(keep)
    index = {k: i for i, k in enumerate(kept)}
    return TipPath(path.points[kept].copy(), tuple(index[c] for c in path.corners))


def unlocked(boom, q0, path, method, formulation, variant):
    """Signs of the net motion, Newton iterations, completion and net motion (rad) of
    one unlocked pre-plan (``variant``: target spacing, tolerance)."""
    step, tolerance = variant
    result = boomplan.plan(
        boom, q0, coarse_path(path, step), method, formulation=formulation,
        lock_directions=False, direction_rule="first-step", tolerance=tolerance,
    )  # fmt: skip
    motion = result.q[-1] - result.q[0]
    signs = tuple(int(np.sign(m)) if abs(m) > LOCK_EPSILON else 0 for m in motion)
    return signs, int(result.iterations.sum()), result.ok, motion


def moves(starts: int) -> list[tuple[str, str, Any, np.ndarray, Any]]:
    """(group, label, boom, q0, path) of every move compared."""
    out = []
    paper = boomplan.paper_boom()
    for c in (3, 4, 5, 6):
        out.append(("cases 3–6", f"case {c}", paper, CASES[c].start(paper), CASES[c].path(paper)))
    for name, boom in (("pump_boom_6", paper), ("pump_boom_5", boomplan.second_boom())):
        rng = np.random.default_rng(11)
        for s in range(starts):
            q0 = rng.uniform(boom.lower + MARGIN, boom.upper - MARGIN)
            q0[0] = rng.uniform(-np.pi, np.pi)
            tip = boom.tip_position(q0)
            for label, d in DIRECTIONS.items():
                path = boomplan.line(tip, LENGTH * np.asarray(d, dtype=float))
                out.append((f"unseen, {name}", f"start {s} {label}", boom, q0, path))
    return out


def compare(starts: int) -> tuple[list[list[Any]], list[str], float]:
    rows, notes, started = [], [], time.perf_counter()
    for title, method, formulation in METHODS:
        tally: dict[tuple[str, str], list[int]] = {}
        for group, label, boom, q0, path in moves(starts):
            full, it_full, ok, motion = unlocked(boom, q0, path, method, formulation, FULL)
            if not ok:
                continue  # not a feasible move: nothing to lock
            for name, variant in VARIANTS.items():
                cheap, it_cheap, cheap_ok, _ = unlocked(
                    boom, q0, path, method, formulation, variant
                )
                t = tally.setdefault((group, name), [0, 0, 0, 0, 0])
                t[0] += 1
                t[1] += cheap == full
                t[2] += it_full
                t[3] += it_cheap
                t[4] += not cheap_ok
                if cheap != full:
                    joints = [
                        f"{boom.joint_names[i]} {full[i]:+d}→{cheap[i]:+d} "
                        f"(full net {np.degrees(motion[i]):+.2f}°)"
                        for i in range(boom.nq)
                        if cheap[i] != full[i]
                    ]
                    stopped = "" if cheap_ok else " [the cheap pre-plan stopped early]"
                    where = f"{title}, {name}, {group}, {label}: "
                    notes.append(where + "; ".join(joints) + stopped)
        for (group, name), (n, same, it_full, it_cheap, failed) in tally.items():
            rows.append([title, name, group, n, f"{same} / {n}", failed, it_full, it_cheap,
                         f"{it_cheap / it_full:.3f}"])  # fmt: skip
    return rows, notes, time.perf_counter() - started


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--starts", type=int, default=50, help="random starts per boom")
    parser.add_argument("--output", default=str(RESULTS / "preplan.md"))
    args = parser.parse_args(argv)
    load = load_average()
    rows, notes, seconds = compare(args.starts)
    settings = {
        "cheap pre-plans": "; ".join(
            f"{k}: spacing {v[0] or 'every target'}, tolerance {1000 * v[1]:g} mm"
            for k, v in VARIANTS.items()
        ),
        "full pre-plan": "every target (0.1 m apart), tolerance 0.1 mm",
        "unseen moves": f"{args.starts} random starts per boom × {len(DIRECTIONS)} lines of "
        f"{LENGTH:g} m ({', '.join(DIRECTIONS)}), seed 11, feasible ones kept",
        "runtime": f"{seconds:.0f} s",
    }
    lines = [
        header(
            "Cheap pre-plan against the full pre-plan (benchmarks/preplan.py)",
            command_line("preplan", argv),
            settings,
            load,
        ),
        markdown_table(
            [
                "method",
                "cheap pre-plan",
                "moves",
                "feasible moves",
                "same directions",
                "cheap stopped early",
                "Newton iterations, full",
                "Newton iterations, cheap",
                "cheap / full",
            ],
            rows,
        ),
        "",
        "Disagreements (joint: full → cheap sign):" if notes else "No disagreement.",
        "",
        *(f"- {n}" for n in notes),
        "",
    ]
    write_report(lines, args.output)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
