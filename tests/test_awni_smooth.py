"""awni-smooth (issue 11, beyond the paper): invariants, the rate bound, task scaling,
the refusal of the closed form, and AWNI's switching without locked directions.

Every check recomputes what it judges from ``plan.q`` and the path (tip positions by
forward kinematics, motions, mean speeds), not from the policy's own bookkeeping.
"""

from __future__ import annotations

import numpy as np
import pytest
from invariants import assert_plan_invariants

import boomplan
from boomplan.errors import InvalidInputError
from boomplan.paper.cases import paper_case
from boomplan.result import EventKind
from boomplan.switches import ramp_windows

#: Unseen moves: (case whose start pose is used, tip displacement in m).
UNSEEN = {"up-back": (3, (-6.0, 0.0, 3.0)), "forward-down": (5, (4.0, 0.0, -4.0))}


def _plan(boom, case: int, move=None, **options):
    q0 = paper_case(case).start(boom)
    path = (
        paper_case(case).path(boom)
        if move is None
        else boomplan.line(boom.tip_position(q0), delta=move, step=0.1)
    )
    return boomplan.plan(boom, q0, path, method="awni-smooth", **options)


@pytest.fixture(scope="module")
def plans(boom):
    out = {f"case {c}": _plan(boom, c) for c in (3, 4, 5, 6)}
    out.update({name: _plan(boom, c, move) for name, (c, move) in UNSEEN.items()})
    return out


def _scaled_steps(plan) -> set[int]:
    return {e.step for e in plan.events if e.kind is EventKind.TASK_SCALING}


def _speed_changes(plan, acceleration: np.ndarray, tip_speed: float = 1.0):
    """(|ω_k − ω_k−1| / (ā Δt_k), k) for k ≥ 2, from plan.q and the path's step lengths."""
    dt = plan.path.step_lengths[: len(plan.q) - 1] / tip_speed
    omega = np.diff(plan.q, axis=0) / dt[:, None]
    ratio = np.abs(np.diff(omega, axis=0)) / (acceleration[None, :] * dt[1:, None])
    return ratio, np.arange(2, len(dt) + 1)


@pytest.mark.parametrize("name", [f"case {c}" for c in (3, 4, 5, 6)] + list(UNSEEN))
def test_invariants(plans, name):
    plan = plans[name]
    assert plan.ok, plan.message
    assert plan.settings["beyond_paper"] is True and plan.method == "AWNI-smooth"
    # ≤ 4 boom joints moving, no reversal, no limit crossed, every target within 0.1 mm.
    assert_plan_invariants(plan, tolerance=1e-4, max_boom_moving=4, no_reversal=True)


@pytest.mark.parametrize("name", [f"case {c}" for c in (3, 4, 5, 6)] + list(UNSEEN))
def test_rate_bound_between_sub_trajectories(plans, boom, name):
    """|ω_k − ω_k−1| ≤ ā Δt_k for every joint, except where a widening was recorded."""
    plan = plans[name]
    ratio, steps = _speed_changes(plan, boom.acceleration_limits)
    scaled = _scaled_steps(plan)
    for row, k in zip(ratio, steps, strict=True):
        if k not in scaled:
            assert row.max() <= 1.0 + 1e-6, f"sub-trajectory {k}: {row.max():.4g} x the bound"


def test_no_working_joint_stalls_beyond_the_rule(plans, boom):
    """A working boom joint never stands still longer than ramp_steps + stall_steps in a row."""
    for name, plan in plans.items():
        allowed = plan.settings["ramp_steps"] + 1 + plan.settings["stall_steps"]
        motion = np.abs(np.diff(plan.q, axis=0))
        run = dict.fromkeys(boom.joint_names, 0)
        for k, step in enumerate(plan.steps):
            for joint in boom.boom_joint_names:
                i = boom.index(joint)
                still = joint in step.working and motion[k, i] <= 1e-9
                run[joint] = run[joint] + 1 if still else 0
                assert run[joint] <= allowed, f"{name}: {joint} still at sub-trajectory {k + 1}"


def test_no_working_joint_stands_still_outside_a_switch_window(plans, boom):
    """Issue 11's target: a working boom joint that does not move (from plan.q) is inside
    one of its own switch windows (ramp up, ramp down, the stall rule's window before a
    stall switch-off), or has stood still for at most stall_steps sub-trajectories (the
    rule's detection window: it is switched off at the next)."""
    for name, plan in plans.items():
        windows = ramp_windows(plan)
        rule = plan.settings["stall_steps"]
        motion = np.abs(np.diff(plan.q, axis=0))
        run = dict.fromkeys(boom.boom_joint_names, 0)
        for k, step in enumerate(plan.steps, start=1):
            for joint in boom.boom_joint_names:
                still = joint in step.working and motion[k - 1, boom.index(joint)] <= 1e-9
                run[joint] = run[joint] + 1 if still else 0
                inside = any(w["joint"] == joint and w["first"] <= k <= w["last"] for w in windows)
                assert inside or run[joint] <= rule, (
                    f"{name}: {joint} still for {run[joint]} sub-trajectories at {k}, "
                    "outside its switch windows"
                )


