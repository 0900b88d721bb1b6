"""plan(..., callback=...): progress after every sub-trajectory, clean cancellation."""

from __future__ import annotations

import numpy as np
import pytest

import boomplan
from boomplan.errors import InvalidInputError
from boomplan.planning import planner
from boomplan.solvers.registry import make_step_solver


@pytest.fixture(scope="module")
def straight(boom, q_paper):
    path = boomplan.line(boom.tip_position(q_paper), delta=[0.8, 0, 0], step=0.1)
    return path, boomplan.plan(boom, q_paper, path, method="awni")


def test_the_callback_sees_every_sub_trajectory_and_the_partial_result(boom, q_paper, straight):
    path, full = straight
    seen = []

    def callback(progress, partial):
        seen.append(progress)
        assert partial.status == "in_progress" and not partial.ok
        np.testing.assert_array_equal(partial.q, full.q[: progress.k + 1])
        assert progress.step_time > 0 and progress.elapsed >= progress.step_time

    result = boomplan.plan(boom, q_paper, path, method="awni", callback=callback)
    assert result.ok
    assert [p.k for p in seen] == list(range(1, path.n_steps + 1))
    assert [p.distance for p in seen] == pytest.approx(path.distance[1:])
    assert seen[-1].fraction == 1.0 and seen[-1].length == pytest.approx(0.8)
    np.testing.assert_array_equal(result.q, full.q)  # the callback changes nothing


def test_returning_false_stops_cleanly_with_what_was_planned(boom, q_paper, straight):
    path, full = straight
    result = boomplan.plan(
        boom, q_paper, path, method="awni", callback=lambda progress, _: progress.k < 3
    )
    assert result.status == boomplan.PlanStatus.CANCELLED and not result.ok
    assert "sub-trajectory 3 of 8" in result.message and "callback" in result.message
    assert result.completed_steps == 3 and len(result.steps) == 3 and len(result.tip) == 4
    np.testing.assert_array_equal(result.q, full.q[:4])
    assert result.events[-1].kind == boomplan.EventKind.STOP


class _InterruptAt:
    """A step solver that raises KeyboardInterrupt (a Ctrl-C) at its n-th solve."""

    formulation = "qp"

    def __init__(self, n):
        self.inner = make_step_solver("qp")
        self.name = self.inner.name
        self.n, self.calls = n, 0

    def solve(self, problem):
        self.calls += 1
        if self.calls == self.n:
            raise KeyboardInterrupt
        return self.inner.solve(problem)


def test_a_keyboard_interrupt_inside_plan_returns_the_whole_sub_trajectories(
    boom, q_paper, straight
):
    path, full = straight
    per_step = full.steps[0].iterations
    solver = _InterruptAt(3 * per_step + 1)  # the first solve of sub-trajectory 4, or before
    result = boomplan.plan(boom, q_paper, path, method="awni", step_solver=solver)
    assert result.status == "cancelled"
    assert "KeyboardInterrupt" in result.message
    k = result.completed_steps + 1
    assert f"during sub-trajectory {k} of 8" in result.message
    assert 1 <= k <= 4
    np.testing.assert_array_equal(result.q, full.q[:k])
    assert len(result.steps) == k - 1 and len(result.tip) == k
    assert all(e.step <= k for e in result.events)


def test_a_callback_must_be_callable(boom, q_paper, straight):
    path, _ = straight
    with pytest.raises(InvalidInputError, match="callback must be callable"):
        boomplan.plan(boom, q_paper, path, callback=3)


def test_plan_target_plans_one_sub_trajectory_like_plan(boom, q_paper, straight):
    path, full = straight
    from boomplan.methods.registry import make_policy
    from boomplan.planning.planner import StepSolvers, plan_target

    policy = make_policy(boom, "awni")
    policy.start(q_paper, path.points[1])
    planned = plan_target(boom, policy, q_paper, path.points[1], 1, StepSolvers(make_step_solver()))
    assert planned.reached
    np.testing.assert_array_equal(planned.outcome.q, full.q[1])


def test_partial_results_are_read_only_views_that_stay_put(boom, q_paper):
    """The callback's partial q and tip are the rows so far, read-only (a callback cannot
    edit the plan), and keep their values as the plan grows past its first buffer (a
    200-step path: the row buffer is reallocated on the way); the final arrays are the
    plan's own, writable."""
    path = boomplan.line(boom.tip_position(q_paper), delta=[0.0, 0, -10.0], step=0.05)
    kept = []

    def callback(progress, partial):
        assert not partial.q.flags.writeable and not partial.tip.flags.writeable
        with pytest.raises(ValueError, match="read-only"):
            partial.q[0, 0] = 0.0
        kept.append((progress.k, partial.q, partial.q.copy(), partial.tip.copy()))

    result = boomplan.plan(boom, q_paper, path, method="awni", callback=callback)
    assert result.ok and path.n_steps == 200 and len(kept) == 200
    for k, view, q_then, tip_then in kept:
        assert view.tobytes() == q_then.tobytes()  # unchanged by the steps after k
        assert q_then.tobytes() == result.q[: k + 1].tobytes()
        assert tip_then.tobytes() == result.tip[: k + 1].tobytes()
    assert result.q.flags.writeable and result.tip.flags.writeable
    assert not np.shares_memory(result.q, kept[-1][1])


class _InterruptedRecords(planner._Records):
    """The plan's records, with a Ctrl-C arriving right after the ``at``-th commit of
    records (an append of one sub-trajectory or an extend by a kernel run's rows)."""

    def __init__(self, at):
        super().__init__()
        self.at, self.commits = at, 0

    def _commit(self):
        self.commits += 1
        if self.commits == self.at:
            raise KeyboardInterrupt

    def append(self, item):
        super().append(item)
        self._commit()

    def extend(self, items):
        super().extend(items)
        self._commit()


@pytest.mark.parametrize(("kernel", "at"), [("1", 1), ("1", 2), ("1", 3), ("0", 22), ("0", 40)])
def test_an_interrupt_right_after_a_commit_keeps_whole_sub_trajectories(monkeypatch, kernel, at):
    # Case 3 under AWNI's closed form saturates at most targets (events in the kernel
    # runs' quiet rows too). The records are the commit point: before, a Ctrl-C right
    # after them left q and tip a row short (plan_one) or the rows' saturation events
    # out of the plan's events (a kernel run's rows).
    from boomplan.paper.cases import CASES
    from boomplan.planning import kernel as kernel_module

    boom = boomplan.paper_boom()
    q0, path = CASES[3].start(boom), CASES[3].path(boom)
    monkeypatch.setenv(kernel_module.KERNEL_ENV, kernel)
    full = boomplan.plan(boom, q0, path, "awni", "closed-form")
    original = planner._PlanRun.__init__

    def init(self, *args, **kwargs):
        original(self, *args, **kwargs)
        self.records = _InterruptedRecords(at)

    monkeypatch.setattr(planner._PlanRun, "__init__", init)
    result = boomplan.plan(boom, q0, path, "awni", "closed-form")
    assert result.status == "cancelled" and "KeyboardInterrupt" in result.message
    n = len(result.steps)
    assert n >= 1 and len(result.q) == len(result.tip) == n + 1
    np.testing.assert_array_equal(result.q, full.q[: n + 1])
    assert result.events[:-1] == [e for e in full.events if e.step <= n]
    assert any(s.events for s in result.steps)  # some recorded events to lose
