"""A shared BoomModel is used from many threads at once (issue 13, defect 1).

Each thread must get the same answers as a serial run, bitwise: Pinocchio's
``Data`` is a workspace, and two threads sharing one overwrite each other's
forward kinematics between ``forwardKinematics`` and ``updateFramePlacement``.
A short thread switch interval makes such interleavings frequent.
"""

from __future__ import annotations

import copy
import pickle
import sys
import threading
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager, suppress

import numpy as np
import pytest
from conftest import random_configurations

import boomplan
from boomplan.paper.cases import paper_case

THREADS = 8


@contextmanager
def _fast_switching(interval: float = 1e-5) -> Iterator[None]:
    """Let the interpreter switch threads every ``interval`` s (restored afterwards)."""
    saved = sys.getswitchinterval()
    sys.setswitchinterval(interval)
    try:
        yield
    finally:
        sys.setswitchinterval(saved)


def _in_threads(jobs: list[Callable[[], object]]) -> list[object]:
    """Run ``jobs`` on THREADS threads released together; results in job order."""
    barrier = threading.Barrier(THREADS)

    def run(job: Callable[[], object]) -> object:
        with suppress(threading.BrokenBarrierError):
            barrier.wait(timeout=10)
        return job()

    with _fast_switching(), ThreadPoolExecutor(THREADS) as pool:
        return list(pool.map(run, jobs))


def _kinematics(boom: boomplan.BoomModel, qs: np.ndarray) -> list[tuple[np.ndarray, ...]]:
    out = []
    for q in qs:
        position, jacobian = boom.tip_kinematics(q)
        out.append(
            (
                position,
                jacobian,
                boom.tip_position(q),
                boom.position_jacobian(q),
                boom.mass_matrix(q),
                boom.joint_torques(q, np.ones(boom.nq), np.ones(boom.nq)),
                boom.gravity_torques(q),
            )
        )
    return out


def test_kinematics_in_threads_equal_serial(boom):
    configurations = [random_configurations(boom, 40, seed=s) for s in range(THREADS)]
    serial = [_kinematics(boom, qs) for qs in configurations]
    threaded = _in_threads([lambda qs=qs: _kinematics(boom, qs) for qs in configurations])
    for expected, got in zip(serial, threaded, strict=True):
        for a, b in zip(expected, got, strict=True):
            for x, y in zip(a, b, strict=True):
                assert np.array_equal(x, y)


def _short_plans() -> list[Callable[[boomplan.BoomModel], boomplan.PlanResult]]:
    """Eight different 1.5 m plans of the paper's cases (QP and closed form)."""
    jobs = []
    for number, method, formulation in [
        (3, "awni", "qp"),
        (4, "awni", "closed-form"),
        (5, "wni", "qp"),
        (6, "ni", "closed-form"),
        (3, "wni", "closed-form"),
        (4, "awni", "qp"),
        (5, "awni", "closed-form"),
        (6, "wni", "qp"),
    ]:

        def job(boom, number=number, method=method, formulation=formulation):
            case = paper_case(number)
            q0 = case.start(boom)
            path = case.path(boom).truncated(15)
            return boomplan.plan(boom, q0, path, method=method, formulation=formulation)

        jobs.append(job)
    return jobs


def test_plans_on_a_shared_boom_equal_serial(boom):
    jobs = _short_plans()
    serial = [job(boom) for job in jobs]
    threaded = _in_threads([lambda job=job: job(boom) for job in jobs])
    for expected, got in zip(serial, threaded, strict=True):
        assert got.status == expected.status, got.message
        assert np.array_equal(got.q, expected.q)
        assert np.array_equal(got.tip, expected.tip)


def test_evaluations_of_a_shared_boom_in_threads_equal_serial(boom):
    """evaluate's dynamics run in C++ with the GIL released (kernel_dynamics): threads
    evaluating at once, on the one boom, get the serial figures to the bit."""
    plans = [job(boom) for job in _short_plans()]
    serial = [boomplan.evaluate(plan) for plan in plans]
    threaded = _in_threads(
        [lambda plan=plan: [boomplan.evaluate(plan) for _ in range(20)] for plan in plans]
    )
    for expected, repeats in zip(serial, threaded, strict=True):
        for got in repeats:
            assert got.E1_composite == expected.E1_composite
            assert got.actuator_work == expected.actuator_work
            assert got.E1 == expected.E1 and got.E2 == expected.E2


def test_copies_have_their_own_workspace(boom, q_paper):
    twin = copy.copy(boom)
    assert twin._workspaces is not boom._workspaces
    assert twin._data is not boom._data
    assert np.array_equal(twin.tip_position(q_paper), boom.tip_position(q_paper))


def test_unpickled_boom_has_read_only_limits_and_a_workspace(boom, q_paper):
    clone = pickle.loads(pickle.dumps(boom))
    assert np.array_equal(clone.tip_position(q_paper), boom.tip_position(q_paper))
    assert clone._data is not boom._data
    for limits in (clone.lower, clone.upper):
        assert not limits.flags.writeable
        with pytest.raises(ValueError):
            limits[0] = 0.0
    deep = copy.deepcopy(boom)
    assert not deep.lower.flags.writeable
    assert np.array_equal(deep.tip_position(q_paper), boom.tip_position(q_paper))


def test_each_thread_gets_its_own_workspace(boom):
    # The workspaces themselves are returned (not their ids) so none is freed and reused.
    seen = _in_threads([lambda: boom._data for _ in range(THREADS)])
    assert len({id(data) for data in seen}) == THREADS


def test_qp_plans_in_threads_leave_the_warning_filters_alone(boom):
    """The warning filters are process-wide: a plan must not swap or edit them.

    ``warnings.catch_warnings`` replaces ``warnings.filters`` by a copy for its
    duration, so that every other thread's warnings are filtered by the plan's
    rules meanwhile. A watcher thread samples the list (identity and content)
    while several threads plan with qpsolvers backends.

    The backends are imported before the watch (one plan each): qpsolvers is imported
    on a plan's first use of it, not with boomplan, and some backends' own imports
    (OSQP's, SciPy's) add filters once per process, run alone this test saw those.
    """
    import warnings

    q0 = boom.q_from_degrees(slew=0, boom=[75, 140, 150, 150, 130, 90])
    path = boomplan.line(boom.tip_position(q0), delta=[1.0, 0, 0], step=0.1)
    for solver in ("daqp", "proxqp"):  # the backends' first imports, before the watch
        boomplan.plan(boom, q0, path, method="awni", formulation="qp", solver=solver)
    original, snapshot = warnings.filters, list(warnings.filters)
    changed: list[str] = []
    planning = threading.Event()
    done = threading.Event()

    def watch() -> None:
        planning.wait(timeout=10)
        while not done.is_set():
            if warnings.filters is not original or list(warnings.filters) != snapshot:
                changed.append("warnings.filters changed while plans ran")
                return

    def job(solver: str) -> Callable[[], object]:
        def run() -> object:
            planning.set()
            return boomplan.plan(boom, q0, path, method="awni", formulation="qp", solver=solver)

        return run

    watcher = threading.Thread(target=watch)
    watcher.start()
    try:
        plans = _in_threads([job(("daqp", "proxqp")[i % 2]) for i in range(THREADS)])
    finally:
        done.set()
        watcher.join()
    assert all(p.status is boomplan.PlanStatus.COMPLETED for p in plans)  # type: ignore[attr-defined]
    assert changed == []
    assert warnings.filters is original and list(warnings.filters) == snapshot
