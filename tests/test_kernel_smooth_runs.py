"""awni-smooth in the compiled kernel's runs of sub-trajectories (kernel_run.SmoothKernelRunner).

A run does in C++ what SmoothPolicy's hooks do between targets (AWNI's eq. (18) weights and
box, the rate box around the previous motion, λM(θ) by CRBA, the quiet end_target with the
ramp-down and stall rules, the carry-over of the motion) and hands the rest back. Two
references: the per-target kernel (BOOMPLAN_KERNEL_RUNS=0), whose Newton loops the runs
repeat in the same order, so plans must be the same to the bit; and the Python path
(BOOMPLAN_KERNEL=0), to 1e-10 rad with the same statuses, messages, events and working
sets. The tests count the sub-trajectories the runs planned, so they never compare a
path with itself.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

import boomplan
from boomplan.methods.smooth import SmoothPolicy
from boomplan.paper.cases import CASES
from boomplan.paper.readings import READINGS, SMOOTH_MOVES, limit_start_moves
from boomplan.paths import line, polyline
from boomplan.planning import kernel as kernel_module
from boomplan.planning import kernel_run

if not kernel_module.kernel_available() or not hasattr(kernel_module._native, "run_smooth"):
    if os.environ.get("CI"):
        pytest.fail("the compiled kernel with run_smooth is not built", pytrace=False)
    pytest.skip("the compiled kernel is not built (or BOOMPLAN_KERNEL=0)", allow_module_level=True)


@pytest.fixture
def run_rows(monkeypatch):
    """[sub-trajectories planned in awni-smooth runs, run calls]; ``last`` (an attribute of
    the answer) holds the rows of the last plan's runs (a pre-plan reading plans twice)."""
    counts = _Counts([0, 0])
    original = kernel_run.SmoothKernelRunner.run

    def counted(self, *args, **kwargs):
        run = original(self, *args, **kwargs)
        counts[0] += len(run.q)
        counts[1] += 1
        if self is not counts.runner:
            counts.runner, counts.last = self, 0
        counts.last += len(run.q)
        return run

    monkeypatch.setattr(kernel_run.SmoothKernelRunner, "run", counted)
    return counts


class _Counts(list):
    runner: object = None
    last: int = 0
    missed: int = 0


def _plan(boom, q0, path, mode: str, **options) -> boomplan.PlanResult:
    """mode: "runs" (the default), "per-target" (runs off) or "python" (kernel off)."""
    with pytest.MonkeyPatch.context() as patch:
        patch.delenv(kernel_module.KERNEL_ENV, raising=False)
        patch.delenv(kernel_run.RUNS_ENV, raising=False)
        if mode == "per-target":
            patch.setenv(kernel_run.RUNS_ENV, "0")
        elif mode == "python":
            patch.setenv(kernel_module.KERNEL_ENV, "0")
        return boomplan.plan(boom, q0, path, method="awni-smooth", formulation="qp", **options)


def _bitwise(runs: boomplan.PlanResult, per_target: boomplan.PlanResult) -> None:
    assert runs.status == per_target.status and runs.message == per_target.message
    assert np.array_equal(runs.q, per_target.q)
    assert list(runs.events) == list(per_target.events)
    for a, b in zip(runs.steps, per_target.steps, strict=True):
        assert (a.index, a.iterations, a.working, a.solver_status) == (
            b.index, b.iterations, b.working, b.solver_status,
        )  # fmt: skip
        assert np.array_equal(a.weights, b.weights) and a.residual == b.residual


def _close(runs: boomplan.PlanResult, python: boomplan.PlanResult) -> None:
    assert runs.status == python.status and runs.message == python.message
    assert runs.q.shape == python.q.shape
    assert np.abs(runs.q - python.q).max() <= 1e-10
    assert list(runs.events) == list(python.events)
    assert [s.working for s in runs.steps] == [s.working for s in python.steps]
    assert [s.solver_status for s in runs.steps] == [s.solver_status for s in python.steps]


def _check(boom, q0, path, counts=None, **options) -> int:
    """Compare the three modes; the number of sub-trajectories planned (with ``counts``,
    the run_rows fixture: those the runs did not plan)."""
    if counts is not None:
        counts.runner, counts.last = None, 0
    runs = _plan(boom, q0, path, "runs", **options)
    if counts is not None:
        counts.missed += len(runs.steps) - counts.last
    _bitwise(runs, _plan(boom, q0, path, "per-target", **options))
    _close(runs, _plan(boom, q0, path, "python", **options))
    return len(runs.steps)


