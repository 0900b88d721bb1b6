"""CPU cost of awni-smooth plans with and without the compiled kernel (issue 14).

Plans cases 3–6 (10 m each) with awni-smooth (QP, daqp-native) ``--repeats`` times in
each mode, interleaved: the kernel on (the default) and BOOMPLAN_KERNEL=0 (the Python
Newton loop). Printed: the median CPU ms per plan of each case and mode, their ratio,
and the share of targets the kernel planned. With ``--reproduce`` it also times one
``reproduce(figures=False)`` per mode (CPU seconds).

    python benchmarks/smooth_kernel.py [--repeats 7] [--reproduce]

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


def _set_kernel(on: bool) -> None:
    if on:
        os.environ.pop(_ENV, None)
    else:
        os.environ[_ENV] = "0"


def _cpu_ms(boom: boomplan.BoomModel, case: int) -> float:
    q0, path = CASES[case].start(boom), CASES[case].path(boom)
    start = time.process_time()
    boomplan.plan(boom, q0, path, method="awni-smooth", formulation="qp")
    return 1e3 * (time.process_time() - start)


def _kernel_share(boom: boomplan.BoomModel) -> tuple[int, int]:
    counts = [0, 0]
    original = planner_module.kernel_reach

    def counted(*args, **kwargs):
        answer = original(*args, **kwargs)
        counts[0] += answer is not None
        counts[1] += 1
        return answer

    planner_module.kernel_reach = counted
    try:
        for case in (3, 4, 5, 6):
            _cpu_ms(boom, case)
    finally:
        planner_module.kernel_reach = original
    return counts[0], counts[1]


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="plans per case and mode")
    parser.add_argument("--reproduce", action="store_true", help="also time reproduce()")
    args = parser.parse_args(argv)
    print(f"load average at start: {load_now()}")
    boom = boomplan.paper_boom()
    times: dict[tuple[int, bool], list[float]] = {}
    for _ in range(args.repeats):
        for on in (True, False):
            _set_kernel(on)
            for case in (3, 4, 5, 6):
                times.setdefault((case, on), []).append(_cpu_ms(boom, case))
    _set_kernel(True)
    print("case  kernel ms  python ms  ratio")
    for case in (3, 4, 5, 6):
        fast = statistics.median(times[case, True])
        slow = statistics.median(times[case, False])
        print(f"{case:>4}  {fast:9.1f}  {slow:9.1f}  {slow / fast:5.2f}")
    planned, total = _kernel_share(boom)
    print(f"targets planned by the kernel: {planned} of {total}")
    if args.reproduce:
        from boomplan.paper.experiments import reproduce

        for on in (True, False):
            _set_kernel(on)
            start = time.process_time()
            reproduce(figures=False)
            print(
                f"reproduce(figures=False), kernel {'on' if on else 'off'}: "
                f"{time.process_time() - start:.2f} s CPU"
            )
        _set_kernel(True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
