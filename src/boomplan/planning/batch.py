"""Many plans at once: :func:`plan_many` on a process pool, a Dask cluster or any executor.

Each plan is an independent call of :func:`boomplan.plan` (the sub-trajectory loop of
Liu et al. (2023), Algorithm 1), so a batch parallelises by plan. The results are those
of serial ``plan`` calls, in input order: same joint trajectories bit for bit, statuses
and events; only ``planning_time`` differs.

What travels:

* the boom, once per worker: its Pinocchio model pickled and compressed (about 1 kB
  for the bundled boom), rebuilt into a :class:`BoomModel` on the worker and cached
  there under a digest of those bytes. The default process pool installs it with an
  initializer; with any other executor (Dask ``client.get_executor()``, Ray's, a
  user's pool) the task carries the compressed bytes and a worker that has already
  built that boom reuses it;
* a start, a path and the plan options per task;
* the result, without its boom (a pickled BoomModel carries its Pinocchio data,
  ~250 kB): the caller's boom is put back on arrival.
"""

from __future__ import annotations

import concurrent.futures as cf
import hashlib
import os
import pickle
import signal
import threading
import zlib
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from boomplan.errors import InvalidInputError
from boomplan.model.boom import BoomModel
from boomplan.paths import TipPath
from boomplan.planning.planner import plan
from boomplan.result import PlanResult
from boomplan.validation import boolean

__all__ = ["BatchResults", "plan_many"]

#: Batches of at least this many plans show a progress bar (when tqdm is installed).
PROGRESS_MIN_PLANS = 8

#: Booms a worker keeps built (least recently used dropped first).
_CACHE_SIZE = 8


class BatchResults(list[PlanResult]):
    """The plans of a batch, in input order.

    Attributes:
        indices: Position in the input of each plan held (``range(n)`` unless interrupted).
        interrupted: True when the batch was cancelled (KeyboardInterrupt) before it
            finished: the list then holds only the plans that had finished, in input order.
    """

    def __init__(self, results: Sequence[PlanResult], indices: Sequence[int], interrupted: bool):
        super().__init__(results)
        self.indices: tuple[int, ...] = tuple(indices)
        self.interrupted = interrupted


@dataclass(frozen=True)
class _BoomSpec:
    """A boom as it travels to a worker: its Pinocchio model, pickled and compressed."""

    digest: str
    model_bytes: bytes
    tip: str
    slew: str | None
    source: Any

    @classmethod
    def of(cls, boom: BoomModel) -> _BoomSpec:
        blob = zlib.compress(pickle.dumps(boom.pinocchio_model, protocol=pickle.HIGHEST_PROTOCOL))
        slew = None if boom.slew_index is None else boom.joint_names[boom.slew_index]
        key = hashlib.sha256(blob + repr((boom.tip_frame, slew)).encode()).hexdigest()
        return cls(key, blob, boom.tip_frame, slew, boom.source)

    def build(self) -> BoomModel:
        model = pickle.loads(zlib.decompress(self.model_bytes))
        return BoomModel(model, tip=self.tip, slew=self.slew, source=self.source)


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


