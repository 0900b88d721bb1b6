"""Where a sub-trajectory's time goes: each part of the planner timed at its real call site.

    python benchmarks/breakdown.py [--case 3] [--k 1]

For sub-trajectory k of a paper case, the policy, the step problem and the step
solvers are set up as the planner sets them up, and each part is timed alone
(the best of 9 rounds of a batch each; timeit). Multiplied by how often one sub-trajectory
calls it (counted in the plan), the parts account for most of the measured cost
per sub-trajectory of ``planning.py``; the rest is the planner's own
bookkeeping (records, events, copies).
"""

from __future__ import annotations

import argparse
import sys
import timeit
from collections.abc import Callable

import numpy as np
import pinocchio as pin
from common import markdown_table

import boomplan
from boomplan.methods.paper import WorkingSetPolicy, method_settings
from boomplan.paper.cases import CASES
from boomplan.solvers.registry import make_step_solver
from boomplan.step.problem import check_solution


def parts(
    boom: boomplan.BoomModel,
    q0: np.ndarray,
    path: boomplan.TipPath,
    k: int,
    method: str,
    formulation: str,
) -> list[tuple[str, Callable[[], object], int]]:
    """(part, the call, calls in a sub-trajectory of two Newton iterations)."""
    model, data = boom.pinocchio_model, boom.pinocchio_model.createData()
    frame = model.getFrameId(boom.tip_frame)

    def bare_kinematics() -> None:
        pin.computeJointJacobians(model, data, q0)
        pin.updateFramePlacement(model, data, frame)
        pin.getFrameJacobian(model, data, frame, pin.LOCAL_WORLD_ALIGNED)

    policy = WorkingSetPolicy(boom, method_settings(method))
    policy.start(q0, path.points[1])
    policy.begin_target(k, q0)
    tip, J = boom.tip_kinematics(q0)
    error = path.points[k] - tip
    problem = policy.build_problem(q0, J, error)
    solver = make_step_solver(formulation)
    step = solver.solve(problem).dtheta
    calls = [
        ("bare FK + frame Jacobian (floor)", bare_kinematics, 3),
        ("BoomModel.tip_kinematics (FK + J, copies)", lambda: boom.tip_kinematics(q0), 3),
        ("policy.build_problem", lambda: policy.build_problem(q0, J, error), 2),
        (f"step solve: {solver.name}", lambda: solver.solve(problem), 2),
    ]
    if formulation == "qp":
        calls.append(
            ("  of which: raw_solve (data into DAQP, solve)", lambda: solver.raw_solve(problem), 2)
        )
    checks = {} if formulation == "qp" else {"optimality_tolerance": None}
    calls += [
        ("  of which: condition test", lambda: problem.condition_above(1e8), 2),
        # The closed form's step is the minimiser by construction: no stationarity check.
        ("  of which: check_solution", lambda: check_solution(problem, step, "", 0, **checks), 2),
        ("policy.begin_target", lambda: policy.begin_target(k, q0), 1),
        ("policy.end_target", lambda: policy.end_target(k, q0, q0 + step, path.points[k + 1]), 1),
    ]
    return calls


def breakdown(case_number: int, k: int, number: int, rounds: int = 9) -> list[list[object]]:
    """Rows of the table. In each of ``rounds`` rounds every part runs one batch of
    ``number`` calls; a part's time is its best batch (a slow spell of the machine
    then hits all parts alike and is discarded)."""
    boom = boomplan.paper_boom()
    case = CASES[case_number]
    q0, path = case.start(boom), case.path(boom)
    labelled = []
    for method, formulation in (("wni", "closed-form"), ("awni", "qp")):
        label = f"{method.upper()} {'closed form' if formulation == 'closed-form' else 'QP'}"
        labelled += [(label, *part) for part in parts(boom, q0, path, k, method, formulation)]
    best = [float("inf")] * len(labelled)
    for _ in range(rounds):
        for i, (_, _, call, _) in enumerate(labelled):
            best[i] = min(best[i], timeit.timeit(call, number=number) / number * 1e6)
    return [
        [label, name, f"{us:.2f}", calls, f"{us * calls:.1f}"]
        for (label, name, _, calls), us in zip(labelled, best, strict=True)
    ]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", type=int, default=3)
    parser.add_argument("--k", type=int, default=1, help="sub-trajectory")
    parser.add_argument("--number", type=int, default=2000, help="calls per timed batch")
    args = parser.parse_args(argv)
    rows = breakdown(args.case, args.k, args.number)
    print(
        markdown_table(
            ["method", "part", "µs per call", "calls per sub-traj.", "µs per sub-traj."], rows
        )
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
