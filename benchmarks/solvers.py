"""Every installed QP solver on the step problems of the paper's cases, qpbenchmark-style.

    python benchmarks/solvers.py [--repeats 3] [--out benchmarks/results/solvers.md]

The test set is ``benchmarks/data/step_problems.npz`` (``record_problems.py``):
the QPs that WNI-QP and AWNI-QP pose along cases 1–6, in plan order. Every
solver qpsolvers finds installed is run through ``qpsolvers.solve_problem``, and
boomplan's persistent backends through their bare solve (``raw_solve``), with

* **default** settings (the solver's own) and **tight** ones (those boomplan
  uses, or tolerances of 1e-10 for solvers boomplan does not tune);
* **cold**: every problem from scratch (a persistent backend is set up anew);
  **warm**: along each plan, each problem starts from the previous answer
  (``initvals`` for qpsolvers, which some solvers ignore; the live, warm-started
  workspace for the persistent backends).

A run *succeeds* (``judging.judge``) on a feasible problem when the solver's
status says solved, the answer passes the planner's own checks
(``boomplan.step.check_solution``: ‖Ax − b‖ ≤ 1e-6 m, bound violation ≤ 1e-8 rad,
stationarity on the free joints) and ‖x − x*‖∞ ≤ 1e-8 + 1e-6‖x*‖∞ against the
reference x* (an active-set answer verified by its KKT conditions); on an
infeasible problem, when the solver's status says infeasible. Time and
iteration limits are counted in a column of their own. Accuracy is ‖x − x*‖∞
over the successful runs. Times are those of the
solver call alone (problem objects are built beforehand), the median over
``--repeats`` passes; each plan of the test set is run by every configuration
in turn, so that a change in the machine's load hits them alike. As in
qpbenchmark, the shifted geometric mean of the times (shift 10) is normalised
so that the best solver is 1.0, and a failed run counts as the time limit;
here times are in microseconds and the shift is 10 µs (in seconds, a shift of
10 would flatten every difference between these microsecond solves).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass, field

import numpy as np
import qpsolvers
import scipy.sparse as sparse
import step_problems
from common import (
    RESULTS,
    command_line,
    header,
    markdown_table,
    median,
    shifted_geometric_mean,
    shown,
    write_report,
)
from judging import ATOL, RTOL, Status, judge
from solver_status import StatusReader

from boomplan.solvers.persistent import BACKENDS, make_backend
from boomplan.solvers.qp import QPStepSolver
from boomplan.step.problem import BOUND_TOLERANCE, EQUALITY_TOLERANCE

#: Time charged to a failed run in the shifted geometric mean, µs.
TIME_LIMIT_US = 10_000.0

#: Tight settings for the qpsolvers backends boomplan does not tune (QPStepSolver.default_settings).
EXTRA_TIGHT = {
    "quadprog": {},
    "cvxopt": {"abstol": 1e-10, "reltol": 1e-10, "feastol": 1e-10},
    "ecos": {"abstol": 1e-10, "reltol": 1e-10, "feastol": 1e-10},
    "scs": {"eps_abs": 1e-10, "eps_rel": 0.0},
    "qpalm": {"eps_abs": 1e-10, "eps_rel": 0.0},
}

#: Solver time limits, s, in both settings (as qpbenchmark's): HiGHS was seen to spend
#: 30–40 s on a single step problem without one.
TIME_LIMITS = {"highs": {"time_limit": TIME_LIMIT_US * 1e-6}}

#: The solver defaults of the persistent backends (their settings attribute, for "default").
PERSISTENT_DEFAULTS: dict[str, dict] = {
    "daqp-native": {},
    "proxqp-persistent": {},
    "osqp-persistent": {"verbose": False},
}


def tight_settings(solver: str) -> dict:
    if solver in BACKENDS:
        return make_backend(solver).settings
    return {**EXTRA_TIGHT.get(solver, {}), **QPStepSolver.default_settings.get(solver, {})}


class Runner:
    """One solver in one configuration (settings × cold/warm), run along the test set."""

    def __init__(self, solver: str, tight: bool, warm: bool) -> None:
        self.solver, self.tight, self.warm = solver, tight, warm
        self.persistent = solver in BACKENDS
        self.settings = {
            **(tight_settings(solver) if tight else {}),
            **TIME_LIMITS.get(solver, {}),
        }
        if self.persistent:
            self.backend = make_backend(solver, warm_start=warm)
            if not tight:  # the solver's own defaults, not boomplan's
                self.backend.settings = dict(PERSISTENT_DEFAULTS[solver])
        else:
            QPStepSolver(solver)  # raises a clear error if the solver is not installed
            self.sparse = solver not in qpsolvers.dense_solvers
        self.previous: np.ndarray | None = None
        self.sequence = -1
        self.status = StatusReader(solver, self.backend if self.persistent else None)

    @property
    def label(self) -> str:
        return f"{self.solver} ({'warm' if self.warm else 'cold'})"

    def prepare(self, record: step_problems.RecordedProblem) -> object:
        """What the timed call needs, built outside the timing."""
        if self.persistent:
            return record.step
        problem = record.problem
        if self.sparse:  # as the solver takes it, so that no conversion is timed
            problem.P, problem.A = sparse.csc_matrix(problem.P), sparse.csc_matrix(problem.A)
        return problem

    def start_sequence(self, sequence: int) -> None:
        if sequence != self.sequence:
            self.sequence = sequence
            self.previous = None
            if self.persistent:
                self.backend.reset()

    def run(
        self, record: step_problems.RecordedProblem, prepared: object
    ) -> tuple[Status, object, float]:
        """(the solver's normalised status, x, the time of the solver call in s)."""
        self.start_sequence(record.sequence)
        if self.persistent and not self.warm:
            self.backend.reset()
        with self.status.reading() as read:
            start = time.perf_counter()
            try:
                if self.persistent:
                    found, x = self.backend.raw_solve(prepared)
                    solution = None
                else:
                    initvals = self.previous if self.warm else None
                    solution = qpsolvers.solve_problem(
                        prepared, solver=self.solver, initvals=initvals, **self.settings
                    )
                    found, x = bool(solution.found), solution.x
            except Exception as error:  # a solver that raises has failed this problem
                found, x, solution = False, None, error
            elapsed = time.perf_counter() - start
        status = read(found, solution)
        if self.persistent and status is not Status.SOLVED:
            self.backend.reset()
        solved = status is Status.SOLVED and x is not None
        self.previous = np.asarray(x, dtype=float) if solved else None
        return status, x, elapsed


@dataclass
class Outcome:
    """Per-problem results of one runner."""

    success: list[bool] = field(default_factory=list)
    limits: list[bool] = field(default_factory=list)  # stopped by a time or iteration limit
    times_us: list[float] = field(default_factory=list)
    errors: list[float] = field(default_factory=list)  # ‖x − x*‖∞ of successful feasible runs
    failures: dict[str, int] = field(default_factory=dict)


def benchmark(
    records: list[step_problems.RecordedProblem],
    solvers: list[str],
    repeats: int,
) -> dict[tuple[str, bool, bool], Outcome]:
    """Run every (solver, tight, warm) along the test set."""
    configs = [(s, t, w) for t in (False, True) for w in (False, True) for s in solvers]
    outcomes = {c: Outcome() for c in configs}
    times = {c: np.zeros((repeats, len(records))) for c in configs}
    verdicts: dict[tuple, list[tuple[int, bool, str, Status, object]]] = {c: [] for c in configs}
    # Plan by plan, each configuration runs along the whole plan: its caches stay warm,
    # as in a planner, and a change in the machine's load spreads over all of them.
    sequences: dict[int, list[int]] = {}
    for i, record in enumerate(records):
        sequences.setdefault(record.sequence, []).append(i)
    for repeat in range(repeats):
        runners = {c: Runner(*c) for c in configs}
        prepared = {c: [runners[c].prepare(r) for r in records] for c in configs}
        for indices in sequences.values():
            for c in configs:
                for i in indices:
                    status, x, elapsed = runners[c].run(records[i], prepared[c][i])
                    times[c][repeat, i] = elapsed * 1e6
                    if repeat == 0:
                        r = records[i]
                        ok, why = judge(r.step, r.reference, status, x)
                        verdicts[c].append((i, ok, why, status, x))
    for c in configs:
        verdicts[c] = [v[1:] for v in sorted(verdicts[c], key=lambda v: v[0])]
    for c in configs:
        outcome = outcomes[c]
        median_times = np.median(times[c], axis=0)
        for i, record in enumerate(records):
            ok, why, status, x = verdicts[c][i]
            outcome.success.append(ok)
            outcome.limits.append(status.limit)
            outcome.times_us.append(float(median_times[i]))
            if why:
                outcome.failures[why] = outcome.failures.get(why, 0) + 1
            if ok and record.feasible:
                xa = np.asarray(x, dtype=float)
                outcome.errors.append(float(np.max(np.abs(xa - record.reference))))
    return outcomes


def percent(flags: np.ndarray) -> float:
    """Share of True in %, rounded down to 0.1 (so that 100.0 means every one)."""
    return math.floor(1000.0 * float(np.mean(flags))) / 10.0


def table(
    outcomes: dict[tuple[str, bool, bool], Outcome],
    records: list[step_problems.RecordedProblem],
    tight: bool,
) -> str:
    feasible = np.array([r.feasible for r in records])
    active = np.array([r.active_bounds > 0 for r in records])
    chosen = {c: o for c, o in outcomes.items() if c[1] == tight}
    shm = {
        c: shifted_geometric_mean(
            [t if ok else TIME_LIMIT_US for t, ok in zip(o.times_us, o.success, strict=True)]
        )
        for c, o in chosen.items()
    }
    best = min(shm.values())
    rows = []
    for c, o in sorted(chosen.items(), key=lambda item: shm[item[0]]):
        success = np.array(o.success)
        ok_times = [t for t, ok in zip(o.times_us, o.success, strict=True) if ok]
        rows.append(
            [
                f"{c[0]} ({'warm' if c[2] else 'cold'})",
                percent(success),
                percent(success[feasible & active]) if active.any() else "",
                percent(success[~feasible]) if (~feasible).any() else "",
                int(np.sum(o.limits)),
                round(median(ok_times), 1) if ok_times else "",
                round(shm[c] / best, 2),
                f"{median(o.errors):.1e}" if o.errors else "",
                f"{max(o.errors):.1e}" if o.errors else "",
                ", ".join(f"{why}: {n}" for why, n in sorted(o.failures.items())) or "-",
            ]
        )
    return markdown_table(
        [
            "solver",
            "success %",
            "with active bounds %",
            "infeasible detected %",
            "time/iteration limits",
            "median time (µs)",
            "time shm (best = 1)",
            "median ‖x−x*‖∞",
            "max ‖x−x*‖∞",
            "failures",
        ],
        rows,
    )


def settings_table(solvers: list[str]) -> str:
    rows = []
    for s in solvers:
        default = PERSISTENT_DEFAULTS.get(s, {})
        limit = TIME_LIMITS.get(s, {})
        rows.append(
            [
                s,
                str({**default, **limit} or "solver defaults"),
                str({**tight_settings(s), **limit} or "-"),
            ]
        )
    return markdown_table(["solver", "default", "tight"], rows)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default=str(step_problems.DEFAULT_PATH))
    parser.add_argument("--repeats", type=int, default=3, help="timing passes (median)")
    parser.add_argument("--solvers", help="comma-separated subset (default: all installed)")
    parser.add_argument("--limit", type=int, help="only every k-th problem, to about this many")
    parser.add_argument("--out", default=str(RESULTS / "solvers.md"), help="markdown table")
    args = parser.parse_args(argv)

    records = step_problems.load(args.data)
    if args.limit:
        stride = max(1, math.ceil(len(records) / args.limit))
        records = records[::stride]
    installed = [s for s in qpsolvers.available_solvers] + list(BACKENDS)
    solvers = args.solvers.split(",") if args.solvers else installed
    started = time.perf_counter()
    outcomes = benchmark(records, solvers, max(1, args.repeats))
    n_feasible = sum(r.feasible for r in records)
    n_active = sum(r.feasible and r.active_bounds > 0 for r in records)
    text = [
        header(
            "QP solvers on boomplan's step problems",
            command_line("solvers", argv),
            {
                "test set": f"{shown(args.data)}: {len(records)} problems ({n_feasible} feasible, "
                f"{n_active} of them with an active bound at the optimum, "
                f"{len(records) - n_feasible} infeasible), 7 variables, 3 equalities, 7 bounds",
                "success": f"status solved, check_solution passes (‖Ax − b‖ ≤ "
                f"{EQUALITY_TOLERANCE:g} m, bound violation ≤ {BOUND_TOLERANCE:g} rad, "
                f"stationarity), ‖x − x*‖∞ ≤ {ATOL:g} + {RTOL:g} ‖x*‖∞; infeasible: "
                "the solver's status says infeasible",
                "machine": "shared with other jobs (load average above): "
                "compare times as ratios within this table",
                "time": f"solver call only, median of {args.repeats} passes, µs; "
                f"shm: shift 10 µs, failures at {TIME_LIMIT_US:g} µs",
                "qpsolvers": qpsolvers.__version__,
            },
        ),
        "Solver settings (default = the solver's own; tight = boomplan's):",
        "",
        settings_table(solvers),
        "",
        "## Default settings",
        "",
        table(outcomes, records, tight=False),
        "",
        "## Tight settings",
        "",
        table(outcomes, records, tight=True),
        "",
        f"Benchmark wall time: {time.perf_counter() - started:.1f} s.",
        "",
    ]
    write_report(text, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