def _moves(boom):
    out = [(CASES[c].start(boom), CASES[c].path(boom)) for c in (3, 4, 5, 6)]
    for case, move in SMOOTH_MOVES.values():
        q0 = CASES[case].start(boom)
        out.append((q0, line(boom.tip_position(q0), move)))
    return out


@pytest.mark.parametrize("reading", READINGS, ids=["-".join(r) for r in READINGS])
def test_cases_and_unseen_moves(boom, run_rows, reading):
    options = {"direction_rule": reading[0], "boundary_rule": reading[1]}
    total = sum(_check(boom, q0, path, run_rows, **options) for q0, path in _moves(boom))
    # Every Newton loop of these 525 sub-trajectories ran in a run (2026-12-16); the
    # threshold leaves room for a few deferrals.
    assert run_rows.missed <= 0.05 * total, (run_rows.missed, total)


def test_limit_start_moves(boom, run_rows):
    moves = limit_start_moves(boom)[:10]
    total = sum(_check(boom, q0, path, run_rows) for q0, path in moves)
    assert run_rows.missed <= 0.05 * total, (run_rows.missed, total)  # here 0 of 176


def test_smoothness_zero_and_a_path_with_corners(boom, run_rows):
    q0 = CASES[4].start(boom)
    tip = boom.tip_position(q0)
    offsets = np.array([[0.0, 0.0, 0.0], [-3.0, 0.0, 2.0], [-3.0, 0.0, 4.0], [1.0, 0.0, 4.0]])
    corners = polyline(tip + offsets)
    assert len([c for c in corners.corners if 0 < c < corners.n_steps]) == 2
    total = _check(boom, q0, corners, run_rows)
    total += _check(boom, q0, CASES[3].path(boom), run_rows, smoothness=0.0)
    assert run_rows.missed <= 0.05 * total, (run_rows.missed, total)  # here 2 of 197


@pytest.mark.parametrize("weights", ["inertia", "gravity"])
def test_physical_weights_plan_per_target(boom, run_rows, weights):
    """T_i and S_i change per sub-trajectory: no runs, the per-target kernel's plan."""
    q0 = CASES[3].start(boom)
    _check(boom, q0, line(boom.tip_position(q0), (-3.0, 0.0, 2.0)), physical_weights=weights)
    assert run_rows == [0, 0]


def test_a_patched_hook_falls_back_to_per_target(boom, run_rows, monkeypatch):
    original = SmoothPolicy.end_target
    calls = []

    def traced(self, *args, **kwargs):
        calls.append(1)
        return original(self, *args, **kwargs)

    monkeypatch.setattr(SmoothPolicy, "end_target", traced)
    q0 = CASES[5].start(boom)
    _check(boom, q0, CASES[5].path(boom))
    assert run_rows == [0, 0] and calls


def test_a_patched_parent_hook_falls_back(boom):
    from boomplan.methods.paper import WorkingSetPolicy

    policy = SmoothPolicy(boom, boomplan.methods.smooth.smooth_settings())
    assert policy.kernel_smooth_run() is not None
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(WorkingSetPolicy, "end_target", lambda *a, **k: [])
        assert policy.kernel_smooth_run() is None
    policy.begin_target = lambda *a: None  # type: ignore[method-assign]
    assert policy.kernel_smooth_run() is None


def test_the_kernels_crba_is_boom_mass_matrix(boom):
    """λM(θ) in a run comes from the kernel's CRBA: it must be BoomModel.mass_matrix, to the
    bit, at poses over the whole range of the joints (and symmetric)."""
    kernel = kernel_module.new_kernel(boom)
    rng = np.random.default_rng(7)
    for _ in range(50):
        q = rng.uniform(boom.lower, boom.upper)
        M = kernel_module._native.smooth_mass_matrix(kernel, q)
        assert np.array_equal(M, boom.mass_matrix(q))
        assert np.array_equal(M, M.T)


@pytest.mark.parametrize(("case", "acceleration"), [(3, 0.002), (4, 0.004)])
def test_rate_boxes_that_need_widening_go_back_to_python(boom, run_rows, case, acceleration):
    """Low acceleration limits: some rate boxes _fits cannot show feasible (here 23 and 2
    task_scaling events), so runs end deferred and Python's widening LP plans those
    targets from the state the run left (the carried-over motion and rate)."""
    q0, path = CASES[case].start(boom), CASES[case].path(boom)
    _check(boom, q0, path, run_rows, acceleration=acceleration)
    reference = _plan(boom, q0, path, "python", acceleration=acceleration)
    assert any(e.kind == "task_scaling" for e in reference.events)
    assert 0 < run_rows.last < len(reference.steps)