@pytest.mark.parametrize("name", [f"case {c}" for c in (3, 4, 5, 6)] + list(UNSEEN))
def test_peak_jerk_after_the_start_transient_is_not_above_it(plans, name):
    """Issue 11's jerk target at equal tip speed (1 m/s, from rest), the jerk by hand:
    ω = Δθ/Δt, α and j by backward differences with ω_0 = α_0 = 0."""
    plan = plans[name]
    dt = plan.path.step_lengths[: len(plan.q) - 1][:, None]  # s at 1 m/s
    omega = np.diff(plan.q, axis=0) / dt
    alpha = np.diff(np.vstack([np.zeros((1, plan.boom.nq)), omega]), axis=0) / dt
    jerk = np.abs(np.diff(np.vstack([np.zeros((1, plan.boom.nq)), alpha]), axis=0) / dt)
    start, after = jerk[:3].max(), jerk[3:].max()
    assert after <= start, f"{name}: peak jerk {after:.3g} after the start's {start:.3g}"


def test_ramp_windows_follow_the_events(plans):
    """A switch-on opens a ramp-up window of ramp_steps + 1 sub-trajectories that starts
    where the joint first works; windows lie on the path."""
    plan = plans["case 4"]
    ramp = plan.settings["ramp_steps"]
    ups = [w for w in ramp_windows(plan) if w["kind"] == "up"]
    ons = [e for e in plan.events if e.kind is EventKind.SWITCH_ON]  # the start's too
    assert len(ups) == len(ons) > 0
    for w in ups:
        assert w["last"] - w["first"] == ramp
        assert w["joint"] in plan.steps[w["first"] - 1].working
        assert w["first"] == 1 or w["joint"] not in plan.steps[w["first"] - 2].working
        assert plan.path.distance[0] <= w["start_m"] < w["end_m"] <= plan.path.distance[-1]


def test_ramp_down_windows_run_from_the_threshold_to_the_switch_off(boom):
    """Case 1 (boom6 reaches its threshold): a ramp-down window opens at the joint's
    threshold event and closes at its switch-off, and the joint slows down across it."""
    plan = _plan(boom, 1)
    downs = [w for w in ramp_windows(plan) if w["kind"] == "down"]
    assert downs, "the test needs a joint past its threshold"
    motion = np.abs(np.diff(plan.q, axis=0))
    for w in downs:
        events = {(e.kind, e.step) for e in plan.events if e.joint == w["joint"]}
        assert (EventKind.THRESHOLD, w["first"]) in events
        assert (EventKind.SWITCH_OFF, w["last"]) in events or w["last"] == plan.completed_steps
        i = boom.index(w["joint"])
        assert motion[w["last"] - 1, i] < motion[w["first"] - 1, i], w


def test_task_scaling_is_recorded_when_the_bound_is_widened(boom):
    """With a tiny ā the rate box cannot hold: the plan completes, and the sub-trajectories
    whose speed change exceeds ā Δt are exactly those with a task-scaling event."""
    acceleration = 1e-3  # rad/s², a hundredth of the default
    plan = _plan(boom, 3, acceleration=acceleration)
    assert plan.ok, plan.message
    ratio, steps = _speed_changes(plan, np.full(boom.nq, acceleration))
    over = {int(k) for row, k in zip(ratio, steps, strict=True) if row.max() > 1.0 + 1e-6}
    scaled = _scaled_steps(plan)
    assert over, "the test needs a plan in which the bound must be widened"
    assert over <= scaled
    assert_plan_invariants(plan, tolerance=1e-4, max_boom_moving=4, no_reversal=True)


def test_closed_form_refused(boom):
    with pytest.raises(InvalidInputError, match="closed form has no equivalent"):
        _plan(boom, 3, formulation="closed-form")


def test_bad_options_refused(boom):
    with pytest.raises(InvalidInputError, match="physical_weights"):
        _plan(boom, 3, physical_weights="mass")
    with pytest.raises(InvalidInputError, match="acceleration"):
        _plan(boom, 3, acceleration=-1.0)


def test_physical_weights_plan(boom):
    plan = _plan(boom, 4, physical_weights="inertia")
    assert plan.ok, plan.message
    assert_plan_invariants(plan, tolerance=1e-4, max_boom_moving=4, no_reversal=True)


