"""plan_many: the same plans as serial plan() on a process pool, a Dask cluster, any executor."""

from __future__ import annotations

import concurrent.futures as cf
import os
import pickle
import signal
import threading

import numpy as np
import pytest

import boomplan
from boomplan.paper.cases import CASES

MOVES = ([1.0, 0, 0], [-1.0, 0, 0], [0, 0, 1.0], [0, 0, -1.0], [0.6, 0, 0.8])


@pytest.fixture(scope="module")
def boom():
    return boomplan.paper_boom()


@pytest.fixture(scope="module")
def batch(boom):
    """A handful of 1 m paths from the paper's start pose and one from the sweep start."""
    starts, paths = [], []
    for case, move in [(3, m) for m in MOVES] + [(1, [0, 0, 1.0])]:
        q0 = CASES[case].start(boom)
        starts.append(q0)
        paths.append(boomplan.line(boom.tip_position(q0), move, step=0.1))
    return starts, paths


@pytest.fixture(scope="module")
def serial(boom, batch):
    starts, paths = batch
    return [boomplan.plan(boom, q0, p, method="awni") for q0, p in zip(starts, paths, strict=True)]


def assert_same(results, expected, boom):
    assert len(results) == len(expected)
    for got, want in zip(results, expected, strict=True):
        assert got.boom is boom
        assert got.status == want.status and got.message == want.message
        assert got.q.tobytes() == want.q.tobytes()  # bit for bit
        assert got.tip.tobytes() == want.tip.tobytes()
        assert got.events == want.events
        assert [s.working for s in got.steps] == [s.working for s in want.steps]
        assert [s.iterations for s in got.steps] == [s.iterations for s in want.steps]


def test_serial_batch_sample_is_varied(serial):
    # The batch is worth comparing: several plans, not all the same outcome or length.
    assert len({r.q.shape[0] for r in serial} | {r.status for r in serial}) >= 2
    assert any(r.events for r in serial)


def test_process_pool_two_workers(boom, batch, serial):
    with cf.ProcessPoolExecutor(2) as pool:
        results = boomplan.plan_many(boom, *batch, executor=pool, method="awni", progress=False)
    assert not results.interrupted and results.indices == tuple(range(len(serial)))
    assert_same(results, serial, boom)


def test_default_pool_and_thread_pool(boom, batch, serial):
    assert_same(boomplan.plan_many(boom, *batch, method="awni", progress=False), serial, boom)
    with cf.ThreadPoolExecutor(2) as pool:
        results = boomplan.plan_many(boom, *batch, executor=pool, method="awni")
    assert_same(results, serial, boom)


def test_dask_local_cluster(boom, batch, serial):
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        results = boomplan.plan_many(
            boom, *batch, executor=client.get_executor(), method="awni", progress=False
        )
    assert_same(results, serial, boom)


def test_results_travel_without_the_boom(boom, batch, serial):
    from boomplan.planning.batch import _BoomSpec, _plan_task

    starts, paths = batch
    spec = _BoomSpec.of(boom)
    travelling = _plan_task(spec.digest, spec, starts[0], paths[0], {"method": "awni"})
    assert travelling.boom is None
    assert len(pickle.dumps(travelling)) < len(pickle.dumps(serial[0])) / 3
    assert len(pickle.dumps(spec)) < 4000  # the boom that travels, once per worker
    assert travelling.q.tobytes() == serial[0].q.tobytes()


def test_a_pickled_plan_rebuilds_every_record_exactly(serial):
    """Plans travel with their records packed as columns (PlanResult.__getstate__): the
    unpickled records must equal the originals field by field, types included."""
    for result in serial:
        copy = pickle.loads(pickle.dumps(result))
        assert copy.q.tobytes() == result.q.tobytes() and copy.events == result.events
        assert len(copy.steps) == len(result.steps)
        for got, want in zip(copy.steps, result.steps, strict=True):
            for name in want.__dataclass_fields__:
                a, b = getattr(got, name), getattr(want, name)
                if isinstance(b, np.ndarray):
                    assert a.dtype == b.dtype and a.tobytes() == b.tobytes(), name
                else:
                    assert type(a) is type(b) and a == b, name


class _StallingExecutor(cf.Executor):
    """Runs the first ``finish`` tasks at once; the others stay pending until cancelled."""

    def __init__(self, finish: int):
        self.finish, self.pending = finish, []

    def submit(self, fn, /, *args, **kwargs):
        future: cf.Future = cf.Future()
        if self.finish > 0:
            self.finish -= 1
            future.set_result(fn(*args, **kwargs))
        else:
            self.pending.append(future)
        return future


def test_keyboard_interrupt_returns_what_finished(boom, batch, serial):
    executor = _StallingExecutor(finish=2)
    # A real SIGINT (as Ctrl-C sends), so that it interrupts the wait for the pending plans.
    timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    try:
        results = boomplan.plan_many(boom, *batch, executor=executor, method="awni")
    finally:
        timer.cancel()
    assert results.interrupted
    assert results.indices == (0, 1)
    assert_same(results, serial[:2], boom)
    assert executor.pending and all(f.cancelled() for f in executor.pending)


def test_bad_input_is_named(boom, batch):
    starts, paths = batch
    with pytest.raises(boomplan.InvalidInputError, match="2 given for"):
        boomplan.plan_many([boom, boom], starts, paths, progress=False)
    with pytest.raises(boomplan.InvalidInputError, match=r"paths\[1\]"):
        boomplan.plan_many(boom, starts[:2], [paths[0], "x"], progress=False)
    bad = np.array(starts)
    bad[3, 1] = 10.0
    with pytest.raises(boomplan.InvalidInputError, match=r"starts\[3\].*boom1"):
        boomplan.plan_many(boom, bad, paths, progress=False)
    # A plan's own error (here: a path that does not start at the tip) propagates.
    with (
        cf.ThreadPoolExecutor(1) as pool,
        pytest.raises(boomplan.InvalidInputError, match="path starts"),
    ):
        boomplan.plan_many(boom, starts[0], paths[4:6], executor=pool)
