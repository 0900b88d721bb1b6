"""How steady this machine's cores are: a fixed pure-Python loop's rate, quarter second by
quarter second, in one process and in two at once.

Throughput ratios (benchmarks/speed.py's plan_many against serial plans) divide times
taken at different moments; they mean something only if a core does the same work in
the same time from one second to the next. This prints, for 1 and then 2 processes
spinning the same loop for ``--seconds``, each process's rate per 0.25 s (millions of
loop iterations) and the spread: fastest / slowest quarter. On a dedicated core the
spread stays near 1; on a shared virtual machine it shows how far the machine (its
cores and the other jobs on it) moves any timing. Each quarter's CPU share (this
process's CPU time / wall time) tells the two apart: a quarter slow at a full share ran
on a slower core; one slow at a low share waited for a core another job held. The rate
per CPU second, fastest / slowest, is the spread with the waiting taken out.

    python benchmarks/machine_steadiness.py [--seconds 8] [--output F]

It writes ``benchmarks/results/machine_steadiness.md`` (``--output``; '' for none):
the figures describe the machine at the moment of the run, not boomplan.
"""

from __future__ import annotations

import argparse
import multiprocessing
import statistics
import sys
import time
from collections.abc import Sequence

from common import RESULTS, command_line, load_now, run_settings_table, utc_now, write_report

#: Length of one sample, s.
QUARTER = 0.25


def spin_rates(seconds: float) -> list[tuple[float, float]]:
    """A fixed loop's iterations per :data:`QUARTER` s, millions, for ``seconds``, each
    with the quarter's CPU share (this process's CPU time / wall time)."""
    samples = []
    end = time.perf_counter() + seconds
    while time.perf_counter() < end:
        started, cpu, count = time.perf_counter(), time.process_time(), 0
        while time.perf_counter() - started < QUARTER:
            for _ in range(1000):
                count += 1
        wall = time.perf_counter() - started
        share = (time.process_time() - cpu) / wall
        samples.append((count / 1e6 * QUARTER / wall, share))
    return samples


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=8.0, help="spin time per run, s")
    parser.add_argument(
        "--output",
        default=str(RESULTS / "machine_steadiness.md"),
        help="results file ('' for none)",
    )
    args = parser.parse_args(argv)
    started, load_before = utc_now(), load_now()
    rows = [
        "| processes | process | median, M per 0.25 s | slowest | fastest | fastest / slowest "
        "| CPU share: median | lowest | per CPU s: fastest / slowest |",
        "| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    samples = []
    for processes in (1, 2):
        with multiprocessing.get_context().Pool(processes) as pool:
            runs = pool.map(spin_rates, [args.seconds] * processes)
        for k, run in enumerate(runs, 1):
            rates, shares = [r for r, _ in run], [s for _, s in run]
            per_cpu = [r / s for r, s in run if s > 0]
            rows.append(
                f"| {processes} | {k} | {statistics.median(rates):.2f} | {min(rates):.2f} | "
                f"{max(rates):.2f} | {max(rates) / min(rates):.2f}× | "
                f"{statistics.median(shares):.0%} | {min(shares):.0%} | "
                f"{max(per_cpu) / min(per_cpu):.2f}× |"
            )
            samples.append(
                f"- {processes} process(es), #{k}: " + " ".join(f"{r:.2f}" for r in rates)
            )
            samples.append(
                f"- {processes} process(es), #{k}, CPU share: "
                + " ".join(f"{s:.0%}" for s in shares)
            )
    settings = run_settings_table(
        started,
        load_before,
        [
            ("spin per run", f"{args.seconds:g} s, sampled every {QUARTER} s"),
            ("command", f"`{command_line('machine_steadiness', argv)}`"),
        ],
    )
    text = (
        "# How steady the machine's cores are (benchmarks/machine_steadiness.py)\n\n"
        "Written by benchmarks/machine_steadiness.py; do not edit.\n\n"
        + settings
        + "\n\n## Rates\n\n"
        + "\n".join(rows)
        + "\n\n## Samples, M per 0.25 s\n\n"
        + "\n".join(samples)
        + "\n"
    )
    if args.output:
        write_report([text], args.output)  # prints it too
    else:
        print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