def _install(specs: Sequence[_BoomSpec]) -> None:
    """Initializer of the default pool: build the booms once; leave Ctrl-C to the parent."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    for spec in specs:
        _worker_boom(spec.digest, spec)


def _plan_task(
    digest: str, spec: _BoomSpec | None, q0: np.ndarray, path: TipPath, options: dict[str, Any]
) -> PlanResult:
    """One plan on a worker; the result travels back without its boom."""
    result = plan(_worker_boom(digest, spec), q0, path, **options)
    result.boom = None  # type: ignore[assignment]  # put back by the caller
    return result


def plan_many(
    boom: BoomModel | Sequence[BoomModel],
    starts: np.ndarray | Sequence[Any],
    paths: Sequence[TipPath],
    *,
    executor: cf.Executor | None = None,
    progress: bool = True,
    **plan_options: Any,
) -> BatchResults:
    """Plan many paths, in parallel: ``[plan(boom, q0, path, **plan_options) ...]``.

    Args:
        boom: The boom, or one boom per plan.
        starts: Start configurations, rad: one per path (shape (n, nq)), or one for all.
        paths: Tip paths, each starting at the tip of its start.
        executor: Where the plans run: any :class:`concurrent.futures.Executor`
            (a ``ProcessPoolExecutor``, Dask's ``client.get_executor()``, Ray's).
            None: a process pool over the machine's cores, shut down on return.
        progress: Show a progress bar (tqdm, if installed) for batches of
            ``PROGRESS_MIN_PLANS`` plans or more.
        **plan_options: Passed to every :func:`boomplan.plan` call (method,
            formulation, solver, tolerance, method options…); they must pickle.

    Returns:
        The plans in input order (a list). If the batch is cancelled (Ctrl-C,
        KeyboardInterrupt), the plans not yet started are cancelled and the list holds
        those that finished, with ``interrupted`` True and their input positions in
        ``indices``.

    Raises:
        InvalidInputError: mismatched lengths or wrong types; the first plan to raise
            (bad input) stops the batch and its error propagates.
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
    starts_list = [
        b.check_configuration(q, f"starts[{k}]")
        for k, (b, q) in enumerate(zip(booms, _starts(starts, len(paths)), strict=True))
    ]
    for k, path in enumerate(paths):
        if not isinstance(path, TipPath):
            raise InvalidInputError(
                f"paths[{k}] must be a TipPath (see boomplan.line), got {type(path).__name__}"
            )
    specs: dict[int, _BoomSpec] = {}
    for b in booms:
        specs.setdefault(id(b), _BoomSpec.of(b))
    own = executor is None
    if executor is None:
        workers = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None
        executor = cf.ProcessPoolExecutor(
            max_workers=min(workers or os.cpu_count() or 1, max(len(paths), 1)),
            initializer=_install,
            initargs=(list({s.digest: s for s in specs.values()}.values()),),
        )
    try:
        return _run(executor, own, booms, specs, starts_list, paths, progress, plan_options)
    finally:
        if own:
            executor.shutdown(wait=True, cancel_futures=True)


def _run(executor, own, booms, specs, starts, paths, progress, options) -> BatchResults:
    """Submit the plans, gather them in order, stop cleanly on KeyboardInterrupt."""
    futures: dict[cf.Future, int] = {}
    done: dict[int, PlanResult] = {}
    bar = _progress_bar(len(paths)) if progress else None
    try:
        for k, (b, q0, path) in enumerate(zip(booms, starts, paths, strict=True)):
            spec = specs[id(b)]
            # The default pool installed the booms at start-up: tasks carry only the digest.
            carried = None if own else spec
            futures[executor.submit(_plan_task, spec.digest, carried, q0, path, options)] = k
        for future in cf.as_completed(futures):
            k = futures[future]
            result = future.result()  # a plan's exception (bad input) propagates
            result.boom = booms[k]
            done[k] = result
            if bar is not None:
                bar.update(1)
    except KeyboardInterrupt:
        for future, k in futures.items():
            if k not in done and not future.cancel() and future.done():
                _collect(future, k, booms, done)
        order = sorted(done)
        return BatchResults([done[k] for k in order], order, interrupted=True)
    except BaseException:
        for future in futures:
            future.cancel()
        raise
    finally:
        if bar is not None:
            bar.close()
    return BatchResults([done[k] for k in range(len(paths))], range(len(paths)), False)


def _collect(future: cf.Future, k: int, booms, done: dict[int, PlanResult]) -> None:
    """Keep a plan that finished while the batch was being cancelled."""
    if future.cancelled() or future.exception() is not None:
        return
    result = future.result()
    result.boom = booms[k]
    done[k] = result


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


def _starts(starts: Any, n: int) -> list[np.ndarray]:
    try:
        array = np.asarray(starts, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInputError(f"starts must be joint angles in rad, got {starts!r:.80}") from None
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
