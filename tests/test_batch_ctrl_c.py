"""plan_many's Ctrl-C handling at awkward moments (review of the pools' SIGINT handler)."""

from __future__ import annotations

import multiprocessing
import os
import signal
import threading
import time

import numpy as np
import pytest

import boomplan
from boomplan.paper.cases import CASES
from boomplan.planning import batch as module

#: The default pool starts at once for these small batches (see conftest.py).
pytestmark = pytest.mark.usefixtures("default_pool_at_once")


@pytest.fixture(scope="module")
def batch(boom):
    q0 = CASES[3].start(boom)
    paths = [boomplan.line(boom.tip_position(q0), m, step=0.1) for m in ([1.0, 0, 0], [0, 0, 1.0])]
    return [q0] * 2, paths


def _spawn():
    """Workers started by spawn (macOS's default; forkserver, Linux's from Python 3.14,
    alike): each imports boomplan first (~1 s), before its initializer runs."""
    return multiprocessing.get_context("spawn")


def test_ctrl_c_before_the_workers_installed_their_handler_keeps_the_pool(boom, batch, monkeypatch):
    """A Ctrl-C while a kept pool's workers still start (spawned workers import boomplan
    for ~1 s): plan_many sent them SIGINT before their initializer installed _on_ctrl_c,
    the workers died of the KeyboardInterrupt and the pool was broken for good
    (BrokenProcessPool on the next batch)."""
    monkeypatch.setattr(module, "_mp_context", _spawn)
    starts, paths = batch
    with boomplan.process_pool(2) as pool:
        timer = threading.Timer(0.1, os.kill, (os.getpid(), signal.SIGINT))
        timer.start()
        try:
            first = boomplan.plan_many(
                boom, starts * 10, paths * 10, executor=pool, progress=False, chunksize=10
            )
        finally:
            timer.cancel()
        # Every chunk was handed out before the Ctrl-C, while no worker had started: the
        # workers, once started, end them at once rather than plan all ten plans each.
        assert first.interrupted and len(first) == 0
        after = boomplan.plan_many(boom, starts, paths, executor=pool, progress=False)
    assert not after.interrupted and len(after) == 2


def test_a_worker_forked_while_a_thread_plans_a_chunk_survives_a_ctrl_c(boom, batch, monkeypatch):
    """A pool forked while a thread of the caller is in _plan_chunk (a ThreadPoolExecutor
    batch beside it): its workers inherited that chunk's Ctrl-C state ("planning",
    handed out at t), so a Ctrl-C before their first chunk raised KeyboardInterrupt in
    the idle worker, which died and broke the pool (BrokenProcessPool)."""
    # The state a thread's _plan_chunk has set while the pool forks.
    monkeypatch.setattr(module._ChunkInterrupt, "handed_out", time.monotonic())
    monkeypatch.setattr(module._ChunkInterrupt, "planning", True)
    starts, paths = batch
    with boomplan.process_pool(2) as pool:
        # Start both workers (and let them install their handler) without a chunk.
        list(pool.map(time.sleep, [0.3, 0.3]))
        module._ctrl_c_to_workers(pool)()  # as on a Ctrl-C in another batch
        time.sleep(0.2)
        results = boomplan.plan_many(boom, starts, paths, executor=pool, progress=False)
    assert not results.interrupted and len(results) == 2


def _a_lock(result):
    return threading.Lock()


def test_then_that_does_not_pickle_is_named(boom, batch, monkeypatch):
    """then (a lambda) or its value (a lock) that cannot travel from a process pool's
    worker: a bare PicklingError or "TypeError: cannot pickle '_thread.lock' object"
    came out of plan_many, naming neither then nor its value (and on one core, where no
    pool starts, the same call passed)."""
    monkeypatch.setattr(module, "_machine_cores", lambda: 2)
    starts, paths = batch
    with pytest.raises(boomplan.InvalidInputError, match=r"then=.*lambda.* must pickle"):
        boomplan.plan_many(boom, starts * 4, paths * 4, then=lambda r: 1, progress=False)
    with pytest.raises(boomplan.InvalidInputError, match=r"then=.*_a_lock.*value .*must pickle"):
        boomplan.plan_many(boom, starts * 4, paths * 4, then=_a_lock, progress=False)


def test_then_values_that_do_not_pickle_are_fine_on_a_thread_pool(boom, batch):
    """A thread pool's values never travel: a lock as then's value is returned, not
    refused (the pickling check of a process pool's worker ran in threads too)."""
    import concurrent.futures as cf

    with cf.ThreadPoolExecutor(2) as pool:
        results = boomplan.plan_many(boom, *batch, executor=pool, then=_a_lock, progress=False)
    assert len(results.then) == len(results)
    assert all(isinstance(v, type(threading.Lock())) for v in results.then)


