"""How steady this machine's cores are: a fixed pure-Python loop's rate, quarter second by
quarter second, in one process and in two at once.

Throughput ratios (benchmarks/speed.py's plan_many against serial plans) divide times
taken at different moments; they mean something only if a core does the same work in
the same time from one second to the next. This prints, for 1 and then 2 processes
spinning the same loop for ``--seconds``, each process's rate per 0.25 s (millions of
loop iterations) and the spread: fastest / slowest quarter. On a dedicated core the
spread stays near 1; on a shared virtual machine it shows how far the machine alone
moves any timing.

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
from pathlib import Path

from common import RESULTS, command_line, load_now, run_settings_table, utc_now

from boomplan.io import atomic_write_text

#: Length of one sample, s.
QUARTER = 0.25


def spin_rates(seconds: float) -> list[float]:
    """A fixed loop's iterations per :data:`QUARTER` s, millions, for ``seconds``."""
    rates = []
    end = time.perf_counter() + seconds
    while time.perf_counter() < end:
        started, count = time.perf_counter(), 0
        while time.perf_counter() - started < QUARTER:
            for _ in range(1000):
                count += 1
        rates.append(count / 1e6)
    return rates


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
        "| processes | process | median, M per 0.25 s | slowest | fastest | fastest / slowest |",
        "| ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    samples = []
    for processes in (1, 2):
        with multiprocessing.get_context().Pool(processes) as pool:
            runs = pool.map(spin_rates, [args.seconds] * processes)
        for k, rates in enumerate(runs, 1):
            rows.append(
                f"| {processes} | {k} | {statistics.median(rates):.2f} | {min(rates):.2f} | "
                f"{max(rates):.2f} | {max(rates) / min(rates):.2f}× |"
            )
            samples.append(
                f"- {processes} process(es), #{k}: " + " ".join(f"{r:.2f}" for r in rates)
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
    print(text)
    if args.output:
        atomic_write_text(Path(args.output), text)
        print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
