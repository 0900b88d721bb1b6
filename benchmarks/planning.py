"""What planning costs: per sub-trajectory, per Newton iteration and per case, against a floor.

    python benchmarks/planning.py [--repeats 5] [--out benchmarks/results/planning.md]

For NI, WNI and AWNI, each in closed form (``wln``, ``paper``) and as a QP with
every chosen backend, the paper's cases 3–6 are planned ``--repeats`` times and
timed:

* **per sub-trajectory**: wall time from the start of one sub-trajectory to the
  start of the next (its Newton iterations, any other working sets AWNI tries,
  and the planner's bookkeeping), the best of the repeats, then the median over
  all sub-trajectories of the four cases. The repeats are rounds in which every
  configuration and the floor run once, so that a slow spell of the machine
  (other processes only ever add time) hits them all and the best round of each
  is kept;
* **per Newton iteration**: the sum of those times over the step solves made;
* **per case**: the wall time of ``plan()``, best of the repeats.

Best-of-rounds takes each sub-trajectory's minimum over the rounds, mixed across
rounds, which lies below what any single plan took; so every table also gives the
**median of rounds**: per round, the median over the sub-trajectories of that
round's times (and of time / floor, with that round's floor), then the median of
those over the rounds; per case, the median of the plan times.

The **floor** is measured in the same run: the bare Pinocchio calls of one
forward kinematics + frame Jacobian (``computeJointJacobians``,
``updateFramePlacement``, ``getFrameJacobian``), timed over the configurations
the plans visit, and one bare ``daqp.solve`` on arrays built beforehand, timed
over the step problems AWNI-QP poses (each the best of 3 batches of 20 calls,
then the median; the best of the rounds). For each sub-trajectory of each method the
floor is (its FK + Jacobian calls) × t_FK + (its step solves) × t_QP, counted
in an extra, untimed run of the same (deterministic) plan; each method's cost
is reported as the median over sub-trajectories of time / floor.

It also times the whole reproduction of the paper's experiments (cases 3–6 with
NI, WNI, AWNI in closed form and WNI, AWNI as QPs, and the two nine-point
threshold sweeps of cases 1 and 2), or ``boomplan.paper.experiments.reproduce`` when
that exists.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import time
from collections import defaultdict
from collections.abc import Callable
from ctypes import c_int
from dataclasses import dataclass, field

import daqp
import numpy as np
import pinocchio as pin
import qpsolvers
from common import (
    RESULTS,
    SubTrajectoryClock,
    command_line,
    header,
    markdown_table,
    median,
    timed_plan,
    write_report,
)

import boomplan
from boomplan.paper.cases import CASES
from boomplan.solvers.persistent import BACKENDS
from boomplan.solvers.registry import make_step_solver
from boomplan.step.problem import StepProblem, StepSolution

METHODS = ("ni", "wni", "awni", "wln", "sns", "minke")
#: Baselines, not part of the paper (boomplan.methods.baselines): timed with their default
#: formulations only (SNS is its own step; MinKE's closed form is the WLN variant).
BASELINES = {"wln", "sns", "minke"}
CLOSED_FORMS = ("wln", "paper")
#: QP backends timed by default (those installed).
QP_SOLVERS = ("daqp", *BACKENDS, "proxqp", "osqp", "quadprog")

#: Targets of the issue, as ratios to the floor per sub-trajectory and seconds.
TARGETS = {"AWNI-QP (default solver)": 2.0, "WNI closed form": 1.5, "reproduction_s": 5.0}


# ----------------------------------------------------------------------------- floor
def best_of(call: Callable[..., object], *args: object, repeats: int = 3, batch: int = 20) -> float:
    """Time of one ``call(*args)``: the best of ``repeats`` batches of ``batch`` calls, s."""
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(batch):
            call(*args)
        best = min(best, (time.perf_counter() - start) / batch)
    return best


def bare_fk_time(boom: boomplan.BoomModel, configurations: np.ndarray) -> float:
    """Median over ``configurations`` of one bare FK + frame Jacobian, s."""
    model = boom.pinocchio_model
    data = model.createData()
    frame = model.getFrameId(boom.tip_frame)
    world = pin.LOCAL_WORLD_ALIGNED

    def kinematics(q: np.ndarray) -> None:
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacement(model, data, frame)
        pin.getFrameJacobian(model, data, frame, world)

    return median([best_of(kinematics, q) for q in configurations])


def bare_daqp_time(problems: list[StepProblem]) -> float:
    """Median over ``problems`` of one bare ``daqp.solve`` (arrays built beforehand), s."""
    times = []
    for p in problems:
        n = p.n
        H, f = p.weight_matrix, np.zeros(n)
        upper = np.concatenate((p.upper, p.error))
        lower = np.concatenate((p.lower, p.error))
        sense = np.zeros(n + 3, dtype=c_int)
        sense[n:] = 5
        times.append(best_of(daqp.solve, H, f, p.jacobian, upper, lower, sense))
    return median(times)


class Counting:
    """Counts step solves and FK + Jacobian calls per sub-trajectory (for the floor)."""

    def __init__(self, solver: object, boom: boomplan.BoomModel, clock: SubTrajectoryClock):
        self.inner, self.clock = solver, clock
        self.formulation, self.name = solver.formulation, solver.name
        self.solves: dict[int, int] = defaultdict(int)
        self.kinematics: dict[int, int] = defaultdict(int)
        self.problems: list[StepProblem] = []
        self.configurations: list[np.ndarray] = []
        tip_kinematics = boom.tip_kinematics

        def counted(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            self.kinematics[self.clock.current[0]] += 1
            self.configurations.append(q.copy())
            return tip_kinematics(q)

        boom.tip_kinematics = counted  # on this benchmark's own boom instance only

    def solve(self, problem: StepProblem) -> StepSolution:
        self.solves[self.clock.current[0]] += 1
        self.problems.append(problem)
        return self.inner.solve(problem)


# ----------------------------------------------------------------------------- methods
@dataclass(frozen=True)
class Config:
    method: str
    formulation: str
    solver: str | None  # None: the formulation's default

    @property
    def label(self) -> str:
        form = {"closed-form": "closed form", "qp": "QP", "sns": "step"}[self.formulation]
        name = {"minke": "MinKE"}.get(self.method, self.method.upper())
        return f"{name} {form}" + (" (baseline)" if self.method in BASELINES else "")


@dataclass
class Measured:
    """Timings of one configuration over the cases."""

    solver: str = ""
    reached: dict[int, list[int]] = field(default_factory=dict)  # case -> reached k
    kinematics: dict[int, list[int]] = field(default_factory=dict)  # case -> FK + J calls per k
    solves: dict[int, list[int]] = field(default_factory=dict)  # case -> step solves per k
    runs: dict[int, list[dict[int, float]]] = field(default_factory=dict)  # case -> per-k times
    totals: dict[int, list[float]] = field(default_factory=dict)  # case -> plan times, s
    completed: dict[int, bool] = field(default_factory=dict)
    per_step: dict[int, list[float]] = field(default_factory=dict)  # case -> best per k, s
    floor: dict[int, list[float]] = field(default_factory=dict)  # case -> floor per k, s
    case_time: dict[int, float] = field(default_factory=dict)  # best plan time, s
    case_median: dict[int, float] = field(default_factory=dict)  # median plan time, s


def case_plan(number: int, steps: int | None) -> tuple[np.ndarray, boomplan.TipPath]:
    case = CASES[number]
    boom = boomplan.paper_boom()
    path = case.path(boom)
    return case.start(boom), path if steps is None else path.truncated(steps)


def count(config: Config, cases: list[int], steps: int | None) -> Measured:
    """The floor's counts of a configuration, from an untimed run of each (deterministic) plan."""
    result = Measured()
    for number in cases:
        q0, path = case_plan(number, steps)
        boom = boomplan.paper_boom()  # the counting wrapper goes on this boom only
        clock = SubTrajectoryClock()
        counting = Counting(make_step_solver(config.formulation, config.solver), boom, clock)
        with clock.running():
            plan = boomplan.plan(boom, q0, path, method=config.method, step_solver=counting)
        reached = [s.index for s in plan.steps]
        result.solver = plan.solver
        result.reached[number] = reached
        result.kinematics[number] = [counting.kinematics[k] for k in reached]
        result.solves[number] = [counting.solves[k] for k in reached]
        result.completed[number] = plan.ok
        result.runs[number], result.totals[number] = [], []
    return result


