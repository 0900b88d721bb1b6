"""awni-smooth (issue 11, beyond the paper) against AWNI, WNI and NI: issue 11's targets.

    python benchmarks/awni_smooth.py [--no-timed] [--output FILE]

Prints, and writes to ``benchmarks/results/awni_smooth.md`` (``--output ''``: none):

1. **Equal tip speed** (1 m/s, Δt = 0.1 s per 0.1 m sub-trajectory, from rest;
   ``metrics.motion_profile``), the paper's cases 3–6 and two unseen moves, AWNI-QP
   and awni-smooth:

   * stalled: (sub-trajectory, joint) pairs where a working boom joint did not move
     (|Δθ| ≤ 1e-9 rad) outside its switch windows
     (:func:`boomplan.switches.ramp_windows`) and longer than the stall rule's
     detection window (``stall_steps`` in a row); target 0;
   * jerk: peak |j| over all joints in the start transient (sub-trajectories 1–3) and
     after it, rad/s³; target: after ≤ start;
   * invariants: most boom joints moving at once (≤ 4), reversals (0), limit crossings
     (0), largest tip error (≤ 0.1 mm) or a task-scaling event.

2. **Equal actuator limits** (``boomplan.time_parameterize`` with the URDF speed limits
   and the common acceleration limit, ``evaluate(timed)``): E1, E2 and actuator work of
   NI, WNI (closed form, as in Table 3) and awni-smooth, and which of the 24 orderings
   awni-smooth < WNI < NI hold (cases 3–6 × 3 figures × 2 inequalities). Beside the
   default awni-smooth, readings that explain the result (none of them is the
   method's default, and none was chosen to make an ordering hold):

   * ``smoothness=0``: without the inertia-weighted smoothness term;
   * ``max_working=6``: every boom joint may work (not AWNI any more: it tests
     whether the four-joint working set is what costs the ordering);
   * ``physical_weights`` ``"inertia"`` (M_ii) and ``"gravity"`` (|g_i|) in place of
     [6, 5, 4, 3, 2, 1];
   * ``j_max``: the same plans timed with the library's default jerk limit
     (``timing.limits.default_jerk_limits``), a jerk-limited time law;
   * for E2, the share of E2 in the eight largest sub-trajectory jerks of the joint
     that sets it (without a jerk limit the time-optimal law's acceleration jumps at
     grid points: those jumps, not the plan, make most of E2);
   * for E1, E1 over its rest-to-rest floor (1/Z) Σ_i (2 max_t KE_i − KE_i,last),
     KE_i = ½ J_i ω_i² (each joint's kinetic energy rises from rest to its peak and
     falls back): near 1, E1 compares the joints' peak speeds, which the time law sets.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

import boomplan
from boomplan.io import atomic_write_text
from boomplan.metrics import motion_profile
from boomplan.paper.cases import paper_case
from boomplan.result import EventKind
from boomplan.switches import ramp_windows
from boomplan.timing.limits import default_jerk_limits

MOVES = {
    "case 3": (3, None),
    "case 4": (4, None),
    "case 5": (5, None),
    "case 6": (6, None),
    "unseen up-back (case 3 pose, -6/0/+3 m)": (3, (-6.0, 0.0, 3.0)),
    "unseen forward-down (case 5 pose, +4/0/-4 m)": (5, (4.0, 0.0, -4.0)),
}
TRANSIENT = 3  # sub-trajectories in which ω, α and j leave rest
STILL = 1e-9  # rad: a joint that moved less did not move
METRICS = ("E1", "E2", "work")


def path_of(boom, case, move):
    q0 = paper_case(case).start(boom)
    if move is None:
        return q0, paper_case(case).path(boom)
    return q0, boomplan.line(boom.tip_position(q0), delta=move, step=0.1)


def stalls(plan) -> tuple[int, int]:
    """(still outside the switch windows beyond the stall rule's detection window, inside it)."""
    boom = plan.boom
    rule = plan.settings.get("stall_steps") or 0
    windows = ramp_windows(plan)
    motion = np.abs(np.diff(plan.q, axis=0))
    outside = inside = 0
    run = dict.fromkeys(boom.boom_joint_names, 0)
    for k, step in enumerate(plan.steps, start=1):
        for joint in boom.boom_joint_names:
            still = joint in step.working and motion[k - 1, boom.index(joint)] <= STILL
            run[joint] = run[joint] + 1 if still else 0
            if not still or any(
                w["joint"] == joint and w["first"] <= k <= w["last"] for w in windows
            ):
                continue
            if run[joint] <= rule:
                inside += 1
            else:
                outside += 1
    return outside, inside


def jerk(plan) -> tuple[float, float]:
    _, _, _, j = motion_profile(plan.q, plan.path.step_lengths[: len(plan.q) - 1], 1.0)
    peak = np.abs(j).max(axis=1)
    return float(peak[:TRANSIENT].max()), float(peak[TRANSIENT:].max(initial=0.0))


def invariants(plan) -> dict[str, Any]:
    boom = plan.boom
    dq = np.diff(plan.q, axis=0)
    moving = int((np.abs(dq[:, list(boom.boom_indices)]) > STILL).sum(axis=1).max())
    rev = sum(bool((dq[:, i] > STILL).any() and (dq[:, i] < -STILL).any()) for i in range(boom.nq))
    crossed = int(np.sum((plan.q < boom.lower - 1e-12) | (plan.q > boom.upper + 1e-12)))
    tips = np.array([boom.tip_position(q) for q in plan.q[1:]])
    err = 1000 * float(np.linalg.norm(tips - plan.path.points[1 : len(plan.q)], axis=1).max())
    scaled = sum(e.kind is EventKind.TASK_SCALING for e in plan.events)
    ok = moving <= 4 and rev == 0 and crossed == 0 and (err <= 0.1 or scaled > 0) and plan.ok
    return {
        "moving": moving,
        "rev": rev,
        "crossed": crossed,
        "err": err,
        "scaled": scaled,
        "ok": ok,
    }


def _row(name: str, label: str, plan) -> tuple[str, tuple[bool, bool, bool]]:
    """A table row of one plan, and its three targets (stalls, jerk, invariants)."""
    outside, inside = stalls(plan)
    start, after = jerk(plan)
    inv = invariants(plan)
    row = (
        f"| {name} | {label} | {plan.status} | {outside} | {inside} | {start:.3g} "
        f"| {after:.3g} | {inv['moving']} | {inv['rev']} | {inv['crossed']} "
        f"| {inv['err']:.3f} | {inv['scaled']} |"
    )
    return row, (outside == 0, after <= start, bool(inv["ok"]))


#: awni-smooth readings whose targets are counted too (rows shown for the default only).
TARGET_READINGS = (
    ("awni-smooth", {}),
    ("inertia weights", {"physical_weights": "inertia"}),
    ("gravity weights", {"physical_weights": "gravity"}),
)


def geometry(boom, out: list[str]) -> None:
    out += ["## Equal tip speed (1 m/s, from rest)", ""]
    out.append("| move | method | status | stalled | in rule window | jerk start | jerk after "
               "| moving ≤ | reversals | crossed | max err (mm) | task scaling |")  # fmt: skip
    out.append("|---" * 12 + "|")
    targets: dict[str, list[tuple[bool, bool, bool]]] = {k: [] for k, _ in TARGET_READINGS}
    for name, (case, move) in MOVES.items():
        q0, path = path_of(boom, case, move)
        awni = boomplan.plan(boom, q0, path, method="awni", formulation="qp")
        out.append(_row(name, "awni", awni)[0])
        for label, options in TARGET_READINGS:
            plan = boomplan.plan(boom, q0, path, method="awni-smooth", **options)
            row, met = _row(name, label, plan)
            targets[label].append(met)
            if label == "awni-smooth":
                out.append(row)
    n = len(MOVES)
    out += ["", "Targets (cases 3–6 and the unseen moves):", ""]
    for label, met in targets.items():
        stalled, jerks, kept = (sum(m[i] for m in met) for i in range(3))
        out.append(
            f"* {label}: 0 stalled working joints outside a switch window {stalled} of {n}; "
            f"peak jerk after the start transient ≤ the start's {jerks} of {n}; "
            f"every invariant {kept} of {n}"
        )
    out.append("")


def _timed(plan, j_max=None):
    timed = boomplan.time_parameterize(plan, j_max=j_max)
    ev = boomplan.evaluate(timed)
    return ev, timed


def _top_share(ev, timed) -> float:
    """Share of E2 in the 8 largest sub-trajectory jerks of the joint that sets E2."""
    dt = np.maximum(np.diff(timed.waypoint_times), 1e-12)
    omega = np.diff(timed.waypoints, axis=0) / dt[:, None]
    alpha = np.diff(omega, axis=0, prepend=0.0) / dt[:, None]
    j = np.abs(np.diff(alpha, axis=0, prepend=0.0) / dt[:, None])[:, int(np.argmax(ev.mean_jerk))]
    return float(np.sort(j)[-8:].sum() / j.sum())


def _e1_floor_ratio(ev, timed, boom) -> float:
    """E1 over (1/Z) Σ_i (2 max_t KE_i − KE_i at the last sub-trajectory), KE_i = ½ J_i ω_i²."""
    dt = np.maximum(np.diff(timed.waypoint_times), 1e-12)
    kinetic = 0.5 * boom.axis_inertias * (np.diff(timed.waypoints, axis=0) / dt[:, None]) ** 2
    floor = float((2 * kinetic.max(axis=0) - kinetic[-1]).sum()) / ev.path_length
    return ev.E1 / floor


def _orderings(figures: dict[int, dict[str, tuple[float, ...]]], smooth: str) -> list[str]:
    """The orderings that fail, as 'case N METRIC: A<B'."""
    failed = []
    for case, f in figures.items():
        for m, metric in enumerate(METRICS):
            s, w, n = f[smooth][m], f["WNI"][m], f["NI"][m]
            for ok, text in ((s < w, f"{smooth}<WNI"), (w < n, "WNI<NI")):
                if not ok:
                    failed.append(f"case {case} {metric}: {text}")
    return failed


READINGS = (
    ("AWNI-smooth", {}, False),
    ("smoothness=0", {"smoothness": 0.0}, False),
    ("max_working=6", {"max_working": 6}, False),
    ("inertia weights", {"physical_weights": "inertia"}, False),
    ("gravity weights", {"physical_weights": "gravity"}, False),
)


def timed(boom, out: list[str]) -> None:
    out += ["## Equal actuator limits (time_parameterize, URDF speeds, common acceleration)", ""]
    out.append("| case | planner | E1 (J/m) | E2 (rad/s³) | work (J/m) | duration (s) "
               "| E2 top-8 share | E1 / floor | E1 with j_max | E2 with j_max "
               "| work with j_max |")  # fmt: skip
    out.append("|---" * 11 + "|")
    jm = default_jerk_limits(boom.velocity_limits)
    plain: dict[int, dict[str, tuple[float, ...]]] = {}
    jerk_limited: dict[int, dict[str, tuple[float, ...]]] = {}
    planners = [("NI", "ni", "closed-form", {}), ("WNI", "wni", "closed-form", {})]
    planners += [(label, "awni-smooth", "qp", options) for label, options, _ in READINGS]
    for case in (3, 4, 5, 6):
        q0, path = path_of(boom, case, None)
        plain[case], jerk_limited[case] = {}, {}
        for label, method, formulation, options in planners:
            plan = boomplan.plan(boom, q0, path, method=method, formulation=formulation, **options)
            ev, timing = _timed(plan)
            evj, _ = _timed(plan, jm)
            plain[case][label] = (ev.E1, ev.E2, ev.actuator_work)
            jerk_limited[case][label] = (evj.E1, evj.E2, evj.actuator_work)
            out.append(
                f"| {case} | {label} | {ev.E1:.4g} | {ev.E2:.4g} | {ev.actuator_work:.4g} "
                f"| {ev.duration:.2f} | {_top_share(ev, timing):.2f} "
                f"| {_e1_floor_ratio(ev, timing, boom):.3f} | {evj.E1:.4g} "
                f"| {evj.E2:.4g} | {evj.actuator_work:.4g} |"
            )
    out += ["", "Orderings awni-smooth < WNI < NI (24 = 4 cases × 3 figures × 2):", ""]
    for label, _, _ in READINGS:
        for name, figures in (("", plain), (", timed with j_max", jerk_limited)):
            failed = _orderings(figures, label)
            out.append(f"* {label}{name}: {24 - len(failed)} of 24 hold; fail: "
                       + ("; ".join(failed) or "none"))  # fmt: skip
    out.append("")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-timed", action="store_true", help="skip the timed orderings")
    parser.add_argument(
        "--output",
        default=str(Path(__file__).resolve().parent / "results" / "awni_smooth.md"),
        help="results file to write ('' to write none)",
    )
    args = parser.parse_args(argv)
    boom = boomplan.paper_boom()
    out = ["# awni-smooth: issue 11's targets", "", "`python benchmarks/awni_smooth.py`", ""]
    geometry(boom, out)
    if not args.no_timed:
        timed(boom, out)
    text = "\n".join(out)
    print(text)
    if args.output:
        atomic_write_text(Path(args.output), text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
