"""NI, WNI and AWNI on the paper's cases and on random moves, in both formulations."""

from __future__ import annotations

import numpy as np
import pytest
from invariants import assert_plan_invariants

import boomplan
from boomplan.paper.cases import CASES

METHODS = [
    ("ni", "closed-form"),
    ("wni", "closed-form"),
    ("wni", "qp"),
    ("awni", "closed-form"),
    ("awni", "qp"),
]


@pytest.mark.parametrize("number", [3, 4, 5, 6])
@pytest.mark.parametrize(("method", "formulation"), METHODS)
def test_paper_cases_keep_the_invariants(boom, number, method, formulation):
    case = CASES[number]
    result = boomplan.plan(
        boom, case.start(boom), case.path(boom), method=method, formulation=formulation
    )
    awni = method == "awni"
    assert_plan_invariants(result, max_boom_moving=4 if awni else None, no_reversal=awni)
    assert result.ok, result.message
    assert result.completed_steps == 100
    if awni:
        # boom1, the heaviest section, is never needed on these moves (§5.3).
        assert np.all(result.q[:, 1] == result.q[0, 1])
        for record in result.steps:
            assert len([n for n in record.working if n != "slew"]) <= 4


@pytest.mark.parametrize("formulation", ["closed-form", "qp"])
def test_second_boom_plans_all_four_moves_with_every_method(boom5, formulation):
    q0 = boom5.q_from_degrees(slew=30, boom=[60, 130, 140, 140, 90])
    for move in ([10, 0, 0], [-10, 0, 0], [0, 0, 10], [0, 0, -10]):
        path = boomplan.line(boom5.tip_position(q0), move)
        for method in ("ni", "wni", "awni"):
            result = boomplan.plan(boom5, q0, path, method=method, formulation=formulation)
            assert result.ok, f"{method} {move}: {result.message}"
            awni = method == "awni"
            assert_plan_invariants(result, max_boom_moving=4 if awni else None, no_reversal=awni)


def random_reachable_moves(boom, count, seed):
    """Start poses inside the limits and straight 2 m moves whose end the boom can reach."""
    rng = np.random.default_rng(seed)
    margin = np.radians(15)
    moves = []
    while len(moves) < count:
        q0 = rng.uniform(boom.lower + margin, boom.upper - margin)
        q0[0] = rng.uniform(-np.pi, np.pi)
        q_end = np.clip(q0 + rng.normal(size=boom.nq) * 0.05, boom.lower, boom.upper)
        delta = boom.tip_position(q_end) - boom.tip_position(q0)
        if np.linalg.norm(delta) < 0.5:
            continue
        delta *= 2.0 / np.linalg.norm(delta)
        moves.append((q0, delta))
    return moves


@pytest.mark.parametrize(("method", "formulation"), METHODS)
def test_random_moves_keep_the_invariants(boom, method, formulation):
    completed = 0
    for q0, delta in random_reachable_moves(boom, 8, seed=21):
        path = boomplan.line(boom.tip_position(q0), delta)
        result = boomplan.plan(boom, q0, path, method=method, formulation=formulation)
        awni = method == "awni"
        assert_plan_invariants(result, max_boom_moving=4 if awni else None, no_reversal=awni)
        completed += result.ok
    assert completed >= 4  # most random 2 m moves are feasible


def test_plan_records_explain_the_motion(boom):
    case = CASES[3]
    result = boomplan.plan(boom, case.start(boom), case.path(boom), method="awni")
    assert len(result.steps) == 100
    first = result.steps[0]
    assert first.working == ("slew", "boom3", "boom4", "boom5", "boom6")
    assert first.iterations >= 1 and first.residual <= 1e-4
    assert first.weights.shape == (7,) and np.all(first.weights > 0)
    kinds = {e.kind for e in result.events}
    assert boomplan.EventKind.DIRECTION_LOCK in kinds
    summary = result.summary()
    assert summary["status"] == "completed" and summary["completed_steps"] == 100


def test_unreachable_target_stops_with_status_and_keeps_the_plan(boom, q_paper):
    # 40 m further out than the tip is: beyond the 59.3 m reach.
    path = boomplan.line(boom.tip_position(q_paper), [40.0, 0, 0])
    for method in ("ni", "wni", "awni"):
        result = boomplan.plan(boom, q_paper, path, method=method)
        assert not result.ok
        assert result.status in (
            boomplan.PlanStatus.INFEASIBLE,
            boomplan.PlanStatus.SINGULAR,
            boomplan.PlanStatus.NOT_CONVERGED,
        )
        assert 0 < result.completed_steps < result.n_targets
        assert f"sub-trajectory {result.stopped_at} of 400" in result.message
        assert_plan_invariants(result, no_reversal=method == "awni")


