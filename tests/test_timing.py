"""Timed motion (issue 10): every timing checked at 1 kHz, independently of its qd/qdd.

Each check differentiates the sampled joint angles by finite differences and
computes the tip by forward kinematics, so nothing here trusts the trajectory's
own derivatives: speeds and accelerations within the limits (1 % slack), no
joint moving backwards where its plan does not, the tip within 1 mm of the
polyline of planned tip points and within 0.1 mm of each at the waypoints, at
rest at both ends.
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np
import pytest

import boomplan
from boomplan.model.urdf_builder import boom_urdf, uniform_boom_sections
from boomplan.paper.cases import CASES
from boomplan.timing import time_parameterize

RATE = 1000.0
SLACK = 1.01


def polyline_distance(points: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    """Distance of each point to the polyline through ``vertices``, m (brute force)."""
    a, b = vertices[:-1], vertices[1:]
    ab = b - a
    out = np.empty(len(points))
    for start in range(0, len(points), 2000):
        p = points[start : start + 2000]
        ap = p[:, None, :] - a[None]
        t = np.clip((ap * ab).sum(axis=2) / (ab * ab).sum(axis=1), 0.0, 1.0)
        closest = a[None] + t[..., None] * ab[None]
        out[start : start + 2000] = np.linalg.norm(p[:, None, :] - closest, axis=2).min(axis=1)
    return out


def planned_reversals(q: np.ndarray) -> np.ndarray:
    counts = []
    for column in np.diff(q, axis=0).T:
        signs = np.sign(column[np.abs(column) > 1e-9])
        counts.append(int(np.count_nonzero(np.diff(signs))))
    return np.array(counts)


def check_timed(plan, timed, jerk: bool = False) -> dict[str, float]:
    """Every property of the issue, checked on 1 kHz samples; returns the worst figures."""
    boom = plan.boom
    samples = timed.sample(RATE)
    t, q = samples.t, samples.q
    h = 1.0 / RATE
    uniform = np.isclose(np.diff(t), h)
    assert uniform[:-1].all()
    q_u = q[: len(t) - (0 if uniform[-1] else 1)]  # the uniform part
    v = np.diff(q_u, axis=0) / h
    a = np.diff(q_u, n=2, axis=0) / h**2
    limits = timed.limits
    worst = {
        "speed": float(np.max(np.abs(v) / limits.velocity)),
        "acceleration": float(np.max(np.abs(a) / limits.acceleration)),
    }
    assert worst["speed"] <= SLACK, worst
    assert worst["acceleration"] <= SLACK, worst
    if jerk:
        j = np.diff(q_u, n=3, axis=0) / h**3
        worst["jerk"] = float(np.max(np.abs(j) / limits.jerk))
        assert worst["jerk"] <= SLACK, worst
    # Never backwards: a joint the plan moves one way only is monotone at 1 kHz.
    dq = np.diff(q, axis=0)
    planned = planned_reversals(plan.q)
    for i in range(boom.nq):
        moving = dq[:, i][np.abs(dq[:, i]) > 1e-10]
        timed_reversals = int(np.count_nonzero(np.diff(np.sign(moving))))
        assert timed_reversals <= planned[i], (boom.joint_names[i], timed_reversals, planned[i])
        if planned[i] == 0:
            direction = np.sign(plan.q[-1, i] - plan.q[0, i])
            assert np.all(dq[:, i] * direction >= -1e-12), boom.joint_names[i]
    # The tip on the planned path, by forward kinematics.
    tips = np.array([boom.tip_position(x) for x in q])
    worst["tip_mm"] = 1000.0 * float(polyline_distance(tips, plan.tip).max())
    assert worst["tip_mm"] <= 1.0, worst
    at_waypoints = timed.at(timed.waypoint_times).q
    error = np.linalg.norm(
        np.array([boom.tip_position(x) for x in at_waypoints]) - plan.tip, axis=1
    )
    worst["waypoint_mm"] = 1000.0 * float(error.max())
    assert worst["waypoint_mm"] <= 0.1, worst
    # At rest at both ends, where the plan starts and ends.
    np.testing.assert_allclose(q[0], plan.q[0], atol=1e-12)
    np.testing.assert_allclose(q[-1], plan.q[-1], atol=1e-9)
    rest = SLACK * limits.acceleration * h  # from rest, the first 1 ms moves at most ½ a h²
    ends = timed.at([0.0, h, timed.duration - h, timed.duration]).q
    assert np.all(np.abs(ends[1] - ends[0]) / h <= rest)
    assert np.all(np.abs(ends[3] - ends[2]) / h <= rest)
    assert abs(t[-1] - timed.duration) < 1e-12
    return worst


@functools.cache
def seven_section_boom(folder: str) -> boomplan.BoomModel:
    path = f"{folder}/boom7.urdf"
    with open(path, "w") as handle:
        handle.write(boom_urdf("boom7", uniform_boom_sections(7)))
    return boomplan.load_boom(path)


@functools.cache
def paper_plan(case: int, method: str):
    boom = boomplan.paper_boom()
    c = CASES[case]
    return boomplan.plan(
        boom, c.start(boom), c.path(boom), method=method, formulation="closed-form"
    )


@pytest.mark.parametrize("method", ["ni", "wni", "awni"])
@pytest.mark.parametrize("case", [3, 4, 5, 6])
def test_paper_cases_within_limits_on_the_path(case, method):
    plan = paper_plan(case, method)
    timed = time_parameterize(plan)
    check_timed(plan, timed)
    assert timed.complete and timed.duration > 0


def test_unseen_moves_on_both_bundled_booms():
    boom6 = boomplan.paper_boom()
    q6 = boom6.q_from_degrees(slew=20, boom=[60, 150, 160, 150, 140, 100])
    plan = boomplan.plan(boom6, q6, boomplan.line(boom6.tip_position(q6), [-3, 2, 2]))
    assert plan.ok
    check_timed(plan, time_parameterize(plan))
    boom5 = boomplan.second_boom()
    q5 = boom5.q_from_degrees_vector([30, 60, 130, 140, 140, 90])
    for move in ([0, 0, -5], [5, 0, 0]):
        plan = boomplan.plan(boom5, q5, boomplan.line(boom5.tip_position(q5), move), method="wni")
        assert plan.ok
        check_timed(plan, time_parameterize(plan, a_max={"boom1": 0.05}))


def test_polyline_stops_at_its_corner():
    boom = boomplan.paper_boom()
    q0 = boom.q_from_degrees(slew=0, boom=[75, 140, 150, 150, 130, 90])
    p = boom.tip_position(q0)
    path = boomplan.polyline([p, np.add(p, [3, 2, 0]), np.add(p, [3, 2, -3])])
    plan = boomplan.plan(boom, q0, path, method="wni")
    assert plan.ok and len(plan.path.corners) == 3
    timed = time_parameterize(plan)
    check_timed(plan, timed)
    corner_time = timed.waypoint_times[plan.path.corners[1]]
    assert np.abs(timed.at([corner_time]).qd).max() < 1e-6
    assert len(timed.segments) == 2


def test_seven_section_boom_and_jerk_limit(tmp_path):
    boom = seven_section_boom(str(tmp_path))
    q0 = boom.q_from_degrees(slew=10, boom=[60, 150, 150, 160, 150, 140, 120])
    for move in ([6, 0, 0], [-4, 3, 2]):
        plan = boomplan.plan(boom, q0, boomplan.line(boom.tip_position(q0), move))
        assert plan.ok
        check_timed(plan, time_parameterize(plan))
    timed = time_parameterize(plan, j_max=boom.jerk_limits)
    check_timed(plan, timed, jerk=True)


def test_tip_speed_limit_and_overrides():
    plan = paper_plan(5, "wni")
    timed = time_parameterize(plan, tip_speed_max=0.5, v_max=np.full(7, 0.15))
    check_timed(plan, timed)
    samples = timed.sample(RATE)
    tips = np.array([plan.boom.tip_position(x) for x in samples.q])
    tip_speed = np.linalg.norm(np.diff(tips, axis=0), axis=1) * RATE
    assert tip_speed.max() <= 0.5 * SLACK
    assert timed.duration >= 10.0 / 0.5  # 10 m at no more than 0.5 m/s


def test_jerk_limited_on_a_paper_case():
    plan = paper_plan(6, "awni")
    timed = time_parameterize(plan, j_max=0.5)
    check_timed(plan, timed, jerk=True)
    assert timed.duration >= time_parameterize(plan).duration


def test_reachability_matches_toppra_on_the_same_path():
    """The vectorised TOPP-RA and toppra's own solver: the same duration."""
    pytest.importorskip("toppra")
    for case, method in ((3, "awni"), (5, "ni")):
        plan = paper_plan(case, method)
        ours = time_parameterize(plan).duration
        reference = time_parameterize(plan, engine="toppra").duration
        assert ours == pytest.approx(reference, rel=1e-3)
    plan = paper_plan(5, "wni")
    capped = time_parameterize(plan, tip_speed_max=1.0).duration
    assert capped == pytest.approx(
        time_parameterize(plan, tip_speed_max=1.0, engine="toppra").duration, rel=1e-3
    )


