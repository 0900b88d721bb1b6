"""The weights package: eq. (18) and Chan & Dubey's weights recomputed by hand, the shared
hold rule, and WLN as a QP a hair from a limit (issue 13, item 4)."""

from __future__ import annotations

from math import radians

import numpy as np
import pytest

import boomplan
from boomplan.errors import InvalidInputError
from boomplan.methods.paper import WorkingSetPolicy, method_settings
from boomplan.tolerances import MAX_WEIGHT_FACTOR, ON_BOUNDARY
from boomplan.weights import (
    adaptive_weights,
    boundary_towards,
    check_boom_weights,
    constant_weights,
    default_weights,
    hold_near_boundary,
    scaled_mass_matrix,
    wln_weights,
)


def test_default_weights_are_the_papers_for_six_sections_and_n_to_1_otherwise():
    assert default_weights(6) == (6.0, 5.0, 4.0, 3.0, 2.0, 1.0)
    assert default_weights(5) == (5.0, 4.0, 3.0, 2.0, 1.0)


def test_constant_weights_put_the_slew_at_the_first_boom_weight(boom):
    T = constant_weights(boom, default_weights(6))
    assert T[boom.slew_index] == 6.0
    np.testing.assert_array_equal(T[list(boom.boom_indices)], [6, 5, 4, 3, 2, 1])
    assert constant_weights(boom, default_weights(6), 2.5)[boom.slew_index] == 2.5


@pytest.mark.parametrize(
    ("weights", "message"),
    [([1, 2, 3], "6 positive numbers"), ([-1] * 6, "6 positive numbers"), ([np.nan] * 6, "finite")],
)
def test_one_validation_of_user_weights_for_every_method(boom, q_paper, weights, message):
    with pytest.raises(InvalidInputError, match=message):
        check_boom_weights(boom, weights)
    path = boomplan.line(boom.tip_position(q_paper), delta=[0.2, 0, 0], step=0.1)
    for method, extra in (("wni", {}), ("wln", {"proximal_weights": True})):
        with pytest.raises(InvalidInputError, match=message):
            boomplan.plan(boom, q_paper, path, method=method, weights=weights, **extra)


def test_eq18_by_hand():
    # T = 4, S = 4, 0.3 rad from the upper boundary, threshold 5 deg: W = 8 * (5 deg) / 0.3.
    w = adaptive_weights(
        np.array([4.0]),
        np.array([4.0]),
        np.array([1.7]),
        np.array([2.0]),
        np.array([2.0 - radians(5)]),
    )
    assert w[0] == pytest.approx(8.0 * radians(5) / 0.3, rel=1e-12)
    # At the threshold the factor is 1: W = T + S.
    at = adaptive_weights(
        np.array([3.0]),
        np.array([0.0]),
        np.array([0.5 + radians(4)]),
        np.array([0.5]),
        np.array([0.5 + radians(4)]),
    )
    assert at[0] == pytest.approx(3.0, rel=1e-12)


def test_eq18_through_the_awni_policy_at_a_few_poses(boom, q_paper):
    """begin_target's weights equal eq. (18) written out for each working boom joint."""
    threshold = radians(5)
    rng = np.random.default_rng(7)
    for _ in range(3):
        q = np.clip(
            q_paper + rng.normal(0, radians(3), boom.nq), boom.lower + 0.1, boom.upper - 0.1
        )
        policy = WorkingSetPolicy(boom, method_settings("awni"))
        target = boom.tip_position(q) + np.array([0.1, 0.0, 0.0])
        policy.start(q, target)
        policy.begin_target(1, q)
        T = dict(zip(boom.boom_joint_names, default_weights(6), strict=True))
        for name in policy.working_names:
            i = boom.index(name)
            if i == boom.slew_index:
                continue
            d = policy.state.direction[i]
            boundary = boom.upper[i] if d > 0 else boom.lower[i]
            if d == 0:  # direction unknown: the nearer limit
                boundary = (
                    boom.upper[i] if boom.upper[i] - q[i] <= q[i] - boom.lower[i] else boom.lower[i]
                )
            # S = T while ramping (k = 1 after activation at 0, ramp_steps = 3).
            expected = (T[name] + T[name]) * threshold / abs(boundary - q[i])
            assert policy.weights[i] == pytest.approx(expected, rel=1e-12), name
        for i in boom.boom_indices:  # non-working joints keep T_i
            if boom.joint_names[i] not in policy.working_names:
                assert policy.weights[i] == T[boom.joint_names[i]]


def _wln_by_hand(q, lower, upper):
    span = upper - lower
    return 1.0 + abs(span**2 * (2 * q - upper - lower) / (4 * (upper - q) ** 2 * (q - lower) ** 2))


