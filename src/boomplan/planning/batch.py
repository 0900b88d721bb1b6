"""Many plans at once: :func:`plan_many` on a process pool, a Dask cluster or any executor.

Each plan is an independent call of :func:`boomplan.plan` (the sub-trajectory loop of
Liu et al. (2023), Algorithm 1), so a batch parallelises by plan. The results are those
of serial ``plan`` calls, in input order: same joint trajectories bit for bit, statuses
and events; only ``planning_time`` differs.

Given no executor, plan_many makes a process pool of one worker fewer than the cores
and plans in the caller too: the caller would otherwise only wait, and its own plans
need no pickling either way (a result costs ~0.2 ms to pickle in a worker and as much
to unpickle in the caller, on the cores the workers plan on); on one core, or for one
plan, no pool is started at all, nor for a small batch: starting one, its workers'
first plans and its shutdown cost ~40 ms on the 2-core development VM, more than 16
plans of 100 targets gain from it (0.8-0.9× serial); below ``POOL_SURE_TARGETS``
targets the caller plans the first plan alone, and starts the pool only if at that
pace (per target it planned) the rest would take ``POOL_MIN_SECONDS`` or more, with a
worker at most per plan left beside the caller's. With an executor given, the
caller only hands out and gathers (a Dask cluster's client may be a laptop).

What travels:

* the plans in chunks: a task plans several consecutive plans, so that a plan of
  ~20 ms does not pay a submission round trip of its own. A given ``chunksize`` fixes
  their size; by default the chunks shrink (guided self-scheduling, Polychronopoulos
  and Kuck, IEEE Trans. Computers 36(12), 1987): each takes 1/(``GUIDED_SHARE`` ·
  workers) of the plans not yet handed out, so the first are large and the last hold
  one plan each, and a worker that finishes early waits about one plan, not one chunk,
  for the others (with Pool.map's four equal chunks per worker that wait cost ~10 % of
  a 64-plan batch on 2 processes);
* the boom: its Pinocchio model pickled and compressed (about 1 kB for the bundled
  boom) with its tip, slew and section radii (a cluster's worker may not have its URDF
  file), packed once per boom and kept while the boom lives; rebuilt into a
  :class:`BoomModel` on the worker and cached there under a digest of all that, so
  each worker (thread) builds it once. The pool plan_many makes installs it once per
  worker with an initializer and its tasks carry only the digest; with any other
  executor (:func:`process_pool`'s, Dask ``client.get_executor()``, a Ray adapter, a user's
  pool), which says nothing of which worker runs a task, each chunk carries the
  compressed bytes of its booms;
* per chunk, its starts and paths and the plan options;
* the results, without their boom (a pickled BoomModel carries its Pinocchio data,
  ~250 kB) and path: the caller's boom and path objects are put back on arrival, so
  that ``result.path is paths[k]`` as after a serial ``plan``; with ``then``, each
  beside the value ``then`` gave for it in the worker.
"""

from __future__ import annotations

import _thread
import concurrent.futures as cf
import contextlib
import dataclasses
import hashlib
import math
import multiprocessing
import os
import pickle
import queue
import signal
import threading
import time
import weakref
import zlib
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from boomplan.errors import InvalidInputError
from boomplan.model.boom import BoomModel
from boomplan.paths import TipPath
from boomplan.planning.planner import INTERRUPTED, plan
from boomplan.result import PlanResult, PlanStatus
from boomplan.validation import boolean

__all__ = ["PIPE_BYTES", "BatchResults", "plan_many", "process_pool"]

#: Batches of at least this many plans show a progress bar (when tqdm is installed).
PROGRESS_MIN_PLANS = 8

#: Guided chunks (``chunksize`` not given): each takes 1/(GUIDED_SHARE · workers) of the
#: plans not yet handed out, so ~GUIDED_SHARE · workers · ln(n) tasks in all.
GUIDED_SHARE = 2

#: Serial work, s, from which plan_many's own pool (no executor given) is worth its cost:
#: starting it (a fork), its worker's first plans (building the boom, first touches of
#: the memory it inherited) and its shutdown take ~40 ms on the 2-core development VM,
#: and the pool at best halves the rest: it pays from ~90 ms (measured: 16 plans of 100
#: targets, ~70 ms serially, ran at 0.79-0.90× serial through a pool, 24 at 1.0-1.14×).
POOL_MIN_SECONDS = 0.1

#: Targets (sub-trajectories, all plans together) from which plan_many starts its own
#: pool at once: the fastest planner here takes ~35 µs a target, so from 4000 the
#: batch is ~0.14 s or more of serial work; below, the caller times the first plan.
POOL_SURE_TARGETS = 4000

#: Booms a worker keeps built (least recently used dropped first).
_CACHE_SIZE = 8


class BatchResults(list[PlanResult]):
    """The plans of a batch, in input order.

    Attributes:
        indices: Position in the input of each plan held (``range(n)`` unless interrupted).
        interrupted: True when the batch was cancelled (KeyboardInterrupt) before it
            finished: the list then holds only the plans that had finished, in input order.
        then: With plan_many's ``then``, its value for each plan held, in the same
            order; else None.
    """

    def __init__(
        self,
        results: Sequence[PlanResult],
        indices: Sequence[int],
        interrupted: bool,
        then: Sequence[Any] | None = None,
    ):
        super().__init__(results)
        self.indices: tuple[int, ...] = tuple(indices)
        self.interrupted = interrupted
        self.then: list[Any] | None = None if then is None else list(then)

    @classmethod
    def _of(
        cls, done: dict[int, tuple[PlanResult, Any]], indices: Sequence[int], interrupted: bool,
        then: bool,
    ) -> BatchResults:  # fmt: skip
        """The plans (and ``then`` values) of ``done`` at ``indices``."""
        values = [done[k][1] for k in indices] if then else None
        return cls([done[k][0] for k in indices], indices, interrupted, values)


