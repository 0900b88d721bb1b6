"""Where E1 and E2 accumulate: the split of each figure, and what it shows about AWNI.

Every number comes from the breakdown of :mod:`boomplan.paper.breakdown` in the
JSON (start from rest, switching windows, the rest of the path); the bullets
compare AWNI with WNI on the cases that ran all of the paper's methods.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from boomplan.paper.report.data import PAPER_KEYS, ReportData, Run
from boomplan.paper.report.text import g, listed, percent_span, table
from boomplan.weights.adaptive import PAPER_CONSTANT_WEIGHTS

__all__ = ["accumulation"]

_BOOM = ("boom1", "boom2", "boom3", "boom4", "boom5", "boom6")
#: T of eq. (18), boom1…boom6 (the defaults every plan ran with).
_T = PAPER_CONSTANT_WEIGHTS

Cases = dict[int, dict[str, Run]]


def accumulation(data: ReportData) -> list[str]:
    """The section: E1 and E2 split per plan, the findings, AWNI's first weights."""
    cases = data.paper_cases()
    if not cases:
        return []
    weights = _first_weights(cases)
    lines = [
        "## Where E1 and E2 accumulate",
        "",
        "E1 and E2 are sums over the sub-trajectories, so each splits exactly into the terms "
        "of the start from rest (E1: the first sub-trajectory; E2: the first two jerk terms), "
        "of the switching windows (each switch event and the S_i ramp after it) and of the "
        "rest of the path (`boomplan.paper.breakdown`); the along-path part of E1 splits into the "
        "net change of the total kinetic energy and the energy passed between joints. KE is "
        "Σ ½ J_i ω_i², the kinetic energy E1 counts.",
        "",
        *_e1_table(cases),
        *_e2_table(cases),
        f"What the numbers show (cases {', '.join(str(c) for c in cases)} in order):",
        "",
        *_energy_findings(cases, data),
        _direction_rule(cases),
    ]
    if weights.rows:
        lines.append(_reweighting(cases, weights))
    lines.append(_jerk(cases))
    lines += [_switching(c, runs["AWNI"]) for c, runs in cases.items() if _switched(runs["AWNI"])]
    lines.append("")
    if weights.rows:
        header = ("case", "AWNI's working joints", "weights used (relative)", "T (relative)")
        lines += table(header, weights.rows)
    return lines


def _top_joint(run: Run) -> str:
    """The joint carrying most of a plan's E1, with its share."""
    per = run.breakdown.E1.per_joint
    name = max(per, key=lambda j: per[j])
    total = sum(per.values())
    return f"{name} ({per[name] / total:.0%})" if total else "–"


def _e1_table(cases: Cases) -> list[str]:
    rows = []
    for c, runs in cases.items():
        for key in PAPER_KEYS:
            run = runs[key]
            e1, ke = run.breakdown.E1, run.breakdown.kinetic_energy
            along = f"{g(e1.along_path)} ({g(e1.along_path_net)} / {g(e1.along_path_exchange)})"
            first = (c, key, g(run.E1), g(e1.start_up), g(e1.switching), along)
            rows.append((*first, g(ke.first_step), g(ke.last_step), _top_joint(run)))
    header = ("case", "method", "E1 (J/m)", "start-up", "switching")
    more = ("along path (net / exchange)", "KE first step (J)", "KE last step (J)")
    return table((*header, *more, "largest E1 joint (share)"), rows)


def _e2_table(cases: Cases) -> list[str]:
    rows = []
    for c, runs in cases.items():
        for key in PAPER_KEYS:
            run = runs[key]
            e2 = run.breakdown.E2
            first = (c, key, g(run.E2), e2.joint, g(e2.start_up), g(e2.switching))
            rows.append((*first, g(e2.along_path), g(run.peak_joint_speed_deg_s)))
    header = ("case", "method", "E2 (rad/s³)", "set by", "start-up", "switching")
    return table((*header, "along path", "peak joint speed (deg/s)"), rows)


@dataclass
class _FirstWeights:
    """The weights AWNI's first step used, relative to the smallest working one, against T."""

    rows: list[tuple[int, str, str, str]] = field(default_factory=list)
    heavy_light: list[float] = field(default_factory=list)
    t_ratio: set[float] = field(default_factory=set)
    reorders: list[bool] = field(default_factory=list)


