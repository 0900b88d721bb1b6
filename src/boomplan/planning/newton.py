"""Newton iteration towards one sub-trajectory target (eqs. (6)–(7), (19)).

Starting from the pose at the start of a sub-trajectory, repeat

    e = P_goal − P(Θ);   stop when ‖e‖₂ ≤ ξ;   Θ ← Θ + Δθ(e, J(Θ))

where Δθ solves the step problem that the planner's policy poses (weights and
bounds) with the chosen formulation. Each step respects the bounds, so every
iterate stays inside the joint limits, keeps each joint's direction and leaves
non-working joints still.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from boomplan.errors import BoomplanError
from boomplan.model.boom import BoomModel
from boomplan.step.problem import StepProblem, StepSolution, StepSolver, StepStatus, check_solution

__all__ = [
    "DEFAULT_MAX_ITERATIONS",
    "DEFAULT_TOLERANCE",
    "TargetOutcome",
    "checks_own_answers",
    "guarded_solve",
    "reach_target",
]

#: ξ of the paper, m (0.1 mm).
DEFAULT_TOLERANCE = 1e-4

#: Newton iterations allowed per sub-trajectory.
DEFAULT_MAX_ITERATIONS = 25

#: Largest joint step of one Newton iteration, rad. A 0.1 m target never needs
#: more than a few tenths of a degree; a larger step means a near-singular pose.
DEFAULT_MAX_STEP = 0.35

ProblemBuilder = Callable[[np.ndarray, np.ndarray, np.ndarray], StepProblem]


@dataclass
class TargetOutcome:
    """Result of the Newton iterations for one target.

    Attributes:
        reached: ‖e‖ ≤ ξ was reached.
        q: Final configuration (the start one if not reached), rad.
        iterations: Step solves performed.
        residual: Final ‖e‖, m.
        status: Status of the last step solve, or the reason for stopping.
        message: Why the target was not reached.
        solve_time: Total step-solver time, s.
        saturated: Joints the closed form held at a bound in some iteration.
        task_scales: Task scale s < 1 of each scaled step (SNS), in order.
        tip: Tip position at ``q`` when reached, m (from the last FK of the loop).
    """

    reached: bool
    q: np.ndarray
    iterations: int
    residual: float
    status: StepStatus
    message: str = ""
    solve_time: float = 0.0
    saturated: set[int] = field(default_factory=set)
    task_scales: list[float] = field(default_factory=list)
    tip: np.ndarray | None = None


def reach_target(
    boom: BoomModel,
    q_start: np.ndarray,
    target: np.ndarray,
    build_problem: ProblemBuilder,
    solver: StepSolver,
    tolerance: float = DEFAULT_TOLERANCE,
    max_iterations: int = DEFAULT_MAX_ITERATIONS,
    max_step: float = DEFAULT_MAX_STEP,
) -> TargetOutcome:
    """Run Newton iterations from ``q_start`` until the tip is within ``tolerance`` of ``target``.

    Args:
        boom: The boom.
        q_start: Configuration at the start of the sub-trajectory, rad.
        target: P_goal, m.
        build_problem: ``(q, J, e) -> StepProblem``: the policy's weights and bounds.
        solver: Step solver (closed form or QP).
        tolerance: ξ, m.
        max_iterations: Iteration cap.
        max_step: Largest accepted joint step per iteration, rad.

    Returns:
        The outcome. When the target is not reached, ``q`` is ``q_start``:
        a plan keeps only reached targets.
    """
    q = q_start.copy()
    solve_time = 0.0
    saturated: set[int] = set()
    task_scales: list[float] = []
    last_scale = 1.0
    first_residual = None
    status = StepStatus.SOLVED
    for iteration in range(max_iterations + 1):
        tip, jacobian = boom.tip_kinematics(q)
        error = target - tip
        residual = math.sqrt(float(error @ error))  # ‖e‖₂, without np.linalg.norm's overhead
        if residual <= tolerance:
            return TargetOutcome(
                True, q, iteration, residual, status, "", solve_time, saturated, task_scales, tip
            )
        if first_residual is None:
            first_residual = residual
        elif residual > 10.0 * first_residual:
            message = f"Newton iterations diverge (‖e‖ = {residual:.3g} m)"
            return _failed(q_start, iteration, residual, StepStatus.DIVERGED, message, solve_time)
        if iteration == max_iterations:
            break
        solution = guarded_solve(solver, build_problem(q, jacobian, error))
        solve_time += solution.solve_time
        status = solution.status
        if not solution.ok:
            return _failed(
                q_start, iteration, residual, status, solution.message, solve_time, task_scales
            )
        dtheta = solution.dtheta
        assert dtheta is not None  # a SOLVED solution has a step
        largest = float(np.abs(dtheta).max())
        if largest > max_step:
            message = _too_large(largest, max_step)
            return _failed(q_start, iteration, residual, StepStatus.SINGULAR, message, solve_time)
        saturated.update(solution.saturated)
        last_scale = solution.task_scale
        if last_scale < 1.0:
            task_scales.append(last_scale)
        # The bounds keep q inside the limits; the clip only removes rounding.
        q = np.minimum(np.maximum(q + dtheta, boom.lower), boom.upper)  # np.clip
    status, message = _cap_reached(residual, max_iterations, tolerance, task_scales, last_scale)
    return _failed(q_start, max_iterations, residual, status, message, solve_time, task_scales)


def _too_large(largest: float, max_step: float) -> str:
    return (
        f"a Newton step of {np.degrees(largest):.3g} deg exceeds the "
        f"{np.degrees(max_step):.3g} deg cap (a near-singular pose, or a target too "
        "far for one sub-trajectory)"
    )


def _cap_reached(
    residual: float,
    max_iterations: int,
    tolerance: float,
    task_scales: list[float],
    last_scale: float,
) -> tuple[StepStatus, str]:
    """Status and message when the iteration cap is reached with ‖e‖ > ξ."""
    message = (
        f"‖e‖ = {residual:.3g} m after {max_iterations} Newton iterations "
        f"(tolerance {tolerance:g} m)"
    )
    if last_scale >= 1.0:
        return StepStatus.NOT_CONVERGED, message
    # The steps were scaled down to stay within the bounds: no step reaches the target.
    return StepStatus.INFEASIBLE, message + (
        f"; {len(task_scales)} steps were scaled down to keep within the bounds "
        f"(task scale s as low as {min(task_scales):.3g}), so the target is out of reach"
    )


def checks_own_answers(solver: object) -> bool:
    """True when ``solver``'s ``solve()`` checks its answers itself.

    A solver class says so with ``checks_own_answers = True``; it counts only in
    the class that defines ``solve()``, so a subclass that overrides ``solve()``
    without saying so again is checked.
    """
    for cls in type(solver).__mro__:
        if "solve" in vars(cls):
            return vars(cls).get("checks_own_answers", False) is True
    return False


def guarded_solve(solver: StepSolver, problem: StepProblem) -> StepSolution:
    """``solver.solve(problem)``, trusting nothing: a fault becomes SOLVER_FAILED.

    A solver that raises (other than a BoomplanError, which is bad input and
    propagates), returns something other than a StepSolution, or says SOLVED
    with a step that fails :func:`~boomplan.step.problem.check_solution` (shape,
    finiteness, equality, bounds, optimality) is reported as failed, so that its
    step is never used and the planner can fall back or stop.
    """
    name = str(getattr(solver, "name", type(solver).__name__))
    try:
        solution = solver.solve(problem)
    except BoomplanError:
        raise
    except Exception as error:  # a faulty solver must not crash the host
        message = f"{name} raised {type(error).__name__}: {error}"
        return StepSolution.failed(StepStatus.SOLVER_FAILED, name, 0.0, message)
    if not isinstance(solution, StepSolution) or not isinstance(solution.status, StepStatus):
        message = f"{name} returned {type(solution).__name__}, not a StepSolution"
        return StepSolution.failed(StepStatus.SOLVER_FAILED, name, 0.0, message)
    if not solution.ok or checks_own_answers(solver):
        return solution
    scale = solution.task_scale
    if not 0.0 < scale <= 1.0:
        message = f"{name} returned a task scale of {scale}, outside (0, 1]"
        return StepSolution.failed(StepStatus.SOLVER_FAILED, name, 0.0, message)
    if scale < 1.0:
        # A scaled step (SNS-like) solves J Δθ = s e; it is feasible, not the minimiser.
        checked = check_solution(
            replace(problem, error=scale * problem.error),
            solution.dtheta,
            solution.solver,
            solution.solve_time,
            solution.saturated,
            optimality_tolerance=None,
        )
        return replace(checked, task_scale=scale) if checked.ok else checked
    return check_solution(
        problem, solution.dtheta, solution.solver, solution.solve_time, solution.saturated
    )


def _failed(
    q_start: np.ndarray,
    iterations: int,
    residual: float,
    status: StepStatus,
    message: str,
    solve_time: float,
    task_scales: list[float] | None = None,
) -> TargetOutcome:
    return TargetOutcome(
        False,
        q_start.copy(),
        iterations,
        residual,
        status,
        message,
        solve_time,
        task_scales=list(task_scales or []),
    )
