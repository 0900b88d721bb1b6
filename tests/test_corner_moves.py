"""A polyline corner starts a new move for AWNI's direction rule (corner_new_move).

The review's moves: from slew 30°, booms [60, 120, 160, 140, 120, 100] deg, 5 m +X then
5 m up (a 90° corner at sub-trajectory 50); and 25 m +X from the paper's start pose.
"""

from __future__ import annotations

from itertools import pairwise

import numpy as np
import pytest
from invariants import assert_plan_invariants

import boomplan
from boomplan.metrics import MOTION_EPSILON
from boomplan.paper.cases import paper_case
from boomplan.result import EventKind, PlanStatus


@pytest.fixture(scope="module")
def boom():
    return boomplan.paper_boom()


@pytest.fixture(scope="module")
def corner(boom):
    q0 = boom.q_from_degrees(slew=30, boom=[60, 120, 160, 140, 120, 100])
    p0 = boom.tip_position(q0)
    return q0, boomplan.polyline([p0, p0 + np.array([5.0, 0, 0]), p0 + np.array([5.0, 0, 5.0])])


def test_turn_angles_of_paths(boom):
    p0 = np.zeros(3)
    square = boomplan.polyline([p0, p0 + np.array([1.0, 0, 0]), p0 + np.array([1.0, 0, 1.0])])
    assert square.corners == (0, 10, 20)
    assert square.turn_at(10) == pytest.approx(np.pi / 2)  # a right angle by construction
    assert square.turn_at(0) == square.turn_at(20) == 0.0
    assert square.turning_corners(np.radians(30)) == (10,)
    bend = boomplan.polyline(
        [p0, np.array([1.0, 0, 0]), np.array([2.0, np.tan(np.radians(10)), 0])]
    )
    assert bend.turn_at(10) == pytest.approx(np.radians(10))
    assert bend.turning_corners(np.radians(30)) == ()
    assert boomplan.line(p0, [10.0, 0, 0]).turning_corners(0.0) == ()


@pytest.mark.parametrize("method", ["awni", "awni-smooth"])
def test_corner_polyline_completes_with_a_new_move(boom, corner, method):
    q0, path = corner
    # The first-step rule's directions after the corner come from the step towards the
    # next target, and some reverse (the pre-plan's need not: the tests below).
    plan = boomplan.plan(boom, q0, path, method=method, direction_rule="first-step")
    assert plan.status is PlanStatus.COMPLETED, plan.message
    # ≤ 4 boom joints at once, every target within 0.1 mm, no reversal within a segment.
    assert_plan_invariants(plan, 1e-4, max_boom_moving=4, no_reversal=True, move_starts=(50,))
    # Across the corner some joints do reverse (recomputed from q), so the whole-path rule
    # would not hold; each reversal is recorded at the corner.
    dq = np.diff(plan.q, axis=0)
    before, after = dq[:50], dq[50:]
    reversed_joints = set()
    for i, name in enumerate(boom.joint_names):
        a = before[np.abs(before[:, i]) > MOTION_EPSILON, i]
        b = after[np.abs(after[:, i]) > MOTION_EPSILON, i]
        if len(a) and len(b) and np.sign(a[-1]) != np.sign(b[0]):
            reversed_joints.add(name)
    assert reversed_joints
    with pytest.raises(AssertionError, match="reverses"):
        assert_plan_invariants(plan, 1e-4, no_reversal=True)
    recorded = {
        e.joint
        for e in plan.events
        if e.step == 50 and e.kind is EventKind.DIRECTION_LOCK and "reverses" in e.detail
    }
    assert reversed_joints <= recorded


def test_without_new_moves_the_locks_stop_at_the_corner(boom, corner):
    q0, path = corner
    # First-step locks (the pre-plan's whole-path signs happen to fit this path).
    plan = boomplan.plan(
        boom, q0, path, method="awni", corner_new_move=False, direction_rule="first-step"
    )
    assert plan.status is PlanStatus.INFEASIBLE and plan.stopped_at == 51
    conflicts = [e for e in plan.events_of(EventKind.INFEASIBLE_STEP) if e.joint]
    assert conflicts and all("against its locked direction" in e.detail for e in conflicts)
    # Each named joint is working and locked the other way at the stop.
    for event in conflicts:
        assert (
            f"{event.joint} {'increasing' if 'decreasing' in event.detail else 'decreasing'}"
            in (plan.message)
        )


