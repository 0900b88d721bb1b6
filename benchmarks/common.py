"""What the benchmark scripts share: machine facts, a sub-trajectory clock, statistics, tables.

The scripts are run from the repository root (``python benchmarks/solvers.py``);
Python then puts this folder on ``sys.path``, so they import this module by name.
"""

from __future__ import annotations

import contextlib
import datetime
import importlib.metadata
import math
import os
import platform
import sys
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import boomplan
import boomplan.planning.planner
from boomplan.io import atomic_write_text

#: The folder of the benchmark scripts, and where their tables go by default.
HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
DATA = HERE / "data"

#: Packages whose versions every table header names.
PACKAGES = (
    "boomplan",
    "pin",
    "numpy",
    "scipy",
    "qpsolvers",
    "daqp",
    "proxsuite",
    "osqp",
    "quadprog",
    "clarabel",
    "piqp",
    "highspy",
    "scs",
    "cvxopt",
    "ecos",
    "qpalm",
)


def cpu_model() -> str:
    """The CPU's model name (Linux /proc/cpuinfo, else the platform's processor string)."""
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.processor() or platform.machine()


def versions(packages: Sequence[str] = PACKAGES) -> dict[str, str]:
    """Installed version of each package (those not installed are left out)."""
    found = {}
    for package in packages:
        with contextlib.suppress(importlib.metadata.PackageNotFoundError):
            found[package] = importlib.metadata.version(package)
    return found


def load_average() -> str:
    """The 1/5/15-minute load averages, to judge how busy the machine was."""
    with contextlib.suppress(OSError, AttributeError):
        return ", ".join(f"{x:.2f}" for x in os.getloadavg())
    return "n/a"


def header(
    title: str, command: str, settings: dict[str, object], load_at_start: str | None = None
) -> str:
    """Markdown header: title, date, machine, versions, the command and its settings.

    ``load_at_start``: the load average read when the run began (a header written after
    the timing would otherwise show the end's load under "at start").
    """
    lines = [
        f"# {title}",
        "",
        markdown_table(
            ["", ""],
            [
                ["Date (UTC)", datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M")],
                ["CPU", f"{cpu_model()} ({os.cpu_count()} logical cores)"],
                ["Load average at start", load_at_start or load_average()],
                ["Platform", platform.platform()],
                ["Python", platform.python_version()],
                ["Command", f"`{command}`"],
            ],
        ),
        "",
        "Versions: " + ", ".join(f"{k} {v}" for k, v in versions().items()) + ".",
        "",
        "Settings:",
        "",
        markdown_table(["setting", "value"], [[k, str(v)] for k, v in settings.items()]),
        "",
    ]
    return "\n".join(lines)


def load_now() -> str:
    """The 1/5/15-minute load averages to one decimal ("1.9, 3.1, 4.0")."""
    return ", ".join(f"{v:.1f}" for v in os.getloadavg())


def utc_now() -> str:
    """The time a run starts, for its results file ("2026-12-16 08:15 UTC")."""
    return time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())


def run_settings_table(started: str, load_before: str, rows: Sequence[tuple[str, str]]) -> str:
    """The settings table that opens a timed results file (speed.md, timing.md).

    Date, cores and the load average at the start and at the end of the run
    (``load_before`` from :func:`load_now` at the start; the end is read now),
    then the script's own ``rows`` (setting, value). benchmarks/readme_figures.py
    reads these rows by name.
    """
    lines = [
        "| setting | value |",
        "| --- | --- |",
        f"| date | {started} |",
        f"| cores available | {len(os.sched_getaffinity(0))} |",
        f"| load average (1, 5, 15 min) at start | {load_before} |",
        f"| load average (1, 5, 15 min) at end | {load_now()} |",
        *(f"| {name} | {value} |" for name, value in rows),
    ]
    return "\n".join(lines)


def command_line(script: str, argv: Sequence[str] | None) -> str:
    """How the benchmark was run, for its header."""
    args = list(argv) if argv is not None else sys.argv[1:]
    return " ".join(["python", f"benchmarks/{script}.py", *args])


def shown(path: str | Path) -> str:
    """``path`` relative to the repository when inside it (for the tables)."""
    resolved = Path(path).resolve()
    try:
        return str(resolved.relative_to(HERE.parent))
    except ValueError:
        return str(resolved)