@dataclass(frozen=True)
class _BoomSpec:
    """A boom as it travels to a worker: its Pinocchio model, pickled and compressed."""

    digest: str
    model_bytes: bytes
    tip: str
    slew: str | None
    source: Any
    section_radii: tuple[float, ...]  # the caller's: a cluster's worker may not have its file

    @classmethod
    def of(cls, boom: BoomModel) -> _BoomSpec:
        """The boom's spec, made once per boom (a BoomModel is read only) and kept."""
        with _SPECS_LOCK:
            spec = _SPECS.get(boom)
        if spec is None:  # pickling and compressing a model takes ~1.5 ms
            blob = zlib.compress(
                pickle.dumps(boom.pinocchio_model, protocol=pickle.HIGHEST_PROTOCOL)
            )
            slew = None if boom.slew_index is None else boom.joint_names[boom.slew_index]
            radii = tuple(boom.section_radii.tolist())
            key = hashlib.sha256(blob + repr((boom.tip_frame, slew, radii)).encode()).hexdigest()
            spec = cls(key, blob, boom.tip_frame, slew, boom.source, radii)
            with _SPECS_LOCK:  # a thread that packed it meanwhile: keep the first
                spec = _SPECS.setdefault(boom, spec)
        return spec

    def build(self) -> BoomModel:
        model = pickle.loads(zlib.decompress(self.model_bytes))
        # No source: the radii come with the spec, not from a file this machine may not
        # have (or have changed); the source is only named.
        boom = BoomModel(model, tip=self.tip, slew=self.slew)
        boom._set_section_radii(np.array(self.section_radii))
        boom.source = self.source
        return boom


# Each boom's spec, while the boom lives (BoomModel is hashed by identity).
_SPECS: weakref.WeakKeyDictionary[BoomModel, _BoomSpec] = weakref.WeakKeyDictionary()
_SPECS_LOCK = threading.Lock()


# Built booms, by digest, per thread: a worker serves many tasks, and a Dask worker runs
# several threads, each of which gets a boom (and Pinocchio data) of its own.
_LOCAL = threading.local()


def _worker_boom(digest: str, spec: _BoomSpec | None) -> BoomModel:
    cache: dict[str, BoomModel] = _LOCAL.__dict__.setdefault("booms", {})
    boom = cache.pop(digest, None)
    if boom is None:
        if spec is None:
            raise RuntimeError(f"boom {digest[:12]} was not installed on this worker")
        boom = spec.build()
    cache[digest] = boom  # most recently used last
    while len(cache) > _CACHE_SIZE:
        del cache[next(iter(cache))]
    return boom


def _install(specs: Sequence[_BoomSpec], control: _PoolControl | None = None) -> None:
    """Initializer of plan_many's pools: build the booms once; a Ctrl-C stops the chunk
    being planned, not the worker (see :func:`_on_ctrl_c`). ``control``: what the
    caller tells the workers of a Ctrl-C (:class:`_PoolControl`).

    With ``control``, the handler goes in even where the worker inherited SIGINT
    ignored (a caller that ignored it when the pool started: a background job, a block
    that ignores it): it acts only on the caller's own Ctrl-C, dated in ``control``, so
    a SIGINT to the process group alone still stops nothing, while a kept pool's
    workers stop their chunks once the caller takes Ctrl-C again (they kept ignoring
    it, and the batch waited for their whole chunks). Without it, a worker of a caller
    that ignores SIGINT ignores it too."""
    # A forked worker inherits the caller's state, which a thread of the caller
    # planning a chunk (a ThreadPoolExecutor batch) leaves half set: start afresh.
    _ChunkInterrupt.handed_out, _ChunkInterrupt.planning = math.inf, False
    _ChunkInterrupt.last_ctrl_c, _ChunkInterrupt.control = -math.inf, control
    if control is not None or signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:
        signal.signal(signal.SIGINT, _on_ctrl_c)
    if control is not None:
        with control.ready.get_lock():  # the workers only: the caller reads without it
            free = [k for k, pid in enumerate(control.ready) if pid == 0]
            if free:
                control.ready[free[0]] = os.getpid()
        # A Ctrl-C that came as this worker started, which the caller did not signal.
        _ChunkInterrupt.last_ctrl_c = max(_ChunkInterrupt.last_ctrl_c, control.ctrl_c.value)
    for spec in specs:
        _worker_boom(spec.digest, spec)


class _ChunkInterrupt:
    """A pool worker's state for Ctrl-C (SIGINT; one per process: a worker plans one
    chunk at a time, in its main thread, where Python runs signal handlers). Times are
    ``time.monotonic()``, the machine's clock, the same in the caller and its workers."""

    handed_out = math.inf  # when the caller submitted the chunk being planned
    last_ctrl_c = -math.inf
    planning = False  # a plan of the chunk is running: stop it
    control: _PoolControl | None = None  # the pool's, shared with the caller


