"""Checks every plan must pass, shared by the planner and property tests."""

from __future__ import annotations

import itertools

import numpy as np

from boomplan.metrics import MOTION_EPSILON
from boomplan.result import PlanResult


def assert_plan_invariants(
    result: PlanResult,
    tolerance: float = 1e-4,
    max_boom_moving=None,
    no_reversal: bool = False,
    move_starts=(),
) -> None:
    """Targets reached within ξ, limits kept, no NaN; optionally AWNI's rules.

    ``move_starts``: path point indices after which a new move starts (a polyline
    corner, ``corner_new_move``); no reversal is then checked per segment.
    """
    boom = result.boom
    q = result.q
    assert np.all(np.isfinite(q)) and np.all(np.isfinite(result.tip))
    assert np.all(q >= boom.lower - 1e-12) and np.all(q <= boom.upper + 1e-12)
    reached = result.path.points[: len(q)]
    tips = np.array([boom.tip_position(qk) for qk in q])  # recomputed, not trusted
    np.testing.assert_allclose(tips, result.tip, atol=1e-12)
    errors = np.linalg.norm(tips[1:] - reached[1:], axis=1)
    assert np.all(errors <= tolerance), f"max tip error {errors.max():.3g} m"
    if not result.ok:
        assert result.message and result.stopped_at == result.completed_steps + 1
    dq = np.diff(q, axis=0)
    if max_boom_moving is not None and len(dq):
        moving = (np.abs(dq[:, list(boom.boom_indices)]) > MOTION_EPSILON).sum(axis=1)
        assert moving.max() <= max_boom_moving, f"{moving.max()} boom joints moved at once"
    if no_reversal:
        bounds = [0, *sorted(c for c in move_starts if 0 < c < len(dq)), len(dq)]
        for a, b in itertools.pairwise(bounds):
            for i, name in enumerate(boom.joint_names):
                column = dq[a:b, i][np.abs(dq[a:b, i]) > MOTION_EPSILON]
                assert np.all(column > 0) or np.all(column < 0), (
                    f"joint {name} reverses within sub-trajectories {a + 1}-{b}"
                )