def test_plan_input_errors(boom, q_paper):
    path = boomplan.line(boom.tip_position(q_paper), [1.0, 0, 0])
    bad = [
        dict(q0=q_paper[:3]),
        dict(q0=np.full(7, np.nan)),
        dict(method="rrt"),
        dict(formulation="magic"),
        dict(tolerance=0.0),
        dict(tolerance=-1.0),
        dict(max_iterations=0),
        dict(threshold=-0.1),
        dict(weights=[1, 2, 3]),
        dict(q0=q_paper + 0.5),
    ]
    for kwargs in bad:
        args = dict(q0=q_paper, method="awni", formulation="qp") | kwargs
        q0 = args.pop("q0")
        with pytest.raises(boomplan.BoomplanError):
            boomplan.plan(boom, q0, path, **args)
    with pytest.raises(boomplan.SolverUnavailableError, match="pip install"):
        boomplan.plan(boom, q_paper, path, solver="clarabel")
    with pytest.raises(boomplan.InvalidInputError, match="starts"):
        boomplan.plan(boom, q_paper, boomplan.line([0, 0, 0], [1, 0, 0]))


def test_plans_are_deterministic(boom):
    case = CASES[5]
    a = boomplan.plan(boom, case.start(boom), case.path(boom), method="awni")
    b = boomplan.plan(boom, case.start(boom), case.path(boom), method="awni")
    assert np.array_equal(a.q, b.q)


def test_records_of_kernel_runs_are_columns_until_read(monkeypatch, caplog):
    """A plan whose kernel runs planned most targets keeps those records as columns
    (building ~100 SubTrajectory objects cost a tenth of the plan) and builds them when
    ``steps`` is first read: the same records as the Python path's, in order, with
    Python ints and floats, and the run's rows and the Python path's targets in between
    (case 3's AWNI-QP switches working sets: both kinds of record). Logging the plan
    (INFO) does not build them either."""
    import logging

    from boomplan.paper.cases import CASES
    from boomplan.planning import kernel as kernel_module
    from boomplan.result import SubTrajectory

    if not kernel_module.kernel_available():
        pytest.skip("the compiled kernel is not built")
    boom = boomplan.paper_boom()
    q0, path = CASES[3].start(boom), CASES[3].path(boom)
    caplog.set_level(logging.INFO, logger="boomplan")
    fast = boomplan.plan(boom, q0, path, "awni", "qp")
    assert "steps" not in vars(fast)  # columns, not objects
    assert "completed after 100 of 100" in caplog.text
    iterations, residuals = fast.iterations, fast.residuals  # read from the columns
    monkeypatch.setenv(kernel_module.KERNEL_ENV, "0")
    reference = boomplan.plan(boom, q0, path, "awni", "qp")
    assert "steps" in vars(reference)  # the Python path's records are objects already
    steps = fast.steps
    assert len(steps) == len(reference.steps) == path.n_steps
    for k, (mine, theirs) in enumerate(zip(steps, reference.steps, strict=True), start=1):
        assert isinstance(mine, SubTrajectory)
        assert mine.index == theirs.index == k and type(mine.index) is int
        assert type(mine.iterations) is int and mine.iterations == theirs.iterations
        assert type(mine.residual) is float
        np.testing.assert_array_equal(mine.target, path.points[k])
        assert mine.working == theirs.working
        np.testing.assert_allclose(mine.weights, theirs.weights, rtol=1e-12)
        assert mine.solver_status == theirs.solver_status
        assert mine.events == theirs.events
    np.testing.assert_array_equal(iterations, [s.iterations for s in steps])
    np.testing.assert_array_equal(residuals, [s.residual for s in steps])
    np.testing.assert_allclose(residuals, reference.residuals, rtol=1e-6, atol=1e-12)
    # A completed plan's events: the start's (step 0), then each record's, in order.
    assert fast.ok
    assert [e for s in steps for e in s.events] == [e for e in fast.events if e.step >= 1]


def test_assigned_steps_are_the_records(boom):
    """``steps`` assigned to a plan whose records are still columns (unpickled, or planned
    by the kernel's runs) replaces them: iterations and residuals read the new list, as
    they do for any plan, not the columns left behind."""
    import pickle

    from boomplan.paper.cases import CASES

    case = CASES[3]
    plan = pickle.loads(pickle.dumps(boomplan.plan(boom, case.start(boom), case.path(boom))))
    assert plan.iterations.shape == (100,)  # read from the columns
    kept = plan.steps[:3]
    plan = pickle.loads(pickle.dumps(plan))
    plan.steps = kept  # not read first
    assert plan.iterations.tolist() == [s.iterations for s in kept]
    assert plan.residuals.tolist() == [s.residual for s in kept]
    assert len(pickle.loads(pickle.dumps(plan)).steps) == 3
