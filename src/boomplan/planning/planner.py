"""Plan a tip path: sub-trajectory by sub-trajectory, Newton iterations under a policy.

This is Algorithm 1 of Liu et al. (2023) with the policy of the chosen method:

    for each sub-trajectory target P_goal,k (k = 1…N):
        set the weights W for this sub-trajectory (constant, or eq. (18))
        Newton iterations with the step problem of the chosen formulation
        if the target cannot be reached: try other working sets (AWNI);
            if none reaches it, stop and return what was planned
        switch working joints that passed their thresholds (Algorithm 2)
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from boomplan.errors import InvalidInputError
from boomplan.methods.paper import MethodSettings
from boomplan.methods.registry import check_step_solver, make_policy, method_spec
from boomplan.model.boom import BoomModel
from boomplan.obstacles.clearance import DEFAULT_CLEARANCE, ClearanceField
from boomplan.obstacles.shapes import Obstacle
from boomplan.paths import TipPath
from boomplan.planning.diagnostics import explain_stop
from boomplan.planning.newton import (
    DEFAULT_MAX_ITERATIONS,
    DEFAULT_MAX_STEP,
    DEFAULT_TOLERANCE,
    reach_target,
)
from boomplan.result import Event, EventKind, PlanResult, PlanStatus, SubTrajectory
from boomplan.solvers.registry import as_step_solver, make_step_solver
from boomplan.step.problem import StepSolver, StepStatus
from boomplan.validation import integer, optional_name, positive_number

__all__ = ["plan"]

#: Largest gap between the path's start and the tip at q0, m.
START_TOLERANCE = 1e-3

_STATUS_OF_STEP = {
    StepStatus.INFEASIBLE.value: PlanStatus.INFEASIBLE,
    StepStatus.SINGULAR.value: PlanStatus.SINGULAR,
    StepStatus.SOLVER_FAILED.value: PlanStatus.SOLVER_FAILED,
    "not_converged": PlanStatus.NOT_CONVERGED,
    "diverged": PlanStatus.NOT_CONVERGED,
}


#: Most Newton iterations allowed per sub-trajectory (bounds the time of a failing plan).
MAX_ITERATIONS_CAP = 1000


def plan(
    boom: BoomModel,
    q0: np.ndarray,
    path: TipPath,
    method: str | MethodSettings = "awni",
    formulation: str | None = None,
    solver: str | None = None,
    *,
    tolerance: float = DEFAULT_TOLERANCE,
    max_iterations: int = DEFAULT_MAX_ITERATIONS,
    max_step: float = DEFAULT_MAX_STEP,
    solver_settings: Mapping[str, Any] | None = None,
    fallback: StepSolver | str | None = None,
    step_solver: StepSolver | None = None,
    obstacles: Sequence[Obstacle] | None = None,
    clearance: float = DEFAULT_CLEARANCE,
    **options: Any,
) -> PlanResult:
    """Plan joint motion that takes the tip of ``boom`` along ``path``.

    Args:
        boom: The boom (:func:`boomplan.paper_boom`, :func:`boomplan.load_boom`).
        q0: Start configuration, rad (``boom.q_from_degrees(...)``).
        path: Tip path starting at the tip of ``q0`` (:func:`boomplan.line`).
        method: ``"ni"``, ``"wni"``, ``"awni"``, or a baseline (not the paper's,
            :mod:`boomplan.methods.baselines`): ``"wln"``, ``"sns"``, ``"minke"`` (any
            case); or method settings.
        formulation: ``"qp"`` or ``"closed-form"``; ``"sns"`` for SNS. None:
            the method's default (``"qp"``; SNS: ``"sns"``).
        solver: Step-solver backend (QP: ``"daqp-native"`` by default, or
            another persistent backend or qpsolvers name, see :func:`make_step_solver`;
            closed form: ``"wln"`` or ``"paper"``).
        tolerance: ξ, the Newton tolerance on the tip position, m.
        max_iterations: Newton iterations allowed per sub-trajectory.
        max_step: Largest joint step of one Newton iteration, rad.
        solver_settings: Backend settings overriding boomplan's.
        fallback: A second step solver, or its name (a QP backend, or ``"wln"`` /
            ``"paper"`` for the closed form), used when the first fails: raises,
            returns nothing, or returns a step that fails the checks (not when
            the step is infeasible or singular).
        step_solver: A ready step solver, overriding ``formulation``/``solver``.
        obstacles: Obstacles to keep every boom section clear of
            (:class:`boomplan.Ground`, :class:`boomplan.Box`, :class:`boomplan.Capsule`,
            :class:`boomplan.HalfSpace`; world frame, m), as inequality rows of the
            step QP (:mod:`boomplan.obstacles.clearance`). QP formulation only.
        clearance: Smallest distance between a section's surface and an
            obstacle's, m, at every planned pose and along the motion between them.
        **options: Method options (see :class:`boomplan.methods.paper.MethodSettings`
            and :mod:`boomplan.methods.baselines`), e.g. ``threshold=np.radians(4)``,
            ``max_working=4``, ``weights=[...]``.

    Returns:
        A :class:`PlanResult`. If the path cannot be completed its status says
        why and where, and it holds everything planned up to there.

    Raises:
        InvalidInputError: malformed arguments (shape, NaN, limits, names), obstacles
            with a non-QP formulation, or a start pose already within the clearance.
        SolverUnavailableError: unknown or missing solver.
    """
    started = time.perf_counter()
    if not isinstance(boom, BoomModel):
        raise InvalidInputError(f"boom must be a BoomModel, got {type(boom).__name__}")
    if not isinstance(path, TipPath):
        raise InvalidInputError(
            f"path must be a TipPath (see boomplan.line), got {type(path).__name__}"
        )
    q0 = boom.check_configuration(q0, "start configuration")
    optional_name("formulation", formulation)
    tolerance = positive_number("tolerance", tolerance, "m")
    max_step = positive_number("max_step", max_step, "rad")
    max_iterations = integer("max_iterations", max_iterations, 1, MAX_ITERATIONS_CAP)
    if path.n_steps == 0:
        raise InvalidInputError("the path has no sub-trajectory (zero length)")
    longest = float(path.step_lengths.max())
    if tolerance >= longest / 2:
        raise InvalidInputError(
            f"tolerance {tolerance:g} m is not below half the path's sub-trajectory length "
            f"({longest:g} m): targets would count as reached without moving there"
        )
    policy = make_policy(boom, method, **options)
    settings = policy.settings
    primary = (
        as_step_solver(step_solver, "step_solver")
        if step_solver is not None
        else make_step_solver(
            formulation or method_spec(method).default_formulation, solver, solver_settings
        )
    )
    if fallback is not None:
        fallback = as_step_solver(fallback, "fallback")
    for chosen in (primary, fallback):
        if chosen is not None:
            check_step_solver(method, chosen)
            # A reused persistent solver starts cold: the previous plan's warm start
            # must not change this plan (issue 13).
            begin_plan = getattr(chosen, "begin_plan", None)
            if callable(begin_plan):
                begin_plan()
    start_gap = float(np.linalg.norm(boom.tip_position(q0) - path.start))
    if start_gap > START_TOLERANCE:
        raise InvalidInputError(
            f"the path starts {start_gap:.4g} m from the tip at the start configuration; "
            "start it at boom.tip_position(q0)"
        )
    field = _clearance_field(boom, q0, obstacles, clearance, (primary, fallback))
    build = policy.build_problem if field is None else field.constrain(policy.build_problem)

    trajectory = [q0]
    tips = [boom.tip_position(q0)]
    records: list[SubTrajectory] = []
    events = policy.start(q0, path.points[1]) if path.n_steps else []
    status, message = PlanStatus.COMPLETED, f"all {path.n_steps} sub-trajectories planned"
    q = q0
    for k in range(1, path.n_steps + 1):
        target = path.points[k]
        step_events: list[Event] = []
        policy.begin_target(k, q)
        outcome = _reach(
            boom,
            q,
            target,
            policy,
            primary,
            fallback,
            tolerance,
            max_iterations,
            max_step,
            k,
            step_events,
            build,
        )
        if not outcome.reached:
            failure = outcome
            step_events.append(
                Event(k, EventKind.INFEASIBLE_STEP, None, f"{outcome.status}: {outcome.message}")
            )
            saved = policy.state
            for description, trial_state, change_events in policy.alternatives(k, q, target):
                policy.state = trial_state
                policy.begin_target(k, q)
                trial = _reach(
                    boom,
                    q,
                    target,
                    policy,
                    primary,
                    fallback,
                    tolerance,
                    max_iterations,
                    max_step,
                    k,
                    [],
                    build,
                )
                if trial.reached:
                    outcome = trial
                    step_events.append(Event(k, EventKind.WORKING_SET_CHANGE, None, description))
                    step_events.extend(change_events)
                    break
            else:
                policy.state = saved
        blocked = None if field is None else _blocked(field, q, outcome)
        if not outcome.reached or blocked:
            if blocked:
                status, reason = PlanStatus.BLOCKED, blocked
            else:
                step_events.extend(_scaling_events(k, failure))
                status = _STATUS_OF_STEP.get(failure.status, PlanStatus.SOLVER_FAILED)
                reason = failure.message + "".join(
                    f"; {hint}" for hint in explain_stop(policy, q, target)
                )
            distance = path.distance[k - 1]
            message = (
                f"stopped at sub-trajectory {k} of {path.n_steps} (after {distance:.3f} m of "
                f"{path.length:.3f} m): {reason}"
            )
            step_events.append(Event(k, EventKind.STOP, None, message))
            events.extend(step_events)
            break
        for i in sorted(outcome.saturated):
            step_events.append(
                Event(
                    k,
                    EventKind.SATURATION,
                    boom.joint_names[i],
                    f"held at a bound by the {primary.formulation} step",
                )
            )
        step_events.extend(_scaling_events(k, outcome))
        next_target = path.points[k + 1] if k < path.n_steps else None
        working_during = policy.working_names
        switch_events = policy.end_target(k, q, outcome.q, next_target)
        records.append(
            SubTrajectory(
                index=k,
                target=target.copy(),
                iterations=outcome.iterations,
                working=working_during,
                weights=policy.weights.copy(),
                residual=outcome.residual,
                solver_status=outcome.status,
                solve_time=outcome.solve_time,
                events=tuple(step_events + switch_events),
            )
        )
        events.extend(step_events + switch_events)
        q = outcome.q
        trajectory.append(q)
        tips.append(outcome.tip)  # computed by the Newton loop's last FK at q

    return PlanResult(
        boom=boom,
        path=path,
        method=settings.name,
        formulation=primary.formulation,
        solver=primary.name,
        q=np.array(trajectory),
        tip=np.array(tips),
        steps=records,
        events=events,
        status=status,
        message=message,
        settings={
            "tolerance_m": tolerance,
            "max_iterations": int(max_iterations),
            "max_step_rad": max_step,
            "fallback": None if fallback is None else fallback.name,
            **settings.as_dict(),
            **({} if field is None else field.settings()),
        },
        planning_time=time.perf_counter() - started,
    )


def _scaling_events(k: int, outcome) -> list[Event]:
    """One event for the Newton steps of sub-trajectory k that reached only s·e (SNS)."""
    if not outcome.task_scales:
        return []
    return [
        Event(
            k,
            EventKind.TASK_SCALING,
            None,
            f"{len(outcome.task_scales)} Newton steps scaled to stay within the bounds, "
            f"task scale s = {min(outcome.task_scales):.4g} at the lowest",
        )
    ]


def _clearance_field(boom, q0, obstacles, clearance, solvers) -> ClearanceField | None:
    """The plan's obstacle field (None without obstacles), its start pose checked clear."""
    if obstacles is None or (isinstance(obstacles, Sequence) and len(obstacles) == 0):
        return None
    field = ClearanceField(boom, obstacles, clearance)
    for chosen in solvers:
        if chosen is not None and chosen.formulation != "qp":
            raise InvalidInputError(
                f"obstacles need the QP formulation (inequality rows); the "
                f"{chosen.formulation!r} step solver {chosen.name!r} cannot take them"
            )
    field.check_start(q0)
    return field


