"""awni-smooth in the compiled kernel (NewtonKernel.reach_smooth) against the Python path.

awni-smooth's step problems (boomplan.methods.smooth.SmoothPolicy.build_problem) add to
AWNI's, from the second sub-trajectory on, a rate box and a dense smoothness term. The
kernel poses them per target and defers wherever the quick feasibility test does not
show the rate box feasible (Python's widening LP decides). The reference is the Python
path (BOOMPLAN_KERNEL=0): plans must agree to 1e-10 rad with the same statuses,
messages, events (task-scaling events included) and working sets. The tests count the
targets the kernel planned, so they never compare the Python path with itself.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

import boomplan
import boomplan.planning.planner as planner_module
from boomplan.methods.smooth import SmoothPolicy
from boomplan.paper.cases import CASES
from boomplan.paper.readings import SMOOTH_MOVES, limit_start_moves
from boomplan.paths import line
from boomplan.planning import kernel as kernel_module
from boomplan.planning.kernel_run import RUNS_ENV

if not kernel_module.kernel_available():
    if os.environ.get("CI"):
        pytest.fail("the compiled kernel boomplan._newton_kernel is not built", pytrace=False)
    pytest.skip("the compiled kernel is not built (or BOOMPLAN_KERNEL=0)", allow_module_level=True)

READINGS = [
    ("first-step", "direction"),
    ("first-step", "nearest"),
    ("pre-plan", "direction"),
    ("pre-plan", "nearest"),
]


@pytest.fixture
def kernel_targets(monkeypatch):
    """[kernel-planned, all] targets of awni-smooth plans with the kernel on (kernel_reach's
    answers; the reference plans, BOOMPLAN_KERNEL=0, are not counted)."""
    counts = [0, 0]
    original = planner_module.kernel_reach

    def counted(boom, policy, *args, **kwargs):
        answer = original(boom, policy, *args, **kwargs)
        if isinstance(policy, SmoothPolicy) and kernel_module.kernel_available():
            counts[1] += 1
            counts[0] += answer is not None
        return answer

    monkeypatch.setattr(planner_module, "kernel_reach", counted)
    return counts


def _plan(boom, q0, path, kernel: bool, **options) -> boomplan.PlanResult:
    with pytest.MonkeyPatch.context() as patch:
        if kernel:
            patch.delenv(kernel_module.KERNEL_ENV, raising=False)
            # The per-target kernel (kernel_reach); its runs: tests/test_kernel_smooth_runs.py.
            patch.setenv(RUNS_ENV, "0")
        else:
            patch.setenv(kernel_module.KERNEL_ENV, "0")
        return boomplan.plan(boom, q0, path, method="awni-smooth", formulation="qp", **options)


def _same_plan(fast: boomplan.PlanResult, reference: boomplan.PlanResult) -> None:
    assert fast.status == reference.status
    assert fast.message == reference.message
    assert fast.q.shape == reference.q.shape
    assert np.abs(fast.q - reference.q).max() <= 1e-10
    assert list(fast.events) == list(reference.events)
    assert [s.working for s in fast.steps] == [s.working for s in reference.steps]
    assert [s.solver_status for s in fast.steps] == [s.solver_status for s in reference.steps]


def _moves(boom):
    """Cases 3–6 and the two unseen moves of readings.SMOOTH_MOVES: (name, q0, path)."""
    out = [(f"case {c}", CASES[c].start(boom), CASES[c].path(boom)) for c in (3, 4, 5, 6)]
    for name, (case, move) in SMOOTH_MOVES.items():
        q0 = CASES[case].start(boom)
        out.append((name, q0, line(boom.tip_position(q0), move)))
    return out


@pytest.mark.parametrize("reading", READINGS, ids=["-".join(r) for r in READINGS])
def test_cases_and_unseen_moves_match_python(boom, kernel_targets, reading):
    for _, q0, path in _moves(boom):
        options = {"direction_rule": reading[0], "boundary_rule": reading[1]}
        fast = _plan(boom, q0, path, True, **options)
        reference = _plan(boom, q0, path, False, **options)
        _same_plan(fast, reference)
    planned, total = kernel_targets
    # The kernel planned them all here since _fits' second candidate (the rate box in its
    # own scale); before it, 80-97 % (the rest waited for the widening LP to find β < 1).
    assert total > 0 and planned >= 0.98 * total, (planned, total)


def test_limit_start_moves_match_python(boom, kernel_targets):
    moves = limit_start_moves(boom)[:10]
    for q0, path in moves:
        fast = _plan(boom, q0, path, True)
        reference = _plan(boom, q0, path, False)
        _same_plan(fast, reference)
    planned, total = kernel_targets
    assert planned > 0.85 * total, (planned, total)  # here 176 of 190


def test_task_scaling_targets_defer_to_python(boom, monkeypatch):
    """A rate box the quick test cannot show feasible is Python's: with a tiny acceleration
    limit every target from the second on needs the widening LP, and the kernel defers them
    all; the plan (its task_scaling events) is the Python path's."""
    q0 = CASES[3].start(boom)
    path = line(boom.tip_position(q0), (0.0, 0.0, 2.0))
    options = {"acceleration": 1e-4}
    deferred = []
    original = kernel_module._smooth_reach

    def counted(boom_, kernel_smooth, *args, **kwargs):
        answer = original(boom_, kernel_smooth, *args, **kwargs)
        smooth = kernel_smooth()
        if smooth is not None and smooth.rated:
            deferred.append(answer is None)
        return answer

    monkeypatch.setattr(kernel_module, "_smooth_reach", counted)
    fast = _plan(boom, q0, path, True, **options)
    reference = _plan(boom, q0, path, False, **options)
    _same_plan(fast, reference)
    scaling = [e for e in reference.events if e.kind == "task_scaling"]
    assert scaling, "the tiny rate bound should need widening"
    assert deferred and sum(deferred) >= len(scaling)


