"""plan_many: the same plans as serial plan() on a process pool, a Dask cluster, any executor."""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import functools
import logging
import math
import os
import pickle
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import boomplan
from boomplan.paper.cases import CASES
from boomplan.planning import batch as module
from boomplan.planning.batch import PIPE_BYTES

try:
    import fcntl
except ImportError:  # not a POSIX system
    fcntl = None

MOVES = ([1.0, 0, 0], [-1.0, 0, 0], [0, 0, 1.0], [0, 0, -1.0], [0.6, 0, 0.8])

#: plan_many's own choice for small batches, as shipped (the fixture below overrides it).
SURE_TARGETS, MIN_SECONDS = module.POOL_SURE_TARGETS, module.POOL_MIN_SECONDS


#: The default pool starts at once for these small batches (see conftest.py).
pytestmark = pytest.mark.usefixtures("default_pool_at_once")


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
        assert got.boom is boom and got.path is want.path  # the caller's objects, as serially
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
    import dask

    # Under load (a full suite beside other jobs) two spawned workers, each importing
    # boomplan and Pinocchio, took long to start: generous timeouts, loopback only, and
    # both workers up before the batch (so that it really runs on two processes).
    slow_machine = {
        "distributed.comm.timeouts.connect": "120s",
        "distributed.comm.timeouts.tcp": "120s",
    }
    with (
        dask.config.set(slow_machine),
        distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            worker_dashboard_address=None,
            silence_logs=logging.ERROR,
        ) as cluster,
        distributed.Client(cluster, timeout="120s") as client,
    ):
        client.wait_for_workers(2, timeout=120)
        results = boomplan.plan_many(
            boom, *batch, executor=client.get_executor(), method="awni", progress=False
        )
    assert_same(results, serial, boom)


#: The batch through Ray, in a fresh interpreter: a Ray driver left in the test process
#: (its threads and handlers, after ray.shutdown) made a later test's fork pool keep a
#: worker past its shutdown (3 runs in 8 of this file). Ray ships no concurrent.futures
#: executor: this one, as README's "Many plans" shows it, runs each task as a Ray task
#: and hands out its ObjectRef's Future.
_THROUGH_RAY = """
import concurrent.futures as cf, os, sys
import ray, boomplan
from boomplan.paper.cases import CASES

class RayExecutor(cf.Executor):
    def __init__(self):
        self.task = ray.remote(lambda fn, args, kwargs: fn(*args, **kwargs))
    def submit(self, fn, /, *args, **kwargs):
        return self.task.remote(fn, args, kwargs).future()

def steps_planned(result):
    return result.completed_steps, os.getpid()

boom = boomplan.paper_boom()
starts, paths = [], []
for case, move in [(3, m) for m in MOVES] + [(1, [0, 0, 1.0])]:
    q0 = CASES[case].start(boom)
    starts.append(q0)
    paths.append(boomplan.line(boom.tip_position(q0), move, step=0.1))
serial = [boomplan.plan(boom, q, p, method="awni") for q, p in zip(starts, paths)]
ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False,
         runtime_env={"env_vars": {"PYTHONPATH": os.pathsep.join(sys.path)}})
try:
    got = boomplan.plan_many(boom, starts, paths, executor=RayExecutor(), method="awni",
                             progress=False, then=steps_planned)
finally:
    ray.shutdown()
assert [g.q.tobytes() for g in got] == [s.q.tobytes() for s in serial]
assert [g.tip.tobytes() for g in got] == [s.tip.tobytes() for s in serial]
assert [(g.status, g.message, g.events) for g in got] == [
    (s.status, s.message, s.events) for s in serial]
assert all(g.boom is boom and g.path is p for g, p in zip(got, paths))
assert [v[0] for v in got.then] == [s.completed_steps for s in serial]
assert os.getpid() not in {v[1] for v in got.then}  # worked out in Ray's workers
print("ok", len(got))
"""


def test_a_ray_cluster_through_a_six_line_executor():
    pytest.importorskip("ray")
    code = f"MOVES = {MOVES!r}\n" + _THROUGH_RAY
    run = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
    )
    assert run.returncode == 0, run.stderr[-3000:]
    assert run.stdout.split()[-2:] == ["ok", str(len(MOVES) + 1)]


def test_results_travel_without_the_boom(boom, batch, serial):
    from boomplan.planning.batch import _BoomSpec, _plan_chunk

    starts, paths = batch
    spec = _BoomSpec.of(boom)
    (travelling,) = _plan_chunk([spec.digest], [spec], starts[:1], paths[:1], {"method": "awni"})
    assert travelling.boom is None and travelling.path is None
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


def _same_records(got, want):
    assert len(got) == len(want)
    for a, b in zip(got, want, strict=True):
        for name in b.__dataclass_fields__:
            x, y = getattr(a, name), getattr(b, name)
            assert x.tobytes() == y.tobytes() if isinstance(y, np.ndarray) else x == y, name


def test_unpickled_records_are_built_on_first_read(serial):
    """The parent of a batch unpickles every plan while its workers plan: the records
    stay columns until read, then are built once; a plan pickled again before its
    records were read travels the same columns."""
    result = serial[0]
    copy = pickle.loads(pickle.dumps(result))
    assert "steps" not in vars(copy)  # not built yet
    again = pickle.loads(pickle.dumps(copy))  # re-pickled while still columns
    _same_records(copy.steps, result.steps)
    assert "steps" in vars(copy) and copy.steps is copy.steps  # built once, then kept
    assert "_step_columns" not in vars(copy)
    _same_records(again.steps, result.steps)
    assert copy.iterations.tolist() == result.iterations.tolist()
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        copy.nothing  # noqa: B018 - only "steps" is built on demand


