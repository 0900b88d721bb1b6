"""The compiled kernel's closed form with the saturation rule of §4.2, against the Python path.

``ClosedFormSolver("wln").solve`` holds a joint whose step would leave its box at the
bound and solves again for the others (Liu et al. 2023, §4.2); the kernel's closed-form
mode does the same pass by pass, so a saturating target no longer goes back to Python.
The reference is the Python path (``BOOMPLAN_KERNEL=0``): the same joint trajectories
to 1e-10 rad, statuses, messages, every event (saturation events included: the joints
held at a bound at each sub-trajectory), working sets and iteration counts. Each test
also checks that the kernel planned the saturating targets (the Python Newton loop ran
for almost none), so it never compares the Python path with itself; before the rule was
in the kernel, AWNI's closed form on case 3 sent 78 of its 100 targets to Python.
"""

from __future__ import annotations

import os
import re
from collections import defaultdict

import numpy as np
import pytest

import boomplan
import boomplan.planning.planner as planner_module
from boomplan.paper.cases import CASES
from boomplan.paper.readings import limit_start_moves
from boomplan.planning import kernel as kernel_module
from boomplan.result import EventKind

if not kernel_module.kernel_available(closed_form=True):
    if os.environ.get("CI"):
        pytest.fail("the compiled kernel boomplan._newton_kernel is not built", pytrace=False)
    pytest.skip("the compiled kernel is not built (or BOOMPLAN_KERNEL)", allow_module_level=True)


@pytest.fixture
def python_loops(monkeypatch):
    """The targets the Python Newton loop runs (the kernel's deferrals), in order."""
    calls = []
    original = planner_module.reach_target

    def counted(*args, **kwargs):
        calls.append(args[2] if len(args) > 2 else kwargs.get("target"))
        return original(*args, **kwargs)

    monkeypatch.setattr(planner_module, "reach_target", counted)
    return calls


def _plan(boom, q0, path, method, kernel, **options):
    with pytest.MonkeyPatch.context() as patch:
        if kernel:
            patch.delenv(kernel_module.KERNEL_ENV, raising=False)
        else:
            patch.setenv(kernel_module.KERNEL_ENV, "0")
        return boomplan.plan(boom, q0, path, method, "closed-form", **options)


def _saturation(result: boomplan.PlanResult) -> dict[int, set[str]]:
    """Sub-trajectory k → the joints its closed-form steps held at a bound."""
    held: dict[int, set[str]] = defaultdict(set)
    for event in result.events:
        if event.kind == EventKind.SATURATION:
            held[event.step].add(event.joint)
    return dict(held)


def _noise_free(text: str) -> str:
    """``text`` with condition numbers beyond 1/ε (a Jacobian singular to working
    precision, whose computed condition number is rounding noise) written as one word."""
    return _SINGULAR.sub("condition number (singular)", text)


_SINGULAR = re.compile(r"condition number \d(\.\d+)?e\+(1[6-9]|[2-9]\d|\d{3})")


def _same_plan(fast: boomplan.PlanResult, reference: boomplan.PlanResult) -> None:
    assert fast.status == reference.status
    assert fast.q.shape == reference.q.shape
    assert np.abs(fast.q - reference.q).max() <= 1e-10
    assert np.abs(fast.tip - reference.tip).max() <= 1e-10
    assert _noise_free(fast.message) == _noise_free(reference.message)
    assert [(e.step, e.kind, e.joint, _noise_free(e.detail)) for e in fast.events] == [
        (e.step, e.kind, e.joint, _noise_free(e.detail)) for e in reference.events
    ]
    assert _saturation(fast) == _saturation(reference)
    assert [len(s.events) for s in fast.steps] == [len(s.events) for s in reference.steps]
    assert [s.working for s in fast.steps] == [s.working for s in reference.steps]
    assert [s.iterations for s in fast.steps] == [s.iterations for s in reference.steps]
    assert [s.solver_status for s in fast.steps] == [s.solver_status for s in reference.steps]


def _compare(boom, q0, path, method, python_loops, **options):
    """(kernel plan, Python targets of the kernel plan) after checking it equals the reference."""
    python_loops.clear()
    fast = _plan(boom, q0, path, method, True, **options)
    deferred = len(python_loops)
    reference = _plan(boom, q0, path, method, False, **options)
    _same_plan(fast, reference)
    return fast, deferred


_AWNI_SWITCH = {"threshold_rule": "switch", "threshold": np.radians(8)}


