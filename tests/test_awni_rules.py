"""AWNI's rules, checked on whole plans through the public result only.

Every test reads ``plan.q``, ``plan.steps[k].weights`` / ``.working`` and
``plan.events``, and recomputes what the paper's rules say independently of the
planner's internals (Liu et al. 2023):

* eq. (18): W_i = (T_i + S_i)·(θ_boundary − θ_threshold)/(θ_boundary − θ_original),
  with T = [6, 5, 4, 3, 2, 1] (§5.3), θ_original the pose at the start of the
  sub-trajectory, θ_boundary the limit in the joint's direction of motion (the
  default ``boundary_rule="direction"``; the nearer one while the direction is not
  yet fixed) or the nearer limit (``"nearest"``), and |θ_boundary − θ_threshold|
  = Δθ_threshold;
* S_i = T_i during the first ``ramp_steps`` sub-trajectories after a joint starts
  working and while it decelerates past its threshold, 0 otherwise;
* a joint past its threshold keeps working until its motion over a
  sub-trajectory falls to ``stop_fraction`` of its motion in the sub-trajectory
  in which it crossed (or it stands on its limit), then switches off for good;
* a joint whose direction is fixed never moves the other way.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

import boomplan
from boomplan.paper.cases import CASES
from boomplan.result import EventKind

#: The paper's T_i for boom1…boom6 (§5.3); the slew takes boom1's.
T_PAPER = {"slew": 6.0, "boom1": 6.0, "boom2": 5.0, "boom3": 4.0, "boom4": 3.0, "boom5": 2.0}
T_PAPER["boom6"] = 1.0
#: Closer than this (rad) to its boundary a joint is held (boomplan's documented rule).
ON_BOUNDARY = 1e-6


@pytest.fixture(scope="module")
def boom():
    return boomplan.paper_boom()


@dataclass(frozen=True)
class Run:
    plan: boomplan.PlanResult
    adaptive: tuple[str, ...]
    threshold: float
    ramp_steps: int
    stop_fraction: float
    boundary_rule: str


def awni(boom, case: int, **options) -> Run:
    c = CASES[case]
    plan = boomplan.plan(boom, c.start(boom), c.path(boom), method="awni", **options)
    return Run(
        plan,
        options.get("adaptive_joints", boom.boom_joint_names),
        options["threshold"],
        options.get("ramp_steps", 3),
        options.get("stop_fraction", 0.1),
        options.get("boundary_rule", "direction"),  # the documented default
    )


#: The plans checked: cases 3–6 as in the paper's Table 3, and the §5.2 threshold study
#: (one adaptive joint) at two thresholds, where joints decelerate and switch off.
FIVE = np.radians(5.0)  # the documented default Δθ_threshold, given explicitly
PLANS = {
    "case 3": (3, {"threshold": FIVE}),
    "case 4": (4, {"threshold": FIVE}),
    "case 5": (5, {"threshold": FIVE}),
    "case 6": (6, {"threshold": FIVE}),
    "case 1, 8 deg": (1, {"adaptive_joints": ("boom6",), "threshold": np.radians(8.0)}),
    "case 2, 5 deg": (2, {"adaptive_joints": ("boom3",), "threshold": np.radians(5.0)}),
    "case 3, ramp 5": (3, {"threshold": FIVE, "ramp_steps": 5}),
    # The other reading of θ_boundary (issue 11): always the nearer limit.
    "case 3, nearest boundary": (3, {"threshold": FIVE, "boundary_rule": "nearest"}),
    "case 6, nearest boundary": (6, {"threshold": FIVE, "boundary_rule": "nearest"}),
    # Directions never fixed: θ_boundary is then the nearer limit at every sub-trajectory.
    "case 4, free directions": (4, {"threshold": FIVE, "lock_directions": False}),
    "case 1, stop 0.5": (
        1,
        {"adaptive_joints": ("boom6",), "threshold": np.radians(8.0), "stop_fraction": 0.5},
    ),
}


class Runs(dict):
    """The plans of PLANS, each planned the first time a test asks for it."""

    def __init__(self, boom) -> None:
        super().__init__()
        self.boom = boom

    def __missing__(self, name: str) -> Run:
        case, options = PLANS[name]
        self[name] = awni(self.boom, case, **options)
        return self[name]


@pytest.fixture(scope="module")
def runs(boom):
    return Runs(boom)


def events(plan, kind, joint):
    return [e for e in plan.events if e.kind is EventKind(kind) and e.joint == joint]


def lock_of(plan, joint) -> tuple[int, int] | None:
    """(step of the first direction lock, +1/−1), or None."""
    for e in events(plan, "direction_lock", joint):
        return e.step, (1 if "increasing" in e.detail else -1)
    return None


def boundary(boom, i: int, q: float, direction: int, rule: str) -> float:
    """θ_boundary of eq. (18) under ``rule`` for a joint at q locked to ``direction``."""
    lower, upper = boom.lower[i], boom.upper[i]
    if rule == "nearest":
        direction = 0
    if direction > 0:
        return upper
    if direction < 0:
        return lower
    return upper if upper - q <= q - lower else lower


def expected_state_weight(run: Run, joint: str, k: int) -> bool:
    """Whether S_i = T_i at sub-trajectory k (ramping after switch-on, or decelerating)."""
    plan = run.plan
    on = [e.step for e in events(plan, "switch_on", joint) if e.step <= k]
    activated = max(on) if on else 0
    ramping = k - activated <= run.ramp_steps
    decelerating = any(e.step < k for e in events(plan, "threshold", joint))
    return ramping or decelerating


def expected_weights(boom, run: Run, k: int) -> list[set[float]]:
    """Per joint, the eq. (18) weight(s) at sub-trajectory k (two when a lock lands at k)."""
    plan = run.plan
    step, q = plan.steps[k - 1], plan.q[k - 1]
    out = []
    for i, name in enumerate(boom.joint_names):
        T = T_PAPER[name]
        if name not in run.adaptive or name not in step.working:
            out.append({T})
            continue
        lock = lock_of(plan, name)
        directions = {0}
        if lock is not None and lock[0] < k:
            directions = {lock[1]}
        elif lock is not None and lock[0] == k:
            directions = {0, lock[1]}  # locked during k (a switch) or at its end
        S = T if expected_state_weight(run, name, k) else 0.0
        values = set()
        for d in directions:
            distance = abs(boundary(boom, i, q[i], d, run.boundary_rule) - q[i])
            values.add(T if distance <= ON_BOUNDARY else (T + S) * run.threshold / distance)
        out.append(values)
    return out


@pytest.mark.parametrize("name", list(PLANS))
def test_every_recorded_weight_is_eq_18(boom, runs, name):
    run = runs[name]
    assert run.plan.steps, name
    adaptive_seen = 0
    for k in range(1, len(run.plan.steps) + 1):
        recorded = run.plan.steps[k - 1].weights
        for i, values in enumerate(expected_weights(boom, run, k)):
            assert any(np.isclose(recorded[i], v, rtol=1e-12, atol=0.0) for v in values), (
                name,
                k,
                boom.joint_names[i],
                recorded[i],
                values,
            )
            adaptive_seen += recorded[i] != T_PAPER[boom.joint_names[i]]
    assert adaptive_seen > 0


def test_the_ramp_doubles_the_weight_for_exactly_ramp_steps_sub_trajectories(boom, runs):
    """From the start, S_i = T_i at k = 1…ramp_steps and 0 from the next one on."""
    for name, ramp in (("case 4", 3), ("case 3, ramp 5", 5)):
        run = runs[name]
        plan = run.plan
        joint = "boom6"  # works from the start in every case, far from its threshold early on
        i = boom.index(joint)
        assert lock_of(plan, joint)[0] == 0
        d = lock_of(plan, joint)[1]
        for k in range(1, ramp + 4):
            q = plan.q[k - 1, i]
            base = (
                T_PAPER[joint] * run.threshold / abs(boundary(boom, i, q, d, run.boundary_rule) - q)
            )
            ratio = plan.steps[k - 1].weights[i] / base
            assert ratio == pytest.approx(2.0 if k <= ramp else 1.0, rel=1e-12), (name, k)


@pytest.mark.parametrize("name", ["case 1, 8 deg", "case 2, 5 deg", "case 1, stop 0.5", "case 3"])
def test_a_slowing_joint_works_until_its_motion_falls_to_the_stop_fraction(boom, runs, name):
    run = runs[name]
    plan = run.plan
    crossings = [e for e in plan.events if e.kind is EventKind.THRESHOLD]
    assert crossings, name
    for crossing in crossings:
        joint, j = crossing.joint, crossing.step
        i = boom.index(joint)
        motion = np.abs(np.diff(plan.q[:, i]))  # motion[k-1]: over sub-trajectory k
        at_crossing = motion[j - 1]
        assert at_crossing > 0.0
        offs = [e for e in events(plan, "switch_off", joint) if e.step >= j]
        end = offs[0].step if offs else len(plan.steps)
        swapped = bool(offs) and offs[0].detail.startswith("swapped out")
        last_worked = end - 1 if swapped else end
        for k in range(j + 1, last_worked):
            assert joint in plan.steps[k - 1].working, (name, joint, k)
            on_limit = plan.q[k, i] in (boom.lower[i], boom.upper[i])
            assert motion[k - 1] > run.stop_fraction * at_crossing and not on_limit, (name, k)
        if offs and not swapped:
            s = offs[0].step
            on_limit = plan.q[s, i] in (boom.lower[i], boom.upper[i])
            assert motion[s - 1] <= run.stop_fraction * at_crossing or on_limit, (name, s)
            for k in range(s + 1, len(plan.steps) + 1):
                assert joint not in plan.steps[k - 1].working, (name, joint, k)


def test_the_stop_fraction_itself_ends_a_deceleration(boom, runs):
    """With stop_fraction = 0.5 the joint stops by the fraction, away from its limit."""
    plan = runs["case 1, stop 0.5"].plan
    (off,) = [e for e in events(plan, "switch_off", "boom6") if "stopped" in e.detail]
    i = boom.index("boom6")
    assert plan.q[off.step, i] not in (boom.lower[i], boom.upper[i])
    default = runs["case 1, 8 deg"].plan
    (later,) = [e for e in events(default, "switch_off", "boom6") if "stopped" in e.detail]
    assert later.step > off.step  # a smaller fraction lets it decelerate longer


@pytest.mark.parametrize("name", list(PLANS))
def test_no_joint_moves_against_its_locked_direction(boom, runs, name):
    plan = runs[name].plan
    for i, joint in enumerate(boom.joint_names):
        lock = lock_of(plan, joint)
        if lock is None:
            continue
        step, d = lock
        motion = np.diff(plan.q[:, i])[step:]  # from the sub-trajectory after the lock
        assert np.all(d * motion >= -1e-12), (name, joint)


@pytest.mark.parametrize("name", list(PLANS))
def test_at_most_four_boom_joints_work_and_only_working_joints_move(boom, runs, name):
    plan = runs[name].plan
    for k, step in enumerate(plan.steps, start=1):
        assert len([j for j in step.working if j != "slew"]) <= 4
        still = [i for i, n in enumerate(boom.joint_names) if n not in step.working]
        assert np.all(plan.q[k, still] == plan.q[k - 1, still]), (name, k)


#: Plans in which Algorithm 2 switches a joint on after a joint stopped (cases 3–6 switch
#: only by trying another working set for a target out of reach, "swapped out").
SWITCHING_PLANS = ["case 1, 8 deg", "case 2, 5 deg", "case 1, stop 0.5"]


@pytest.mark.parametrize("name", SWITCHING_PLANS)
def test_a_joint_switched_on_takes_its_direction_from_the_next_target(boom, runs, name):
    """Algorithm 1's direction rule for a joint that starts working after sub-trajectory k:
    its direction is that of its weighted least-norm step towards target k + 1, fixed at
    once (a lock event at k), not left free until it happens to move."""
    plan = runs[name].plan
    swapped = {
        e.step for e in plan.events if e.kind is EventKind.SWITCH_OFF and "swapped" in e.detail
    }
    switched = [e for e in plan.events if e.kind is EventKind.SWITCH_ON and e.step > 0]
    checked = 0
    for on in switched:
        if on.step in swapped:
            continue  # another working set for target k itself, not a switch after k
        earlier = [e for e in events(plan, "direction_lock", on.joint) if e.step < on.step]
        if earlier or on.step >= plan.completed_steps:
            continue  # kept from before (directions last the whole move), or the last step
        locks = [e.step for e in events(plan, "direction_lock", on.joint)]
        assert locks and locks[0] == on.step, (name, on.joint, on.step, locks)
        # ... and it is the sign of the weighted least-norm step W⁻¹Jᵀ(JW⁻¹Jᵀ)⁻¹e towards
        # target k + 1 from the pose after k, over the joints working from then on
        # (recomputed here from the boom's public Jacobian and the paper's T_i). A lock
        # from any other target (the one just reached, say) has no reason to agree.
        i = boom.index(on.joint)
        q, working = plan.q[on.step], plan.steps[on.step].working
        columns = [boom.index(j) for j in working]
        J = boom.position_jacobian(q)[:, columns]
        w_inv = np.diag([1.0 / T_PAPER[j] for j in working])
        e = plan.steps[on.step].target - boom.tip_position(q)
        step = w_inv @ J.T @ np.linalg.solve(J @ w_inv @ J.T, e)
        preferred = step[working.index(on.joint)]
        assert abs(preferred) > 1e-6, (name, on.joint, preferred)  # a clear direction
        assert np.sign(preferred) == lock_of(plan, on.joint)[1], (name, on.joint, on.step)
        # ... which is the direction of its first motion after the switch.
        motion = np.diff(plan.q[on.step :, i])
        first = motion[np.flatnonzero(np.abs(motion) > 1e-9)[0]]
        assert np.sign(first) == lock_of(plan, on.joint)[1], (name, on.joint)
        checked += 1
    assert checked >= 1  # boom2 replaces boom6 once it has stopped


def test_a_joint_switched_on_at_a_corner_takes_the_direction_of_the_next_segment(boom, runs):
    """The same rule where it matters: the path turns back at the point where boom6 stops.

    Along a straight path the step towards target k + 1 and the little that is left
    of target k point the same way; at a corner they need not. The plan of case 1
    (Δθ_threshold = 8°, eq. (18) on boom6) is replanned on a polyline that follows
    the straight path to the switch and then turns back along −X: boom2, switched
    on there, must take the sign of its weighted least-norm step towards the first
    target of the new segment (recomputed here), which is the opposite of its
    direction on the straight path.
    """
    straight = runs["case 1, 8 deg"]
    k = next(e.step for e in straight.plan.events if e.kind is EventKind.SWITCH_ON and e.step > 0)
    c = CASES[1]
    points = c.path(boom).points
    corner = boomplan.polyline([points[0], points[k], points[k] + [-1.0, 0.0, 0.0]], step=0.1)
    options = {"adaptive_joints": ("boom6",), "threshold": np.radians(8.0)}
    plan = boomplan.plan(boom, c.start(boom), corner, method="awni", **options)
    on = [e for e in plan.events if e.kind is EventKind.SWITCH_ON and e.step == k]
    off = [e for e in plan.events if e.kind is EventKind.SWITCH_OFF and e.step == k]
    assert len(on) == 1 and len(off) == 1  # the same switch as on the straight path
    joint = on[0].joint
    working = [
        n
        for n in boom.joint_names
        if n == joint or (n in plan.steps[k - 1].working and n != off[0].joint)
    ]
    q = plan.q[k]
    J = boom.position_jacobian(q)[:, [boom.index(n) for n in working]]
    w_inv = np.diag([1.0 / T_PAPER[n] for n in working])
    e = corner.points[k + 1] - boom.tip_position(q)
    preferred = (w_inv @ J.T @ np.linalg.solve(J @ w_inv @ J.T, e))[working.index(joint)]
    assert abs(preferred) > 1e-6
    lock = [e for e in events(plan, "direction_lock", joint) if e.step == k]
    assert lock, (joint, k)
    sign = 1 if "increasing" in lock[0].detail else -1
    assert sign == np.sign(preferred)
    assert sign == -lock_of(straight.plan, joint)[1]  # the corner turned it round