def _on_ctrl_c(signum: int, frame: Any) -> None:
    """A pool worker's SIGINT handler: the terminal's Ctrl-C reaches the pool's workers
    with the caller, and plan_many signals its own pool's workers when the caller has
    one. A chunk handed out before it ends at once, with the plans it has finished (the
    plan being planned is dropped: plan turns the KeyboardInterrupt into a cancelled
    plan), instead of the caller's waiting for it, or the worker's ending (a
    KeyboardInterrupt outside a plan would end it and break the pool); a chunk handed
    out later (the next batch on a kept pool) plans as usual. A second Ctrl-C is not
    raised inside plan's own handling of the first.

    Its time is the caller's, written before it signals (:class:`_PoolControl`), not
    this handler's: a signal handled late (a worker not yet scheduled on a busy machine)
    stopped the next batch's first chunk, handed out meanwhile (1 run in ~10 of the
    kept-pool Ctrl-C test). The terminal's Ctrl-C alone then stops nothing: it reaches
    the caller, which signals the workers."""
    control = _ChunkInterrupt.control
    sent = time.monotonic() if control is None else control.ctrl_c.value
    first = _ChunkInterrupt.last_ctrl_c < _ChunkInterrupt.handed_out
    _ChunkInterrupt.last_ctrl_c = max(_ChunkInterrupt.last_ctrl_c, sent)
    if first and _ChunkInterrupt.planning and sent >= _ChunkInterrupt.handed_out:
        raise KeyboardInterrupt


def _plan_chunk(
    digests: Sequence[str],
    specs: Sequence[_BoomSpec],
    starts: Sequence[np.ndarray],
    paths: Sequence[TipPath],
    options: dict[str, Any],
    handed_out: float | None = None,
    then: Callable[[PlanResult], Any] | None = None,
) -> list[PlanResult] | list[tuple[PlanResult, Any]]:
    """Consecutive plans on a worker; the results travel back without boom and path
    (with ``then``, each as a pair with ``then(result)``, run here, before that).

    ``specs`` are the chunk's booms for a worker that may not have built them yet
    (empty when the default pool installed them at start-up); ``handed_out``, when the
    caller submitted the chunk (``time.monotonic()``; None: now). Fewer results than
    plans: a Ctrl-C came after that and stopped the chunk (in a worker of plan_many's
    pools, :func:`_on_ctrl_c`); the results are the chunk's first plans.
    """
    carried = {spec.digest: spec for spec in specs}
    results: list[Any] = []
    # Values go back pickled from a process pool's worker; a thread pool's stay put.
    in_a_child = multiprocessing.parent_process() is not None
    _ChunkInterrupt.handed_out = time.monotonic() if handed_out is None else handed_out
    try:
        for digest, q0, path in zip(digests, starts, paths, strict=True):
            boom = _worker_boom(digest, carried.get(digest))
            if _ChunkInterrupt.last_ctrl_c >= _ChunkInterrupt.handed_out:
                break
            _ChunkInterrupt.planning = True
            result = plan(boom, q0, path, **options)
            _ChunkInterrupt.planning = False
            if result.status is PlanStatus.CANCELLED and result.message.startswith(INTERRUPTED):
                break  # not the plan a serial call makes
            value = None if then is None else then(result)
            if then is not None and in_a_child:
                _check_travels(then, value)
            result.boom = result.path = None  # type: ignore[assignment]  # the caller's
            results.append(result if then is None else (result, value))
    except KeyboardInterrupt:  # raised just outside plan's own handling: the same
        pass
    finally:
        _ChunkInterrupt.planning = False
        _ChunkInterrupt.handed_out = math.inf
    return results


def _check_travels(then: Callable[[PlanResult], Any], value: Any) -> None:
    """``then``'s value pickles, to go back from a worker process (the pickling error of
    a result sent back names nothing of ``then``)."""
    error = _pickling_error(value)
    if error is not None:
        raise InvalidInputError(
            f"then={then!r:.80}: its value for a plan must pickle to come back from the "
            f"worker that planned it ({error})"
        )


def _check_then(then: Any, executor: cf.Executor | None) -> None:
    """``then`` is a function that can travel to ``executor``'s processes."""
    if then is not None and not callable(then):
        raise InvalidInputError(
            f"then must be a function of a PlanResult or None, got {type(then).__name__}"
        )
    if then is not None and (executor is None or isinstance(executor, cf.ProcessPoolExecutor)):
        error = _pickling_error(then)  # before any plan: the pool fails its first chunk
        if error is not None:
            raise InvalidInputError(
                f"then={then!r:.80} must pickle to run in a process pool's workers "
                f"(a module-level function or a functools.partial of one): {error}"
            )


def _pickling_error(value: Any) -> Exception | None:
    """Why ``value`` does not pickle, or None."""
    try:
        pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)
    except (pickle.PicklingError, TypeError, AttributeError) as error:
        return error
    return None