# ------------------------------------------------------------------ bad input
def test_bad_limits_name_the_joint():
    plan = paper_plan(3, "wni")
    with pytest.raises(boomplan.InvalidInputError, match="joint slew"):
        time_parameterize(plan, v_max=0.0)
    with pytest.raises(boomplan.InvalidInputError, match="joint boom3"):
        time_parameterize(plan, a_max={"boom3": float("nan")})
    with pytest.raises(boomplan.InvalidInputError, match="joint boom2"):
        time_parameterize(plan, j_max=[1, 1, -1, 1, 1, 1, 1])
    with pytest.raises(boomplan.InvalidInputError, match="one per joint"):
        time_parameterize(plan, v_max=[0.1, 0.2])
    with pytest.raises(boomplan.InvalidInputError, match="no joint 'boom9'"):
        time_parameterize(plan, v_max={"boom9": 0.1})
    with pytest.raises(boomplan.InvalidInputError, match="tip_speed_max"):
        time_parameterize(plan, tip_speed_max=-1)
    with pytest.raises(boomplan.InvalidInputError, match="PlanResult"):
        time_parameterize(plan.q)


def _stopped(plan, steps: int):
    return dataclasses.replace(
        plan,
        q=plan.q[: steps + 1],
        tip=plan.tip[: steps + 1],
        steps=plan.steps[:steps],
        status=boomplan.PlanStatus.INFEASIBLE,
        message=f"sub-trajectory {steps + 1}: no step within the bounds",
    )


def test_a_stopped_plan_is_timed_up_to_its_stop():
    plan = _stopped(paper_plan(3, "awni"), 30)
    timed = time_parameterize(plan)
    assert not timed.complete
    assert "up to waypoint 30 of 100" in timed.message and "infeasible" in timed.message
    check_timed(plan, timed)
    with pytest.raises(boomplan.InvalidInputError, match="at least two waypoints"):
        time_parameterize(_stopped(paper_plan(3, "awni"), 0))


# ------------------------------------------------------------------ model
def test_limits_on_the_model():
    boom = boomplan.paper_boom()
    np.testing.assert_array_equal(boom.velocity_limits, np.full(7, 0.2))  # the URDF's velocity=
    assert boom.effort_limits[0] == 1e6 and boom.effort_limits[1] == 5e6  # effort=
    np.testing.assert_allclose(boom.acceleration_limits, 0.1)  # 0.2 rad/s in 2 s
    np.testing.assert_allclose(boom.jerk_limits, 0.2)  # 0.1 rad/s² in 0.5 s