def time_once(config: Config, cases: list[int], steps: int | None, into: Measured) -> None:
    """One timed run of each case's plan, added to ``into``."""
    boom = boomplan.paper_boom()
    for number in cases:
        q0, path = case_plan(number, steps)
        solver = make_step_solver(config.formulation, config.solver)
        start = time.perf_counter()
        _, durations = timed_plan(boom, q0, path, method=config.method, step_solver=solver)
        into.totals[number].append(time.perf_counter() - start)
        into.runs[number].append(durations)


def settle(m: Measured, t_fk: float, t_qp: float) -> None:
    """Best of the runs per sub-trajectory and per case, and the floor of each sub-trajectory."""
    for number, reached in m.reached.items():
        m.per_step[number] = [min(run[k] for run in m.runs[number]) for k in reached]
        m.case_time[number] = min(m.totals[number])
        m.case_median[number] = median(m.totals[number])
        m.floor[number] = [
            fk * t_fk + qp * t_qp
            for fk, qp in zip(m.kinematics[number], m.solves[number], strict=True)
        ]


def median_of_rounds(
    m: Measured, fk_times: list[float], qp_times: list[float]
) -> tuple[float, float]:
    """(µs per sub-trajectory, × floor): per round the median over sub-trajectories, then
    the median over rounds (each round's time / floor with that round's floor)."""
    per_round, ratio_round = [], []
    for r, (t_fk, t_qp) in enumerate(zip(fk_times, qp_times, strict=True)):
        times, ratios_r = [], []
        for number, reached in m.reached.items():
            run = m.runs[number][r]
            for k, fk, qp in zip(reached, m.kinematics[number], m.solves[number], strict=True):
                times.append(run[k])
                ratios_r.append(run[k] / (fk * t_fk + qp * t_qp))
        per_round.append(median(times))
        ratio_round.append(median(ratios_r))
    return median(per_round) * 1e6, median(ratio_round)