def test_unpickled_records_read_from_threads_at_once(serial):
    """Threads reading the records of one unpickled plan at once all get the same list."""
    for _ in range(20):
        copy = pickle.loads(pickle.dumps(serial[1]))
        barrier, seen = threading.Barrier(4), []

        def read(copy=copy, barrier=barrier, seen=seen):
            barrier.wait()
            seen.append(copy.steps)

        threads = [threading.Thread(target=read) for _ in range(4)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert all(s is copy.steps for s in seen)
    _same_records(copy.steps, serial[1].steps)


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
        results = boomplan.plan_many(boom, *batch, executor=executor, method="awni", chunksize=1)
    finally:
        timer.cancel()
    assert results.interrupted
    assert results.indices == (0, 1)
    assert_same(results, serial[:2], boom)
    assert executor.pending and all(f.cancelled() for f in executor.pending)


def _failing_then(result):
    raise ValueError(f"then failed on a plan of {result.completed_steps} steps")


@pytest.mark.parametrize("where", ["default", "thread pool", "process pool"])
def test_then_runs_where_each_plan_is_planned_and_its_values_come_back_in_order(
    boom, batch, serial, where
):
    """``then=evaluate``: the figures are those evaluate gives for each serial plan, in
    input order, bit for bit, whether worked out in a worker or in the caller."""
    starts, paths = batch
    then = functools.partial(boomplan.evaluate, tip_speed=0.8)
    with contextlib.ExitStack() as stack:
        executor = {
            "default": None,
            "thread pool": stack.enter_context(cf.ThreadPoolExecutor(2)),
            "process pool": stack.enter_context(boomplan.process_pool(2)),
        }[where]
        results = boomplan.plan_many(
            boom, starts * 3, paths * 3, executor=executor, then=then, method="awni",
            chunksize=2,
        )  # fmt: skip
    assert_same(results, serial * 3, boom)
    assert results.then is not None and len(results.then) == len(results)
    for got, plan in zip(results.then, serial * 3, strict=True):
        want = boomplan.evaluate(plan, tip_speed=0.8)
        assert (got.E1, got.E2, got.actuator_work, got.duration) == (
            want.E1, want.E2, want.actuator_work, want.duration
        )  # fmt: skip
        assert got.peak_speed.tobytes() == want.peak_speed.tobytes()
    assert boomplan.plan_many(boom, *batch, progress=False, method="awni").then is None


def test_then_must_be_callable_and_its_error_propagates(boom, batch):
    with pytest.raises(boomplan.InvalidInputError, match="then must be a function"):
        boomplan.plan_many(boom, *batch, then="evaluate", progress=False)
    for executor in (None, cf.ThreadPoolExecutor(1)):
        with pytest.raises(ValueError, match="then failed on a plan of 10 steps"):
            boomplan.plan_many(boom, *batch, executor=executor, then=_failing_then)
        if executor is not None:
            executor.shutdown()


def _mid_range(boom):
    return (boom.lower + boom.upper) / 2


@pytest.mark.parametrize("where", ["thread pool", "default"])
def test_booms_of_different_joint_counts_share_one_batch(boom, where):
    """A 7-joint and a 6-joint boom (6 and 5 sections) in one batch, each plan with a
    start of its own length (a sweep over booms): plan_many refused such ragged starts
    as "not real joint angles", so ``boomplan sweep`` over the two booms failed."""
    other = boomplan.second_boom()
    assert other.nq != boom.nq
    booms, starts, paths = [], [], []
    for b, q0 in [(boom, CASES[3].start(boom)), (other, _mid_range(other))] * 2:
        booms.append(b)
        starts.append(q0)
        paths.append(boomplan.line(b.tip_position(q0), [0.5, 0, 0], step=0.1))
    expected = [boomplan.plan(b, q, p) for b, q, p in zip(booms, starts, paths, strict=True)]
    assert all(r.ok for r in expected)
    with contextlib.ExitStack() as stack:
        pool = stack.enter_context(cf.ThreadPoolExecutor(2)) if where == "thread pool" else None
        results = boomplan.plan_many(booms, starts, paths, executor=pool, progress=False)
    for got, want, b in zip(results, expected, booms, strict=True):
        assert got.boom is b and got.q.shape == (len(want.q), b.nq)
        assert got.q.tobytes() == want.q.tobytes()
    # A start of the other boom's length is named, with its boom's joints.
    with pytest.raises(boomplan.InvalidInputError, match=r"starts\[1\] must have 6 joint"):
        boomplan.plan_many(booms[:2], [starts[0], starts[0]], paths[:2], progress=False)
    with pytest.raises(boomplan.InvalidInputError, match="3 configurations given for 4"):
        boomplan.plan_many(booms, starts[:3], paths, progress=False)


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


class _RecordingPool(cf.ThreadPoolExecutor):
    """A thread pool that records what each task carried: its plans and its booms."""

    def __init__(self, workers: int = 2):
        super().__init__(workers)
        self.tasks: list[tuple[list[str], list]] = []

    def submit(self, fn, /, *args, **kwargs):
        digests, specs = args[0], args[1]
        self.tasks.append((list(digests), list(specs)))
        return super().submit(fn, *args, **kwargs)


def test_default_chunks_shrink_to_single_plans():
    from boomplan.planning.batch import GUIDED_SHARE, chunk_sizes

    assert chunk_sizes(0, 2) == []
    assert chunk_sizes(1, 2) == [1]
    for n, workers in [(6, 2), (16, 2), (64, 2), (256, 2), (100, 3), (5, 0), (1000, 8)]:
        sizes = chunk_sizes(n, workers)
        assert sum(sizes) == n and min(sizes) >= 1
        assert sizes == sorted(sizes, reverse=True)  # large first, small at the end
        remaining = n
        for size in sizes:  # each a 1/(GUIDED_SHARE · workers) share of what is left
            assert size == max(1, -(-remaining // (GUIDED_SHARE * max(workers, 1))))
            remaining -= size
        if n >= 4 * workers:
            assert sizes[-1] == 1 and sizes[0] > 1
            # few round trips: about share · ln(n) tasks, not one per plan
            assert len(sizes) <= GUIDED_SHARE * max(workers, 1) * (1 + np.log(n))


@pytest.mark.parametrize("chunksize", [None, 1, 4, 6, 50])
def test_chunks_keep_order_and_identity(boom, batch, serial, chunksize):
    # 6 plans: default (2 workers: shrinking chunks 2, 1, 1, 1, 1), single plans, 4 + 2
    # (not divisible), one chunk of all, and a chunk size above the batch size.
    with _RecordingPool(2) as pool:
        results = boomplan.plan_many(
            boom, *batch, executor=pool, method="awni", progress=False, chunksize=chunksize
        )
    assert_same(results, serial, boom)
    if chunksize is None:
        expected = [2, 1, 1, 1, 1]
    else:
        n = len(serial)
        expected = [min(chunksize, n - first) for first in range(0, n, chunksize)]
    assert [len(digests) for digests, _ in pool.tasks] == expected
    # A pool it did not start may run a chunk anywhere: each chunk carries its boom, once.
    assert all(len(specs) == 1 for _, specs in pool.tasks)


def test_one_plan_and_fewer_plans_than_workers(boom, batch, serial):
    starts, paths = batch
    one = boomplan.plan_many(boom, starts[:1], paths[:1], method="awni")  # default pool
    assert_same(one, serial[:1], boom)
    with cf.ProcessPoolExecutor(4) as pool:
        few = boomplan.plan_many(boom, starts[3:6], paths[3:6], executor=pool, method="awni")
    assert_same(few, serial[3:6], boom)
    assert few.indices == (0, 1, 2)


def test_chunks_not_divisible_on_processes(boom, batch, serial):
    with cf.ProcessPoolExecutor(2) as pool:
        results = boomplan.plan_many(
            boom, *batch, executor=pool, method="awni", progress=False, chunksize=4
        )
    assert_same(results, serial, boom)


def test_progress_bar_advances_by_chunk(boom, batch, monkeypatch):
    class Bar:
        def __init__(self, total):
            self.total, self.updates, self.closed = total, [], False

        def update(self, n):
            self.updates.append(n)

        def close(self):
            self.closed = True

    bars = []
    monkeypatch.setattr(module, "_progress_bar", lambda n: bars.append(Bar(n)) or bars[-1])
    with cf.ThreadPoolExecutor(2) as pool:
        boomplan.plan_many(boom, *batch, executor=pool, method="awni", chunksize=4)
    (bar,) = bars
    assert bar.total == 6 and sorted(bar.updates) == [2, 4] and bar.closed


def test_cancel_keeps_whole_finished_chunks(boom, batch, serial):
    executor = _StallingExecutor(finish=1)
    timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    try:
        results = boomplan.plan_many(boom, *batch, executor=executor, method="awni", chunksize=2)
    finally:
        timer.cancel()
    assert results.interrupted and results.indices == (0, 1)
    assert_same(results, serial[:2], boom)
    assert len(executor.pending) == 2 and all(f.cancelled() for f in executor.pending)


def test_chunksize_must_be_a_positive_whole_number(boom, batch):
    for bad in (0, -1, 2.0, True, "2"):
        with pytest.raises(boomplan.InvalidInputError, match="chunksize"):
            boomplan.plan_many(boom, *batch, chunksize=bad, progress=False)


def test_each_boom_is_packed_once_per_batch(boom, batch, monkeypatch):
    # Packing a boom (pickling and compressing its model) took ~1.5 ms: it was done
    # once per plan, in the caller's process, before the batch even started.
    packed = []
    original = module._BoomSpec.of
    monkeypatch.setattr(
        module._BoomSpec, "of", classmethod(lambda cls, b: packed.append(b) or original(b))
    )
    other = boomplan.paper_boom()
    starts, paths = batch
    with cf.ThreadPoolExecutor(2) as pool:
        boomplan.plan_many([boom, other] * 3, starts, paths, executor=pool, method="awni")
    assert len(packed) == 2 and packed[0] is boom and packed[1] is other


def test_a_boom_is_packed_once_and_travels_with_its_section_radii(tmp_path):
    """A boom's spec is kept for its next batches; the worker's boom gets the caller's
    section radii (obstacle clearance), also where its URDF file is not there (a
    cluster's other machine): rebuilt from the file's path they came out as the default."""
    from boomplan.model.urdf_builder import Section, boom_urdf
    from boomplan.planning.batch import _BoomSpec

    sections = [Section(10.0, 1000, 0, 90, radius=0.45), Section(8.0, 500, 0, 180, radius=0.2)]
    path = tmp_path / "two.urdf"
    path.write_text(boom_urdf("two", sections))
    boom = boomplan.load_boom(path)
    spec = _BoomSpec.of(boom)
    assert _BoomSpec.of(boom) is spec
    path.unlink()
    rebuilt = spec.build()
    np.testing.assert_array_equal(rebuilt.section_radii, [0.45, 0.2])
    assert not rebuilt.section_radii.flags.writeable
    other = boomplan.load_boom_xml(boom_urdf("two", [*sections[:1], Section(8.0, 500, 0, 180)]))
    assert _BoomSpec.of(other).digest != spec.digest  # the radii are part of the boom


def test_a_kept_process_pool_plans_batch_after_batch(boom, batch, serial):
    """boomplan.process_pool: the default pool to keep; its pipes hold a chunk's plans
    (Linux: 64 kB, about three plans, made a worker wait for the parent to read)."""
    with boomplan.process_pool(2) as pool:
        assert isinstance(pool, cf.ProcessPoolExecutor) and pool._max_workers == 2
        if hasattr(fcntl, "F_GETPIPE_SZ"):  # Linux
            for queue in (pool._call_queue, pool._result_queue):
                size = fcntl.fcntl(queue._reader.fileno(), fcntl.F_GETPIPE_SZ)
                assert size == min(PIPE_BYTES, _pipe_max())
        for _ in range(2):
            results = boomplan.plan_many(boom, *batch, executor=pool, method="awni", progress=False)
            assert_same(results, serial, boom)
    for bad in (0, -1, 1.5, True, "2"):
        with pytest.raises(boomplan.InvalidInputError, match="max_workers"):
            boomplan.process_pool(bad)


def _pipe_max() -> int:
    try:
        return int(Path("/proc/sys/fs/pipe-max-size").read_text())
    except OSError:
        return PIPE_BYTES


def test_a_copied_or_unpickled_boom_keeps_its_section_radii_read_only(tmp_path):
    """A boom is read only, so plan_many keeps its spec (radii included): a copy's or an
    unpickled boom's radii were writable, and an edit went unseen by the kept spec."""
    import copy

    from boomplan.model.urdf_builder import Section, boom_urdf

    sections = [Section(10.0, 1000, 0, 90, radius=0.45), Section(8.0, 500, 0, 180, radius=0.2)]
    boom = boomplan.load_boom_xml(boom_urdf("two", sections))
    for other in (pickle.loads(pickle.dumps(boom)), copy.deepcopy(boom), copy.copy(boom)):
        np.testing.assert_array_equal(other.section_radii, [0.45, 0.2])
        with pytest.raises(ValueError, match="read-only"):
            other.section_radii[0] = 0.9


def test_a_boom_spec_is_made_once_when_threads_plan_at_once():
    """Threads calling plan_many on one new boom at once: one spec for all, the kept one
    (each thread made and stored its own)."""
    from boomplan.planning.batch import _BoomSpec

    boom = boomplan.paper_boom()
    barrier, specs = threading.Barrier(8), []

    def pack():
        barrier.wait()
        specs.append(_BoomSpec.of(boom))

    threads = [threading.Thread(target=pack) for _ in range(8)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert len(specs) == 8 and all(spec is _BoomSpec.of(boom) for spec in specs)


def test_complex_starts_are_refused_as_by_plan(boom, batch):
    """plan refuses complex joint angles; plan_many cast them to real, dropping the
    imaginary part with only a ComplexWarning, and planned."""
    starts, paths = batch
    cases = [
        (starts[0] + 1e-3j, paths[:1]),
        (np.array(starts) + 1e-3j, paths),
        ([q + 0j for q in starts], paths),
    ]
    for bad, some in cases:
        with (
            cf.ThreadPoolExecutor(1) as pool,
            pytest.raises(boomplan.InvalidInputError, match="real"),
        ):
            boomplan.plan_many(boom, bad, some, executor=pool, progress=False)
    with pytest.raises(boomplan.InvalidInputError, match="real"):
        boomplan.plan(boom, starts[0] + 1e-3j, paths[0])


def test_a_worker_builds_the_boom_from_its_spec_not_its_file(tmp_path):
    """The spec carries the radii; a worker read the boom's file again all the same (a
    wasted parse per build) and failed where that path now holds something else."""
    from boomplan.model.urdf_builder import Section, boom_urdf
    from boomplan.planning.batch import _BoomSpec

    sections = [Section(10.0, 1000, 0, 90, radius=0.45), Section(8.0, 500, 0, 180, radius=0.2)]
    path = tmp_path / "two.urdf"
    path.write_text(boom_urdf("two", sections))
    spec = _BoomSpec.of(boomplan.load_boom(path))
    path.write_text(boom_urdf("two", sections).replace('radius="0.45"', 'radius="0,45"'))
    rebuilt = spec.build()
    np.testing.assert_array_equal(rebuilt.section_radii, [0.45, 0.2])
    assert rebuilt.source == path


def test_fat_sections_and_obstacles_plan_as_serially_everywhere():
    """A boom whose URDF cylinders are not the default radius, near obstacles: plan_many
    gives the serial plans bit for bit on a kept process pool, on threads, with mixed booms
    and one start for all (the radii change the plans, so a worker using the default shows)."""
    import re

    base = boomplan.paper_boom()
    text = re.sub(r'(<cylinder[^>]*radius=")[0-9.]+', r"\g<1>0.7", base.urdf_text)
    fat = boomplan.load_boom_xml(text)
    assert np.all(fat.section_radii == 0.7) and np.all(base.section_radii != 0.7)
    q0 = CASES[3].start(base)
    paths = [boomplan.line(base.tip_position(q0), d, step=0.1) for d in ([10, 0, 0], [0, 0, 4])]
    options = {
        "method": "wni",
        "obstacles": [
            boomplan.Box([40, -15, 0], [60, 15, 30]),
            boomplan.Capsule([21, -40, 20.5], [21, 40, 20.5], 0.05),
        ],
        "clearance": 0.5,
    }
    thin = [boomplan.plan(base, q0, p, **options) for p in paths]
    wide = [boomplan.plan(fat, q0, p, **options) for p in paths]
    assert all(a.q.tobytes() != b.q.tobytes() for a, b in zip(thin, wide, strict=True))
    mixed = [fat, base]
    with boomplan.process_pool(2) as pool:
        assert_same(boomplan.plan_many(fat, q0, paths, executor=pool, **options), wide, fat)
        results = boomplan.plan_many(mixed, q0, paths, executor=pool, chunksize=1, **options)
    with cf.ThreadPoolExecutor(2) as pool:
        threads = boomplan.plan_many(mixed, [q0, q0], paths, executor=pool, **options)
    for got in (results, threads):
        for k, (result, want) in enumerate(zip(got, [wide[0], thin[1]], strict=True)):
            assert_same([result], [want], mixed[k])


def test_a_pool_whose_pipes_cannot_be_widened_still_plans(boom, batch, serial, monkeypatch):
    """F_SETPIPE_SZ refused (over /proc/sys/fs/pipe-max-size, a container's limits): the
    pipes keep their size and the pool works."""
    if fcntl is None or not hasattr(fcntl, "F_SETPIPE_SZ"):
        pytest.skip("no F_SETPIPE_SZ on this system")
    asked = []

    def refuse(fd, command, *args):
        if command == fcntl.F_SETPIPE_SZ:
            asked.append(fd)
            raise PermissionError(1, "Operation not permitted")
        return real(fd, command, *args)

    real = fcntl.fcntl
    monkeypatch.setattr(fcntl, "fcntl", refuse)
    with boomplan.process_pool(2) as pool:
        monkeypatch.undo()
        assert len(asked) == 2
        results = boomplan.plan_many(boom, *batch, executor=pool, method="awni", progress=False)
    assert_same(results, serial, boom)


def test_ctrl_c_on_a_kept_process_pool_leaves_it_usable(boom, batch, serial):
    """Ctrl-C reaches the caller and (from a terminal) the workers too: the batch returns
    what finished and the pool's workers, which leave SIGINT to the caller, plan on."""
    starts, paths = batch
    many = len(paths) * 200
    with boomplan.process_pool(2) as pool:
        assert_same(boomplan.plan_many(boom, *batch, executor=pool, method="awni"), serial, boom)
        workers = list(pool._processes)

        def ctrl_c():
            for pid in [*workers, os.getpid()]:
                os.kill(pid, signal.SIGINT)

        timer = threading.Timer(0.3, ctrl_c)
        timer.start()
        try:
            results = boomplan.plan_many(
                boom, starts * 200, paths * 200, executor=pool, chunksize=1, method="awni"
            )
        finally:
            timer.cancel()
        assert results.interrupted and len(results) < many
        assert_same(results, [serial[k % len(serial)] for k in results.indices], boom)
        after = boomplan.plan_many(boom, *batch, executor=pool, method="awni")
        assert_same(after, serial, boom)
        assert list(pool._processes) == workers


def test_pipes_widen_to_the_systems_maximum_where_it_is_lower(tmp_path, monkeypatch):
    """Linux refuses a user more than /proc/sys/fs/pipe-max-size: the pool asked for
    PIPE_BYTES only, and where the maximum is lower its pipes kept 64 kB."""
    if fcntl is None or not hasattr(fcntl, "F_GETPIPE_SZ"):
        pytest.skip("no F_SETPIPE_SZ on this system")
    limit = 1 << 18  # 256 kB, above the 64 kB default and below PIPE_BYTES
    (tmp_path / "pipe-max-size").write_text(f"{limit}\n")
    monkeypatch.setattr(module, "_PIPE_MAX_SIZE_FILE", tmp_path / "pipe-max-size")
    real = fcntl.fcntl

    def kernel(fd, command, *args):
        if command == fcntl.F_SETPIPE_SZ and args[0] > limit:
            raise PermissionError(1, "Operation not permitted")  # as for a user
        return real(fd, command, *args)

    monkeypatch.setattr(fcntl, "fcntl", kernel)
    with boomplan.process_pool(1) as pool:
        for queue in (pool._call_queue, pool._result_queue):
            assert real(queue._reader.fileno(), fcntl.F_GETPIPE_SZ) == limit


def _cancel_at_once(progress, partial):
    """A plan callback that stops every plan after its first sub-trajectory."""
    return False


def test_the_default_plans_in_the_caller_too(boom, batch, serial, monkeypatch):
    """No executor: the caller plans chunks beside cores - 1 workers (their plans need
    no pickling), or every plan alone on one core, with no pool at all."""
    planned_here = []
    original = module._Jobs.plan_here
    monkeypatch.setattr(
        module._Jobs, "plan_here", lambda jobs, k: planned_here.append(k) or original(jobs, k)
    )
    monkeypatch.setattr(module, "_machine_cores", lambda: 2)
    starts, paths = batch
    results = boomplan.plan_many(boom, starts * 4, paths * 4, method="awni", progress=False)
    assert_same(results, serial * 4, boom)
    assert 0 < len(planned_here) < len(results)  # shared with the worker

    def no_pool(*args, **kwargs):
        raise AssertionError("a pool was started for one core")

    planned_here.clear()
    monkeypatch.setattr(module, "_process_pool", no_pool)
    monkeypatch.setattr(module, "_machine_cores", lambda: 1)
    assert_same(boomplan.plan_many(boom, *batch, method="awni"), serial, boom)
    assert planned_here == list(range(len(serial)))
    monkeypatch.setattr(module, "_machine_cores", lambda: 2)  # one plan: no pool either
    (alone,) = boomplan.plan_many(boom, starts[:1], paths[:1], method="awni")
    assert_same([alone], serial[:1], boom)


def test_a_plan_its_callback_cancels_is_a_result_not_a_ctrl_c(boom, batch, monkeypatch):
    """Planning in the caller, a plan that plan() turned into a cancelled plan because of
    a KeyboardInterrupt stops the batch; one its callback cancelled is just a result."""
    monkeypatch.setattr(module, "_machine_cores", lambda: 1)
    results = boomplan.plan_many(boom, *batch, method="awni", callback=_cancel_at_once)
    assert not results.interrupted and len(results) == len(batch[1])
    assert all(r.status is boomplan.PlanStatus.CANCELLED for r in results)
    assert not any(r.message.startswith(module.INTERRUPTED) for r in results)


#: The caller's process id and how many of its plans the Ctrl-C callback has seen.
_CALLER = {"pid": None, "plans": 0}


def _ctrl_c_in_the_caller(progress, partial):
    """A plan callback: Ctrl-C in the caller's process, halfway through its 4th plan."""
    if os.getpid() == _CALLER["pid"] and progress.k == 1:
        _CALLER["plans"] += 1
    if os.getpid() == _CALLER["pid"] and _CALLER["plans"] == 4 and progress.k == 5:
        os.kill(os.getpid(), signal.SIGINT)
    return True


def test_ctrl_c_while_the_caller_plans_returns_what_finished(boom, batch, serial, monkeypatch):
    """Ctrl-C while the caller plans (the default batch, the caller beside a worker):
    plan() turns it into a cancelled plan; the batch stops and returns the plans that
    had finished, in input order, not the one being planned."""
    monkeypatch.setattr(module, "_machine_cores", lambda: 2)
    monkeypatch.setitem(_CALLER, "pid", os.getpid())
    monkeypatch.setitem(_CALLER, "plans", 0)
    starts, paths = batch
    results = boomplan.plan_many(
        boom, starts * 20, paths * 20, method="awni", callback=_ctrl_c_in_the_caller
    )
    assert results.interrupted and _CALLER["plans"] == 4
    assert 3 <= len(results) < len(paths) * 20  # the caller's first three at least
    assert list(results.indices) == sorted(results.indices)
    assert all(r.status is boomplan.PlanStatus.COMPLETED for r in results)
    assert_same(results, [serial[k % len(serial)] for k in results.indices], boom)


_SLOW_WORKERS: dict[str, int] = {}


def _steps_planned(result):
    return result.completed_steps


def _slow_in_workers(boom, q0, path, **options):
    """plan, 50 ms slower in any process but the test's (the pool's workers)."""
    if os.getpid() != _SLOW_WORKERS["caller"]:
        time.sleep(0.05)  # a Ctrl-C raises KeyboardInterrupt here, as inside a plan
    return boomplan.plan(boom, q0, path, **options)


@pytest.mark.parametrize("pool", ["default", "kept", "kept, started while Ctrl-C was ignored"])
def test_ctrl_c_stops_the_running_chunks_of_our_pools_and_keeps_their_plans(
    boom, batch, serial, monkeypatch, pool
):
    """A KeyboardInterrupt in the caller alone (not from a terminal: e.g. a notebook's
    interrupt) while a pool worker is in the middle of a chunk, on plan_many's own pool
    and on process_pool's: plan_many sends the workers a Ctrl-C, their chunks end at
    once with the plans they had finished, and those are returned. The batch waited for
    the whole chunk (here ten 50 ms plans, and thousands of plans in a big sweep's first
    chunks) and then dropped it; the chunks queued behind, handed out before the
    Ctrl-C, stop too. A kept pool then plans the next batch whole. A kept pool whose
    workers started while the caller ignored SIGINT (its first batch in a block that
    ignores it) stops them as well once the caller takes Ctrl-C again: its workers
    kept ignoring it, and the batch waited for their whole chunks."""
    monkeypatch.setattr(module, "_machine_cores", lambda: 2)
    monkeypatch.setattr(module, "plan", _slow_in_workers)  # the workers fork with it
    monkeypatch.setitem(_SLOW_WORKERS, "caller", os.getpid())
    starts, paths = batch
    n = 10 * len(paths)
    with contextlib.ExitStack() as stack:
        executor = stack.enter_context(boomplan.process_pool(2)) if pool != "default" else None
        if pool == "kept, started while Ctrl-C was ignored":
            previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
            try:  # the workers fork with SIGINT ignored
                boomplan.plan_many(boom, *batch, executor=executor, method="awni")
            finally:
                signal.signal(signal.SIGINT, previous)
        # The first chunk, plans 0 … first-1, goes to a worker in both.
        first = module.chunk_sizes(n, 2)[0]
        timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT))
        timer.start()
        try:
            results = boomplan.plan_many(
                boom, starts * 10, paths * 10, executor=executor, method="awni",
                progress=False, then=_steps_planned,
            )  # fmt: skip
        finally:
            timer.cancel()
        assert results.interrupted and first >= 10
        assert results.then == [r.completed_steps for r in results]  # beside their plans
        from_the_worker = [k for k in results.indices if k < first]
        assert 1 <= len(from_the_worker) < first  # the running chunk, cut short
        assert from_the_worker == list(range(len(from_the_worker)))  # its first plans
        assert_same(results, [serial[k % len(serial)] for k in results.indices], boom)
        if executor is not None:
            after = boomplan.plan_many(boom, *batch, executor=executor, method="awni")
            assert not after.interrupted
            assert_same(after, serial, boom)


def _slow_and_counted_in_workers(boom, q0, path, **options):
    """_slow_in_workers, each worker plan counted in a file (one line each)."""
    if os.getpid() != _SLOW_WORKERS["caller"]:
        with open(_SLOW_WORKERS["count"], "a") as counted:
            counted.write("plan\n")
    return _slow_in_workers(boom, q0, path, **options)


def test_a_plans_error_stops_the_default_pools_running_chunks(boom, batch, monkeypatch, tmp_path):
    """The caller's first plan raises (its path does not start at the tip): the error
    propagates once the pool's worker has stopped its chunk, not after the worker has
    planned the whole chunk (here ~15 plans of 50 ms) for nothing."""
    monkeypatch.setattr(module, "_machine_cores", lambda: 2)
    monkeypatch.setattr(module, "plan", _slow_and_counted_in_workers)
    monkeypatch.setitem(_SLOW_WORKERS, "caller", os.getpid())
    monkeypatch.setitem(_SLOW_WORKERS, "count", str(tmp_path / "worker_plans"))
    starts, paths = batch
    n = 10 * len(paths)
    sizes = module.chunk_sizes(n, 2)
    paths = list(paths * 10)
    bad = sizes[0]  # the first plan of the caller's first chunk
    paths[bad] = boomplan.line(paths[bad].start + 1.0, [0.5, 0, 0], step=0.1)
    with pytest.raises(boomplan.InvalidInputError, match="path starts"):
        boomplan.plan_many(boom, starts * 10, paths, method="awni", progress=False)
    counted = tmp_path / "worker_plans"
    planned = counted.read_text().count("plan") if counted.exists() else 0
    assert planned < sizes[0] - 2  # the worker's first chunk, stopped early


def test_workers_of_a_caller_that_ignores_ctrl_c_ignore_it_too(boom, batch, serial, monkeypatch):
    """A caller that ignores SIGINT (a background job inherits it ignored): a SIGINT to
    its pool's workers (the whole process group, say) stops nothing; the batch is whole."""
    import multiprocessing

    monkeypatch.setattr(module, "_machine_cores", lambda: 2)
    monkeypatch.setattr(module, "plan", _slow_in_workers)
    monkeypatch.setitem(_SLOW_WORKERS, "caller", os.getpid())

    def ctrl_c_to_the_workers():
        for child in multiprocessing.active_children():
            os.kill(child.pid, signal.SIGINT)

    starts, paths = batch
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    timer = threading.Timer(0.3, ctrl_c_to_the_workers)
    try:
        timer.start()
        results = boomplan.plan_many(boom, starts * 10, paths * 10, method="awni", progress=False)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    assert not results.interrupted
    assert_same(results, serial * 10, boom)


@pytest.mark.parametrize("cores", [2, 3])
def test_a_batch_of_as_many_plans_as_cores_plans_one_in_the_caller(
    boom, batch, serial, monkeypatch, cores
):
    """One plan per core: each worker takes one and the caller the last, not a worker
    two while the caller waits (all the chunks in flight went to the pool)."""
    planned_here = []
    original = module._Jobs.plan_here
    monkeypatch.setattr(
        module._Jobs, "plan_here", lambda jobs, k: planned_here.append(k) or original(jobs, k)
    )
    monkeypatch.setattr(module, "_machine_cores", lambda: cores)
    starts, paths = batch
    results = boomplan.plan_many(boom, starts[:cores], paths[:cores], method="awni")
    assert_same(results, serial[:cores], boom)
    assert planned_here == [cores - 1]


def test_ctrl_c_while_the_default_pool_shuts_down_keeps_the_plans(boom, batch, serial, monkeypatch):
    """A Ctrl-C while plan_many's own pool shuts down (the batch planned) does not drop the
    plans: they are returned, marked interrupted, and the pool's workers have exited."""
    import multiprocessing

    made = module._process_pool

    def pool_interrupted_at_shutdown(workers, specs):
        pool = made(workers, specs)
        shutdown = pool.shutdown

        def ctrl_c_then_shutdown(*args, **kwargs):
            if not calls:  # as a Ctrl-C in the wait: the shutdown begun, not waited for
                calls.append(1)
                shutdown(wait=False, cancel_futures=True)
                raise KeyboardInterrupt
            return shutdown(*args, **kwargs)

        pool.shutdown = ctrl_c_then_shutdown
        return pool

    calls: list[int] = []
    monkeypatch.setattr(module, "_process_pool", pool_interrupted_at_shutdown)
    monkeypatch.setattr(module, "_machine_cores", lambda: 2)
    # Children of earlier tests' pools may still be exiting: only this batch's count.
    before = set(multiprocessing.active_children())
    results = boomplan.plan_many(boom, *batch, method="awni", progress=False)
    assert calls and results.interrupted and results.indices == tuple(range(len(serial)))
    assert_same(results, serial, boom)
    assert set(multiprocessing.active_children()) <= before


def test_a_ctrl_c_cutting_the_pools_shutdown_short_waits_for_its_manager_thread(
    boom, batch, serial, monkeypatch
):
    """After a Ctrl-C cut the pool's shutdown short, CPython's manager thread goes on
    joining the workers while plan_many joins them too. plan_many returns once that thread
    has ended: before, a worker that thread had reaped first was still in
    multiprocessing.active_children() for a moment (the test above failed 1 time in 8
    with both cores busy). Here the thread is held for 0.3 s after it joined the workers."""
    made = module._process_pool
    managers: list = []

    def pool_interrupted_at_shutdown(workers, specs):
        pool = made(workers, specs)
        shutdown = pool.shutdown

        def ctrl_c_then_shutdown(*args, **kwargs):
            if not managers:
                manager = pool._executor_manager_thread
                managers.append(manager)
                join_internals = manager.join_executor_internals

                def slowly() -> None:
                    join_internals()
                    time.sleep(0.3)

                manager.join_executor_internals = slowly
                shutdown(wait=False, cancel_futures=True)
                raise KeyboardInterrupt
            return shutdown(*args, **kwargs)

        pool.shutdown = ctrl_c_then_shutdown
        return pool

    monkeypatch.setattr(module, "_process_pool", pool_interrupted_at_shutdown)
    monkeypatch.setattr(module, "_machine_cores", lambda: 2)
    results = boomplan.plan_many(boom, *batch, method="awni", progress=False)
    assert managers and results.interrupted
    assert_same(results, serial, boom)
    assert not managers[0].is_alive()


def test_ctrl_c_as_the_default_pool_starts_leaves_no_worker_behind(
    boom, batch, serial, monkeypatch
):
    """A Ctrl-C just as a worker of plan_many's own pool has forked (before the pool has
    recorded it): the batch returns, interrupted, and no worker is left (one left unknown
    to the pool was never stopped, and the interpreter's exit waited for it forever)."""
    import multiprocessing

    made = module._process_pool

    def pool_interrupted_at_start(workers, specs):
        pool = made(workers, specs)
        context = pool._mp_context

        class Process(context.Process):
            def start(self):
                super().start()
                os.kill(os.getpid(), signal.SIGINT)  # raised as start returns

        class Context:
            def __getattr__(self, name):
                return getattr(context, name)

        Context.Process = Process
        pool._mp_context = Context()
        return pool

    monkeypatch.setattr(module, "_process_pool", pool_interrupted_at_start)
    monkeypatch.setattr(module, "_machine_cores", lambda: 2)
    starts, paths = batch
    before = set(multiprocessing.active_children())  # earlier tests' may still be exiting
    results = boomplan.plan_many(boom, starts * 4, paths * 4, method="awni", progress=False)
    assert results.interrupted  # raised as the pool started, or soon after in the batch
    assert_same(results, [serial[k % len(serial)] for k in results.indices], boom)
    assert set(multiprocessing.active_children()) <= before


class _CtrlCTwiceExecutor(cf.Executor):
    """Ctrl-C at the second submit, and again when the batch cancels the first task."""

    def __init__(self):
        self.shut = False
        self.submitted = 0

    def submit(self, fn, /, *args, **kwargs):
        self.submitted += 1
        if self.submitted == 2:
            raise KeyboardInterrupt
        return _CancelRaises()

    def shutdown(self, wait=True, *, cancel_futures=False):
        self.shut = True


class _CancelRaises(cf.Future):
    def cancel(self):
        raise KeyboardInterrupt


def test_a_second_ctrl_c_never_shuts_the_callers_executor_down(boom, batch):
    """A Ctrl-C in the batch's own Ctrl-C handling ends the batch (interrupted) but leaves
    an executor the caller gave alone: only plan_many's own pool is shut down."""
    executor = _CtrlCTwiceExecutor()
    results = boomplan.plan_many(boom, *batch, executor=executor, chunksize=1, method="awni")
    assert results.interrupted and len(results) == 0
    assert not executor.shut


class _PoolSpy:
    """Records when plan_many makes its own pool, and when the caller plans."""

    def __init__(self, monkeypatch):
        self.log: list[str] = []
        make, plan_here = module._process_pool, module._Jobs.plan_here

        def making(*args, **kwargs):
            self.log.append("pool")
            return make(*args, **kwargs)

        def planning(jobs, k):
            self.log.append(f"caller {k}")
            return plan_here(jobs, k)

        monkeypatch.setattr(module, "_process_pool", making)
        monkeypatch.setattr(module._Jobs, "plan_here", planning)
        monkeypatch.setattr(module, "_machine_cores", lambda: 2)


def test_a_small_batch_is_planned_in_the_caller_alone(boom, batch, serial, monkeypatch):
    # Six paths of 10 targets, as shipped: a pool would cost more than it gives (its
    # start-up ~40 ms against ~25 ms of plans), so the caller plans them all.
    monkeypatch.setattr(module, "POOL_SURE_TARGETS", SURE_TARGETS)
    monkeypatch.setattr(module, "POOL_MIN_SECONDS", MIN_SECONDS)
    spy = _PoolSpy(monkeypatch)
    starts, paths = batch
    results = boomplan.plan_many(boom, starts, paths, method="awni", progress=False)
    assert spy.log == [f"caller {k}" for k in range(len(paths))]
    assert_same(results, serial, boom)


def test_a_small_batch_whose_first_plan_shows_enough_work_starts_the_pool(
    boom, batch, serial, monkeypatch
):
    # The caller plans the first plan, timed; when the rest would take
    # POOL_MIN_SECONDS or more at that pace (here: any time), the pool plans beside it.
    monkeypatch.setattr(module, "POOL_SURE_TARGETS", SURE_TARGETS)
    monkeypatch.setattr(module, "POOL_MIN_SECONDS", 0.0)
    spy = _PoolSpy(monkeypatch)
    starts, paths = batch
    results = boomplan.plan_many(
        boom, starts * 3, paths * 3, method="awni", progress=False, then=_steps_planned
    )
    assert spy.log[:2] == ["caller 0", "pool"]
    assert len([entry for entry in spy.log if entry.startswith("caller")]) < len(paths) * 3
    assert_same(results, serial * 3, boom)
    assert results.then == [r.completed_steps for r in serial * 3]


def test_a_big_batch_starts_the_pool_before_any_plan(boom, batch, serial, monkeypatch):
    starts, paths = batch
    monkeypatch.setattr(module, "POOL_SURE_TARGETS", sum(p.n_steps for p in paths))
    monkeypatch.setattr(module, "POOL_MIN_SECONDS", math.inf)  # not asked
    spy = _PoolSpy(monkeypatch)
    results = boomplan.plan_many(boom, starts, paths, method="awni", progress=False)
    assert spy.log[0] == "pool"
    assert_same(results, serial, boom)


def _ctrl_c_in_the_first_plan(progress, partial):
    """A plan callback: Ctrl-C halfway through the caller's first plan."""
    if os.getpid() == _CALLER["pid"] and progress.k == 5:
        os.kill(os.getpid(), signal.SIGINT)
    return True


def test_ctrl_c_while_the_caller_times_the_first_plan_returns_no_plan(boom, batch, monkeypatch):
    monkeypatch.setattr(module, "POOL_SURE_TARGETS", SURE_TARGETS)
    spy = _PoolSpy(monkeypatch)
    monkeypatch.setitem(_CALLER, "pid", os.getpid())
    starts, paths = batch
    results = boomplan.plan_many(
        boom, starts, paths, method="awni", callback=_ctrl_c_in_the_first_plan, then=len
    )
    assert results.interrupted and list(results) == [] and results.then == []
    assert spy.log == ["caller 0"]  # no pool was started


@pytest.mark.parametrize("where", ["packing the boom", "starting the pool"])
def test_ctrl_c_between_the_timed_first_plan_and_the_pool_keeps_that_plan(
    boom, batch, serial, monkeypatch, where
):
    # The caller had planned the first plan when the Ctrl-C came: it is a finished plan
    # (the batch returned none: interrupted, empty, or a bare KeyboardInterrupt).
    monkeypatch.setattr(module, "POOL_SURE_TARGETS", SURE_TARGETS)
    monkeypatch.setattr(module, "POOL_MIN_SECONDS", 0.0)  # the pool pays
    monkeypatch.setattr(module, "_machine_cores", lambda: 2)

    def ctrl_c(*args, **kwargs):
        raise KeyboardInterrupt

    if where == "packing the boom":
        monkeypatch.setattr(module._BoomSpec, "of", classmethod(ctrl_c))
    else:
        monkeypatch.setattr(module, "_start_workers", ctrl_c)
    starts, paths = batch
    results = boomplan.plan_many(
        boom, starts, paths, method="awni", progress=False, then=_steps_planned
    )
    assert results.interrupted and results.indices == (0,)
    assert_same(results, serial[:1], boom)
    assert results.then == [serial[0].completed_steps]


@pytest.mark.parametrize(("cores", "plans", "pool"), [(2, 2, []), (4, 3, [1])])
def test_after_the_timed_first_plan_no_worker_waits_for_want_of_a_plan(
    boom, batch, serial, monkeypatch, cores, plans, pool
):
    # After the caller's first plan, plans - 1 are left: a pool of cores - 1 workers
    # beside the caller had idle workers; with one plan left, the pool took it and the
    # caller waited for it (the serial time, plus the pool's start-up).
    monkeypatch.setattr(module, "POOL_SURE_TARGETS", SURE_TARGETS)
    monkeypatch.setattr(module, "POOL_MIN_SECONDS", 0.0)  # the pool pays
    spy = _PoolSpy(monkeypatch)
    monkeypatch.setattr(module, "_machine_cores", lambda: cores)
    made, sizes = module._process_pool, []

    def making(workers, specs):
        sizes.append(workers)
        return made(workers, specs)

    monkeypatch.setattr(module, "_process_pool", making)
    starts, paths = batch
    results = boomplan.plan_many(boom, starts[:plans], paths[:plans], method="awni")
    assert sizes == pool
    assert spy.log[0] == "caller 0" and (pool or spy.log == ["caller 0", "caller 1"])
    assert_same(results, serial[:plans], boom)


def _first_plan_stops_at_its_first_target(progress, partial):
    """A plan callback: the caller's first plan spends 5 ms on its first target and is
    cancelled there (as a plan that fails early); every other plan runs whole."""
    if os.getpid() == _CALLER["pid"] and _CALLER["plans"] == 0:
        _CALLER["plans"] += 1
        time.sleep(0.005)
        return False
    return True


def test_a_first_plan_that_stops_early_is_timed_per_target_it_planned(boom, batch, monkeypatch):
    # Its 5 ms over all its path's 100 targets made the other 500 look like 25 ms, below
    # POOL_MIN_SECONDS: no pool; at its pace per target planned (one), they are 2.5 s.
    monkeypatch.setattr(module, "POOL_SURE_TARGETS", SURE_TARGETS)
    monkeypatch.setattr(module, "POOL_MIN_SECONDS", MIN_SECONDS)
    monkeypatch.setitem(_CALLER, "pid", os.getpid())
    monkeypatch.setitem(_CALLER, "plans", 0)
    spy = _PoolSpy(monkeypatch)
    starts, paths = batch
    paths = [boomplan.line(p.start, p.points[-1] - p.start, step=0.01) for p in paths]
    results = boomplan.plan_many(
        boom, starts, paths, method="awni", progress=False,
        callback=_first_plan_stops_at_its_first_target,
    )  # fmt: skip
    assert spy.log[:2] == ["caller 0", "pool"]
    assert results[0].status is boomplan.PlanStatus.CANCELLED
    rest = zip(starts[1:], paths[1:], strict=True)
    assert_same(results[1:], [boomplan.plan(boom, q, p, method="awni") for q, p in rest], boom)