def test_a_gentle_bend_keeps_the_move(boom, corner):
    q0, _ = corner
    p0 = boom.tip_position(q0)
    bend = boomplan.polyline(
        [p0, p0 + np.array([3.0, 0, 0]), p0 + np.array([6.0, 0, 3.0 * np.tan(np.radians(10))])]
    )
    on = boomplan.plan(boom, q0, bend, method="awni")
    off = boomplan.plan(boom, q0, bend, method="awni", corner_new_move=False)
    np.testing.assert_array_equal(on.q, off.q)


@pytest.mark.parametrize(
    ("method", "status"),
    [("awni", PlanStatus.INFEASIBLE), ("awni-smooth", PlanStatus.NOT_CONVERGED)],
)
def test_long_reach_names_its_cause(boom, method, status):
    q0 = paper_case(3).start(boom)
    path = boomplan.line(boom.tip_position(q0), [25.0, 0, 0])
    plan = boomplan.plan(boom, q0, path, method=method)
    if plan.ok:
        assert_plan_invariants(plan, 1e-4, max_boom_moving=4, no_reversal=True)
        return
    assert plan.status is status
    assert "no idle joint left to switch in" in plan.message
    assert "switched off past their thresholds" in plan.message
    needed = [e for e in plan.events_of(EventKind.INFEASIBLE_STEP) if e.joint]
    assert needed
    for event in needed:  # named in the message with the direction it needs
        sign = "increasing" if "needs it increasing" in event.detail else "decreasing"
        assert f"{event.joint} {sign}" in plan.message.split("needs", 1)[1]


def _segment_signs(unlocked, cuts):
    """Independent per-move signs: the unlocked run's net motion between the cuts."""
    return [
        tuple(int(v) for v in np.sign(np.round(unlocked.q[b] - unlocked.q[a], 9)))
        for a, b in pairwise(cuts)
    ]


def _check_move_directions(boom, q0, path, cuts):
    unlocked = boomplan.plan(boom, q0, path, method="awni", lock_directions=False)
    assert unlocked.status is PlanStatus.COMPLETED, unlocked.message
    expected = _segment_signs(unlocked, cuts)
    plan = boomplan.plan(boom, q0, path, method="awni", direction_rule="pre-plan")
    assert plan.status is PlanStatus.COMPLETED, plan.message
    assert plan.completed_steps == path.n_steps
    assert [tuple(m) for m in plan.settings["move_directions"]] == expected
    dq = np.diff(plan.q, axis=0)
    for (a, b), signs in zip(pairwise(cuts), expected, strict=True):
        for i, d in enumerate(signs):
            if d != 0:  # never against the move's pre-planned direction
                assert np.all(d * dq[a:b, i] >= -1e-12), (boom.joint_names[i], a)
    assert_plan_invariants(
        plan, 1e-4, max_boom_moving=4, no_reversal=True, move_starts=tuple(cuts[1:-1])
    )
    return plan, expected


def test_pre_plan_directions_are_per_move(boom, corner):
    """direction_rule="pre-plan" takes each move's directions from the unlocked run's net
    motion over that move (the corner at 50 splits the path), recomputed here from an
    unlocked plan of the same path."""
    q0, path = corner
    _check_move_directions(boom, q0, path, [0, 50, 100])


def test_pre_plan_per_move_lets_a_joint_reverse_at_a_corner(boom, corner):
    """Out and back (5 m +X, then 5 m −X and 3 m up): joints reverse at the corner.
    Whole-path signs stop there; the per-move directions complete the path."""
    q0, _ = corner
    p0 = boom.tip_position(q0)
    path = boomplan.polyline([p0, p0 + np.array([5.0, 0, 0]), p0 + np.array([0.0, 0, 3.0])])
    corner_at = path.turning_corners(np.radians(30))
    assert corner_at == (50,)
    plan, expected = _check_move_directions(boom, q0, path, [0, 50, path.n_steps])
    reversing = [i for i, (a, b) in enumerate(zip(*expected, strict=True)) if a * b < 0]
    assert reversing
    recorded = {
        e.joint
        for e in plan.events
        if e.step == 50 and e.kind is EventKind.DIRECTION_LOCK and "reverses" in e.detail
    }
    assert {boom.joint_names[i] for i in reversing} <= recorded
    unlocked = boomplan.plan(boom, q0, path, method="awni", lock_directions=False)
    whole = _segment_signs(unlocked, [0, path.n_steps])[0]
    held = boomplan.plan(boom, q0, path, method="awni", directions=whole)
    assert not held.ok and held.completed_steps <= 51
