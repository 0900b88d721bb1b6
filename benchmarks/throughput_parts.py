"""Where plan_many's throughput on 2 processes goes: the same batch with parts taken away.

On the 64-plan sweep batch of benchmarks/speed.py (a 4 × 4 grid of starts × the
paper's four 10 m moves), on one warm ``boomplan.process_pool(2)``, in plan_many's
chunks (:func:`boomplan.planning.batch.chunk_sizes`), it times:

* **serial**: the plans one after the other in this process, after an untimed quarter
  of them, as in speed.py (every other kind is pooled, and right after a pooled batch
  the same plans ran ~8-25 % slower there, which would flatter every ratio below);
* **plan_many**: ``boomplan.plan_many(..., executor=pool)``;
* **plans + both trips**: each task carries its starts and paths, as plan_many's
  do, plans them and returns them as plan_many's workers do: plan_many's traffic
  without plan_many;
* **plans + results**: each chunk a task that plans its plans on the worker (the
  starts and paths built there, the task carries only their indices) and returns them
  as plan_many's workers do (without boom and path);
* **plans + arguments**: each task carries its starts and paths, as plan_many's do,
  and returns only a count;
* **plans only**: each task carries indices and returns a count: the plans on the
  workers, with no plan and no path travelling.

Between "plans only" and plan_many lie the arguments' trip, the results' trip
(pickling in the worker, the pipe, unpickling in the caller) and plan_many's own work
(its checks in the caller, its chunks, the booms its tasks carry, putting boom and path
back). The order of the kinds changes from round to round in a Williams design
(:func:`balanced_orders`): over each cycle of rounds every kind runs straight after
every other kind equally often (once, for the six kinds here) and takes each position in
the round once, so that no kind always follows the same one (one run straight after the
serial one was up to ~10 % slower here). The medians are quoted, with each kind's
throughput against serial.

    python benchmarks/throughput_parts.py [--rounds 30] [--output F]

It writes ``benchmarks/results/throughput_parts.md`` (``--output``; '' for none).
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import statistics
import sys
import time
from collections.abc import Callable, Sequence

from common import RESULTS, command_line, load_now, run_settings_table, utc_now, write_report
from speed import plan_serially, sweep_batch

import boomplan
from boomplan.planning.batch import chunk_sizes

#: The grid side of the batch (4·side² plans): speed.py's headline batch.
SIDE = 4

_WORKER_BATCH: tuple | None = None


def _worker_batch() -> tuple:
    """In a worker: the paper's boom and the batch's starts and paths, built once."""
    global _WORKER_BATCH
    if _WORKER_BATCH is None:
        boom = boomplan.paper_boom()
        _WORKER_BATCH = (boom, *sweep_batch(boom, SIDE))
    return _WORKER_BATCH


def plans_only(indices: Sequence[int]) -> int:
    """Plan the batch's plans at ``indices`` on the worker; only their count returns."""
    boom, starts, paths = _worker_batch()
    for k in indices:
        boomplan.plan(boom, starts[k], paths[k])
    return len(indices)


def plans_and_results(indices: Sequence[int]) -> list[boomplan.PlanResult]:
    """Plan them and return them as plan_many's workers do: without boom and path."""
    boom, starts, paths = _worker_batch()
    results = []
    for k in indices:
        result = boomplan.plan(boom, starts[k], paths[k])
        result.boom = result.path = None
        results.append(result)
    return results


def both_trips(starts: Sequence, paths: Sequence) -> list[boomplan.PlanResult]:
    """Plan the starts and paths the task carried and return the plans as plan_many's
    workers do: both trips, without plan_many's own work."""
    boom = _worker_batch()[0]
    results = []
    for q0, path in zip(starts, paths, strict=True):
        result = boomplan.plan(boom, q0, path)
        result.boom = result.path = None
        results.append(result)
    return results


def plans_and_arguments(starts: Sequence, paths: Sequence) -> int:
    """Plan the starts and paths the task carried; only their count returns."""
    boom = _worker_batch()[0]
    for q0, path in zip(starts, paths, strict=True):
        boomplan.plan(boom, q0, path)
    return len(paths)


def balanced_orders(n: int) -> list[list[int]]:
    """Orders of ``n`` kinds for successive rounds (a Williams design): each row a
    permutation of ``range(n)``; over all rows each kind is in each position equally
    often and straight after each other kind equally often (n rows for an even n, 2n
    for an odd one). A plain rotation keeps the cyclic order: a kind then follows the
    same kind in all rounds but one of n."""
    base, low, high = [0], 1, n - 1
    while len(base) < n:  # 0, 1, n-1, 2, n-2, ...: all differences distinct mod n
        base.append(low)
        low += 1
        if len(base) < n:
            base.append(high)
            high -= 1
    rows = [[(k + shift) % n for k in base] for shift in range(n)]
    return rows if n % 2 == 0 else rows + [row[::-1] for row in rows]