def test_a_patched_build_problem_keeps_the_python_path(boom, kernel_targets, monkeypatch):
    """A subclass hook patched on the class: kernel_smooth answers None, Python plans."""
    original = SmoothPolicy._smoothed
    calls = []

    def traced(self, *args, **kwargs):
        calls.append(1)
        return original(self, *args, **kwargs)

    monkeypatch.setattr(SmoothPolicy, "_smoothed", traced)
    q0 = CASES[4].start(boom)
    _plan(boom, q0, line(boom.tip_position(q0), (0.0, 0.0, 1.0)), True)
    assert kernel_targets[0] == 0 and kernel_targets[1] > 0
    assert calls


@pytest.mark.parametrize(
    "options",
    [{"physical_weights": "inertia"}, {"physical_weights": "gravity"}, {"smoothness": 0.0}],
    ids=["inertia-weights", "gravity-weights", "no-smoothness"],
)
def test_options_match_python(boom, kernel_targets, options):
    """physical_weights (in the weights the kernel is given) and ρ = 0 (the rate box
    without the dense term) are planned by the kernel, as the Python path plans them."""
    q0 = CASES[3].start(boom)
    path = CASES[3].path(boom)
    _same_plan(_plan(boom, q0, path, True, **options), _plan(boom, q0, path, False, **options))
    planned, total = kernel_targets
    # Inertia weights made the first candidate of _fits miss more often (the kernel
    # planned 78 of 101 targets before the second candidate, now 99).
    assert total > 0 and planned >= 0.9 * total, (planned, total)


def test_a_singular_free_set_is_no_fit_in_either(kernel_targets):
    """A fuzzed move of a generated 5-section boom (benchmarks' uniform sections) whose
    rate box at target 29 holds the slew at a bound, leaving pitch joints whose columns
    span one vertical plane: the quick test's near-singular solve found a step inside the
    box that missed e by 3e-4 m. Python's test (and the kernel's, which must agree) called
    that a fit, skipped the widening and stopped at target 29; the widening LP widens the
    box x1.04 there and the plan goes on to target 31 (the boom runs out of reach then)."""
    from boomplan.model.boom import load_boom_xml
    from boomplan.model.urdf_builder import boom_urdf, uniform_boom_sections
    from boomplan.result import EventKind

    boom = load_boom_xml(boom_urdf("g5", uniform_boom_sections(5, 50.0)))
    q0 = np.array([-0.8775784085211984, np.pi / 2, 3.2721562793165813, 0.08330026575385859,
                   0.0, 0.8584122803168645])  # fmt: skip
    move = [-3.4521685787350003, 2.136368720646076, -0.9711549845155574]
    path = line(boom.tip_position(q0), move)
    fast = _plan(boom, q0, path, True)
    reference = _plan(boom, q0, path, False)
    _same_plan(fast, reference)
    assert kernel_targets[0] >= 20  # the kernel planned most of it
    assert any(e.step == 29 and e.kind == EventKind.TASK_SCALING for e in reference.events)
    assert reference.completed_steps >= 30