def _first_weights(cases: Cases) -> _FirstWeights:
    out = _FirstWeights()
    for c, runs in cases.items():
        run = runs["AWNI"]
        working = run.working_first_step
        if not working:
            continue
        idx = [_BOOM.index(j) for j in working]
        used = np.array([run.weights_first_step[i] for i in idx])
        t = np.array([_T[i] for i in idx])
        out.rows.append(
            (
                c,
                ", ".join(working),
                ", ".join(g(v, 2) for v in used / used.min()),
                ", ".join(g(v, 2) for v in t / t.min()),
            )
        )
        out.heavy_light.append(float(used[0] / used[-1]))
        out.t_ratio.add(float(t[0] / t[-1]))
        order_used, order_t = np.argsort(-used, kind="stable"), np.argsort(-t, kind="stable")
        out.reorders.append(bool(np.any(order_used != order_t)))
    return out


def _share(cases: Cases, key: str, part: str, metric: str) -> list[float]:
    """``part`` of ``metric`` (E1 or E2) as a share of the whole, per case."""
    return [
        getattr(getattr(runs[key].breakdown, metric), part) / getattr(runs[key], metric)
        for runs in cases.values()
        if getattr(runs[key], metric)
    ]


def _ratio(cases: Cases, get: Callable[[Run], float]) -> list[float]:
    """AWNI's figure over WNI's, per case (where WNI's is not 0)."""
    return [get(runs["AWNI"]) / get(runs["WNI"]) for runs in cases.values() if get(runs["WNI"])]


def _joint_sum(run: Run, joints: Sequence[str]) -> float:
    per = run.breakdown.E1.per_joint
    return sum(per.get(j, 0.0) for j in joints)


def _energy_findings(cases: Cases, data: ReportData) -> list[str]:
    """The bullets on E1: the ordering, the start from rest, the path, the speeds."""
    n = len(cases)
    above_e1 = sum(runs["AWNI"].E1 > runs["WNI"].E1 for runs in cases.values())
    above_e2 = sum(runs["AWNI"].E2 > runs["WNI"].E2 for runs in cases.values())
    return [
        f"* AWNI's E1 is above WNI's in {above_e1}/{n} cases and its E2 in {above_e2}/{n}.",
        _start_from_rest(cases),
        _along_path(cases),
        _fewer_joints(cases, data),
    ]


def _start_from_rest(cases: Cases) -> str:
    n = len(cases)
    first_ke = _ratio(cases, lambda r: r.breakdown.kinetic_energy.first_step)
    no_start = sum(
        runs["AWNI"].E1 - runs["AWNI"].breakdown.E1.start_up
        < runs["WNI"].E1 - runs["WNI"].breakdown.E1.start_up
        for runs in cases.values()
    )
    shares = {k: percent_span(_share(cases, k, "start_up", "E1")) for k in PAPER_KEYS}
    return (
        f"* **Start from rest.** The first sub-trajectory is {shares['NI']} "
        f"of NI's E1, {shares['WNI']} of WNI's and {shares['AWNI']} of AWNI's. AWNI's "
        f"first-step kinetic energy is {listed(first_ke)} × WNI's. Leaving the start-up term "
        f"out, AWNI's E1 is below WNI's in {no_start}/{n} cases"
        + (
            ": the start from rest inflates every method's E1 but does not decide the ordering."
            if no_start == 0
            else "."
        )
    )


def _along_path(cases: Cases) -> str:
    n = len(cases)
    path_below = sum(
        runs["AWNI"].breakdown.E1.along_path < runs["WNI"].breakdown.E1.along_path
        for runs in cases.values()
    )
    growth = {
        key: [
            ke.last_step / ke.first_step
            for runs in cases.values()
            if (ke := runs[key].breakdown.kinetic_energy).first_step
        ]
        for key in ("WNI", "AWNI")
    }

    def share(key: str, part: str) -> str:
        return percent_span(_share(cases, key, part, "E1"))

    return (
        f"* **Along the path.** AWNI's along-path E1 is below WNI's in {path_below}/{n} cases. "
        f"From the first to the last sub-trajectory AWNI's kinetic energy changes by a factor "
        f"{listed(growth['AWNI'])}, WNI's by {listed(growth['WNI'])}; the net change of the "
        f"total is {share('AWNI', 'along_path_net')} of AWNI's E1 and the energy "
        f"passed between its joints {share('AWNI', 'along_path_exchange')} "
        f"(WNI: {share('WNI', 'along_path_net')} and "
        f"{share('WNI', 'along_path_exchange')}). The joint speeds in "
        "`joints_case*.png` show it: with four joints, a joint held at zero when its optimal "
        "step would reverse, or slowed near its limit, makes the others speed up."
    )


