"""CPU cost of the baselines' plans with and without the compiled kernel (issue 14).

Plans cases 3–6 (10 m each) with WLN and MinKE (closed form) and SNS (its own step),
the reproduction's formulations, ``--repeats`` times in each mode, interleaved: the
kernel on (the default) and BOOMPLAN_KERNEL=0 (the Python Newton loop). Printed: the
median CPU ms of the four plans of each method and mode, their ratio, and the share of
targets the kernel planned.

    python benchmarks/baselines_kernel.py [--repeats 7]

Process time (CPU of this process), robust to other jobs on a shared machine.
It prints only; nothing is written.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from collections.abc import Sequence

from common import load_now

import boomplan
import boomplan.planning.planner as planner_module
from boomplan.paper.cases import CASES

_ENV = "BOOMPLAN_KERNEL"
_METHODS = (("WLN", "wln", "closed-form"), ("MinKE", "minke", "closed-form"), ("SNS", "sns", "sns"))


def _set_kernel(on: bool) -> None:
    if on:
        os.environ.pop(_ENV, None)
    else:
        os.environ[_ENV] = "0"


def _cpu_ms(boom: boomplan.BoomModel, method: str, formulation: str) -> float:
    """CPU ms of the plans of cases 3–6 with ``method``."""
    start = time.process_time()
    for case in (3, 4, 5, 6):
        q0, path = CASES[case].start(boom), CASES[case].path(boom)
        boomplan.plan(boom, q0, path, method=method, formulation=formulation)
    return 1e3 * (time.process_time() - start)


def _kernel_share(boom: boomplan.BoomModel, method: str, formulation: str) -> tuple[int, int]:
    counts = [0, 0]
    original = planner_module.kernel_reach

    def counted(*args, **kwargs):
        answer = original(*args, **kwargs)
        counts[0] += answer is not None
        counts[1] += 1
        return answer

    planner_module.kernel_reach = counted
    try:
        _cpu_ms(boom, method, formulation)
    finally:
        planner_module.kernel_reach = original
    return counts[0], counts[1]


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="runs per method and mode")
    args = parser.parse_args(argv)
    print(f"load average at start: {load_now()}")
    boom = boomplan.paper_boom()
    times: dict[tuple[str, bool], list[float]] = {}
    for _ in range(args.repeats):
        for on in (True, False):
            _set_kernel(on)
            for name, method, formulation in _METHODS:
                times.setdefault((name, on), []).append(_cpu_ms(boom, method, formulation))
    _set_kernel(True)
    print("method  kernel ms  python ms  ratio  targets in the kernel (cases 3-6)")
    for name, method, formulation in _METHODS:
        fast = statistics.median(times[name, True])
        slow = statistics.median(times[name, False])
        planned, total = _kernel_share(boom, method, formulation)
        print(f"{name:>6}  {fast:9.1f}  {slow:9.1f}  {slow / fast:5.2f}  {planned} of {total}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