def plan_many(
    boom: BoomModel | Sequence[BoomModel],
    starts: np.ndarray | Sequence[Any],
    paths: Sequence[TipPath],
    *,
    executor: cf.Executor | None = None,
    progress: bool = True,
    chunksize: int | None = None,
    then: Callable[[PlanResult], Any] | None = None,
    **plan_options: Any,
) -> BatchResults:
    """Plan many paths, in parallel: ``[plan(boom, q0, path, **plan_options) ...]``.

    Args:
        boom: The boom, or one boom per plan.
        starts: Start configurations, rad: one for all, or one per path (an (n, nq)
            array, or a sequence whose configurations may differ in length when the
            booms do: each is checked against its own boom).
        paths: Tip paths, each starting at the tip of its start.
        executor: Where the plans run: any :class:`concurrent.futures.Executor`
            (:func:`process_pool`'s, a ``ProcessPoolExecutor``, Dask's
            ``client.get_executor()``, Ray through a six-line adapter (README's
            "Many plans"; Ray ships no Executor)). None: the caller and a process pool of
            the machine's cores but one (shut down on return), or the caller alone on
            one core, for one plan, or for a batch whose first plan shows the rest
            would take less than ``POOL_MIN_SECONDS`` serially (see
            ``POOL_SURE_TARGETS``).
        progress: Show a progress bar (tqdm, if installed) for batches of
            ``PROGRESS_MIN_PLANS`` plans or more; it advances as chunks finish (plan by
            plan in the caller).
        chunksize: Plans per task (consecutive plans, planned one after the other
            on one worker). None: shrinking chunks (:func:`chunk_sizes`) for the
            workers of the pool, the Dask cluster's threads, or the machine's cores
            for an executor that does not say. 1 submits every plan alone.
        then: A function of a finished plan (e.g. ``boomplan.evaluate``, or a
            ``functools.partial`` of it), run where the plan was planned, a worker or
            the caller: the work runs in parallel with the plans' and only its value
            travels back; the values are in the result's ``then``. It must pickle.
        **plan_options: Passed to every :func:`boomplan.plan` call (method,
            formulation, solver, tolerance, method options…); they must pickle.

    Returns:
        The plans in input order (a list). If the batch is cancelled (Ctrl-C,
        KeyboardInterrupt), the chunks not yet started are cancelled and the list holds
        the plans that had finished, with ``interrupted`` True and their input positions
        in ``indices``; the plans being planned are left out. On plan_many's own pool
        (no executor given) and :func:`process_pool`'s, the caller sends the workers a
        Ctrl-C: the chunks they are planning end within a plan, and the plans they had
        finished are kept (a pool shared by batches of other threads: theirs stop too).
        With any other executor, the plans of a chunk still running are left out.

    Raises:
        InvalidInputError: mismatched lengths or wrong types; the first plan to raise
            (bad input) stops the batch and its error propagates (with no executor
            given, once its pool's workers have stopped their running chunks).
    """
    if not isinstance(paths, Sequence) or isinstance(paths, str | bytes):
        raise InvalidInputError(
            f"paths must be a sequence of TipPath (see boomplan.line), got {type(paths).__name__}"
        )
    paths = list(paths)
    progress = boolean("progress", progress)
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise InvalidInputError(
            f"executor must be a concurrent.futures.Executor or None, got {type(executor).__name__}"
        )
    booms = _per_plan("boom", boom, len(paths), BoomModel)
    starts_list = _checked_starts(booms, _starts(starts, len(paths)))
    for k, path in enumerate(paths):
        if not isinstance(path, TipPath):
            raise InvalidInputError(
                f"paths[{k}] must be a TipPath (see boomplan.line), got {type(path).__name__}"
            )
    _check_then(then, executor)
    if chunksize is not None and (
        isinstance(chunksize, bool) or not isinstance(chunksize, int) or chunksize < 1
    ):
        raise InvalidInputError(f"chunksize must be a whole number ≥ 1 or None, got {chunksize!r}")
    n = len(paths)
    own = executor is None
    # The default: the caller plans beside cores - 1 worker processes (its own plans
    # need no pickling, and it would otherwise only wait), or alone on one core.
    workers = min(_machine_cores(), max(n, 1)) - 1 if own else 0
    jobs = _Jobs(booms, [None] * n, starts_list, paths, plan_options, own, then)
    done: dict[int, tuple[PlanResult, Any]] = {}  # by input position, as they finish
    try:  # a Ctrl-C from the first plan the caller times on keeps the plans finished
        if workers > 0 and sum(path.n_steps for path in paths) < POOL_SURE_TARGETS:
            # n - 1 plans left for the caller and the workers: a worker more has none
            # (one plan left: the pool took it while the caller waited for it).
            workers = min(workers, n - 2) if _pool_pays(jobs, done) else 0
        jobs, specs = _with_specs(jobs, not own or workers > 0)
        participants = workers + 1 if executor is None else _executor_workers(executor)
        rest = n - len(done)
        sizes = [chunksize] * math.ceil(rest / chunksize) if chunksize else None
        if own and workers > 0:
            executor = _process_pool(workers, specs)
            _start_workers(executor)
        results = _run(
            executor,
            jobs,
            _chunks(sizes or chunk_sizes(rest, participants), n, len(done)),
            progress,
            2 * workers if own else None,
            _ctrl_c_to_workers(executor)
            if executor is not None and executor in _OUR_POOLS
            else None,
            done,
        )
    except KeyboardInterrupt:  # as the pool started, or a second one in _run's handler
        if own and executor is not None:  # never the caller's executor
            _shut_down(executor)
        return BatchResults._of(done, sorted(done), True, then is not None)
    except BaseException:
        if own and executor is not None:
            # A plan's error ends the batch: the workers' running chunks too, at once
            # (the shutdown waited for them, thousands of plans in a big sweep's first).
            with contextlib.suppress(KeyboardInterrupt):
                _ctrl_c_to_workers(executor)()
            _shut_down(executor)
        raise
    if own and executor is not None and _shut_down(executor):
        results.interrupted = True  # Ctrl-C came as the pool shut down: say so, keep the plans
    return results


