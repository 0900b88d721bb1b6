"""The step problem of one Newton iteration and its checked solution.

    minimise Σ W_i Δθ_i²  subject to  J Δθ = e,  lb ≤ Δθ ≤ ub     (eqs. (7), (10))

Step problems know nothing of policy (who works, which way) or of solvers.
"""

from boomplan.step.problem import (
    BOUND_TOLERANCE,
    EQUALITY_TOLERANCE,
    MAX_CONDITION,
    OPTIMALITY_TOLERANCE,
    StepProblem,
    StepSolution,
    StepSolver,
    StepStatus,
    check_solution,
)

__all__ = [
    "BOUND_TOLERANCE",
    "EQUALITY_TOLERANCE",
    "MAX_CONDITION",
    "OPTIMALITY_TOLERANCE",
    "StepProblem",
    "StepSolution",
    "StepSolver",
    "StepStatus",
    "check_solution",
]
