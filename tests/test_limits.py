"""The limits package: each rule's box bounds by hand, and their composition."""

from __future__ import annotations

import numpy as np
import pytest

from boomplan.errors import InvalidInputError
from boomplan.limits import (
    DirectionLimit,
    JointRoomLimit,
    StepLimit,
    WorkingMaskLimit,
    compose_bounds,
)

LOWER = np.array([-1.0, 0.0, 0.5])
UPPER = np.array([1.0, 2.0, 3.0])


def test_joint_room_is_the_distance_to_each_limit():
    q = np.array([0.25, 1.5, 0.5])
    box = JointRoomLimit(LOWER, UPPER).bounds(q, q)
    np.testing.assert_array_equal(box.lower, [-1.25, -1.5, 0.0])
    np.testing.assert_array_equal(box.upper, [0.75, 0.5, 2.5])


def test_joint_room_holds_a_joint_a_hair_outside_its_limit():
    q = np.array([1.0 + 1e-10, 1.0, 0.5 - 1e-10])
    box = JointRoomLimit(LOWER, UPPER).bounds(q, q)
    assert box.upper[0] == 0.0 and box.lower[2] == 0.0  # no push back: held
    assert box.lower[0] < 0.0 and box.upper[2] > 0.0


def test_direction_bounds_the_net_motion_of_the_sub_trajectory():
    q_start = np.array([0.0, 1.0, 1.0])
    q = np.array([0.1, 0.9, 1.2])  # joint 0 moved forward 0.1, joint 1 back 0.1
    box = DirectionLimit(np.array([1, -1, 0])).bounds(q, q_start)
    # Forward only: may come back 0.1 to where it started, not further; no upper bound.
    assert box.lower[0] == pytest.approx(-0.1) and box.upper[0] == np.inf
    # Backward only: may go forward 0.1 back to the start.
    assert box.upper[1] == pytest.approx(0.1) and box.lower[1] == -np.inf
    assert box.lower[2] == -np.inf and box.upper[2] == np.inf  # free
    # At the start itself the locked side is closed.
    at_start = DirectionLimit(np.array([1, -1, 0])).bounds(q_start, q_start)
    assert at_start.lower[0] == 0.0 and at_start.upper[1] == 0.0


def test_direction_limit_copies_the_directions():
    direction = np.array([1, 0, 0])
    limit = DirectionLimit(direction)
    direction[1] = -1  # a later lock must not change this sub-trajectory's bounds
    box = limit.bounds(np.zeros(3), np.zeros(3))
    assert box.upper[1] == np.inf


def test_working_mask_holds_exactly_the_masked_joints():
    box = WorkingMaskLimit(np.array([True, False, True])).bounds(np.zeros(3), np.zeros(3))
    np.testing.assert_array_equal(box.lower, [0.0, -np.inf, 0.0])
    np.testing.assert_array_equal(box.upper, [0.0, np.inf, 0.0])


def test_step_limit_by_hand_and_per_joint():
    names = ("a", "b", "c")
    q_start = np.zeros(3)
    q = np.array([0.05, -0.1, 0.0])
    box = StepLimit(0.1, names).bounds(q, q_start)
    np.testing.assert_allclose(box.lower, [-0.15, 0.0, -0.1])
    np.testing.assert_allclose(box.upper, [0.05, 0.2, 0.1])
    per_joint = StepLimit((0.1, 0.2, 0.3), names).bounds(q_start, q_start)
    np.testing.assert_allclose(per_joint.upper, [0.1, 0.2, 0.3])


@pytest.mark.parametrize("bad", [0.0, -1.0, np.nan, (0.1, 0.2)])
def test_step_limit_refuses_bad_values_naming_the_joints(bad):
    with pytest.raises(InvalidInputError, match=r"step_limit.*a, b, c"):
        StepLimit(bad, ("a", "b", "c"))


def test_composition_is_the_intersection_and_always_contains_zero():
    rng = np.random.default_rng(3)
    for _ in range(50):
        q_start = rng.uniform(LOWER, UPPER)
        q = np.clip(q_start + rng.normal(0, 0.2, 3), LOWER, UPPER)
        limits = [
            JointRoomLimit(LOWER, UPPER),
            DirectionLimit(rng.integers(-1, 2, 3)),
            StepLimit(0.3, ("a", "b", "c")),
            WorkingMaskLimit(rng.random(3) < 0.3),
        ]
        box = compose_bounds(limits, q, q_start)
        boxes = [limit.bounds(q, q_start) for limit in limits]
        np.testing.assert_array_equal(box.lower, np.max([b.lower for b in boxes], axis=0))
        np.testing.assert_array_equal(box.upper, np.min([b.upper for b in boxes], axis=0))
        assert np.all(box.lower <= 0.0) and np.all(box.upper >= 0.0)


def test_no_limit_leaves_the_step_unbounded():
    box = compose_bounds([], np.zeros(2), np.zeros(2))
    assert np.all(box.lower == -np.inf) and np.all(box.upper == np.inf)