def _with_specs(jobs: _Jobs, pack: bool) -> tuple[_Jobs, list[_BoomSpec]]:
    """``jobs`` with each boom's travelling spec when ``pack`` (packed once per boom),
    and the batch's distinct specs."""
    specs: dict[int, _BoomSpec] = {}
    if pack:
        for b in jobs.booms:
            if id(b) not in specs:
                specs[id(b)] = _BoomSpec.of(b)
    unique = list({spec.digest: spec for spec in specs.values()}.values())
    return dataclasses.replace(jobs, specs=[specs.get(id(b)) for b in jobs.booms]), unique


def _pool_pays(jobs: _Jobs, done: dict[int, tuple[PlanResult, Any]]) -> bool:
    """Plan the batch's first plan in the caller (into ``done``), timed: True when at
    that pace the other plans would take :data:`POOL_MIN_SECONDS` or more serially
    (per target: paths of different lengths weigh as such; the targets it planned,
    and the one it stopped at, when it stopped early).

    Raises:
        KeyboardInterrupt: a Ctrl-C came while it planned.
    """
    started = time.perf_counter()
    done[0] = jobs.plan_here(0)
    elapsed, result = time.perf_counter() - started, done[0][0]
    # Per target planned: a plan that stopped early (failed, cancelled by its callback)
    # spent its time on its first targets, not on its whole path.
    planned = result.n_targets if result.ok else result.completed_steps + 1
    per_target = elapsed / max(min(planned, result.n_targets), 1)
    return per_target * sum(path.n_steps for path in jobs.paths[1:]) >= POOL_MIN_SECONDS


def _start_workers(pool: cf.ProcessPoolExecutor) -> None:
    """Start the pool's workers from a thread of their own, where no Ctrl-C is raised
    (Python runs signal handlers in the main thread only): one raised in the caller just
    after a worker forked, before the pool recorded it, left that worker unknown to the
    pool, never stopped, and the interpreter's exit then waited for it forever. Its first
    task starts them all (the fork start method; others start one per task as needed).

    Raises:
        KeyboardInterrupt: a Ctrl-C came meanwhile (once the workers are started).
    """
    outcome: list[BaseException | None] = []  # set before ready is: a Ctrl-C raised
    ready: queue.SimpleQueue[bool] = queue.SimpleQueue()  # just after get took it is no loss

    def start() -> None:
        try:
            pool.submit(int)
        except BaseException as error:  # handed to the caller
            outcome.append(error)
        else:
            outcome.append(None)
        ready.put(True)

    # _thread, not threading: Thread.start waits on an Event, whose lock a Ctrl-C could
    # leave held, and the thread would then never run.
    _thread.start_new_thread(start, ())
    interrupted = False
    while not outcome:
        try:
            ready.get()
        except KeyboardInterrupt:
            interrupted = True
    (error,) = outcome
    if error is not None:
        raise error
    if interrupted:
        raise KeyboardInterrupt


def _shut_down(pool: cf.Executor) -> bool:
    """Shut plan_many's own pool down, waiting for its workers to exit; True if a Ctrl-C
    came meanwhile. A KeyboardInterrupt would otherwise drop the batch's plans, and the
    workers left behind then held up the interpreter's exit."""
    # A join that a Ctrl-C interrupted counts the joined thread as ended (CPython 3.11,
    # bpo-45274), so a second shutdown returns at once: join the workers themselves.
    processes = list((getattr(pool, "_processes", None) or {}).values())  # CPython's
    # And the executor's manager thread, which joins the workers too: when a Ctrl-C cut
    # the first shutdown short, it reaps them while this thread joins them, and a join
    # that finds its worker already reaped returns before multiprocessing has recorded
    # the worker's end (active_children() still listed it, under load 13 times in 40).
    manager = getattr(pool, "_executor_manager_thread", None)  # CPython's
    interrupted = False
    while True:
        try:
            pool.shutdown(wait=True, cancel_futures=True)
            for process in processes:
                process.join()
            if manager is not None:
                manager.join()
            return interrupted
        except KeyboardInterrupt:
            interrupted = True


def process_pool(max_workers: int | None = None) -> cf.ProcessPoolExecutor:
    """A process pool to keep for several :func:`plan_many` batches (``executor=``).

    A pool of the kind plan_many starts when given no executor, without its start-up
    cost per batch: a ``concurrent.futures.ProcessPoolExecutor`` whose workers take a
    Ctrl-C as the end of the chunk they are planning, not their own (a cancelled batch
    returns what finished, the workers plan the next batch) and whose pipes are widened
    (:data:`PIPE_BYTES`, Linux): a chunk's plans, ~20 kB each, then pass to the caller
    without the worker waiting until it has read the previous chunk's. Each worker
    builds a boom the first time one of its tasks carries it. With an executor given,
    plan_many does not plan in the caller: all the cores can be workers.

    Args:
        max_workers: Worker processes; None: the cores this process may run on.

    Returns:
        The pool; shut it down (``with boomplan.process_pool() as pool: ...``).
    """
    if max_workers is not None and (
        isinstance(max_workers, bool) or not isinstance(max_workers, int) or max_workers < 1
    ):
        raise InvalidInputError(f"max_workers must be a whole number ≥ 1, got {max_workers!r}")
    return _process_pool(max_workers or _machine_cores(), [])


