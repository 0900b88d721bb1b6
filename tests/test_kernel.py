"""The compiled Newton kernel (boomplan.planning.kernel) against the Python reference path.

The kernel runs whole Newton loops in C++ (Pinocchio's C++ kinematics, vendored
DAQP); the Python path (``DAQPBackend(kernel=False)``, or BOOMPLAN_KERNEL=0) is
the reference. Plans must be the same: joint trajectories to 1e-10 rad, the same
statuses, events and iteration counts. Kinematics are compared with Pinocchio's
Python bindings. The tests check that the kernel did run (a plan with the kernel
calls the Python Newton loop for almost no target), so they never compare the
Python path with itself.
"""

from __future__ import annotations

import importlib.metadata
import os
import threading
from pathlib import Path

import numpy as np
import pytest

import boomplan
import boomplan.planning.planner as planner_module
from boomplan.paper.cases import CASES
from boomplan.planning import kernel as kernel_module
from boomplan.solvers.persistent import DAQPBackend

if not kernel_module.kernel_available():
    # CI builds the package (`pip install .`): there a missing kernel is a failure.
    if os.environ.get("CI"):
        pytest.fail("the compiled kernel boomplan._newton_kernel is not built", pytrace=False)
    pytest.skip("the compiled kernel is not built (or BOOMPLAN_KERNEL=0)", allow_module_level=True)


@pytest.fixture
def python_loops(monkeypatch):
    """Counts the targets the Python Newton loop runs (the kernel's deferrals)."""
    calls = []
    original = planner_module.reach_target

    def counted(*args, **kwargs):
        calls.append(args[3] if len(args) > 3 else kwargs.get("target"))
        return original(*args, **kwargs)

    monkeypatch.setattr(planner_module, "reach_target", counted)
    return calls


def _same_plan(fast: boomplan.PlanResult, reference: boomplan.PlanResult) -> None:
    assert fast.status == reference.status
    assert fast.message == reference.message
    assert fast.q.shape == reference.q.shape
    assert np.abs(fast.q - reference.q).max() <= 1e-10
    assert np.abs(fast.tip - reference.tip).max() <= 1e-10
    assert [e for e in fast.events] == [e for e in reference.events]
    assert [s.iterations for s in fast.steps] == [s.iterations for s in reference.steps]
    assert [s.working for s in fast.steps] == [s.working for s in reference.steps]
    assert [s.solver_status for s in fast.steps] == [s.solver_status for s in reference.steps]


def _fast(boom, q0, path, method="awni", formulation="qp"):
    """The plan with the kernel on (the default, for the QP step and the closed form)."""
    with pytest.MonkeyPatch.context() as patch:
        patch.delenv(kernel_module.KERNEL_ENV, raising=False)
        return boomplan.plan(boom, q0, path, method, formulation)


def _reference(boom, q0, path, method="awni", formulation="qp"):
    if formulation == "qp":
        return boomplan.plan(boom, q0, path, method, step_solver=DAQPBackend(kernel=False))
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv(kernel_module.KERNEL_ENV, "0")
        return boomplan.plan(boom, q0, path, method, formulation, "wln")


@pytest.mark.parametrize(
    ("number", "method", "formulation"),
    [(3, "awni", "qp"), (4, "awni", "qp"), (5, "awni", "qp"), (6, "awni", "qp")]
    + [(n, "wni", "closed-form") for n in (3, 4, 5, 6)],
)
def test_paper_cases_equal_the_python_path(number, method, formulation, python_loops):
    boom = boomplan.paper_boom()
    case = CASES[number]
    q0, path = case.start(boom), case.path(boom)
    fast = _fast(boom, q0, path, method, formulation)
    kernel_targets = path.n_steps - len(python_loops)
    reference = _reference(boom, q0, path, method, formulation)
    _same_plan(fast, reference)
    assert fast.status == "completed"
    # The kernel planned (nearly) every target: the comparison is not Python vs Python.
    assert kernel_targets >= 0.9 * path.n_steps


def test_unseen_moves_and_methods_equal_the_python_path(python_loops):
    boom6 = boomplan.paper_boom()
    q6 = boom6.q_from_degrees(slew=20, boom=[60, 150, 160, 150, 140, 100])
    path6 = boomplan.line(boom6.tip_position(q6), [-3, 2, 2])
    boom5 = boomplan.second_boom()
    q5 = boom5.q_from_degrees_vector([30, 60, 130, 140, 140, 90])
    path5 = boomplan.line(boom5.tip_position(q5), [5, 0, -2])
    for boom, q0, path, method, formulation in (
        (boom6, q6, path6, "awni", "qp"),
        (boom6, q6, path6, "wni", "qp"),
        (boom6, q6, path6, "wni", "closed-form"),
        (boom5, q5, path5, "awni", "qp"),
        (boom5, q5, path5, "ni", "qp"),
        (boom5, q5, path5, "wni", "closed-form"),
    ):
        python_loops.clear()
        fast = _fast(boom, q0, path, method, formulation)
        assert len(python_loops) < path.n_steps  # the kernel ran
        _same_plan(fast, _reference(boom, q0, path, method, formulation))


