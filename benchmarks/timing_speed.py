"""CPU cost of timing the reproduction's plans (issue 14): time_parameterize and evaluate_timed.

The plans are those the reproduction times in its second reading
(:mod:`boomplan.paper.timed`): cases 3–6 × the table's methods, 40 plans,
built once with :func:`boomplan.paper.experiments.run_reproduction`. Each round
times every plan once: :func:`boomplan.time_parameterize` on the plan, then
:func:`boomplan.timing.evaluate.evaluate_timed` on the fresh trajectory (so no
cache of an earlier round helps). Printed: per round, the total CPU time of
each over the 40 plans; then the median over rounds, per call and in total.

    python benchmarks/timing_speed.py [--repeats 7]

Process time (CPU of this process), robust to other jobs on a shared machine.
It prints only; nothing is written.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Sequence

from common import load_now

from boomplan.paper.experiments import run_reproduction
from boomplan.timing import time_parameterize
from boomplan.timing.evaluate import evaluate_timed


def _plans(repro) -> list:
    """The plans :func:`boomplan.paper.timed.timed_document` times, in its order."""
    return [
        run.result
        for runs in repro.table.values()
        for run in runs.values()
        if run.result.completed_steps >= 1
    ]


def _round(plans: list) -> tuple[float, float]:
    """CPU seconds of time_parameterize and of evaluate_timed over every plan, once each."""
    topp = evaluation = 0.0
    for plan in plans:
        start = time.process_time()
        timed = time_parameterize(plan)
        middle = time.process_time()
        evaluate_timed(timed)
        end = time.process_time()
        topp += middle - start
        evaluation += end - middle
    return topp, evaluation


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="rounds over all plans")
    args = parser.parse_args(argv)
    print(f"load average at start: {load_now()}")
    plans = _plans(run_reproduction())
    count = len(plans)
    rounds = []
    for r in range(args.repeats):
        topp, evaluation = _round(plans)
        rounds.append((topp, evaluation))
        print(f"round {r + 1}: time_parameterize {topp:.3f} s, evaluate_timed {evaluation:.3f} s")
    topp = statistics.median(x[0] for x in rounds)
    evaluation = statistics.median(x[1] for x in rounds)
    both = statistics.median(x[0] + x[1] for x in rounds)
    print(f"plans: {count}; rounds: {args.repeats}; load average at end: {load_now()}")
    print(f"time_parameterize: median {1000 * topp / count:.2f} ms per call ({topp:.3f} s total)")
    print(
        f"evaluate_timed:    median {1000 * evaluation / count:.2f} ms per call "
        f"({evaluation:.3f} s total)"
    )
    print(f"both:              median {1000 * both / count:.2f} ms per plan ({both:.3f} s total)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