#: Capacity asked for a process pool's pipes, bytes: Linux's default of 64 kB holds
#: about three plans, so a worker sending a chunk waited for the parent to read it,
#: while the parent was unpickling the other worker's (the default maximum,
#: /proc/sys/fs/pipe-max-size, is 1 MiB).
PIPE_BYTES = 1 << 20

#: Where Linux says the most a user may ask for a pipe, bytes.
_PIPE_MAX_SIZE_FILE = Path("/proc/sys/fs/pipe-max-size")


# The pools whose workers run _install (plan_many's own, process_pool's): a Ctrl-C ends
# the chunk a worker plans, so on one the caller signals them and waits for those chunks;
# each with its _PoolControl.
_OUR_POOLS: weakref.WeakKeyDictionary[cf.Executor, _PoolControl] = weakref.WeakKeyDictionary()


@dataclass(frozen=True)
class _PoolControl:
    """Shared memory between the caller and the workers of one of plan_many's pools.

    A worker signalled before its initializer installed :func:`_on_ctrl_c` (a spawned
    one imports boomplan for ~1 s) died of the KeyboardInterrupt and broke the pool for
    good: the caller signals only the workers in ``ready``, and one starting later
    reads the Ctrl-C's time from ``ctrl_c``.
    """

    ready: Any  # Array("i"): pids of the workers that installed the handler, 0: free
    ctrl_c: Any  # RawValue("d"): time.monotonic() of the caller's last Ctrl-C


def _mp_context() -> multiprocessing.context.BaseContext:
    """How plan_many's pools start their workers: the platform's default."""
    return multiprocessing.get_context()


def _process_pool(workers: int, specs: list[_BoomSpec]) -> cf.ProcessPoolExecutor:
    """A process pool whose workers build ``specs`` at start-up (see process_pool)."""
    context = _mp_context()
    control = _PoolControl(context.Array("i", workers), context.RawValue("d", -math.inf))
    pool = cf.ProcessPoolExecutor(
        max_workers=workers, mp_context=context, initializer=_install, initargs=(specs, control)
    )
    _OUR_POOLS[pool] = control
    _widen_pipes(pool)
    return pool


def _widen_pipes(pool: cf.ProcessPoolExecutor) -> None:
    """Ask for :data:`PIPE_BYTES` on the pool's task and result pipes (CPython's
    ``_call_queue`` and ``_result_queue``, made by its constructor, before any worker
    starts), or the system's maximum where it is lower (Linux refuses a user more);
    where the system or the executor does not allow it, they stay as they are."""
    try:
        import fcntl

        set_size = fcntl.F_SETPIPE_SZ  # Linux only
    except (ImportError, AttributeError):  # pragma: no cover - other systems
        return
    try:
        size = min(PIPE_BYTES, int(_PIPE_MAX_SIZE_FILE.read_text()))
    except (OSError, ValueError):
        size = PIPE_BYTES
    for channel in (getattr(pool, "_call_queue", None), getattr(pool, "_result_queue", None)):
        # AttributeError: another executor's layout; OSError: over the system's limit.
        with contextlib.suppress(AttributeError, OSError, ValueError):
            fcntl.fcntl(channel._reader.fileno(), set_size, size)  # type: ignore[union-attr]


def chunk_sizes(n_plans: int, workers: int) -> list[int]:
    """Plans per task by default, in submission order (guided self-scheduling): each
    chunk ``ceil(remaining / (GUIDED_SHARE · workers))`` of the plans not yet handed out,
    ≥ 1; they sum to ``n_plans``."""
    share = GUIDED_SHARE * max(workers, 1)
    sizes, remaining = [], n_plans
    while remaining > 0:
        sizes.append(max(1, math.ceil(remaining / share)))
        remaining -= sizes[-1]
    return sizes


def _machine_cores() -> int:
    """Cores this process may run on (its affinity, where the system tells)."""
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1  # pragma: no cover - macOS, Windows


def _executor_workers(executor: cf.Executor) -> int:
    """How many plans ``executor`` runs at once: a pool's workers, a Dask cluster's threads."""
    workers = getattr(executor, "_max_workers", None)  # Process- and ThreadPoolExecutor
    if isinstance(workers, int) and workers > 0:
        return workers
    client = getattr(executor, "_client", None)  # distributed.client.ClientExecutor
    if client is not None:
        try:
            return max(1, sum(client.nthreads().values()))
        except Exception:  # a cluster that cannot say: the machine's cores
            pass
    return _machine_cores()