def runs(
    pool: cf.Executor, boom: boomplan.BoomModel, starts: list, paths: list
) -> dict[str, Callable[[], float]]:
    """Each kind of run, returning its wall time, s."""
    chunks, first = [], 0
    for size in chunk_sizes(len(paths), 2):
        chunks.append(range(first, first + size))
        first += size

    def timed(fn: Callable[[], object]) -> float:
        started = time.perf_counter()
        fn()
        return time.perf_counter() - started

    def tasks(fn: Callable, argument_sets: list[tuple]) -> None:
        futures = [pool.submit(fn, *arguments) for arguments in argument_sets]
        [future.result() for future in futures]

    def serial() -> float:
        plan_serially(boom, starts[::4], paths[::4])  # untimed: see the module's docstring
        return timed(lambda: plan_serially(boom, starts, paths))

    return {
        "serial": serial,
        "plan_many": lambda: timed(
            lambda: boomplan.plan_many(boom, starts, paths, executor=pool, progress=False)
        ),
        "plans + both trips": lambda: timed(
            lambda: tasks(
                both_trips, [([starts[k] for k in c], [paths[k] for k in c]) for c in chunks]
            )
        ),
        "plans + results": lambda: timed(
            lambda: tasks(plans_and_results, [(list(c),) for c in chunks])
        ),
        "plans + arguments": lambda: timed(
            lambda: tasks(
                plans_and_arguments,
                [([starts[k] for k in c], [paths[k] for k in c]) for c in chunks],
            )
        ),
        "plans only": lambda: timed(lambda: tasks(plans_only, [(list(c),) for c in chunks])),
    }


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=30, help="rounds; medians are quoted")
    parser.add_argument(
        "--output", default=str(RESULTS / "throughput_parts.md"), help="results file ('' for none)"
    )
    args = parser.parse_args(argv)
    started, load_before = utc_now(), load_now()
    boom = boomplan.paper_boom()
    starts, paths = sweep_batch(boom, SIDE)
    with boomplan.process_pool(2) as pool:
        kinds = runs(pool, boom, starts, paths)
        for run in kinds.values():  # warm: the workers build the boom and the batch
            run()
        names = list(kinds)
        times: dict[str, list[float]] = {name: [] for name in names}
        orders = balanced_orders(len(names))
        for r in range(max(1, args.rounds)):
            for k in orders[r % len(orders)]:
                times[names[k]].append(kinds[names[k]]())
    medians = {name: statistics.median(values) for name, values in times.items()}
    serial = medians["serial"]
    rows = [
        "| run | s per batch (median) | throughput against serial |",
        "| --- | ---: | ---: |",
        *(
            f"| {name} | {seconds:.3f} | {serial / seconds:.2f}× |"
            for name, seconds in medians.items()
        ),
    ]
    only = medians["plans only"]

    def added(name: str) -> str:
        return f"{medians[name] / only - 1:.0%}"

    shares = (
        f"Against the plans alone on the same workers, the arguments' trip adds "
        f"{added('plans + arguments')}, the results' trip {added('plans + results')}, both "
        f"trips {added('plans + both trips')}, and plan_many {added('plan_many')}: its own "
        f"work (checks in the caller, chunks, booms carried, put back) "
        f"{medians['plan_many'] / medians['plans + both trips'] - 1:.0%} over both trips."
    )
    settings = run_settings_table(
        started,
        load_before,
        [
            ("batch", f"{len(paths)} plans ({SIDE}×{SIDE} starts × 4 moves), "
                      f"{len(chunk_sizes(len(paths), 2))} chunks"),
            ("rounds", f"{args.rounds} (kinds in a balanced order, changing each round)"),
            ("command", f"`{command_line('throughput_parts', argv)}`"),
        ],
    )  # fmt: skip
    text = (
        "# Where plan_many's throughput goes (benchmarks/throughput_parts.py)\n\n"
        "Written by benchmarks/throughput_parts.py; do not edit. Wall times on a shared "
        "machine: the load average says how shared.\n\n"
        + settings
        + "\n\n## Runs\n\n"
        + "\n".join(rows)
        + "\n\n"
        + shares
        + "\n"
    )
    if args.output:
        write_report([text], args.output)  # prints it too
    else:
        print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
