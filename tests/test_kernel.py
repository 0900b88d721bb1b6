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
from boomplan.step.problem import StepProblem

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


# ------------------------------------------------------------------ runs of sub-trajectories
# The kernel plans runs of sub-trajectories (boomplan.planning.kernel_run): the eq. (18)
# weights, the boxes and end_target's "nothing to do" test in C++. References: the same
# plan with the kernel called per target (BOOMPLAN_KERNEL_RUNS=0: the policy in Python,
# the same Newton loops, so equal to the bit) and the pure-Python path (to 1e-10 rad).


@pytest.fixture
def kernel_runs(monkeypatch):
    """(k0, rows planned, deferred, policy end) of every kernel run."""
    from boomplan.planning.kernel_run import KernelRunner

    runs = []
    original = KernelRunner.run

    def counted(self, k0, *args, **kwargs):
        run = original(self, k0, *args, **kwargs)
        runs.append((k0, len(run.q), run.deferred, run.policy_end))
        return run

    monkeypatch.setattr(KernelRunner, "run", counted)
    return runs


def _per_target(boom, q0, path, method="awni", **options):
    """The plan with the kernel called per sub-trajectory and the policy in Python."""
    from boomplan.planning.kernel_run import RUNS_ENV

    with pytest.MonkeyPatch.context() as patch:
        patch.setenv(RUNS_ENV, "0")
        return boomplan.plan(boom, q0, path, method, **options)


def _same_bits(fast: boomplan.PlanResult, reference: boomplan.PlanResult) -> None:
    assert (fast.status, fast.message) == (reference.status, reference.message)
    assert fast.q.tobytes() == reference.q.tobytes()
    assert fast.tip.tobytes() == reference.tip.tobytes()
    assert fast.events == reference.events
    assert len(fast.steps) == len(reference.steps)
    for a, b in zip(fast.steps, reference.steps, strict=True):
        assert (a.index, a.iterations, a.working, a.residual) == (
            b.index, b.iterations, b.working, b.residual,
        )  # fmt: skip
        assert a.target.tobytes() == b.target.tobytes()
        assert a.weights.tobytes() == b.weights.tobytes()
        assert (a.solver_status, a.events) == (b.solver_status, b.events)


_RUN_SETTINGS = [
    ("awni", {}),
    ("awni", {"lock_directions": False}),
    ("awni", {"boundary_rule": "nearest"}),
    ("awni", {"lock_directions": False, "boundary_rule": "nearest"}),
    ("awni", {"direction_rule": "pre-plan"}),
    ("awni", {"direction_rule": "pre-plan", "boundary_rule": "nearest"}),
    ("awni", {"threshold_rule": "switch", "threshold": np.radians(8)}),
    ("awni", {"max_working": 3, "ramp_steps": 1}),
    ("wni", {}),
    ("ni", {}),
]


@pytest.mark.parametrize(("method", "options"), _RUN_SETTINGS)
def test_runs_equal_the_per_target_kernel_to_the_bit(method, options, kernel_runs, python_loops):
    boom = boomplan.paper_boom()
    for number in (3, 6):
        case = CASES[number]
        q0, path = case.start(boom), case.path(boom)
        kernel_runs.clear()
        fast = boomplan.plan(boom, q0, path, method, **options)
        in_runs = sum(rows for _, rows, _, _ in kernel_runs)
        assert in_runs >= 0.9 * path.n_steps  # the runs planned (nearly) all of it
        _same_bits(fast, _per_target(boom, q0, path, method, **options))
        reference = boomplan.plan(
            boom, q0, path, method, step_solver=DAQPBackend(kernel=False), **options
        )
        _same_plan(fast, reference)


def test_runs_hand_back_events_deferrals_and_corners(kernel_runs, python_loops):
    boom = boomplan.paper_boom()
    case = CASES[3]  # a threshold at 89, an infeasible target at 98 (a working-set change)
    fast = boomplan.plan(boom, case.start(boom), case.path(boom))
    assert any(policy_end for *_, policy_end in kernel_runs)
    assert any(deferred for _, _, deferred, _ in kernel_runs)
    _same_bits(fast, _per_target(boom, case.start(boom), case.path(boom)))
    # A polyline: every run ends at a corner at the latest (corner_new_move is Python's).
    q0 = case.start(boom)
    p0 = boom.tip_position(q0)
    legs = np.array([[0.0, 0, 0], [3.0, 0, 0], [3.0, 0, 2.0], [1.0, 0, 2.5]])
    path = boomplan.polyline(p0 + legs)
    kernel_runs.clear()
    fast = boomplan.plan(boom, q0, path)
    corners = [c for c in path.corners if 0 < c < path.n_steps]
    ends = [k0 + rows - 1 for k0, rows, deferred, _ in kernel_runs if not deferred]
    assert set(corners) <= set(ends)
    _same_bits(fast, _per_target(boom, q0, path))
    _same_plan(fast, _reference(boom, q0, path))