def _fewer_joints(cases: Cases, data: ReportData) -> str:
    speed = _ratio(cases, lambda r: r.peak_joint_speed_deg_s)
    proximal_wni = [_joint_sum(runs["WNI"], _BOOM[:2]) for runs in cases.values()]
    distal_wni = [_joint_sum(runs["WNI"], _BOOM[2:]) for runs in cases.values()]
    distal_awni = [_joint_sum(runs["AWNI"], _BOOM[2:]) for runs in cases.values()]
    factor = np.array(data.boom.M_ii_start_kg_m2) / np.array(data.boom.J_i_kg_m2)
    inertia_text = (
        " E1's J_i is each link's own inertia about its joint, not the inertia the joint "
        "moves: at the start pose the composite inertia M_ii is "
        + ", ".join(f"{f:.1f}" for f in factor)
        + " × J_i for joints 1…6, so E1 undervalues moving the proximal joints, and "
        "with it what AWNI saves by keeping them still."
    )
    return (
        f"* **Fewer joints, faster joints.** AWNI's peak joint speed is {listed(speed)} × "
        "WNI's, and E1 grows with the square of the speeds. Keeping joints 1 and 2 still "
        f"saves what they cost WNI ({listed(proximal_wni)} J/m), but joints 3–6 then cost "
        f"AWNI {listed(distal_awni)} J/m against WNI's {listed(distal_wni)} J/m." + inertia_text
    )


def _direction_rule(cases: Cases) -> str:
    awni = [runs["AWNI"] for runs in cases.values()]
    fewest = [r.fewest_moving_boom_joints for r in awni]
    return (
        "* **The direction rule takes joints out.** A working joint whose optimal step "
        "would reverse is held still (§4.2). AWNI holds at least one of its four working "
        "joints in "
        + ", ".join(f"{r.steps_with_held_joint}/{r.completed_steps}" for r in awni)
        + " sub-trajectories, and at times only "
        + ", ".join(str(f) for f in fewest)
        + " boom joints move"
        + (
            "; with two, the in-plane tip motion has no redundancy left and the joint speeds "
            "are whatever the kinematics demand."
            if 2 in fewest
            else "."
        )
    )


def _reweighting(cases: Cases, weights: _FirstWeights) -> str:
    return (
        "* **Eq. (18) re-weights the joints by their room, not their mass.** Its factor "
        "Δθ_threshold / (θ_boundary − θ) depends on how far each joint is from the limit "
        "it moves towards, so the weights AWNI used in its first sub-trajectory (table "
        "below, relative to the smallest) are not T's: their order differs from T's in "
        f"{sum(weights.reorders)}/{len(weights.reorders)} cases, and heaviest/lightest working "
        f"link weigh {listed(weights.heavy_light)} "
        f"(T: {', '.join(f'{v:g}' for v in sorted(weights.t_ratio))}). "
        "The joint carrying most of AWNI's E1 is "
        + ", ".join(f"{_top_joint(runs['AWNI'])} in case {c}" for c, runs in cases.items())
        + "."
    )


def _jerk(cases: Cases) -> str:
    e2_start = {k: percent_span(_share(cases, k, "start_up", "E2")) for k in PAPER_KEYS}
    start_speed = _ratio(cases, lambda r: r.start_speed_deg_s)
    return (
        f"* **E2.** The start-up terms are {e2_start['NI']} of NI's E2, "
        f"{e2_start['WNI']} of WNI's and {e2_start['AWNI']} of AWNI's: the jerk "
        "of the start from rest (j_1 = ω_1/Δt², j_2 = (ω_2 − 2ω_1)/Δt² ≈ −ω_1/Δt²) of the "
        "fastest-starting joint sets E2 unless a switch does. AWNI's fastest joint starts "
        f"at {listed(start_speed)} × the speed of WNI's."
    )


def _switched(run: Run) -> bool:
    return run.breakdown.E1.switching > 0 and bool(run.replacements)


def _switching(case: int, run: Run) -> str:
    """What AWNI's switches cost in one case, and why the joint switched off stopped."""
    parts = run.breakdown
    swaps = "; ".join(
        f"{s.off or 'nothing'} off, {s.on or 'nothing'} on at sub-trajectory {s.step}"
        for s in run.replacements
    )
    speeds = " ".join(
        f"{s.off} was turning at {s.off_speed_deg_s:.2f} deg/s in its last "
        "working sub-trajectory and stands still from the next one"
        + (
            ", on its limit: past its threshold a joint decelerates only as far "
            "as the other working joints can take over its share of the motion; "
            "with a working joint held by its direction too few are left to "
            "redistribute it, so eq. (18)'s rising weight could not slow it."
            if s.off_on_limit
            else "."
        )
        for s in run.replacements
        if s.off_speed_deg_s is not None
    )
    return (
        f"* **Switching, case {case}.** {swaps}: the switching window holds "
        f"{parts.E1.switching / run.E1:.0%} of AWNI's E1 and "
        f"{parts.E2.switching / run.E2:.0%} of its E2 ({parts.E2.joint}). " + speeds
    )
