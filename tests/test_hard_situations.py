"""Hard situations: the plan says what happened and where, keeps what it planned, stays valid.

For every method and formulation: a target outside the workspace, a move AWNI's
rules cannot complete, start poses on a joint limit or exactly on a threshold,
the fully stretched (singular) boom, and a path through the slew axis.
"""

from __future__ import annotations

import numpy as np
import pytest
from invariants import assert_plan_invariants

import boomplan
from boomplan import EventKind, PlanStatus
from boomplan.model.urdf_builder import boom_urdf, uniform_boom_sections

COMBINATIONS = [
    (method, formulation)
    for method in ("ni", "wni", "awni")
    for formulation in ("closed-form", "qp")
]
STOPPED = (PlanStatus.INFEASIBLE, PlanStatus.SINGULAR, PlanStatus.NOT_CONVERGED)


def check(result: boomplan.PlanResult, method: str) -> None:
    """The invariants of every plan, AWNI's rules for AWNI, and a message that says where."""
    awni = method == "awni"
    assert_plan_invariants(result, max_boom_moving=4 if awni else None, no_reversal=awni)
    if not result.ok:
        assert result.status in STOPPED, result.message
        assert f"stopped at sub-trajectory {result.stopped_at} of {result.n_targets}" in (
            result.message
        )
        assert result.events[-1].kind is EventKind.STOP and result.events[-1].step == (
            result.stopped_at
        )


@pytest.fixture(scope="module")
def straight_boom(tmp_path_factory):
    """A 5-section boom whose joints may all be straight (0-240 deg): it can be fully stretched."""
    path = tmp_path_factory.mktemp("booms") / "straight.urdf"
    path.write_text(boom_urdf("straight_boom", uniform_boom_sections(5, total_length=60.0)))
    return boomplan.load_boom(path)


@pytest.mark.parametrize(("method", "formulation"), COMBINATIONS)
def test_target_outside_the_workspace(boom, q_paper, method, formulation):
    # 40 m further out: the tip passes the 59.3 m reach of the stretched boom.
    path = boomplan.line(boom.tip_position(q_paper), [40.0, 0.0, 0.0])
    result = boomplan.plan(boom, q_paper, path, method=method, formulation=formulation)
    assert not result.ok and 0 < result.completed_steps < path.n_steps
    check(result, method)


@pytest.mark.parametrize(("method", "formulation"), COMBINATIONS)
def test_target_beyond_the_reach_is_named(straight_boom, method, formulation):
    q0 = np.radians([0.0, 30.0, 185.0, 185.0, 185.0, 185.0])  # nearly stretched, 60 m boom
    path = boomplan.line(straight_boom.tip_position(q0), [2.0, 0.0, 0.0])
    result = boomplan.plan(straight_boom, q0, path, method=method, formulation=formulation)
    assert not result.ok
    check(result, method)
    # The stop is at the first target beyond 60 m from joint slew (the reach stretched out).
    distances = np.linalg.norm(path.points, axis=1)
    assert result.stopped_at <= int(np.argmax(distances > 60.0))
    if distances[result.stopped_at] > 60.0:
        assert "beyond the boom's reach (60.000 m stretched out)" in result.message


@pytest.mark.parametrize("formulation", ["closed-form", "qp"])
def test_awni_cannot_go_there_and_back_without_reversing(boom, q_paper, formulation):
    start = boom.tip_position(q_paper)
    path = boomplan.polyline([start, start + np.array([2.0, 0, 0]), start], step=0.1)
    # The direction rule held over the whole path (corner_new_move=False): no way back.
    awni = boomplan.plan(
        boom, q_paper, path, method="awni", formulation=formulation, corner_new_move=False
    )
    assert awni.status is PlanStatus.INFEASIBLE
    assert awni.stopped_at == 21  # the first target on the way back
    assert "each moves one way only" in awni.message
    check(awni, "awni")
    # By default the 180° corner starts a new move: the way back may reverse every joint.
    back = boomplan.plan(boom, q_paper, path, method="awni", formulation=formulation)
    assert back.ok, back.message
    assert_plan_invariants(back, max_boom_moving=4, no_reversal=True, move_starts=(20,))
    for method in ("ni", "wni"):  # without the direction rule the path is easy
        result = boomplan.plan(boom, q_paper, path, method=method, formulation=formulation)
        assert result.ok, result.message
        check(result, method)


@pytest.mark.parametrize(("method", "formulation"), COMBINATIONS)
def test_start_on_each_joint_limit(boom, q_paper, method, formulation):
    completed = 0
    for i in range(boom.nq):
        for limit in (boom.lower[i], boom.upper[i]):
            q0 = q_paper.copy()
            q0[i] = limit
            for move in ([0.5, 0.0, 0.0], [0.0, 0.0, -0.5]):
                path = boomplan.line(boom.tip_position(q0), move)
                result = boomplan.plan(boom, q0, path, method=method, formulation=formulation)
                check(result, method)
                completed += result.ok
    assert completed >= 20  # of 28: most moves can be made with the other joints


@pytest.mark.parametrize(("method", "formulation"), COMBINATIONS)
def test_start_with_every_joint_on_its_lower_limit(boom, method, formulation):
    # Folded flat (every boom angle 0): the links are collinear, J has rank 2.
    q0 = boom.lower.copy()
    path = boomplan.line(boom.tip_position(q0), [0.0, 0.0, 1.0])
    result = boomplan.plan(boom, q0, path, method=method, formulation=formulation)
    assert result.status is PlanStatus.SINGULAR and result.completed_steps == 0
    assert "near-singular" in result.message
    check(result, method)