def ratios(m: Measured) -> tuple[float, float, float, float]:
    """(median µs per sub-trajectory, µs per Newton iteration, median ratio, total ratio)."""
    times = [t for case in m.per_step.values() for t in case]
    floors = [f for case in m.floor.values() for f in case]
    solves = sum(s for case in m.solves.values() for s in case)
    per_iteration = sum(times) / solves if solves else float("nan")
    per_ratio = median([t / f for t, f in zip(times, floors, strict=True)])
    return median(times) * 1e6, per_iteration * 1e6, per_ratio, sum(times) / sum(floors)


# ----------------------------------------------------------------------------- reproduction
def reproduction_plans(boom: boomplan.BoomModel) -> list[tuple[np.ndarray, object, dict]]:
    """The plans of the paper's experiments: (q0, path, plan options)."""
    plans = []
    for number in (3, 4, 5, 6):
        case = CASES[number]
        for method, formulation in (
            ("ni", "closed-form"),
            ("wni", "closed-form"),
            ("awni", "closed-form"),
            ("wni", "qp"),
            ("awni", "qp"),
        ):
            plans.append(
                (case.start(boom), case.path(boom), {"method": method, "formulation": formulation})
            )
    for number, joint in ((1, "boom6"), (2, "boom3")):
        case = CASES[number]
        for d in range(1, 10):
            options = {"method": "awni", "adaptive_joints": (joint,), "threshold": np.radians(d)}
            plans.append((case.start(boom), case.path(boom), options))
    return plans