def test_runs_plan_through_vertices_where_no_new_move_starts(kernel_runs, python_loops):
    """A finely sampled arc turns a little at every vertex: no new move starts there, so
    the runs plan on through them (they handed back at each before); a sharp vertex
    (over corner_angle) still ends a run; the plan is the per-target kernel's, bit for
    bit; with corner_new_move off no vertex ends a run."""
    boom = boomplan.paper_boom()
    q0 = CASES[3].start(boom)
    p0 = boom.tip_position(q0)
    s = np.linspace(0.0, 1.0, 41)  # a 4 m arc bending 20 deg over 40 vertices ...
    arc = np.column_stack(
        [4.0 * np.sin(0.35 * s) / 0.35, 0 * s, 4.0 * (1 - np.cos(0.35 * s)) / 0.35]
    )
    sharp = arc[-1] + np.array([0.0, 0.0, -2.0]) * np.linspace(0.05, 1.0, 20)[:, None]
    path = boomplan.polyline(p0 + np.vstack([arc, sharp]), step=0.2)  # ... then a 90+ deg turn
    inner = [c for c in path.corners if 0 < c < path.n_steps]
    sharp_vertex = next(c for c in inner if path.turn_at(c) > np.radians(30))
    assert len(inner) > 50 and all(
        path.turn_at(c) < np.radians(1) for c in inner if c != sharp_vertex
    )
    for options in ({}, {"corner_new_move": False}):
        kernel_runs.clear()
        fast = boomplan.plan(boom, q0, path, **options)
        ends = {k0 + rows - 1 for k0, rows, deferred, policy_end in kernel_runs if policy_end}
        assert (sharp_vertex in ends) == (not options)
        assert len(kernel_runs) < len(inner) / 4  # far fewer runs than vertices
        _same_bits(fast, _per_target(boom, q0, path, **options))
    assert not any("new move" in e.detail for e in fast.events)  # corner_new_move off


def test_runs_on_a_second_boom_and_a_stopping_plan(kernel_runs, python_loops):
    boom5 = boomplan.second_boom()
    q5 = boom5.q_from_degrees_vector([30, 60, 130, 140, 140, 90])
    path5 = boomplan.line(boom5.tip_position(q5), [5, 0, -2])
    boom = boomplan.paper_boom()
    q0 = boom.q_from_degrees(slew=0, boom=[75, 140, 150, 150, 130, 90])
    far = boomplan.line(boom.tip_position(q0), [40.0, 0, 0], step=0.5)
    for b, q, path, options in (
        (boom5, q5, path5, {}),
        (boom5, q5, path5, {"lock_directions": False, "boundary_rule": "nearest"}),
        (boom, q0, far, {}),
    ):
        kernel_runs.clear()
        fast = boomplan.plan(b, q, path, **options)
        assert kernel_runs
        _same_bits(fast, _per_target(b, q, path, **options))
    assert fast.status != "completed"  # the far move stops: its last target went to Python
    assert kernel_runs[-1][2]


def test_no_runs_where_python_decides_every_target(kernel_runs):
    boom = boomplan.paper_boom()
    q0 = CASES[4].start(boom)
    path = boomplan.line(boom.tip_position(q0), [2.0, 0, 0])
    assert boomplan.plan(boom, q0, path, callback=lambda progress, partial: None).ok
    assert boomplan.plan(boom, q0, path, stall_steps=3).ok
    assert boomplan.plan(boom, q0, path, "awni-smooth").ok
    assert boomplan.plan(boom, q0, path, step_solver=DAQPBackend(kernel=False)).ok
    assert kernel_runs == []
    assert boomplan.plan(boom, q0, path).ok and kernel_runs  # and the default does run


def _random_state(policy, rng):
    """A WorkingState of ``policy`` drawn at random (directions, ramps, decelerations)."""
    n = policy.boom.nq
    state = policy.state
    state.working[:] = rng.random(n) < 0.7
    state.direction[:] = rng.integers(-1, 2, n)
    state.activated_at[:] = np.where(state.working, rng.integers(0, 40, n), -1)
    state.crossing_motion[:] = np.where(rng.random(n) < 0.25, rng.uniform(1e-4, 2e-2, n), 0.0)
    return state


