"""A persistent step solver shared by two plans (issue 13, defect 2).

A persistent backend keeps one native workspace (DAQP's model, ProxQP's QP,
OSQP's solver) between solves; two threads in it at once corrupted memory
(OSQP segfaulted, DAQP aborted in glibc). The backend now refuses a second
concurrent user with a BoomplanError, ``plan()`` makes a fresh solver for each
call given a name, and a reused solver starts each plan cold.
"""

from __future__ import annotations

import sys
import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import boomplan
from boomplan.errors import BoomplanError, SolverInUseError
from boomplan.paper.cases import paper_case
from boomplan.solvers import registry
from boomplan.solvers.persistent import BACKENDS, PersistentBackend
from boomplan.step.problem import StepProblem

THREADS = 8
#: Races of THREADS plans run until one has overlapped (see the shared-solver test).
ROUNDS = 5


def _problem() -> StepProblem:
    jacobian = np.array([[1.0, 0.5, 0.2, 0.1], [0.0, 1.0, 0.3, 0.2], [0.2, 0.0, 1.0, 0.4]])
    n = jacobian.shape[1]
    return StepProblem(
        jacobian, np.array([0.01, -0.02, 0.005]), np.ones(n), -np.ones(n), np.ones(n)
    )


class _BlockingBackend(PersistentBackend):
    """A backend whose solve waits until told to go on (to hold it 'in use')."""

    name = "blocking-test"

    def __init__(self) -> None:
        super().__init__()
        self.entered = threading.Event()
        self.go_on = threading.Event()

    def _setup(self, problem: StepProblem) -> None:
        self._problem = problem

    def _update(self, problem: StepProblem) -> None:
        self._problem = problem

    def _run(self) -> tuple[bool, np.ndarray | None]:
        self.entered.set()
        assert self.go_on.wait(timeout=10)
        p = self._problem
        x = np.linalg.lstsq(p.jacobian, p.error, rcond=None)[0]
        return True, x


def test_a_second_concurrent_solve_is_refused():
    backend = _BlockingBackend()
    first: list[object] = []
    worker = threading.Thread(target=lambda: first.append(backend.solve(_problem())))
    worker.start()
    try:
        assert backend.entered.wait(timeout=10)
        with pytest.raises(SolverInUseError, match="blocking-test is in use by another plan"):
            backend.solve(_problem())
    finally:
        backend.go_on.set()
        worker.join(timeout=10)
    assert first and first[0].ok
    assert backend.solve(_problem()).ok  # free again once the first solve returned


@pytest.mark.parametrize("name", sorted(BACKENDS))
def test_one_solver_shared_by_threads_never_corrupts(boom, name):
    """8 plans on one shared solver: each is either refused or equal to a plan run alone."""
    case = paper_case(3)
    # 40 targets: on the compiled kernel (daqp-native) 10 plans were sometimes over
    # before they could overlap.
    q0, path = case.start(boom), case.path(boom).truncated(40)
    alone = boomplan.plan(boom, q0, path, method="wni", solver=name)
    shared = boomplan.make_step_solver("qp", name)
    barrier = threading.Barrier(THREADS)

    def run(_: int) -> object:
        barrier.wait(timeout=10)
        try:
            return boomplan.plan(boom, q0, path, method="wni", step_solver=shared)
        except BoomplanError as error:
            return error

    # The kernel's plans are short enough that 8 threads sometimes finish without ever
    # overlapping: race again (up to ROUNDS times) until a round has seen a refusal;
    # every outcome of every round is checked.
    outcomes: list[object] = []
    saved = sys.getswitchinterval()
    sys.setswitchinterval(1e-5)
    try:
        for _ in range(ROUNDS):
            with ThreadPoolExecutor(THREADS) as pool:
                outcomes += list(pool.map(run, range(THREADS)))
            if any(isinstance(o, BoomplanError) for o in outcomes):
                break
    finally:
        sys.setswitchinterval(saved)
    refused = [o for o in outcomes if isinstance(o, BoomplanError)]
    for error in refused:
        assert isinstance(error, SolverInUseError)
        assert "give each thread its own step solver" in str(error)
    assert refused, f"8 threads on one solver never overlapped in {ROUNDS} rounds"
    # A plan that ran on the shared solver while another was refused mid-way may have
    # seen the other's warm start: only its status and end point are compared.
    for result in outcomes:
        if not isinstance(result, BoomplanError):
            assert result.status == alone.status
            assert np.allclose(result.tip[-1], alone.tip[-1], atol=1e-4)


def test_plan_by_name_makes_a_fresh_solver_per_call(boom, monkeypatch):
    made: list[object] = []
    original = registry._build  # every registered backend is built here

    def spy(*args, **kwargs):
        made.append(original(*args, **kwargs))
        return made[-1]

    monkeypatch.setattr(registry, "_build", spy)
    case = paper_case(3)
    q0, path = case.start(boom), case.path(boom).truncated(3)
    for _ in range(2):
        boomplan.plan(boom, q0, path, method="wni", solver="daqp-native")
    assert len(made) == 2 and made[0] is not made[1]


@pytest.mark.parametrize("name", sorted(BACKENDS))
def test_a_reused_solver_starts_each_plan_cold(boom, name):
    """A solver reused serially gives every plan bitwise what a fresh one gives."""
    shared = boomplan.make_step_solver("qp", name)
    for number, method in [(3, "wni"), (6, "awni"), (5, "ni"), (3, "wni")]:
        case = paper_case(number)
        q0, path = case.start(boom), case.path(boom).truncated(20)
        fresh = boomplan.plan(boom, q0, path, method=method, solver=name)
        reused = boomplan.plan(boom, q0, path, method=method, step_solver=shared)
        assert np.array_equal(reused.q, fresh.q), (number, method)