def test_wln_weights_against_the_formula():
    lower, upper = np.array([0.2, -1.0, 0.0]), np.array([2.8, 1.0, 3.0])
    q = np.array([2.0, -0.3, 1.5])
    w = wln_weights(q, lower, upper, np.array([True, True, True]))
    for i in range(3):
        assert w[i] == pytest.approx(_wln_by_hand(q[i], lower[i], upper[i]), rel=1e-12)
    assert w[2] == 1.0  # mid-range: ∂H/∂θ = 0
    np.testing.assert_array_equal(wln_weights(q, lower, upper, np.array([False] * 3)), 1.0)


def test_the_hold_rule_is_shared_by_eq18_and_wln():
    # Within ON_BOUNDARY, both hold.
    aw = adaptive_weights(
        np.array([1.0]),
        np.array([0.0]),
        np.array([1.0 - ON_BOUNDARY / 2]),
        np.array([1.0]),
        np.array([1.0 - radians(5)]),
    )
    wl = wln_weights(
        np.array([1.0 - ON_BOUNDARY / 2]), np.array([-1.0]), np.array([1.0]), np.array([True])
    )
    assert aw[0] == np.inf and wl[0] == np.inf
    # A factor above MAX_WEIGHT_FACTOR is held too; one just below is kept.
    held = hold_near_boundary(
        np.array([MAX_WEIGHT_FACTOR * 1.01, MAX_WEIGHT_FACTOR * 0.99]), np.array([1.0, 1.0])
    )
    assert held[0] == np.inf and held[1] == MAX_WEIGHT_FACTOR * 0.99
    # A joint moving away from its boundary is never held.
    assert hold_near_boundary(np.array([np.inf]), np.array([0.0]), np.array([False]))[0] == np.inf
    away = wln_weights(np.array([1.0 - 1e-7]), np.array([-1.0]), np.array([1.0]), np.array([False]))
    assert away[0] == 1.0


def test_wln_holds_a_growing_joint_1e5_rad_from_its_limit_instead_of_weighting_it():
    lower, upper = np.array([0.0]), np.array([2.6])
    w = wln_weights(upper - 1e-5, lower, upper, np.array([True]))
    assert _wln_by_hand(2.6 - 1e-5, 0.0, 2.6) > 1e9  # what it would have been
    assert w[0] == np.inf


def test_scaled_mass_matrix_is_symmetric_with_unit_largest_diagonal(boom, q_paper):
    M = scaled_mass_matrix(boom, q_paper)
    np.testing.assert_allclose(M, M.T, atol=0)
    assert np.max(np.diag(M)) == 1.0
    full = boom.mass_matrix(q_paper)
    np.testing.assert_allclose(M * np.max(np.diag(full)), 0.5 * (full + full.T), rtol=1e-12)


# Poses found to fail before the shared hold rule (daqp-native "found no solution although
# a feasible step exists", issue 13 item 4): boom5 1e-6..1e-5 rad from its upper limit;
# along +X it moves on towards the limit at once, along −X in the second sub-trajectory.
@pytest.mark.parametrize(
    ("distance", "delta"),
    [(1e-6, (1, 0, 0)), (2e-6, (1, 0, 0)), (5e-6, (-1, 0, 0)), (1e-5, (-1, 0, 0))],
)
def test_wln_qp_plans_from_a_hair_before_a_limit(boom, q_paper, distance, delta):
    q = q_paper.copy()
    i = boom.index("boom5")
    q[i] = boom.upper[i] - distance
    path = boomplan.line(boom.tip_position(q), delta=list(delta), step=0.1)
    plan = boomplan.plan(boom, q, path, method="wln", formulation="qp", solver="daqp-native")
    assert plan.status == "completed", plan.message
    assert np.all(plan.q <= boom.upper + 1e-12) and np.all(plan.q >= boom.lower - 1e-12)
    # The joint did approach its limit (it is not a plan that just moved away).
    assert np.min(boom.upper[i] - plan.q[:, i]) < distance + 1e-12


def test_boundary_towards_is_the_limit_in_the_direction_of_motion_by_hand():
    """θ_boundary of eq. (18): the upper limit moving up, the lower moving down, and the
    nearer one while the direction is not known (limits ±1 rad, by hand)."""
    q = np.array([0.0, 0.0, 0.9, -0.9, 0.5, -0.5])
    direction = np.array([1, -1, 0, 0, -1, 1])
    expected = [1.0, -1.0, 1.0, -1.0, -1.0, 1.0]
    np.testing.assert_array_equal(boundary_towards(q, -1.0, 1.0, direction), expected)
    for qi, di, bi in zip(q, direction, expected, strict=True):  # the one-joint form
        assert boundary_towards(float(qi), -1.0, 1.0, int(di)) == bi