@dataclass(frozen=True)
class _Jobs:
    """A batch's plans, per plan (the caller's booms and their travelling specs)."""

    booms: Sequence[BoomModel]
    specs: Sequence[_BoomSpec | None]  # None: planned by the caller only
    starts: Sequence[np.ndarray]
    paths: Sequence[TipPath]
    options: dict[str, Any]
    installed: bool  # the default pool built the booms at start-up: carry digests only
    then: Callable[[PlanResult], Any] | None = None

    def submit(self, executor: cf.Executor, chunk: range) -> cf.Future:
        specs = [spec for spec in (self.specs[k] for k in chunk) if spec is not None]
        if len(specs) != len(chunk):  # pragma: no cover - packed for every executor
            raise RuntimeError("a boom of the batch was not packed for its executor")
        return executor.submit(
            _plan_chunk,
            [spec.digest for spec in specs],
            [] if self.installed else list({spec.digest: spec for spec in specs}.values()),
            [self.starts[k] for k in chunk],
            [self.paths[k] for k in chunk],
            self.options,
            time.monotonic(),
            self.then,
        )

    def plan_here(self, k: int) -> tuple[PlanResult, Any]:
        """Plan k in the caller, as a serial ``plan`` (a Ctrl-C while it plans, which
        plan turns into a cancelled plan, stops the batch as anywhere else), and its
        ``then`` value."""
        result = plan(self.booms[k], self.starts[k], self.paths[k], **self.options)
        if result.status is PlanStatus.CANCELLED and result.message.startswith(INTERRUPTED):
            raise KeyboardInterrupt
        return result, None if self.then is None else self.then(result)

    def collect(
        self, future: cf.Future, chunk: range, done: dict[int, tuple[PlanResult, Any]]
    ) -> int:
        """The chunk's plans, with the caller's boom and path put back (a plan's error
        propagates); how many: fewer than the chunk's when a Ctrl-C stopped it in its
        worker (its first plans)."""
        results = future.result()
        if len(results) > len(chunk):  # pragma: no cover - a worker's bug
            raise RuntimeError(f"a chunk of {len(chunk)} plans returned {len(results)}")
        for k, item in zip(chunk, results, strict=False):
            result, value = (item, None) if self.then is None else item
            result.boom, result.path = self.booms[k], self.paths[k]
            done[k] = result, value
        return len(results)


def _chunks(sizes: Sequence[int], n: int, first: int = 0) -> list[range]:
    """Consecutive ranges of those ``sizes`` over ``range(first, n)`` (the last one cut
    at n)."""
    chunks = []
    for size in sizes:
        if first >= n:
            break
        chunks.append(range(first, min(first + size, n)))
        first += size
    return chunks