def _random_pose(boom, rng):
    """Angles across the range, some joints within the thresholds or a hair off a limit."""
    q = rng.uniform(boom.lower, boom.upper)
    near = rng.random(boom.nq) < 0.3
    edge = np.where(rng.random(boom.nq) < 0.5, boom.lower, boom.upper)
    inwards = np.where(edge == boom.lower, 1.0, -1.0)
    offset = np.where(rng.random(boom.nq) < 0.5, rng.uniform(0, 1e-5), rng.uniform(0, 0.12))
    q[near] = (edge + inwards * offset)[near]
    return np.clip(q, boom.lower, boom.upper)


def _native_policy(policy):
    from boomplan.planning.kernel import _native

    constants = policy.kernel_policy()
    assert constants is not None
    return _native.RunPolicy(*constants)


@pytest.mark.parametrize(
    "options", [{}, {"boundary_rule": "nearest"}, {"lock_directions": False}, {"ramp_steps": 0}]
)
def test_kernel_begin_target_is_python_to_the_bit(options):
    from boomplan.methods.registry import make_policy

    rng = np.random.default_rng(11)
    boom = boomplan.paper_boom()
    policy = make_policy(boom, "awni", **options)
    native = _native_policy(policy)
    held = 0
    for _ in range(300):
        state = _random_state(policy, rng)
        q, k = _random_pose(boom, rng), int(rng.integers(1, 50))
        got = native.begin_target(
            k, q, state.working, state.direction, state.activated_at, state.crossing_motion,
            boom.lower, boom.upper,
        )  # fmt: skip
        policy.begin_target(k, q)
        box = policy.kernel_box()
        expected = (box.weights, box.lower_free, box.upper_free, box.mask_lower, box.mask_upper)
        for a, b in zip(got[:5], expected, strict=True):
            assert a.tobytes() == b.tobytes()
        assert got[5:] == (box.locked, box.held)
        held += len(policy._setup.blocked)
    assert held > 0  # joints on their boundary (held by eq. (18)'s infinite weight) occurred


@pytest.mark.parametrize(
    ("method", "options"),
    [
        ("awni", {}),
        ("awni", {"lock_directions": False}),
        ("awni", {"max_working": 2}),
        ("wni", {"lock_directions": True}),
    ],
)
def test_kernel_quiet_end_is_python_end_target_doing_nothing(method, options):
    from boomplan.methods.registry import make_policy

    rng = np.random.default_rng(5)
    boom = boomplan.paper_boom()
    policy = make_policy(boom, method, **options)
    native = _native_policy(policy)
    verdicts = []
    for trial in range(400):
        state = _random_state(policy, rng)
        if method == "wni":
            state.working[:] = True
        q_before = _random_pose(boom, rng)
        motion = rng.normal(0, 0.02, boom.nq) * state.working
        motion[rng.random(boom.nq) < 0.2] = 0.0
        q_after = np.clip(q_before + motion, boom.lower, boom.upper)
        if trial % 10 == 0:  # a decelerating joint standing on its limit
            i = int(rng.integers(1, boom.nq))
            q_after[i] = boom.upper[i] if rng.random() < 0.5 else boom.lower[i]
        before = state.copy()
        quiet = native.quiet_end(
            q_before, q_after, state.working, state.direction, state.activated_at,
            state.crossing_motion, boom.lower, boom.upper,
        )  # fmt: skip
        events = policy.end_target(1, q_before, q_after, None)
        after = policy.state
        unchanged = all(
            np.array_equal(getattr(before, f), getattr(after, f))
            for f in ("working", "direction", "activated_at", "retired", "crossing_motion")
        )
        assert quiet == (not events and unchanged)
        verdicts.append(quiet)
    assert any(verdicts) and not all(verdicts)