@pytest.mark.parametrize("number", [3, 4, 5, 6])
@pytest.mark.parametrize(
    ("method", "options"), [("awni", {}), ("awni", _AWNI_SWITCH), ("wni", {})], ids=str
)
def test_paper_cases_equal_the_python_path(number, method, options, python_loops):
    boom = boomplan.paper_boom()
    case = CASES[number]
    q0, path = case.start(boom), case.path(boom)
    _, deferred = _compare(boom, q0, path, method, python_loops, **options)
    # The kernel planned (nearly) every target, saturating ones included.
    assert deferred <= 0.05 * path.n_steps


def test_case_3_saturates_in_the_kernel(python_loops):
    # AWNI's locked directions saturate at most targets of case 3 (78 of 100 went to
    # Python while the kernel deferred every saturating step): now none does.
    boom = boomplan.paper_boom()
    case = CASES[3]
    q0, path = case.start(boom), case.path(boom)
    fast, deferred = _compare(boom, q0, path, "awni", python_loops)
    saturated = _saturation(fast)
    assert len(saturated) >= 0.5 * path.n_steps  # the rule was exercised
    assert deferred <= 2


def test_per_target_kernel_saturates_as_the_runs(python_loops, monkeypatch):
    # The single-target kernel (the runs off) returns the same saturated joints.
    from boomplan.planning.kernel_run import RUNS_ENV

    boom = boomplan.paper_boom()
    case = CASES[6]
    q0, path = case.start(boom), case.path(boom)
    in_runs = _plan(boom, q0, path, "awni", True)
    monkeypatch.setenv(RUNS_ENV, "0")
    python_loops.clear()
    fast, deferred = _compare(boom, q0, path, "awni", python_loops)
    assert deferred <= 0.05 * path.n_steps
    assert fast.events == in_runs.events and _saturation(fast)
    assert fast.q.tobytes() == in_runs.q.tobytes()


@pytest.mark.parametrize(
    "reading", [("first-step", "direction"), ("pre-plan", "direction"), ("first-step", "nearest")]
)
def test_seeded_starts_on_limits_equal_the_python_path(reading, python_loops):
    # The reproduction's limit-start moves (issue 11): random poses, some joints on a
    # limit, 2 m lines in random directions; some are out of reach and stop (their last
    # target goes to Python, which says why, and so do the working-set alternatives).
    boom = boomplan.paper_boom()
    moves = limit_start_moves(boom)[:12]
    deferred = total = saturating = 0
    for q0, path in moves:
        fast, python = _compare(
            boom, q0, path, "awni", python_loops,
            direction_rule=reading[0], boundary_rule=reading[1],
        )  # fmt: skip
        saturating += len(_saturation(fast))
        if fast.status == "completed":
            deferred += python
            total += path.n_steps
    assert saturating > 0 and total > 0
    assert deferred <= 0.1 * total


class _SevenItems:
    """A kernel workspace answering as an extension built before the saturation rule:
    ``reach`` and ``run`` without their last item (the saturated joints)."""

    calls = 0

    def __init__(self, kernel):
        self._kernel = kernel

    def reach(self, *args):
        _SevenItems.calls += 1
        return self._kernel.reach(*args)[:7]

    def run(self, *args):
        _SevenItems.calls += 1
        return self._kernel.run(*args)[:7]


@pytest.mark.parametrize("runs", ["1", "0"])
def test_an_extension_without_saturated_joints_still_plans(monkeypatch, runs):
    # Case 5 under WNI saturates nowhere: the older answers give the same plan.
    from boomplan.planning import kernel_run
    from boomplan.planning.kernel_run import RUNS_ENV

    monkeypatch.setenv(RUNS_ENV, runs)
    boom = boomplan.paper_boom()
    case = CASES[5]
    q0, path = case.start(boom), case.path(boom)
    new = _plan(boom, q0, path, "wni", True)
    assert not _saturation(new)
    original = kernel_module.kernel_workspace

    def older(solver, boom):
        kernel, mode = original(solver, boom)
        return (None if kernel is None else _SevenItems(kernel)), mode

    monkeypatch.setattr(kernel_module, "kernel_workspace", older)
    monkeypatch.setattr(kernel_run, "kernel_workspace", older)
    _SevenItems.calls = 0
    old = _plan(boom, q0, path, "wni", True)
    assert _SevenItems.calls > 0  # the older answers were used
    assert old.q.tobytes() == new.q.tobytes() and old.events == new.events
