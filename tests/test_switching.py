"""AWNI's switching rule (Algorithm 2 with §4.1) through the policy's public hooks.

The policy is driven by hand, as the planner drives it: ``start``, then per
sub-trajectory ``begin_target`` and ``end_target`` with the poses before and after;
the expected events follow from the rule as the paper states it, not from a run.
"""

from __future__ import annotations

from math import radians

import numpy as np
import pytest

from boomplan.methods.paper import WorkingSetPolicy, method_settings
from boomplan.result import EventKind

THRESHOLD = radians(5)


def _started(boom, q0, **options):
    policy = WorkingSetPolicy(boom, method_settings("awni", **options))
    events = policy.start(q0, boom.tip_position(q0) + np.array([0.1, 0.0, 0.0]))
    directions = {}
    for e in events:
        if e.kind == EventKind.DIRECTION_LOCK:
            directions[e.joint] = 1 if "increasing" in e.detail else -1
    return policy, events, directions


def _past_threshold(boom, q, name, direction, inside=0.5 * THRESHOLD):
    """``q`` with joint ``name`` moved to ``inside`` rad before the boundary it moves towards."""
    i = boom.index(name)
    out = q.copy()
    out[i] = boom.upper[i] - inside if direction > 0 else boom.lower[i] + inside
    return out


def test_awni_starts_with_the_four_distal_joints_and_the_slew(boom, q_paper):
    policy, events, _ = _started(boom, q_paper)
    assert policy.working_names == ("slew", "boom3", "boom4", "boom5", "boom6")
    on = [e.joint for e in events if e.kind == EventKind.SWITCH_ON]
    assert on == ["boom3", "boom4", "boom5", "boom6"]


def _locked_distal_joint(directions):
    for name in ("boom6", "boom5", "boom4", "boom3"):
        if name in directions:
            return name
    pytest.skip("no working joint got a direction at this pose")


def test_a_joint_past_its_threshold_decelerates_then_is_replaced_by_the_most_distal_idle_one(
    boom, q_paper
):
    policy, _, directions = _started(boom, q_paper)
    name = _locked_distal_joint(directions)
    i = boom.index(name)
    policy.begin_target(1, q_paper)
    q1 = _past_threshold(boom, q_paper, name, directions[name])
    events = policy.end_target(1, q_paper, q1, None)
    assert [(e.kind, e.joint) for e in events] == [(EventKind.THRESHOLD, name)]
    assert name in policy.working_names  # decelerating, still working
    # Next sub-trajectory: it moved less than stop_fraction (0.1) of its crossing motion.
    crossing = abs(q1[i] - q_paper[i])
    q2 = q1.copy()
    q2[i] += directions[name] * 0.05 * crossing
    policy.begin_target(2, q1)
    events = policy.end_target(2, q1, q2, None)
    kinds = [(e.kind, e.joint) for e in events]
    assert (EventKind.SWITCH_OFF, name) in kinds
    assert (EventKind.SWITCH_ON, "boom2") in kinds  # the most distal idle joint
    assert name not in policy.working_names and "boom2" in policy.working_names
    assert sum(n.startswith("boom") for n in policy.working_names) == 4


def test_the_literal_rule_switches_off_at_the_crossing(boom, q_paper):
    policy, _, directions = _started(boom, q_paper, threshold_rule="switch")
    name = _locked_distal_joint(directions)
    policy.begin_target(1, q_paper)
    q1 = _past_threshold(boom, q_paper, name, directions[name])
    kinds = [(e.kind, e.joint) for e in policy.end_target(1, q_paper, q1, None)]
    assert kinds[0] == (EventKind.SWITCH_OFF, name)
    assert (EventKind.SWITCH_ON, "boom2") in kinds
    assert name not in policy.working_names


def test_a_joint_inside_its_working_range_keeps_working(boom, q_paper):
    policy, _, directions = _started(boom, q_paper)
    name = _locked_distal_joint(directions)
    policy.begin_target(1, q_paper)
    q1 = _past_threshold(boom, q_paper, name, directions[name], inside=2.0 * THRESHOLD)
    assert policy.end_target(1, q_paper, q1, None) == []
    assert name in policy.working_names


def test_alternatives_are_tried_kept_or_dropped_by_the_policy(boom, q_paper):
    policy, _, _ = _started(boom, q_paper)
    before = policy.working_names
    target = boom.tip_position(q_paper) + np.array([0.1, 0.0, 0.0])
    alternatives = list(policy.alternatives(1, q_paper, target))
    assert alternatives, "AWNI offers swaps when a target is out of reach"
    assert all(a.description.startswith("swap ") for a in alternatives)  # 4 of 4 work
    assert alternatives[0].description.endswith("for boom2")  # most distal alternate first
    policy.try_alternative(alternatives[0])
    assert policy.working_names != before and "boom2" in policy.working_names
    policy.try_alternative(alternatives[1])
    policy.drop_alternatives()
    assert policy.working_names == before  # back to where it was, not to the first try
    policy.try_alternative(alternatives[0])
    policy.keep_alternative()
    policy.drop_alternatives()  # nothing left to drop
    assert "boom2" in policy.working_names
