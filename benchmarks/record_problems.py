"""Record the step problems that WNI-QP and AWNI-QP pose along the paper's cases 1–6.

    python benchmarks/record_problems.py [--out benchmarks/data/step_problems.npz]

Every step problem the planner gives its QP solver is kept, in order, including
those of the working sets AWNI tries when no step reaches a target (which is
where the infeasible ones come from). The plans:

* cases 3–6 (10 m along ±X, ±Z from the paper's pose), AWNI and WNI, defaults;
* cases 1 and 2 (the threshold study, 10 m up from a stretched pose): AWNI
  with the adaptive weight on boom6 (case 1) or boom3 (case 2) and
  Δθ_threshold = 1°…9°, and WNI once (WNI does not depend on the case's
  adaptive joint or threshold, so its plans of cases 1 and 2 are the same).

Each problem gets a reference solution checked by its optimality conditions
(``step_problems.reference_solution``). The file is small (about 0.5 MB) and
committed; rerun this script after a change to the planner's step problems.
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter

import numpy as np
import step_problems
from common import SubTrajectoryClock

import boomplan
from boomplan.paper.cases import CASES
from boomplan.solvers.registry import make_step_solver
from boomplan.step.problem import StepProblem, StepSolution


class Recorder:
    """A QP step solver that keeps every problem it is given, with (k, attempt)."""

    formulation = "qp"

    def __init__(self, clock: SubTrajectoryClock) -> None:
        self.inner = make_step_solver("qp")  # the planner's default QP backend
        self.name = self.inner.name
        self.clock = clock
        self.items: list[tuple[int, int, StepProblem, StepSolution]] = []

    def solve(self, problem: StepProblem) -> StepSolution:
        solution = self.inner.solve(problem)
        k, attempt = self.clock.current
        self.items.append((k, attempt, problem, solution))
        return solution


def plans(thresholds_deg: list[int]) -> list[tuple[str, int, dict]]:
    """(label, case, plan options) of every recorded plan."""
    chosen = []
    for number in (3, 4, 5, 6):
        for method in ("awni", "wni"):
            chosen.append((f"case {number} {method.upper()}-QP", number, {"method": method}))
    chosen.append(("cases 1/2 WNI-QP", 1, {"method": "wni"}))
    for number, joint in ((1, "boom6"), (2, "boom3")):
        for d in thresholds_deg:
            options = {
                "method": "awni",
                "adaptive_joints": (joint,),
                "threshold": np.radians(d),
            }
            chosen.append((f"case {number} AWNI-QP threshold {d} deg", number, options))
    return chosen


def record(thresholds_deg: list[int], verbose: bool = True) -> tuple[list[dict], list[str]]:
    """Run the plans; return the records (with references) and the plan labels."""
    boom = boomplan.paper_boom()
    records: list[dict] = []
    labels: list[str] = []
    for sequence, (label, number, options) in enumerate(plans(thresholds_deg)):
        case = CASES[number]
        clock = SubTrajectoryClock()
        recorder = Recorder(clock)
        with clock.running():
            result = boomplan.plan(
                boom, case.start(boom), case.path(boom), step_solver=recorder, **options
            )
        labels.append(label)
        for k, attempt, problem, solution in recorder.items:
            reference = step_problems.reference_solution(problem)
            records.append(
                {
                    "sequence": sequence,
                    "k": k,
                    "attempt": attempt,
                    "status": solution.status.value,
                    "step": problem,
                    "reference": reference,
                    "active_bounds": step_problems.count_active_bounds(problem, reference),
                }
            )
        if verbose:
            statuses = Counter(item[3].status.value for item in recorder.items)
            print(
                f"{label:38s} {len(recorder.items):4d} problems  plan {result.status} "
                f"after {len(result.steps)} of {result.path.n_steps}  {dict(statuses)}"
            )
    return records, labels


def summary(records: list[dict]) -> str:
    feasible = [r for r in records if r["reference"] is not None]
    active = sum(1 for r in feasible if r["active_bounds"] > 0)
    infeasible = len(records) - len(feasible)
    disagree = sum(1 for r in records if (r["reference"] is None) != (r["status"] == "infeasible"))
    return (
        f"{len(records)} step problems: {len(feasible)} feasible ({active} with an active "
        f"bound at the optimum), {infeasible} infeasible; {disagree} where the planner's "
        "status and the reference disagree on feasibility"
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(step_problems.DEFAULT_PATH), help="output .npz")
    parser.add_argument(
        "--thresholds-deg",
        default="1,2,3,4,5,6,7,8,9",
        help="AWNI threshold margins of cases 1 and 2, deg (default 1,...,9, the paper's)",
    )
    args = parser.parse_args(argv)
    thresholds = [int(x) for x in args.thresholds_deg.split(",")]
    records, labels = record(thresholds)
    notes = summary(records)
    step_problems.save(args.out, records, labels, notes)
    print(notes)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