def _blocked(field: ClearanceField, q: np.ndarray, outcome) -> str | None:
    """Why the obstacles stop the plan at this sub-trajectory, or None if they do not."""
    if outcome.reached:
        violation = field.motion_violation(q, outcome.q)
        if violation is None:
            return None
        s, pair = violation
        return f"the motion to the planned pose breaks the clearance at s = {s:g}: " + (
            field.pair_text(pair)
        )
    blocking = field.blocking_pair()
    field.last_rows = None  # the next sub-trajectory starts afresh
    if blocking is None:
        return None
    reason = "the target cannot be reached while keeping clear of the obstacles: "
    return reason + field.pair_text(blocking)


def _reach(
    boom,
    q,
    target,
    policy,
    primary,
    fallback,
    tolerance,
    max_iterations,
    max_step,
    k,
    events,
    build=None,
):
    """Newton iterations with the primary solver, then the fallback if the primary failed."""
    build = policy.build_problem if build is None else build
    outcome = reach_target(boom, q, target, build, primary, tolerance, max_iterations, max_step)
    if outcome.reached or fallback is None or outcome.status != StepStatus.SOLVER_FAILED.value:
        return outcome
    events.append(Event(k, EventKind.SOLVER_FAILURE, None, f"{primary.name}: {outcome.message}"))
    retry = reach_target(boom, q, target, build, fallback, tolerance, max_iterations, max_step)
    if retry.reached:
        events.append(Event(k, EventKind.FALLBACK, None, f"reached with {fallback.name}"))
    else:
        retry.message = (
            f"{primary.name} failed ({outcome.message}), then the fallback {fallback.name} "
            f"did not reach the target either: {retry.message}"
        )
    return retry