@pytest.mark.parametrize("kind", ["inertia", "gravity"])
def test_physical_weights_enter_eq_18(boom, kind):
    """T_i = 6 · x_i / max_j x_j with x = M_ii(θ) (CRBA) or |g_i(θ)| (RNEA, zero speed) at
    the start of the sub-trajectory, then eq. (18) (nearest boundary, S_i = 0) by hand."""
    case = paper_case(3)
    plan = boomplan.plan(boom, case.start(boom), case.path(boom), method="awni-smooth",
                         physical_weights=kind, boundary_rule="nearest")  # fmt: skip
    assert plan.completed_steps > 10, plan.message  # (it need not complete: only the weights)
    idx = list(boom.boom_indices)
    k = 10  # past the first ramp window, no joint past its threshold
    q = plan.q[k]
    if kind == "inertia":
        raw = np.diag(boom.mass_matrix(q))[idx]
    else:
        raw = np.abs(boom.joint_torques(q, np.zeros(boom.nq), np.zeros(boom.nq)))[idx]
    T = dict(zip(idx, 6.0 * raw / raw.max(), strict=True))
    threshold = np.radians(5.0)
    for joint in plan.steps[k].working:
        i = boom.index(joint)
        if i not in T:
            continue
        lower, upper = boom.lower[i], boom.upper[i]
        bound = upper if upper - q[i] <= q[i] - lower else lower
        expected = T[i] * threshold / abs(bound - q[i])
        assert plan.steps[k].weights[i] == pytest.approx(expected, rel=1e-9), joint


def test_unlocked_directions_still_switch(boom):
    """AWNI with lock_directions=False switches a joint off once past its threshold in the
    direction it moves (it used to never switch: the threshold needed a locked direction)."""
    case = paper_case(1)  # boom6 reaches its threshold within 15 sub-trajectories
    q0 = case.start(boom)
    threshold = np.radians(5.0)
    plan = boomplan.plan(
        boom, q0, case.path(boom), method="awni", lock_directions=False, threshold_rule="switch"
    )
    offs = [
        e
        for e in plan.events
        if e.kind is EventKind.SWITCH_OFF and e.detail.startswith("past its threshold")
    ]
    assert offs, "no joint switched off"
    for e in offs:
        i = boom.index(e.joint)
        moved = plan.q[e.step, i] - plan.q[e.step - 1, i]
        limit = boom.upper[i] if moved > 0 else boom.lower[i]
        assert abs(limit - plan.q[e.step, i]) <= threshold + 1e-9, e


def test_stall_rule_is_off_for_awni(boom):
    """AWNI's defaults are the reproduction's: no stall switching unless asked for."""
    plan = boomplan.plan(boom, paper_case(6).start(boom), paper_case(6).path(boom), method="awni")
    assert not [e for e in plan.events if "stalled" in e.detail]
    asked = boomplan.plan(
        boom, paper_case(6).start(boom), paper_case(6).path(boom), method="awni", stall_steps=3
    )
    assert [e for e in asked.events if "stalled" in e.detail]


def test_pre_plan_directions_are_the_unlocked_runs_net_motion(boom):
    """direction_rule="pre-plan" locks each joint to the sign of its net motion in an
    unlocked plan of the same path (planned here separately), and AWNI then keeps them."""
    case = paper_case(4)
    q0, path = case.start(boom), case.path(boom)
    unlocked = boomplan.plan(boom, q0, path, method="awni", lock_directions=False)
    expected = np.sign(np.round(unlocked.q[-1] - unlocked.q[0], 9)).astype(int)
    plan = boomplan.plan(boom, q0, path, method="awni", direction_rule="pre-plan")
    assert plan.ok, plan.message
    # A straight line is one move: one tuple of directions for the whole path.
    assert [tuple(m) for m in plan.settings["move_directions"]] == [tuple(expected)]
    moved = np.diff(plan.q, axis=0)
    for i, d in enumerate(expected):
        if d != 0:  # never against its pre-planned direction
            assert np.all(d * moved[:, i] >= -1e-12), boom.joint_names[i]
    assert_plan_invariants(plan, tolerance=1e-4, max_boom_moving=4, no_reversal=True)


def test_nearest_boundary_rule_weights(boom):
    """boundary_rule="nearest": eq. (18) with the nearer limit, recomputed here by hand."""
    case = paper_case(3)
    plan = boomplan.plan(
        boom, case.start(boom), case.path(boom), method="awni", boundary_rule="nearest"
    )
    assert plan.ok
    threshold = np.radians(5.0)
    k = 10  # a sub-trajectory well inside the first ramp-free stretch (S_i = 0)
    step = plan.steps[k]
    q = plan.q[k]
    for joint in step.working:
        i = boom.index(joint)
        if i not in boom.boom_indices:
            continue
        lower, upper = boom.lower[i], boom.upper[i]
        bound = upper if upper - q[i] <= q[i] - lower else lower
        inwards = -1.0 if bound == upper else 1.0
        T = 6 - list(boom.boom_indices).index(i)
        expected = T * (bound - (bound + inwards * threshold)) / (bound - q[i])
        assert step.weights[i] == pytest.approx(expected, rel=1e-9), joint


def test_direction_options_refused(boom):
    for options in ({"direction_rule": "guess"}, {"boundary_rule": "far"}, {"directions": [2]}):
        with pytest.raises(InvalidInputError):
            _plan(boom, 3, **options)
