"""The solver benchmark's verdict on one run: is the answer correct, and if not, why.

A run *succeeds* on a feasible step problem only when all three hold:

1. the solver's own status says solved;
2. the answer passes the planner's acceptance checks,
   :func:`boomplan.step.check_solution` (‖JΔθ − e‖ ≤ 1e-6 m, bound violation
   ≤ 1e-8 rad, distance from stationarity on the free joints within the
   planner's tolerance), i.e. the planner would have used it;
3. it is the reference answer: ‖x − x*‖∞ ≤ ATOL + RTOL·‖x*‖∞ (rad).

The third test is the one a cost comparison cannot replace: the step problem
minimises ½ΔθᵀWΔθ on an affine set, so a move along the null space of J
changes the cost only to second order; with |f − f*| ≤ 1e-6 f* a step could be
off by 1e-3 relative and still "succeed". On an infeasible problem a run
succeeds only when the solver's status says (primal) infeasible: running out of
iterations or time, or failing in any other way, is not a detection, and time
and iteration limits are counted in a column of their own (as in qpbenchmark's
results, where a solver's status and the solution's residuals are judged
separately).
"""

from __future__ import annotations

from enum import StrEnum

import numpy as np

from boomplan.step import check_solution
from boomplan.step.problem import (
    BOUND_TOLERANCE,
    EQUALITY_TOLERANCE,
    OPTIMALITY_TOLERANCE,
    StepProblem,
)

#: ‖x − x*‖∞ ≤ ATOL + RTOL·‖x*‖∞, rad: 1e-8 rad is the planner's bound tolerance, and
#: 1e-6 relative is what every exact solver on the test set reaches with room to spare
#: (their max ‖x − x*‖∞ is below 1e-10 rad in the committed table).
ATOL = 1e-8
RTOL = 1e-6


class Status(StrEnum):
    """A solver's status, normalised across solvers."""

    SOLVED = "solved"
    INFEASIBLE = "infeasible"
    TIME_LIMIT = "time limit"
    ITERATION_LIMIT = "iteration limit"
    FAILED = "failed"  # anything else: numerical trouble, refused data, an exception

    @property
    def limit(self) -> bool:
        """A time or iteration limit (reported in a column of its own)."""
        return self in (Status.TIME_LIMIT, Status.ITERATION_LIMIT)


def status_from_text(found: bool, text: object) -> Status:
    """Normalise a solver's status ``text`` (enum, string or message); ``found``: solved.

    "primal infeasible" and plain "infeasible" mean infeasible; "dual infeasible"
    and "unbounded" do not (the step problem's cost is positive definite, so they
    are numerical failures here). Inaccurate verdicts count as the verdict.
    """
    if found:
        return Status.SOLVED
    s = str(text).lower().replace("_", " ")
    squeezed = s.replace(" ", "")
    if "primalinfeasible" in squeezed or "inconsistent" in s:
        return Status.INFEASIBLE
    if "dualinfeasible" in squeezed or "unbounded" in s:
        return Status.FAILED
    if "infeasible" in s:
        return Status.INFEASIBLE
    if "time" in s:
        return Status.TIME_LIMIT
    if "iter" in s:
        return Status.ITERATION_LIMIT
    return Status.FAILED


def close_to_reference(x: np.ndarray, reference: np.ndarray) -> bool:
    """‖x − x*‖∞ ≤ ATOL + RTOL·‖x*‖∞."""
    scale = float(np.max(np.abs(reference))) if reference.size else 0.0
    return float(np.max(np.abs(x - reference))) <= ATOL + RTOL * scale


def why_rejected(step: StepProblem, x: np.ndarray) -> str:
    """Which of the planner's checks a rejected answer fails (for the failures column)."""
    equality, violation = step.residuals(x)
    if not equality <= EQUALITY_TOLERANCE:
        return "equality residual"
    if not violation <= BOUND_TOLERANCE:
        return "bound violation"
    return "not stationary"


def judge(
    step: StepProblem,
    reference: np.ndarray | None,
    status: Status,
    x: object,
) -> tuple[bool, str]:
    """(success, why not): the verdict on one run (see the module docstring).

    Args:
        step: the recorded step problem.
        reference: its verified optimum x* (rad), or None for an infeasible problem.
        status: the solver's normalised status.
        x: the solver's answer (ignored unless ``status`` is SOLVED).
    """
    if reference is None:
        if status is Status.INFEASIBLE:
            return True, ""
        if status is Status.SOLVED:
            return False, "claims a solution of an infeasible problem"
        return False, str(status) if status.limit else "infeasibility not detected"
    if status is not Status.SOLVED:
        return False, {
            Status.INFEASIBLE: "reported infeasible",
            Status.TIME_LIMIT: "time limit",
            Status.ITERATION_LIMIT: "iteration limit",
        }.get(status, "no solution found")
    if x is None:
        return False, "no solution found"
    xa = np.asarray(x, dtype=float)
    if xa.shape != (step.n,) or not np.all(np.isfinite(xa)):
        return False, "malformed solution"
    checked = check_solution(step, xa, "benchmark", 0.0, optimality_tolerance=OPTIMALITY_TOLERANCE)
    if not checked.ok:
        return False, why_rejected(step, xa)
    if not close_to_reference(xa, reference):
        return False, "off the reference"
    return True, ""