def _run(
    executor: cf.Executor | None,
    jobs: _Jobs,
    chunks: Sequence[range],
    progress: bool,
    in_flight: int | None,
    stop_workers: Callable[[], None] | None = None,
    done: dict[int, tuple[PlanResult, Any]] | None = None,
) -> BatchResults:
    """Submit the chunks, gather the plans in order, stop cleanly on KeyboardInterrupt.

    ``in_flight`` None: every chunk is submitted at once. A number: the caller plans
    too: at most that many chunks are out with the executor (None when it plans
    alone), and the caller takes the next chunk in turn, between whose plans it
    collects what came back and hands out more, so that no worker waits for it.

    ``stop_workers``: given for plan_many's pools (its own, :func:`process_pool`'s), whose
    workers it sends a Ctrl-C (:func:`_on_ctrl_c`): on a KeyboardInterrupt their running
    chunks end within a plan and their finished plans are kept. With any other executor
    the running chunks are left to it. ``done``: plans already planned (by the caller),
    by input position; the chunks hold the others."""
    n = len(jobs.paths)
    futures: dict[cf.Future, range] = {}
    done = {} if done is None else done
    pending = deque(chunks)
    limit = len(pending) if in_flight is None else in_flight
    # Finished futures arrive here from their done callbacks (the executor's thread).
    # Waiting on this queue, not polling futures or cf.wait, keeps the caller out of the
    # futures' locks: a Ctrl-C that lands just after one is taken leaves it held (the
    # signal is raised before ``with`` can release it) and the executor, which sets
    # results under it, then hangs (1 batch in 8 in the kept-pool Ctrl-C test).
    finished: queue.SimpleQueue[cf.Future] = queue.SimpleQueue()
    bar = _progress_bar(n) if progress else None
    if bar is not None and done:
        bar.update(len(done))

    def collect(future: cf.Future) -> None:
        chunk = futures[future]
        got = jobs.collect(future, chunk, done)
        del futures[future]  # after its plans are kept: a Ctrl-C between drops none
        if bar is not None:
            bar.update(got)
        if got < len(chunk):  # a Ctrl-C stopped it in its worker: the batch stops
            raise KeyboardInterrupt

    def hand_out(most: int = limit) -> None:
        while True:  # what came back since
            try:
                collect(finished.get_nowait())
            except queue.Empty:
                break
        while pending and len(futures) < most and executor is not None:
            chunk = pending.popleft()
            future = jobs.submit(executor, chunk)
            futures[future] = chunk
            future.add_done_callback(finished.put)

    try:
        # The caller plans too: first one chunk per worker, then the caller's own (with
        # all in_flight out at once, a batch of few chunks went to the pool alone, a
        # worker planning two while the caller waited); the rest once it has planned one.
        hand_out(limit if in_flight is None else in_flight // 2)
        while pending or futures:
            if pending and in_flight is not None:  # the caller's turn: the next chunk
                for k in pending.popleft():
                    done[k] = jobs.plan_here(k)
                    if bar is not None:
                        bar.update(1)
                    hand_out()
            else:
                collect(finished.get())
                hand_out()
    except KeyboardInterrupt:
        running: list[cf.Future] = []
        # A second Ctrl-C anywhere in here returns what is done (it escaped, and the
        # batch returned no plan at all).
        with contextlib.suppress(KeyboardInterrupt):
            if stop_workers is not None:
                stop_workers()
            running = [future for future in futures if not future.cancel()]
            if stop_workers is not None:  # their chunks end within a plan: wait for them
                _wait_for(running, finished)
        with contextlib.suppress(KeyboardInterrupt):
            for future in running:
                if _succeeded(future):  # finished while being cancelled, or stopped
                    jobs.collect(future, futures[future], done)
        return BatchResults._of(done, sorted(done), True, jobs.then is not None)
    except BaseException:
        for future in futures:
            future.cancel()
        raise
    finally:
        if bar is not None:
            bar.close()
    return BatchResults._of(done, range(n), False, jobs.then is not None)


def _wait_for(futures: Sequence[cf.Future], finished: queue.SimpleQueue[cf.Future]) -> None:
    """Wait until ``futures`` are done (their done callbacks feed ``finished``); a
    second Ctrl-C ends the wait (the caller's handler returns without them)."""
    waiting = {future for future in futures if not future.done()}
    while waiting:
        waiting.discard(finished.get())


def _ctrl_c_to_workers(pool: cf.Executor) -> Callable[[], None]:
    """A Ctrl-C (SIGINT) to each worker of one of plan_many's pools (CPython's
    ``_processes``) that has installed :func:`_on_ctrl_c`, which stops the chunk it is
    planning; a worker still starting (a spawned one imports boomplan for ~1 s) would
    die of it."""
    control = _OUR_POOLS.get(pool)

    def send() -> None:
        if control is None:  # pragma: no cover - given for our pools only
            return
        control.ctrl_c.value = time.monotonic()  # for the workers still starting
        installed = set(control.ready.get_obj())  # no lock: see _install
        for process in list((getattr(pool, "_processes", None) or {}).values()):
            if process.pid not in installed:
                continue
            with contextlib.suppress(OSError, TypeError, ValueError):  # ended meanwhile
                os.kill(process.pid, signal.SIGINT)

    return send


def _succeeded(future: cf.Future) -> bool:
    return future.done() and not future.cancelled() and future.exception() is None


def _per_plan(name: str, value: Any, n: int, kind: type) -> list[Any]:
    if isinstance(value, kind):
        return [value] * n
    try:
        items = list(value)
    except TypeError:
        raise InvalidInputError(
            f"{name} must be a {kind.__name__} or one per path, got {type(value).__name__}"
        ) from None
    if len(items) != n:
        raise InvalidInputError(f"{name}: {len(items)} given for {n} paths")
    for k, item in enumerate(items):
        if not isinstance(item, kind):
            raise InvalidInputError(
                f"{name}[{k}] must be a {kind.__name__}, got {type(item).__name__}"
            )
    return items


def _checked_starts(booms: Sequence[BoomModel], starts: list[Any]) -> list[np.ndarray]:
    """Each start checked against its boom (the errors name ``starts[k]``): for one
    boom, all in one vectorised pass (the workers wait for it before their first plan)."""
    if (
        starts
        and all(b is booms[0] for b in booms)
        and all(isinstance(q, np.ndarray) and q.shape == (booms[0].nq,) for q in starts)
    ):
        return list(booms[0].check_configurations(np.array(starts), "starts"))
    return [
        b.check_configuration(q, f"starts[{k}]")
        for k, (b, q) in enumerate(zip(booms, starts, strict=True))
    ]


def _starts(starts: Any, n: int) -> list[Any]:
    """One start per plan: one configuration for all, an (n, nq) array, or a sequence of
    n configurations, which may differ in length (booms of different joint counts, e.g.
    a sweep over 5- and 6-section booms). Each is checked against its own boom later
    (:func:`_checked_starts`: shape, limits, real angles, named ``starts[k]``)."""
    try:
        # Complex angles refused, as by plan (a cast to float drops the imaginary part).
        complex_angles = bool(np.iscomplexobj(starts))
        array = None if complex_angles else np.asarray(starts, dtype=float)
    except (TypeError, ValueError):  # not numbers, or ragged: one per plan, unequal lengths
        complex_angles, array = False, None
    if complex_angles:
        raise InvalidInputError(f"starts must be real joint angles in rad, got {starts!r:.80}")
    if array is None:
        if isinstance(starts, np.ndarray) and starts.dtype == object and starts.ndim == 1:
            starts = list(starts)  # np.array(ragged, dtype=object), a DataFrame column
        if not isinstance(starts, Sequence) or isinstance(starts, str | bytes):
            raise InvalidInputError(f"starts must be real joint angles in rad, got {starts!r:.80}")
        if len(starts) != n:
            raise InvalidInputError(
                f"starts: {len(starts)} configurations given for {n} paths (one per path, "
                "or one configuration for all)"
            )
        return list(starts)
    if array.ndim == 1:
        return [array] * n
    if array.ndim != 2 or len(array) != n:
        raise InvalidInputError(
            f"starts must be one configuration (nq,) or one per path ({n}, nq), "
            f"got shape {array.shape}"
        )
    return list(array)


def _progress_bar(total: int) -> Any:
    if total < PROGRESS_MIN_PLANS:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None
    # disable=None: no bar when stderr is not a terminal (logs, CI).
    return tqdm(total=total, desc="plans", unit="plan", disable=None)
