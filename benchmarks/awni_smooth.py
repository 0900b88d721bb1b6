"""awni-smooth (issue 11, beyond the paper) against AWNI, WNI and NI: stalls, jerk, invariants,
and the orderings under equal actuator limits.

    python benchmarks/awni_smooth.py [--no-timed]

For the paper's cases 3–6 and two unseen moves, AWNI-QP and awni-smooth at equal tip
speed (1 m/s, Δt = 0.1 s per 0.1 m sub-trajectory, from rest; ``metrics.motion_profile``):

* stalled: (sub-trajectory, joint) pairs where a working boom joint did not move
  (|Δθ| ≤ 1e-9 rad) outside its ramp window (the ``ramp_steps`` + 1 sub-trajectories
  after it was switched on); ``stall_rule`` counts those inside the stall rule's own
  detection window (``stall_steps`` in a row, after which the joint is replaced);
* jerk: peak |j| over all joints in the start transient (sub-trajectories 1–3) and
  after it, rad/s³;
* invariants: most boom joints moving at once, reversals, limit crossings, largest tip
  error (mm), task-scaling events.

Then under equal actuator limits (``boomplan.time_parameterize`` with the URDF speed
limits and the common acceleration limit, ``evaluate(timed)``): E1, E2 and actuator
work of NI, WNI (closed form, as in Table 3) and awni-smooth, and how many of the 24
orderings awni-smooth < WNI < NI hold (cases 3–6 × 3 figures × 2 inequalities).
"""

from __future__ import annotations

import argparse

import numpy as np

import boomplan
from boomplan.metrics import motion_profile
from boomplan.paper.cases import paper_case
from boomplan.result import EventKind

MOVES = {
    "case 3": (3, None),
    "case 4": (4, None),
    "case 5": (5, None),
    "case 6": (6, None),
    "unseen up-back (case 3 pose, -6/0/+3 m)": (3, (-6.0, 0.0, 3.0)),
    "unseen forward-down (case 5 pose, +4/0/-4 m)": (5, (4.0, 0.0, -4.0)),
}
TRANSIENT = 3  # sub-trajectories in which ω, α and j leave rest


def path_of(boom, case, move):
    q0 = paper_case(case).start(boom)
    if move is None:
        return q0, paper_case(case).path(boom)
    return q0, boomplan.line(boom.tip_position(q0), delta=move, step=0.1)


def stalls(plan) -> tuple[int, int]:
    """(stalled outside ramp windows and the stall rule's window, inside the rule's window)."""
    boom = plan.boom
    ramp = int(plan.settings.get("ramp_steps", 3))
    rule = plan.settings.get("stall_steps") or 0
    activated = {}
    for e in plan.events:
        if e.kind is EventKind.SWITCH_ON:
            activated.setdefault(e.joint, []).append(e.step)
    motion = np.abs(np.diff(plan.q, axis=0))
    outside = inside = 0
    run = dict.fromkeys(boom.boom_joint_names, 0)
    for k, step in enumerate(plan.steps, start=1):
        for joint in boom.boom_joint_names:
            still = joint in step.working and motion[k - 1, boom.index(joint)] <= 1e-9
            on = max((s for s in activated.get(joint, [0]) if s < k), default=0)
            if not still or k - on <= ramp + 1:
                run[joint] = 0
                continue
            run[joint] += 1
            if run[joint] <= rule:
                inside += 1
            else:
                outside += 1
    return outside, inside


def jerk(plan) -> tuple[float, float]:
    _, _, _, j = motion_profile(plan.q, plan.path.step_lengths[: len(plan.q) - 1], 1.0)
    peak = np.abs(j).max(axis=1)
    return float(peak[:TRANSIENT].max()), float(peak[TRANSIENT:].max(initial=0.0))


def invariants(plan) -> str:
    boom = plan.boom
    dq = np.diff(plan.q, axis=0)
    moving = (np.abs(dq[:, list(boom.boom_indices)]) > 1e-9).sum(axis=1).max()
    rev = sum(bool((dq[:, i] > 1e-9).any() and (dq[:, i] < -1e-9).any()) for i in range(boom.nq))
    crossed = int(np.sum((plan.q < boom.lower - 1e-12) | (plan.q > boom.upper + 1e-12)))
    tips = np.array([boom.tip_position(q) for q in plan.q[1:]])
    err = 1000 * float(np.linalg.norm(tips - plan.path.points[1 : len(plan.q)], axis=1).max())
    scaled = sum(e.kind is EventKind.TASK_SCALING for e in plan.events)
    return (
        f"moving<={moving} reversals={rev} crossed={crossed} "
        f"max_err={err:.3f}mm task_scaling={scaled}"
    )


def geometry(boom) -> None:
    print("== equal tip speed (1 m/s, from rest) ==")
    for name, (case, move) in MOVES.items():
        q0, path = path_of(boom, case, move)
        for method in ("awni", "awni-smooth"):
            plan = boomplan.plan(boom, q0, path, method=method, formulation="qp")
            outside, inside = stalls(plan)
            start, after = jerk(plan)
            verdict = "<=" if after <= start else ">"
            print(
                f"{name:45s} {method:12s} {plan.status!s:10s} stalled={outside:3d} "
                f"(stall-rule window {inside:2d})  jerk start={start:.3g} after={after:.3g} "
                f"({verdict})  {invariants(plan)}"
            )


def timed(boom) -> None:
    print("== equal actuator limits (time_parameterize, URDF speeds, common acceleration) ==")
    methods = (("NI", "ni", "closed-form"), ("WNI", "wni", "closed-form"))
    methods += (("AWNI-smooth", "awni-smooth", "qp"),)
    held = total = 0
    for case in (3, 4, 5, 6):
        q0, path = path_of(boom, case, None)
        figures = {}
        for label, method, formulation in methods:
            plan = boomplan.plan(boom, q0, path, method=method, formulation=formulation)
            ev = boomplan.evaluate(boomplan.time_parameterize(plan))
            figures[label] = (ev.E1, ev.E2, ev.actuator_work)
            print(
                f"case {case} {label:12s} E1={ev.E1:.4g} E2={ev.E2:.4g} "
                f"work={ev.actuator_work:.4g} duration={ev.duration:.1f}s"
            )
        for m, metric in enumerate(("E1", "E2", "work")):
            s, w, n = (figures[k][m] for k in ("AWNI-smooth", "WNI", "NI"))
            for ok, text in ((s < w, "smooth<WNI"), (w < n, "WNI<NI")):
                held += ok
                total += 1
                if not ok:
                    print(f"  case {case} {metric}: {text} does not hold")
    print(f"orderings awni-smooth < WNI < NI held: {held} of {total}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-timed", action="store_true", help="skip the timed orderings")
    args = parser.parse_args()
    boom = boomplan.paper_boom()
    geometry(boom)
    if not args.no_timed:
        timed(boom)


if __name__ == "__main__":
    main()
