"""E1 (eq. 16), E2 (eq. 17) and the physical figures, on a trajectory computed by hand."""

from __future__ import annotations

import numpy as np
import pytest

import boomplan
from boomplan.result import PlanResult, PlanStatus
from boomplan.weights.adaptive import adaptive_weights


def hand_plan(boom, q0, boom6_steps):
    q = [q0]
    for step in boom6_steps:
        nxt = q[-1].copy()
        nxt[6] += step
        q.append(nxt)
    q = np.array(q)
    path = boomplan.line(boom.tip_position(q0), [0.1 * len(boom6_steps), 0, 0])
    return PlanResult(
        boom=boom,
        path=path,
        method="hand",
        formulation="none",
        solver="none",
        q=q,
        tip=np.array([boom.tip_position(x) for x in q]),
        steps=[],
        events=[],
        status=PlanStatus.COMPLETED,
        message="",
    )


def test_e1_e2_by_hand(boom, q_paper):
    # Joint 6 turns 0.01, 0.02, 0.02 rad over three 0.1 m sub-trajectories at 1 m/s (Δt = 0.1 s).
    result = hand_plan(boom, q_paper, [0.01, 0.02, 0.02])
    ev = boomplan.evaluate(result, tip_speed=1.0)
    J6 = 410.0 * 6.3**2 / 3  # rod about its end
    # ω = 0.1, 0.2, 0.2 rad/s from rest: ΔKE = ½J6(0.01), ½J6(0.04 − 0.01), 0.
    e1 = (0.5 * J6 * 0.01 + 0.5 * J6 * 0.03) / 0.3
    assert ev.E1 == pytest.approx(e1, rel=1e-12)
    # α = 1, 1, 0 rad/s²; jerk = 10, 0, −10 rad/s³; mean |jerk| = 20/3.
    assert ev.E2 == pytest.approx(20.0 / 3.0, rel=1e-12)
    np.testing.assert_allclose(ev.mean_jerk[:6], 0.0, atol=0)
    assert ev.variation_deg[6] == pytest.approx(np.degrees(0.05))
    assert ev.net_change_deg[6] == pytest.approx(np.degrees(0.05))
    assert ev.peak_speed[6] == pytest.approx(0.2)
    assert ev.path_length == pytest.approx(0.3) and ev.duration == pytest.approx(0.3)
    assert ev.joints_used == ("boom6",) and ev.max_moving_boom_joints == 1
    # Only joint 6 moves: its composite inertia M_66 is its own rod inertia.
    assert ev.E1_composite == pytest.approx(e1, rel=1e-9)


def test_actuator_work_by_hand(boom, q_paper):
    steps = [0.01, 0.02, 0.02]
    result = hand_plan(boom, q_paper, steps)
    ev = boomplan.evaluate(result)
    J6, m6, l6 = 410.0 * 6.3**2 / 3, 410.0, 6.3
    alpha = [1.0, 1.0, 0.0]
    work = 0.0
    for t, step in enumerate(steps):
        mid = 0.5 * (result.q[t] + result.q[t + 1])
        phi6 = np.sum(mid[1:]) - 5 * np.pi  # elevation of link 6
        holding = m6 * 9.81 * l6 / 2 * np.cos(phi6)
        work += abs((J6 * alpha[t] + holding) * step)
    assert ev.actuator_work == pytest.approx(work / 0.3, rel=1e-9)


def test_slower_tip_means_less_e1_and_e2(boom, q_paper):
    result = hand_plan(boom, q_paper, [0.01, 0.02, 0.02])
    fast, slow = boomplan.evaluate(result, 1.0), boomplan.evaluate(result, 0.5)
    assert slow.E1 == pytest.approx(fast.E1 / 4)  # ω² scales with v²
    assert slow.E2 == pytest.approx(fast.E2 / 8)  # jerk scales with v³


def test_reversals_are_counted(boom, q_paper):
    ev = boomplan.evaluate(hand_plan(boom, q_paper, [0.01, -0.01, 0.01]))
    assert ev.reversals[6] == 2 and ev.variation_deg[6] == pytest.approx(np.degrees(0.03))


def test_adaptive_weight_eq18_by_hand():
    # T = 3, S = 0, boundary 240°, threshold 235°, joint at 150°: 3·5/90.
    w = adaptive_weights(
        np.array([3.0]),
        np.array([0.0]),
        np.radians([150.0]),
        np.radians([240.0]),
        np.radians([235.0]),
    )
    assert w[0] == pytest.approx(3.0 * 5.0 / 90.0)
    # At the threshold the weight is T + S; on the boundary it is infinite.
    w = adaptive_weights(
        np.array([3.0, 3.0]),
        np.array([1.0, 0.0]),
        np.radians([235.0, 240.0]),
        np.radians([240.0, 240.0]),
        np.radians([235.0, 235.0]),
    )
    assert w[0] == pytest.approx(4.0) and np.isinf(w[1])
    # Towards a lower boundary: boundary 0°, threshold 5°, joint at 20°: T·5/20.
    w = adaptive_weights(
        np.array([2.0]), np.array([0.0]), np.radians([20.0]), np.radians([0.0]), np.radians([5.0])
    )
    assert w[0] == pytest.approx(0.5)


def test_e1_counts_kinetic_energy_lost_as_well_as_gained(boom, q_paper):
    # Joint 6 speeds up then slows down: ω = 0.2, 0.1 rad/s; |ΔKE| = ½J6(0.04), ½J6(0.03).
    result = hand_plan(boom, q_paper, [0.02, 0.01])
    ev = boomplan.evaluate(result, tip_speed=1.0)
    J6 = 410.0 * 6.3**2 / 3
    assert ev.E1 == pytest.approx((0.5 * J6 * 0.04 + 0.5 * J6 * 0.03) / 0.2, rel=1e-12)