def markdown_table(headers: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    """A GitHub markdown table; numbers right-aligned."""

    def numeric(value: object) -> bool:
        return isinstance(value, int | float | np.floating | np.integer)

    text = [[str(cell).replace("|", "\\|") for cell in row] for row in rows]
    widths = [
        max(len(str(h)), *(len(r[i]) for r in text)) if text else len(str(h))
        for i, h in enumerate(headers)
    ]
    right = [bool(rows) and all(numeric(r[i]) for r in rows) for i in range(len(headers))]

    def line(cells: Sequence[str]) -> str:
        padded = [
            c.rjust(w) if r else c.ljust(w) for c, w, r in zip(cells, widths, right, strict=True)
        ]
        return "| " + " | ".join(padded) + " |"

    rule = ["-" * (w - 1) + ":" if r else "-" * w for w, r in zip(widths, right, strict=True)]
    return "\n".join([line([str(h) for h in headers]), line(rule), *(line(r) for r in text)])


def write_report(lines: Sequence[str], out: str | Path) -> str:
    """Print the markdown ``lines`` and write them to ``out``; returns the text."""
    report = "\n".join(lines)
    print(report)
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(Path(out), report)
    print(f"wrote {out}")
    return report


def shifted_geometric_mean(values: Sequence[float], shift: float = 10.0) -> float:
    """exp(mean(log(v + shift))) − shift: robust to outliers at both ends (qpbenchmark)."""
    v = np.asarray(values, dtype=float)
    if v.size == 0:
        return math.nan
    return float(np.exp(np.mean(np.log(v + shift))) - shift)


def median(values: Sequence[float]) -> float:
    return float(np.median(values)) if len(values) else math.nan


def loglog_slope(x: Sequence[float], y: Sequence[float]) -> float:
    """Least-squares slope of log y against log x: the fitted growth exponent."""
    return float(np.polyfit(np.log(np.asarray(x, float)), np.log(np.asarray(y, float)), 1)[0])


@dataclass
class SubTrajectoryClock:
    """The (k, attempt) a step solve belongs to, for the plans run under :meth:`running`.

    For counting and recording step problems by sub-trajectory and working-set
    attempt (timing uses the plan's callback, :func:`timed_plan`). The progress
    callback runs after a sub-trajectory, too late to tell which attempt a solve
    belongs to, so this clock still wraps the policy.
    ``plan()`` asks its policy ``begin_target(k, q)`` when it starts
    sub-trajectory k, and again for every other working set it tries there.
    The clock wraps the policy the planner makes (noting the time and k, then
    doing exactly the same), so the planner runs unchanged.
    """

    #: (k, perf_counter) of every begin_target call, in order.
    marks: list[tuple[int, float]] = field(default_factory=list)

    @property
    def current(self) -> tuple[int, int]:
        """(k, attempt) of the latest call: attempt 0 is the first working set tried at k."""
        if not self.marks:
            return 0, 0
        k = self.marks[-1][0]
        attempt = -1
        for mark_k, _ in reversed(self.marks):
            if mark_k != k:
                break
            attempt += 1
        return k, attempt

    def durations(self, end: float) -> dict[int, float]:
        """Wall time of each sub-trajectory k, s: from its first begin_target to the next k's."""
        starts: dict[int, float] = {}
        for k, t in self.marks:
            starts.setdefault(k, t)
        ks = sorted(starts)
        return {
            k: (starts[ks[i + 1]] if i + 1 < len(ks) else end) - starts[k] for i, k in enumerate(ks)
        }

    @contextlib.contextmanager
    def running(self) -> Iterator[SubTrajectoryClock]:
        marks = self.marks
        make_policy = boomplan.planning.planner.make_policy

        def clocked_policy(*args: object, **kwargs: object):
            policy = make_policy(*args, **kwargs)
            begin_target = policy.begin_target

            def begin(k: int, q: np.ndarray) -> None:
                marks.append((k, time.perf_counter()))
                begin_target(k, q)

            policy.begin_target = begin  # the planner runs unchanged
            return policy

        boomplan.planning.planner.make_policy = clocked_policy
        try:
            yield self
        finally:
            boomplan.planning.planner.make_policy = make_policy


def timed_plan(*args: object, **kwargs: object) -> tuple[boomplan.PlanResult, dict[int, float]]:
    """``boomplan.plan(*args, **kwargs)`` and the wall time of each planned sub-trajectory, s.

    The times come from the plan's own progress callback (``PlanProgress.step_time``:
    from the start of sub-trajectory k's Newton iterations to the end of its switching).
    """
    durations: dict[int, float] = {}

    def clock(progress: boomplan.PlanProgress, partial: boomplan.PlanResult) -> None:
        durations[progress.k] = progress.step_time

    result = boomplan.plan(*args, callback=clock, **kwargs)  # type: ignore[arg-type]
    return result, durations
