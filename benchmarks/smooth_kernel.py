"""CPU cost of awni-smooth plans: the kernel's runs, the per-target kernel, Python (issue 14).

Plans cases 3–6 (10 m each) with awni-smooth (QP, daqp-native) ``--repeats`` times in
each mode, interleaved: the kernel's runs of sub-trajectories (the default), the
per-target kernel (BOOMPLAN_KERNEL_RUNS=0) and BOOMPLAN_KERNEL=0 (the Python Newton
loop). Printed: the median CPU ms per plan of each case and mode, their ratios, and the
share of targets the runs and the per-target kernel planned. With ``--reproduce N`` it
also times N interleaved pairs of ``reproduce(figures=False)`` with awni-smooth's runs on
and off (NI/WNI/AWNI in runs both times; CPU seconds).

    python benchmarks/smooth_kernel.py [--repeats 7] [--reproduce 3]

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
from boomplan.planning import kernel_run
from boomplan.planning.kernel_run import SmoothKernelRunner

_ENV = "BOOMPLAN_KERNEL"
_RUNS_ENV = "BOOMPLAN_KERNEL_RUNS"
_MODES = ("runs", "per-target", "python")


def _set_mode(mode: str) -> None:
    """The kernel's runs, the per-target kernel, or the Python path."""
    os.environ.pop(_ENV, None)
    os.environ.pop(_RUNS_ENV, None)
    if mode == "per-target":
        os.environ[_RUNS_ENV] = "0"
    elif mode == "python":
        os.environ[_ENV] = "0"


def _cpu_ms(boom: boomplan.BoomModel, case: int) -> float:
    q0, path = CASES[case].start(boom), CASES[case].path(boom)
    start = time.process_time()
    boomplan.plan(boom, q0, path, method="awni-smooth", formulation="qp")
    return 1e3 * (time.process_time() - start)


def _kernel_share(boom: boomplan.BoomModel) -> tuple[int, int, int]:
    """(targets planned in runs, by the per-target kernel, all) over cases 3-6."""
    counts = [0, 0, 0]
    original = planner_module.kernel_reach
    original_run = SmoothKernelRunner.run

    def counted(*args, **kwargs):
        answer = original(*args, **kwargs)
        counts[1] += answer is not None
        return answer

    def counted_run(self, *args, **kwargs):
        run = original_run(self, *args, **kwargs)
        counts[0] += len(run.q)
        return run

    planner_module.kernel_reach = counted
    SmoothKernelRunner.run = counted_run  # type: ignore[method-assign]
    try:
        for case in (3, 4, 5, 6):
            counts[2] += CASES[case].path(boom).n_steps
            _cpu_ms(boom, case)
    finally:
        planner_module.kernel_reach = original
        SmoothKernelRunner.run = original_run  # type: ignore[method-assign]
    return counts[0], counts[1], counts[2]


def _no_runner(*args: object) -> None:
    """kernel_run._smooth_runner's stand-in: no runs for awni-smooth."""
    return None


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="plans per case and mode")
    parser.add_argument(
        "--reproduce", type=int, default=0, help="interleaved reproduce() pairs (runs on/off)"
    )
    args = parser.parse_args(argv)
    print(f"load average at start: {load_now()}")
    boom = boomplan.paper_boom()
    times: dict[tuple[int, str], list[float]] = {}
    for _ in range(args.repeats):
        for mode in _MODES:
            _set_mode(mode)
            for case in (3, 4, 5, 6):
                times.setdefault((case, mode), []).append(_cpu_ms(boom, case))
    _set_mode("runs")
    print("case  runs ms  per-target ms  python ms  per-target/runs  python/runs")
    for case in (3, 4, 5, 6):
        runs, per, slow = (statistics.median(times[case, m]) for m in _MODES)
        print(
            f"{case:>4}  {runs:7.1f}  {per:13.1f}  {slow:9.1f}  "
            f"{per / runs:15.2f}  {slow / runs:11.2f}"
        )
    in_runs, per_target, total = _kernel_share(boom)
    print(f"targets planned in runs: {in_runs} of {total}; by the per-target kernel: {per_target}")
    if args.reproduce:
        from boomplan.paper.experiments import reproduce

        _set_mode("runs")
        original = kernel_run._smooth_runner
        for pair in range(args.reproduce):
            for smooth_runs in (True, False) if pair % 2 == 0 else (False, True):
                # Off: awni-smooth per target, NI/WNI/AWNI still in runs (before the runs of
                # awni-smooth existed).
                kernel_run._smooth_runner = original if smooth_runs else _no_runner
                start = time.process_time()
                reproduce(figures=False)
                how = "in runs" if smooth_runs else "per target"
                seconds = time.process_time() - start
                print(f"reproduce(figures=False), awni-smooth {how}: {seconds:.2f} s CPU")
        kernel_run._smooth_runner = original
        _set_mode("runs")
    return 0


if __name__ == "__main__":
    sys.exit(main())
