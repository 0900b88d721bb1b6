"""The lean policy path (issue 14) gives the same numbers as the general code, to the bit.

The per-sub-trajectory eq. (18) in plain floats against the vectorised eq. (18), and
the fused box intersection of WorkingSetPolicy.build_problem against
compose_bounds over the policy's own limits, at every Newton iteration of real plans.
"""

from __future__ import annotations

import numpy as np
import pytest

import boomplan
from boomplan.limits import compose_bounds
from boomplan.methods.paper import WorkingSetPolicy
from boomplan.paper.cases import CASES
from boomplan.weights.adaptive import (
    adaptive_weight,
    adaptive_weights,
    boundary_towards,
    threshold_towards,
)


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and a.tobytes() == b.tobytes()


def test_scalar_eq18_is_the_vectorised_one_to_the_bit():
    rng = np.random.default_rng(1)
    n = 4000
    lower, upper = rng.uniform(-3.0, 0.0, n), rng.uniform(0.1, 3.0, n)
    # Angles across the range, and some within a hair of a limit (the hold rule's zone).
    q = rng.uniform(lower, upper)
    near = rng.random(n) < 0.3
    edge = np.where(rng.random(n) < 0.5, lower, upper)
    q[near] = edge[near] + rng.uniform(-1e-5, 1e-5, near.sum()) * np.sign(-edge[near])
    q = np.clip(q, lower, upper)
    direction = rng.integers(-1, 2, n)
    T, S = rng.uniform(1.0, 6.0, n), np.where(rng.random(n) < 0.5, 0.0, rng.uniform(0, 6, n))
    margin = np.radians(5.0)
    boundary = boundary_towards(q, lower, upper, direction)
    threshold = threshold_towards(q, lower, upper, direction, margin)
    expected = adaptive_weights(T, S, q, boundary, threshold)
    got = np.array(
        [
            adaptive_weight(T[i], S[i], q[i], lower[i], upper[i], int(direction[i]), margin)
            for i in range(n)
        ]
    )
    assert np.isinf(expected).any() and np.isfinite(expected).any()  # both branches ran
    assert _same_bits(got, expected)


@pytest.mark.parametrize("method", ["awni", "wni", "ni"])
def test_fused_bounds_are_compose_bounds_to_the_bit(method, monkeypatch):
    checked = []
    original = WorkingSetPolicy.build_problem

    def build_and_compare(self, q, jacobian, error):
        problem = original(self, q, jacobian, error)
        setup = self._setup
        lower, upper = compose_bounds(setup.limits, q, setup.q_start)
        assert _same_bits(problem.lower, lower) and _same_bits(problem.upper, upper)
        checked.append(bool(np.any(problem.lower == problem.upper)))
        return problem

    monkeypatch.setattr(WorkingSetPolicy, "build_problem", build_and_compare)
    boom = boomplan.paper_boom()
    case = CASES[3]
    result = boomplan.plan(boom, case.start(boom), case.path(boom), method=method)
    assert result.ok
    assert len(checked) >= case.path(boom).n_steps
    if method == "awni":
        assert any(checked)  # held joints (the mask) were exercised