def test_ragged_starts_in_an_object_array(boom):
    """Starts of a 7- and a 6-joint boom as an object array (np.array(ragged,
    dtype=object), a DataFrame column's values): refused as "not real joint angles"."""
    other = boomplan.second_boom()
    q7, q6 = CASES[3].start(boom), (other.lower + other.upper) / 2
    booms, starts = [boom, other], np.empty(2, dtype=object)
    starts[0], starts[1] = q7, q6
    paths = [
        boomplan.line(b.tip_position(q), [0.5, 0, 0], step=0.1)
        for b, q in zip(booms, starts, strict=True)
    ]
    results = boomplan.plan_many(booms, starts, paths, progress=False)
    for got, b, q, p in zip(results, booms, starts, paths, strict=True):
        assert got.q.tobytes() == boomplan.plan(b, q, p).q.tobytes()


_CALLER: dict[str, int] = {}


def _ctrl_c_on_the_callers_third_plan(boom, q0, path, **options):
    """plan, but a Ctrl-C in the caller as it starts its third plan."""
    if os.getpid() == _CALLER["pid"]:
        _CALLER["plans"] += 1
        if _CALLER["plans"] == 3:
            raise KeyboardInterrupt
    return boomplan.plan(boom, q0, path, **options)


def test_a_second_ctrl_c_as_the_workers_are_stopped_keeps_the_finished_plans(
    boom, batch, monkeypatch
):
    """Ctrl-C twice quickly: the second while plan_many signals its workers (before it
    waits for them) escaped its handler and the batch returned no plan at all, though
    the caller had finished two (a second Ctrl-C while it waits keeps them)."""
    monkeypatch.setattr(module, "_machine_cores", lambda: 2)
    monkeypatch.setattr(module, "plan", _ctrl_c_on_the_callers_third_plan)
    monkeypatch.setitem(_CALLER, "pid", os.getpid())
    monkeypatch.setitem(_CALLER, "plans", 0)
    signal_workers = module._ctrl_c_to_workers

    def and_a_second_ctrl_c(pool):
        send = signal_workers(pool)

        def second():
            send()
            raise KeyboardInterrupt

        return second

    monkeypatch.setattr(module, "_ctrl_c_to_workers", and_a_second_ctrl_c)
    starts, paths = batch
    results = boomplan.plan_many(
        boom, starts * 4, paths * 4, progress=False, chunksize=4, method="awni"
    )
    # The caller plans the second chunk (plans 4-7): its first two are kept.
    assert results.interrupted and {4, 5} <= set(results.indices)


def _unblock_ctrl_c_then_plan(boom, q0, path, **options):
    """plan, in a worker that blocked SIGINT: a Ctrl-C sent meanwhile is handled now."""
    if os.getpid() != _CALLER["pid"]:
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    return boomplan.plan(boom, q0, path, **options)


@pytest.mark.skipif(not hasattr(signal, "pthread_sigmask"), reason="no sigmask")
def test_a_ctrl_c_handled_late_does_not_stop_the_next_batch(boom, batch, monkeypatch):
    """The caller's Ctrl-C reaches a worker that runs its handler only once the next
    batch's first chunk is there (here: SIGINT blocked until then; on a busy machine, a
    worker not scheduled): the handler stamped the Ctrl-C with its own, later, time and
    cut that chunk short, so the next batch came back interrupted with no plan (the
    kept-pool Ctrl-C test of tests/test_batch.py failed so, 1 run in ~10)."""
    monkeypatch.setattr(module, "plan", _unblock_ctrl_c_then_plan)  # the worker forks with it
    monkeypatch.setitem(_CALLER, "pid", os.getpid())
    starts, paths = batch
    with boomplan.process_pool(1) as pool:
        pool.submit(signal.pthread_sigmask, signal.SIG_BLOCK, {signal.SIGINT}).result()
        module._ctrl_c_to_workers(pool)()  # the first batch's Ctrl-C, pending in the worker
        time.sleep(0.05)
        results = boomplan.plan_many(boom, starts, paths, executor=pool, progress=False)
    assert not results.interrupted and len(results) == 2
    for got, q0, path in zip(results, starts, paths, strict=True):
        assert got.q.tobytes() == boomplan.plan(boom, q0, path).q.tobytes()