def test_a_plan_that_stops_ends_as_the_python_path_does(python_loops):
    # Far beyond reach: the kernel defers at the last targets, the Python path says why.
    boom = boomplan.paper_boom()
    q0 = boom.q_from_degrees(slew=0, boom=[75, 140, 150, 150, 130, 90])
    path = boomplan.line(boom.tip_position(q0), [40.0, 0, 0], step=0.5)
    fast = boomplan.plan(boom, q0, path, "awni")
    assert fast.status != "completed"
    assert len(python_loops) >= 1  # the stopping target went to the reference
    _same_plan(fast, _reference(boom, q0, path))


def test_kernel_kinematics_equal_pinocchio_python():
    rng = np.random.default_rng(7)
    for boom in (boomplan.paper_boom(), boomplan.second_boom()):
        kernel = kernel_module.new_kernel(boom)
        assert kernel is not None
        for _ in range(50):
            q = rng.uniform(boom.lower, boom.upper)
            tip, J = kernel.tip_kinematics(q)
            tip_py, J_py = boom.tip_kinematics(q)
            np.testing.assert_allclose(tip, tip_py, rtol=0, atol=1e-12)
            np.testing.assert_allclose(J, J_py, rtol=0, atol=1e-12)


def test_other_robots_kinematics_equal_pinocchio_python():
    # A UR5 (example-robot-data): joints about other axes than the booms' y.
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("example-robot-data is not installed")
    robots = Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots")))
    boom = boomplan.load_boom(robots / "ur_description/urdf/ur5_robot.urdf", tip="tool0", slew=None)
    kernel = kernel_module.new_kernel(boom)
    assert kernel is not None  # revolute joints only: the kernel takes it
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = rng.uniform(np.maximum(boom.lower, -3), np.minimum(boom.upper, 3))
        tip, J = kernel.tip_kinematics(q)
        tip_py, J_py = boom.tip_kinematics(q)
        np.testing.assert_allclose(tip, tip_py, rtol=0, atol=1e-12)
        np.testing.assert_allclose(J, J_py, rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    ("setting", "closed_form_kernel", "qp_kernel"),
    [
        (None, True, True),
        ("1", True, True),
        ("all", True, True),
        ("qp", False, True),
        ("0", False, False),
        ("off", False, False),
    ],
)
def test_the_switch_sets_which_steps_run_in_the_kernel(
    monkeypatch, python_loops, setting, closed_form_kernel, qp_kernel
):
    # The closed form's kernel is on by default; "qp" keeps the QP step's only.
    if setting is None:
        monkeypatch.delenv(kernel_module.KERNEL_ENV, raising=False)
    else:
        monkeypatch.setenv(kernel_module.KERNEL_ENV, setting)
    boom = boomplan.paper_boom()
    q0 = CASES[3].start(boom)
    path = boomplan.line(boom.tip_position(q0), [2.0, 0, 0])
    for formulation, in_kernel in (("closed-form", closed_form_kernel), ("qp", qp_kernel)):
        python_loops.clear()
        assert boomplan.plan(boom, q0, path, "wni", formulation).ok
        if in_kernel:
            assert len(python_loops) < path.n_steps, formulation
        else:
            assert len(python_loops) == path.n_steps, formulation


def test_environment_switch_turns_the_kernel_off(monkeypatch, python_loops):
    boom = boomplan.paper_boom()
    case = CASES[3]
    q0 = case.start(boom)
    path = boomplan.line(boom.tip_position(q0), [2.0, 0, 0])
    monkeypatch.setenv(kernel_module.KERNEL_ENV, "0")
    plan = boomplan.plan(boom, q0, path, "awni")
    assert plan.ok and len(python_loops) == path.n_steps


def test_threads_sharing_a_boom_plan_as_alone():
    boom = boomplan.paper_boom()
    jobs = [(CASES[n].start(boom), CASES[n].path(boom)) for n in (3, 4, 5, 6)]
    alone = [boomplan.plan(boom, q0, path, "awni") for q0, path in jobs]
    together: list = [None] * len(jobs)

    def run(i: int) -> None:
        together[i] = boomplan.plan(boom, *jobs[i], "awni")

    threads = [threading.Thread(target=run, args=(i,)) for i in range(len(jobs))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(alone, together, strict=True):
        assert b is not None and a.q.tobytes() == b.q.tobytes()