@pytest.mark.parametrize("options", [{}, {"lock_directions": False, "boundary_rule": "nearest"}])
def test_threads_sharing_a_boom_run_as_alone(options, kernel_runs):
    boom = boomplan.paper_boom()
    jobs = [(CASES[n].start(boom), CASES[n].path(boom)) for n in (3, 4, 5, 6)]
    alone = [_per_target(boom, q0, path, **options) for q0, path in jobs]
    together: list = [None] * len(jobs)

    def run(i: int) -> None:
        together[i] = boomplan.plan(boom, *jobs[i], **options)

    threads = [threading.Thread(target=run, args=(i,)) for i in range(len(jobs))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(kernel_runs) >= len(jobs)
    for a, b in zip(alone, together, strict=True):
        assert b is not None
        _same_bits(b, a)


def test_a_wrapped_policy_hook_turns_the_runs_off(monkeypatch, kernel_runs):
    # A hook wrapped on the policy (as benchmarks/common.py's clock does) must see every
    # sub-trajectory: the plan then calls the kernel per target.
    make_policy = planner_module.make_policy
    seen = []

    def wrapped_policy(*args, **kwargs):
        policy = make_policy(*args, **kwargs)
        begin_target = policy.begin_target

        def begin(k, q):
            seen.append(k)
            begin_target(k, q)

        policy.begin_target = begin
        return policy

    monkeypatch.setattr(planner_module, "make_policy", wrapped_policy)
    boom = boomplan.paper_boom()
    q0 = CASES[5].start(boom)
    path = boomplan.line(boom.tip_position(q0), [2.0, 0, 0])
    assert boomplan.plan(boom, q0, path).ok
    assert kernel_runs == [] and sorted(set(seen)) == list(range(1, path.n_steps + 1))


def test_an_extension_without_runs_plans_per_target(monkeypatch, kernel_runs):
    # A kernel built before the runs (no RunPolicy, no NewtonKernel.run): per target.
    import types

    from boomplan.planning import kernel_run

    old = types.SimpleNamespace(
        **{k: v for k, v in vars(kernel_module._native).items() if k != "RunPolicy"}
    )
    monkeypatch.setattr(kernel_run, "_native", old)
    boom = boomplan.paper_boom()
    q0 = CASES[6].start(boom)
    path = boomplan.line(boom.tip_position(q0), [2.0, 0, 0])
    _same_bits(boomplan.plan(boom, q0, path), _per_target(boom, q0, path))
    assert kernel_runs == []


def test_a_build_problem_wrapped_on_the_policy_turns_the_kernel_off(monkeypatch, python_loops):
    # A build_problem set on the policy instance (not its class) poses other problems
    # (here: boom1 held still): the kernel must step aside, per target as in runs.
    make_policy = planner_module.make_policy

    def held_policy(*args, **kwargs):
        policy = make_policy(*args, **kwargs)
        build = policy.build_problem

        def held(q, jacobian, error):
            problem = build(q, jacobian, error)
            lower, upper = problem.lower.copy(), problem.upper.copy()
            lower[1] = upper[1] = 0.0
            return StepProblem(jacobian, error, problem.weights, lower, upper)

        policy.build_problem = held
        return policy

    monkeypatch.setattr(planner_module, "make_policy", held_policy)
    boom = boomplan.paper_boom()
    q0 = CASES[3].start(boom)
    path = boomplan.line(boom.tip_position(q0), boom.tip_position(q0) + np.array([1.0, 0, 0]))
    for runs in ("1", "0"):
        monkeypatch.setenv("BOOMPLAN_KERNEL_RUNS", runs)
        python_loops.clear()
        result = boomplan.plan(boom, q0, path)
        assert np.ptp(result.q[:, 1]) == 0.0  # boom1 never moved
        assert len(python_loops) >= len(result.steps)  # every target in Python


@pytest.mark.parametrize(
    ("offset", "on_limit"), [(0.0, True), (1e-15, True), (0.5e-6, True), (1e-5, False)]
)
def test_a_decelerating_joint_within_on_boundary_of_its_limit_stands_on_it(offset, on_limit):
    """Regression (review 3, F3): WorkingSetPolicy.end_target and the kernel's quiet_end
    tested q == limit exactly, so an 8.8e-20 rad rounding decided a switch-off (here a
    few ulps, 1e-15 rad). A
    decelerating joint still moving (not stopped) that ends within ON_BOUNDARY (1e-6 rad)
    of its limit is on it, on both paths; 1e-5 rad off it is not."""
    from boomplan.methods.registry import make_policy

    boom = boomplan.paper_boom()
    i = boom.index("boom3")
    policy = make_policy(boom, "awni")
    native = _native_policy(policy)
    state = policy.state
    state.working[:] = False
    state.working[i] = True
    state.direction[:] = 0
    state.direction[i] = 1
    state.activated_at[:] = np.where(state.working, 0, -1)
    state.crossing_motion[:] = 0.0
    state.crossing_motion[i] = 0.01  # decelerating; this sub-trajectory moves as much
    q_after = 0.5 * (boom.lower + boom.upper)
    q_after[i] = boom.upper[i] - offset
    assert bool(q_after[i] == boom.upper[i]) is (offset == 0.0)
    q_before = q_after.copy()
    q_before[i] -= 0.01
    quiet = native.quiet_end(
        q_before, q_after, state.working, state.direction, state.activated_at,
        state.crossing_motion, boom.lower, boom.upper,
    )  # fmt: skip
    policy.end_target(1, q_before, q_after, None)
    assert quiet is not on_limit
    assert bool(policy.state.working[i]) is not on_limit  # switched off on its limit
