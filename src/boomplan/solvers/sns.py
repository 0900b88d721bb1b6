"""Saturation in the Null Space (SNS) for the step of one Newton iteration.

A baseline, **not part of Liu et al. (2023)**. The algorithm is that of

* F. Flacco, A. De Luca, O. Khatib, "Motion control of redundant robots under
  joint constraints: Saturation in the Null Space", IEEE ICRA 2012;
* F. Flacco, A. De Luca, O. Khatib, "Control of redundant robots under hard
  joint constraints: Saturation in the Null Space", IEEE Transactions on
  Robotics 31(3), 2015 (Algorithm 1 and its task-scaling Algorithm 2),

written there for joint velocities and used here at the position-step level:
the unknown is the joint step Δθ of one Newton iteration, the task is the tip
error e, and the box lb ≤ Δθ ≤ ub carries the joint-limit room (and, with the
SNS method, per-joint step limits; see :mod:`boomplan.methods.baselines`).

    free = every joint not pinned (lb = ub);  Δθ_N = 0 (pinned joints: their bound)
    repeat
        Δθ = Δθ_N + (J W)⁺ (e − J Δθ_N)          W = diag(free): saturated columns removed
        if lb ≤ Δθ ≤ ub: done (task scale s = 1)
        a = (J W)⁺ e,  b = Δθ − a                 Δθ(s) = b + s a reaches s·e
        s_j = largest s ∈ [0, 1] with Δθ(s) within the bounds (Algorithm 2)
        keep (W, Δθ_N, s) if s beats the best so far
        saturate the most critical joint j: Δθ_N,j = the bound it exceeds, W_jj = 0
        if rank(J W) < 3: out of degrees of freedom:
            restore the best (W, Δθ_N, s) and return Δθ(s), which reaches s·e
    until done

The most critical joint is the free joint whose bound caps the scale first
(smallest upper end of its feasible interval of s); if no upper end is below 1
the violation comes from the null-space term, and the joint whose interval
starts highest above 1 is taken instead (a case Algorithm 2 would score 0 and
that this rule makes explicit). Each pass saturates one joint, so the loop ends
after at most n passes.

With unit weights and no bound active the result is the plain pseudo-inverse
step J⁺e. Positive diagonal weights give the weighted pseudo-inverse
W⁻¹Jᵀ(JW⁻¹Jᵀ)⁻¹ in its place (the SNS method uses unit weights).

In the Newton iteration a scaled step (s < 1) reaches only s·e; the next
iteration starts from there. When every step keeps being scaled, the
target is out of reach within the bounds and the planner stops with the status
``infeasible``; a best scale below :data:`MIN_TASK_SCALE` is reported as
infeasible at once.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from boomplan.errors import InvalidInputError
from boomplan.solvers.closed_form import weighted_least_norm_step
from boomplan.step.problem import (
    MAX_CONDITION,
    StepProblem,
    StepSolution,
    StepStatus,
    check_solution,
)
from boomplan.tolerances import MIN_TASK_SCALE, SNS_INSIDE, SNS_NO_TASK

__all__ = ["MIN_TASK_SCALE", "SNSStepSolver", "task_scaling_factor"]

# Tolerances: boomplan.tolerances (MIN_TASK_SCALE re-exported here).
_INSIDE = SNS_INSIDE
_NO_TASK = SNS_NO_TASK


def task_scaling_factor(
    a: np.ndarray, b: np.ndarray, lower: np.ndarray, upper: np.ndarray, free: np.ndarray
) -> tuple[float, int]:
    """Largest s ∈ [0, 1] with lower ≤ b + s·a ≤ upper on the free joints, and the critical joint.

    Flacco et al. (2015), Algorithm 2: for each free joint the interval of
    feasible s is [S_min,i, S_max,i]; the task scale is min(1, min_i S_max,i)
    if the intervals overlap and reach [0, 1], else 0.

    Args:
        a: Task part of the step, (n,). b: Null-space part, (n,).
        lower, upper: Bounds, (n,). free: Joints not saturated, (n,) bool.

    Returns:
        (s, j): the task scale and the index of the most critical joint (the
        one to saturate; see the module docstring).
    """
    idx = np.flatnonzero(free)
    a_f, b_f, lo, hi = a[idx], b[idx], lower[idx], upper[idx]
    s_low = np.full(idx.size, -np.inf)
    s_high = np.full(idx.size, np.inf)
    moves = np.abs(a_f) > _NO_TASK
    with np.errstate(divide="ignore", invalid="ignore"):
        ends_lo = (lo - b_f) / a_f
        ends_hi = (hi - b_f) / a_f
    s_low[moves] = np.minimum(ends_lo, ends_hi)[moves]
    s_high[moves] = np.maximum(ends_lo, ends_hi)[moves]
    # A joint the task does not move is feasible for every s, or for none.
    stuck_outside = ~moves & ((b_f < lo - _INSIDE) | (b_f > hi + _INSIDE))
    s_low[stuck_outside] = np.inf
    s_high[stuck_outside] = -np.inf
    largest, smallest = float(s_high.min()), float(s_low.max())
    critical = int(idx[np.argmin(s_high)]) if largest < 1.0 else int(idx[np.argmax(s_low)])
    if smallest > largest or largest < 0.0 or smallest > 1.0:
        return 0.0, critical
    return min(largest, 1.0), critical


class SNSStepSolver:
    """The SNS step (see the module docstring): formulation and name ``"sns"``.

    Args:
        max_condition: Condition number of the free joints' Jacobian above
            which they are out of degrees of freedom (and, with no joint
            saturated, the step is refused as singular).
        min_task_scale: Best task scale below which the step is infeasible.
    """

    formulation = "sns"
    name = "sns"
    #: :meth:`solve` ends in check_solution: the Newton loop need not check again.
    checks_own_answers = True

    def __init__(
        self, max_condition: float = MAX_CONDITION, min_task_scale: float = MIN_TASK_SCALE
    ) -> None:
        self.max_condition = max_condition
        self.min_task_scale = min_task_scale

    def solve(self, problem: StepProblem) -> StepSolution:
        """Solve ``problem`` by saturation in the null space, scaling the task if needed."""
        start = time.perf_counter()
        if problem.weights.ndim != 1:
            raise InvalidInputError("SNS takes diagonal weights only")
        if problem.linear is not None:
            raise InvalidInputError("SNS cannot solve a step problem with a linear cost term")
        J, e, w = problem.jacobian, problem.error, problem.weights
        lower, upper = problem.lower, problem.upper
        n = problem.n
        free = ~problem.fixed
        null_step = np.where(free, 0.0, lower)  # Δθ_N: pinned joints sit on their bound
        saturated: list[int] = []
        # The best scaled step so far: (s, a, b, joints saturated in it).
        best: tuple[float, np.ndarray, np.ndarray, tuple[int, ...]] | None = None
        for _ in range(n + 1):
            condition = problem.conditioning(free)
            if condition > self.max_condition:
                elapsed = time.perf_counter() - start
                if not saturated:
                    return StepSolution.failed(
                        StepStatus.SINGULAR,
                        self.name,
                        elapsed,
                        "the working joints' Jacobian is singular "
                        f"(condition number {condition:.3g})",
                    )
                if best is None or best[0] < self.min_task_scale:
                    return StepSolution.failed(
                        StepStatus.INFEASIBLE,
                        self.name,
                        elapsed,
                        f"SNS is out of degrees of freedom after saturating joints {saturated}, "
                        "and no scaled step within the bounds moves the tip towards the "
                        f"target (best task scale {0.0 if best is None else best[0]:.3g})",
                        saturated=tuple(saturated),
                    )
                scale, a, b, held = best
                scaled = replace(problem, error=scale * e)
                solution = check_solution(
                    scaled, b + scale * a, self.name, time.perf_counter() - start, held
                )
                return replace(solution, task_scale=scale)
            a = np.zeros(n)
            b = null_step.copy()
            columns = np.flatnonzero(free)
            a[columns] = weighted_least_norm_step(J[:, columns], e, w[columns])
            b[columns] += weighted_least_norm_step(J[:, columns], -J @ null_step, w[columns])
            step = a + b
            if np.all(step >= lower - _INSIDE) and np.all(step <= upper + _INSIDE):
                return check_solution(
                    problem, step, self.name, time.perf_counter() - start, tuple(saturated)
                )
            scale, critical = task_scaling_factor(a, b, lower, upper, free)
            if scale > (0.0 if best is None else best[0]):
                best = (scale, a, b, tuple(saturated))
            # Saturate the most critical joint at the bound it exceeds.
            exceeds_upper = step[critical] > upper[critical]
            null_step[critical] = upper[critical] if exceeds_upper else lower[critical]
            free[critical] = False
            saturated.append(critical)
        raise AssertionError(
            "SNS saturates one joint per pass; n passes always end"
        )  # pragma: no cover