def time_reproduction(repeats: int) -> tuple[str, list[float], list[float]]:
    """(what was timed, CPU s of each repeat, wall s of each repeat)."""
    try:
        experiments = importlib.import_module("boomplan.paper.experiments")
        reproduce = experiments.reproduce
    except (ImportError, AttributeError):
        reproduce = None
    cpu, wall = [], []
    for _ in range(repeats):
        c0, w0 = time.process_time(), time.perf_counter()
        if reproduce is not None:
            reproduce()
        else:
            boom = boomplan.paper_boom()
            for q0, path, options in reproduction_plans(boom):
                boomplan.plan(boom, q0, path, **options)
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - w0)
    what = (
        "boomplan.paper.experiments.reproduce()"
        if reproduce is not None
        else "cases 3–6 × {NI, WNI, AWNI closed form, WNI-QP, AWNI-QP} + cases 1/2 AWNI "
        "threshold sweeps (1°…9°), default solvers"
    )
    return what, cpu, wall


# ----------------------------------------------------------------------------- report
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", default="3,4,5,6", help="paper cases (default 3,4,5,6)")
    parser.add_argument("--repeats", type=int, default=7, help="timed runs per plan (best of)")
    parser.add_argument("--steps", type=int, help="only the first N sub-trajectories of each case")
    parser.add_argument("--methods", default=",".join(METHODS))
    parser.add_argument(
        "--solvers",
        help="QP backends (default: " + ", ".join(QP_SOLVERS) + ", those installed)",
    )
    parser.add_argument("--no-closed-form", action="store_true", help="QP formulations only")
    parser.add_argument("--no-reproduction", action="store_true")
    parser.add_argument("--out", default=str(RESULTS / "planning.md"), help="markdown table")
    args = parser.parse_args(argv)
    cases = [int(c) for c in args.cases.split(",")]
    methods = args.methods.split(",")
    installed = set(qpsolvers.available_solvers) | set(BACKENDS)
    solvers = args.solvers.split(",") if args.solvers else [s for s in QP_SOLVERS if s in installed]
    repeats = max(1, args.repeats)

    # The floor, from the configurations and step problems of AWNI-QP on the same cases.
    boom = boomplan.paper_boom()
    configurations, problems = [], []
    for number in cases:
        case = CASES[number]
        path = case.path(boom) if args.steps is None else case.path(boom).truncated(args.steps)
        clock = SubTrajectoryClock()
        # The counting wrapper goes on a boom of its own: this plan needs only its problems.
        counting = Counting(make_step_solver("qp"), boomplan.paper_boom(), clock)
        with clock.running():
            plan = boomplan.plan(boom, case.start(boom), path, step_solver=counting)
        configurations.extend(plan.q)
        problems.extend(counting.problems)
    configurations = np.array(configurations)

    default_qp = make_step_solver("qp").name
    configs = []
    for method in methods:
        if method == "sns":
            configs.append(Config("sns", "sns", None))
            continue
        if not args.no_closed_form:
            variants = ("wln",) if method in BASELINES else CLOSED_FORMS
            configs.extend(Config(method, "closed-form", v) for v in variants)
        qp_solvers = [default_qp] if method in BASELINES else solvers
        configs.extend(Config(method, "qp", s) for s in qp_solvers)
    started = time.perf_counter()
    measured = {config: count(config, cases, args.steps) for config in configs}
    # Round by round, every configuration and the floor once: a slow spell of the
    # machine (other processes, frequency changes) then hits them all, and the best of
    # the rounds is kept for each.
    fk_times, qp_times = [], []
    for _ in range(repeats):
        fk_times.append(bare_fk_time(boom, configurations))
        qp_times.append(bare_daqp_time(problems))
        for config in configs:
            time_once(config, cases, args.steps, measured[config])
    t_fk, t_qp = min(fk_times), min(qp_times)
    rows = []
    findings = {}
    for config in configs:
        m = measured[config]
        settle(m, t_fk, t_qp)
        per_step, per_iteration, ratio, total_ratio = ratios(m)
        per_step_median, ratio_median = median_of_rounds(m, fk_times, qp_times)
        iterations = sum(map(sum, m.solves.values())) / sum(map(len, m.solves.values()))
        rows.append(
            [
                config.label,
                m.solver
                + (" (default)" if config.formulation == "qp" and m.solver == default_qp else ""),
                round(iterations, 2),
                round(per_step, 1),
                round(per_step_median, 1),
                round(per_iteration, 1),
                *(
                    f"{1e3 * m.case_time[c]:.1f} / {1e3 * m.case_median[c]:.1f}"
                    + ("" if m.completed[c] else " (stopped)")
                    for c in cases
                ),
                round(ratio, 2),
                round(ratio_median, 2),
                round(total_ratio, 2),
            ]
        )
        if config.method == "awni" and config.formulation == "qp" and m.solver == default_qp:
            findings["AWNI-QP (default solver)"] = ratio
            findings["AWNI-QP (default solver), median of rounds"] = ratio_median
        if config == Config("wni", "closed-form", "wln"):
            findings["WNI closed form"] = ratio
            findings["WNI closed form, median of rounds"] = ratio_median

    floor_rows = [
        ["FK + frame Jacobian (bare Pinocchio)", round(t_fk * 1e6, 2)],
        ["daqp.solve (bare, arrays prebuilt)", round(t_qp * 1e6, 2)],
        ["one Newton iteration (FK + J + QP)", round((t_fk + t_qp) * 1e6, 2)],
    ]
    text = [
        header(
            "Planning cost against the floor",
            command_line("planning", argv),
            {
                "cases": ", ".join(map(str, cases))
                + ("" if args.steps is None else f" (first {args.steps} sub-trajectories)"),
                "repeats": repeats,
                "boom": "bundled pump_boom_6 (7 joints)",
                "default QP backend": default_qp,
                "machine": "shared with other jobs (load average above): compare ratios",
            },
        ),
        "## Floor (measured in this run)",
        "",
        markdown_table(["component", "µs"], floor_rows),
        "",
        "## Cost per method",
        "",
        "Per sub-trajectory: median over the sub-trajectories of all cases (each the best",
        "of the repeats), and beside it the median of rounds (per round the median over the",
        "sub-trajectories, then the median over rounds). × floor: median over",
        "sub-trajectories of time / floor, where the floor counts that method's own FK +",
        "Jacobian calls and step solves (best of, and median of rounds). Per case: best /",
        "median of the repeats.",
        "",
        markdown_table(
            [
                "method",
                "solver",
                "iterations / sub-traj.",
                "µs / sub-traj. (median)",
                "µs / sub-traj. (median of rounds)",
                "µs / Newton iteration",
                *(f"case {c} (ms, best / median)" for c in cases),
                "× floor (median)",
                "× floor (median of rounds)",
                "× floor (total)",
            ],
            rows,
        ),
        "",
    ]
    lines = []
    for name in ("AWNI-QP (default solver)", "WNI closed form"):
        if name in findings:
            target = TARGETS[name]
            verdict = "met" if findings[name] <= target else "missed"
            typical = findings[f"{name}, median of rounds"]
            lines.append(
                f"* {name}: {findings[name]:.2f} × floor, median of rounds {typical:.2f} × "
                f"(target ≤ {target:g}×): {verdict}"
            )
    if not args.no_reproduction:
        what, cpus, walls = time_reproduction(repeats=max(repeats, 3))
        cpu, wall = median(cpus), median(walls)
        verdict = "met" if cpu < TARGETS["reproduction_s"] else "missed"
        lines.append(
            f"* whole reproduction ({what}): {cpu:.2f} s CPU, {wall:.2f} s wall, median of "
            f"{len(cpus)} (CPU {min(cpus):.2f}–{max(cpus):.2f} s; the machine's speed drifts) "
            f"(target < {TARGETS['reproduction_s']:g} s): {verdict}"
        )
    text += [
        "## Targets",
        "",
        *lines,
        "",
        f"Benchmark wall time: {time.perf_counter() - started:.1f} s.",
        "",
    ]
    write_report(text, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