@pytest.mark.parametrize("formulation", ["closed-form", "qp"])
def test_awni_joint_starting_exactly_on_its_threshold(boom, q_paper, formulation):
    threshold = np.radians(5.0)
    q0 = q_paper.copy()
    q0[6] = boom.upper[6] - threshold  # boom6 on its threshold towards its upper limit
    path = boomplan.line(boom.tip_position(q0), [1.0, 0.0, 0.0])  # needs boom6 to open
    # Algorithm 2 read literally: off after its first sub-trajectory, still from then on.
    result = boomplan.plan(
        boom, q0, path, method="awni", formulation=formulation, threshold_rule="switch"
    )
    check(result, "awni")
    assert result.ok, result.message
    off = [e for e in result.events_of(EventKind.SWITCH_OFF) if e.joint == "boom6"]
    assert [e.step for e in off] == [1]
    assert np.all(result.q[1:, 6] == result.q[1, 6])
    # The default (§4.1): past its threshold it decelerates instead, never reaching its limit.
    result = boomplan.plan(boom, q0, path, method="awni", formulation=formulation)
    check(result, "awni")
    assert result.ok, result.message
    crossed = [e for e in result.events_of(EventKind.THRESHOLD) if e.joint == "boom6"]
    assert [e.step for e in crossed] == [1]
    motion = np.diff(result.q[:, 6])
    assert np.all(motion >= 0) and motion[-1] < motion[0]
    assert result.q[-1, 6] < boom.upper[6]


@pytest.mark.parametrize(("method", "formulation"), COMBINATIONS)
def test_fully_stretched_boom_is_singular(straight_boom, method, formulation):
    q0 = np.radians([0.0, 30.0, 180.0, 180.0, 180.0, 180.0])
    for move in ([0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]):
        path = boomplan.line(straight_boom.tip_position(q0), move)
        result = boomplan.plan(straight_boom, q0, path, method=method, formulation=formulation)
        assert result.status is PlanStatus.SINGULAR, result.message
        assert result.completed_steps == 0 and np.array_equal(result.q, q0[None, :])
        assert "singular" in result.message
        check(result, method)


@pytest.fixture(scope="module")
def pose_near_the_axis(boom):
    """A pose at slew 0 with the tip 1.5-2.5 m in front of the slew axis, 10-30 m up."""
    rng = np.random.default_rng(0)
    while True:
        q = rng.uniform(boom.lower + 0.2, boom.upper - 0.2)
        q[0] = 0.0
        tip = boom.tip_position(q)
        if 1.5 < tip[0] < 2.5 and 10.0 < tip[2] < 30.0:
            return q


@pytest.mark.parametrize(("method", "formulation"), COMBINATIONS)
def test_path_through_the_slew_axis(boom, pose_near_the_axis, method, formulation):
    q0 = pose_near_the_axis
    start = boom.tip_position(q0)
    # Ten steps to the axis (x = 0, target 10 exactly on it), ten beyond it.
    path = boomplan.line(start, [-2.0 * start[0], 0.0, 0.0], step=start[0] / 10)
    assert np.hypot(*path.points[10, :2]) < 1e-12
    result = boomplan.plan(boom, q0, path, method=method, formulation=formulation)
    # On the axis the slew's column of J vanishes: the step problem is singular there.
    assert result.status is PlanStatus.SINGULAR, result.message
    assert result.stopped_at == 11
    assert "from the slew axis" in result.message
    check(result, method)


@pytest.mark.parametrize(("method", "formulation"), COMBINATIONS)
def test_path_passing_close_to_the_slew_axis(boom, pose_near_the_axis, method, formulation):
    # 1 cm beside the axis the turret would have to swing half a turn in a few steps.
    q0 = pose_near_the_axis
    start = boom.tip_position(q0)
    beside = [0.0, 0.01, start[2]]
    path = boomplan.polyline([start, beside, [-start[0], 0.0, start[2]]], step=0.1)
    result = boomplan.plan(boom, q0, path, method=method, formulation=formulation)
    assert not result.ok
    assert "from the slew axis" in result.message
    check(result, method)


def test_numerically_singular_weighted_step_is_singular_not_a_solver_fault(boom5):
    # Found by the long property run: on the 5-section boom with boom1, boom3 and boom4 on
    # their lower limits and boom5 2.5e-7 rad above its own, the closed form's 3 x 3 solve
    # (J W⁻¹ Jᵀ, with an adaptive weight of ~3e5) was singular and raised LinAlgError.
    # boom5 now counts as on its boundary (weights.ON_BOUNDARY) and is held, so the
    # working joints' Jacobian is found singular before any solve; either way: SINGULAR.
    q0 = np.array([0.0, boom5.lower[1], 1.21082217, 0.0, 0.0, 2.49671352e-07])
    path = boomplan.line(boom5.tip_position(q0), [1.0, 0.0, 0.0])
    result = boomplan.plan(boom5, q0, path, method="awni", formulation="closed-form")
    assert result.status is PlanStatus.SINGULAR, result.message
    assert "singular" in result.message
    check(result, "awni")
