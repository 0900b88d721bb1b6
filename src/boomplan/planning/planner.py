"""Plan a tip path: sub-trajectory by sub-trajectory, Newton iterations under a policy.

This is Algorithm 1 of Liu et al. (2023) with the policy of the chosen method:

    for each sub-trajectory target P_goal,k (k = 1…N):       plan()
        plan_target():
            set the weights W for this sub-trajectory (constant, or eq. (18))
            Newton iterations with the step problem of the chosen formulation
            (the fallback solver if the first one fails)
            if the target cannot be reached: try the policy's other working
                sets (AWNI); if none reaches it, stop and return what was planned
        switch working joints that passed their thresholds (Algorithm 2)
        callback(progress, partial result): False stops the plan
"""

from __future__ import annotations

import bisect
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from boomplan.errors import InvalidInputError
from boomplan.logs import log_plan
from boomplan.methods.directions import resolve_direction_rule
from boomplan.methods.paper import MethodSettings
from boomplan.methods.registry import Policy, check_step_solver, make_policy, method_spec
from boomplan.model.boom import BoomModel
from boomplan.obstacles.clearance import DEFAULT_CLEARANCE, ClearanceField
from boomplan.obstacles.shapes import Obstacle
from boomplan.paths import TipPath
from boomplan.planning.diagnostics import explain_stop, lock_conflict_events
from boomplan.planning.kernel import kernel_reach
from boomplan.planning.kernel_run import KernelRun, KernelRunner, kernel_runner
from boomplan.planning.newton import (
    DEFAULT_MAX_ITERATIONS,
    DEFAULT_MAX_STEP,
    DEFAULT_TOLERANCE,
    ProblemBuilder,
    TargetOutcome,
    reach_target,
)
from boomplan.result import (
    Event,
    EventKind,
    PlanResult,
    PlanStatus,
    StepColumns,
    SubTrajectory,
    step_columns,
    steps_from_columns,
    with_step_columns,
)
from boomplan.solvers.registry import as_step_solver, make_step_solver
from boomplan.step.problem import StepSolver, StepStatus
from boomplan.tolerances import START_TOLERANCE
from boomplan.validation import finite_array, integer, optional_name, positive_number

__all__ = [
    "INTERRUPTED",
    "MAX_ITERATIONS_CAP",
    "NewtonSettings",
    "PlanCallback",
    "PlanProgress",
    "StepSolvers",
    "TargetPlan",
    "plan",
    "plan_target",
]

#: Plan status of a target that could not be reached, by the status of its Newton iterations.
_STATUS_OF_STEP = {
    StepStatus.INFEASIBLE: PlanStatus.INFEASIBLE,
    StepStatus.SINGULAR: PlanStatus.SINGULAR,
    StepStatus.SOLVER_FAILED: PlanStatus.SOLVER_FAILED,
    StepStatus.NOT_CONVERGED: PlanStatus.NOT_CONVERGED,
    StepStatus.DIVERGED: PlanStatus.NOT_CONVERGED,
}

#: Most Newton iterations allowed per sub-trajectory (bounds the time of a failing plan).
MAX_ITERATIONS_CAP = 1000

#: How the message of a plan stopped by a KeyboardInterrupt begins (plan_many, planning
#: in the caller, tells such a plan from one its callback cancelled).
INTERRUPTED = "cancelled by a KeyboardInterrupt"


@dataclass(frozen=True)
class NewtonSettings:
    """How the Newton iterations of one sub-trajectory run.

    Attributes:
        tolerance: ξ, the tolerance on the tip position, m.
        max_iterations: Newton iterations allowed per sub-trajectory.
        max_step: Largest joint step of one Newton iteration, rad.
    """

    tolerance: float = DEFAULT_TOLERANCE
    max_iterations: int = DEFAULT_MAX_ITERATIONS
    max_step: float = DEFAULT_MAX_STEP


@dataclass(frozen=True)
class StepSolvers:
    """The step solver of a plan, and the one it falls back to when that one fails."""

    primary: StepSolver
    fallback: StepSolver | None = None


@dataclass
class TargetPlan:
    """What :func:`plan_target` did for one sub-trajectory.

    Attributes:
        outcome: The Newton iterations that reached the target, or the failed
            ones (of the policy's own working set, not of an alternative).
        events: Events of the sub-trajectory (solver failures, fallback, the
            working-set change that reached it, or the infeasible first try).
    """

    outcome: TargetOutcome
    events: list[Event] = field(default_factory=list)

    @property
    def reached(self) -> bool:
        return self.outcome.reached


@dataclass(frozen=True)
class PlanProgress:
    """Where a plan is, handed to its callback after every sub-trajectory.

    Attributes:
        k: The sub-trajectory just planned (1…N).
        n_steps: N, the number of sub-trajectories of the path.
        distance: Path distance planned so far, m.
        length: Length of the whole path, m.
        step_time: Wall time of sub-trajectory k, s (from the start of its Newton
            iterations to the end of its switching, the callback excluded).
        elapsed: Wall time since the plan started, s.
    """

    k: int
    n_steps: int
    distance: float
    length: float
    step_time: float
    elapsed: float

    @property
    def fraction(self) -> float:
        """k / N."""
        return self.k / self.n_steps


#: ``callback(progress, partial_result)``; returning False stops the plan.
PlanCallback = Callable[[PlanProgress, PlanResult], "bool | None"]


#: What plan_target calls on its policy (the planner's Policy protocol).
_POLICY_METHODS = ("begin_target", "build_problem", "alternatives", "try_alternative")


def plan_target(
    boom: BoomModel,
    policy: Policy,
    q: np.ndarray,
    target: np.ndarray,
    k: int,
    solvers: StepSolvers,
    newton: NewtonSettings = NewtonSettings(),
    build: ProblemBuilder | None = None,
) -> TargetPlan:
    """Plan sub-trajectory k: from ``q`` (rad) until the tip is within ξ of ``target`` (m).

    Runs the Newton iterations under the policy's weights and bounds
    (:meth:`Policy.begin_target`), with the fallback solver if the primary one
    fails; if the target is not reached, tries the policy's alternatives in order
    and keeps the first that reaches it. The policy's switching after the target
    (:meth:`Policy.end_target`) is left to the caller. ``build`` poses the step
    problems (None: ``policy.build_problem``; the obstacle field wraps it).

    Raises:
        InvalidInputError: an argument of the wrong kind, naming it (``q`` must be
            within the joint limits, ``target`` a finite point, k ≥ 1).
    """
    if not isinstance(boom, BoomModel):
        raise InvalidInputError(f"boom must be a BoomModel, got {type(boom).__name__}")
    missing = [m for m in _POLICY_METHODS if not callable(getattr(policy, m, None))]
    if missing:
        raise InvalidInputError(
            f"policy must be a planner policy (boomplan.methods.registry.Policy), got "
            f"{type(policy).__name__} without {', '.join(missing)}"
        )
    q = boom.check_configuration(q)
    target = finite_array("target", target, (3,))
    k = integer("k", k, 1)
    if not isinstance(solvers, StepSolvers):
        raise InvalidInputError(f"solvers must be a StepSolvers, got {type(solvers).__name__}")
    if not isinstance(newton, NewtonSettings):
        raise InvalidInputError(f"newton must be a NewtonSettings, got {type(newton).__name__}")
    if build is not None and not callable(build):
        raise InvalidInputError(f"build must be callable or None, got {type(build).__name__}")
    return _plan_target(boom, policy, q, target, k, solvers, newton, build)


def _plan_target(
    boom: BoomModel,
    policy: Policy,
    q: np.ndarray,
    target: np.ndarray,
    k: int,
    solvers: StepSolvers,
    newton: NewtonSettings = NewtonSettings(),
    build: ProblemBuilder | None = None,
    kernel_tried: bool = False,
) -> TargetPlan:
    """:func:`plan_target` without the argument checks (plan() has made its arguments);
    ``kernel_tried``: a kernel run deferred at this target, so its first Newton loop is
    the Python path's (what :func:`_reach` runs after the kernel defers)."""
    build = policy.build_problem if build is None else build
    events: list[Event] = []
    policy.begin_target(k, q)
    outcome = _reach(boom, policy, build, q, target, k, solvers, newton, events, kernel_tried)
    if outcome.reached:
        return TargetPlan(outcome, events)
    detail = f"{outcome.status}: {outcome.message}"
    events.append(Event(k, EventKind.INFEASIBLE_STEP, None, detail))
    for alternative in policy.alternatives(k, q, target):
        policy.try_alternative(alternative)
        policy.begin_target(k, q)
        trial = _reach(boom, policy, build, q, target, k, solvers, newton, [])
        if trial.reached:
            policy.keep_alternative()
            events.append(Event(k, EventKind.WORKING_SET_CHANGE, None, alternative.description))
            events.extend(alternative.events)
            return TargetPlan(trial, events)
    policy.drop_alternatives()
    return TargetPlan(outcome, events)


def _reach(
    boom: BoomModel,
    policy: Policy,
    build: ProblemBuilder,
    q: np.ndarray,
    target: np.ndarray,
    k: int,
    solvers: StepSolvers,
    newton: NewtonSettings,
    events: list[Event],
    kernel_tried: bool = False,
) -> TargetOutcome:
    """Newton iterations with the primary solver, then the fallback if the primary failed.

    The compiled kernel runs them where it applies (:mod:`boomplan.planning.kernel`);
    where it does not, or defers (``kernel_tried``: it has, in a run), the Python path does.
    """
    primary, fallback = solvers.primary, solvers.fallback

    def run(solver: StepSolver, kernel: bool = True) -> TargetOutcome:
        fast = kernel_reach(
            boom, policy, build, solver, q, target,
            newton.tolerance, newton.max_iterations, newton.max_step,
        ) if kernel else None  # fmt: skip
        if fast is not None:
            return fast
        return reach_target(
            boom, q, target, build, solver,
            newton.tolerance, newton.max_iterations, newton.max_step,
        )  # fmt: skip

    outcome = run(primary, not kernel_tried)
    if outcome.reached or fallback is None or outcome.status is not StepStatus.SOLVER_FAILED:
        return outcome
    events.append(Event(k, EventKind.SOLVER_FAILURE, None, f"{primary.name}: {outcome.message}"))
    retry = run(fallback)
    if retry.reached:
        events.append(Event(k, EventKind.FALLBACK, None, f"reached with {fallback.name}"))
    else:
        retry.message = (
            f"{primary.name} failed ({outcome.message}), then the fallback {fallback.name} "
            f"did not reach the target either: {retry.message}"
        )
    return retry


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
    callback: PlanCallback | None = None,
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
        callback: Called after every planned sub-trajectory as
            ``callback(progress, partial)`` with a :class:`PlanProgress` and the
            :class:`PlanResult` so far (status ``in_progress``). Returning False
            stops the plan; it then returns what was planned with status
            ``cancelled``, as it does on a KeyboardInterrupt raised while it plans.
        **options: Method options (see :class:`boomplan.methods.paper.MethodSettings`
            and :mod:`boomplan.methods.baselines`), e.g. ``threshold=np.radians(4)``,
            ``max_working=4``, ``weights=[...]``.

    Returns:
        A :class:`PlanResult`. If the path cannot be completed (or the plan is
        cancelled) its status says why and where, and it holds everything
        planned up to there.

    Raises:
        InvalidInputError: malformed arguments (shape, NaN, limits, names), obstacles
            with a non-QP formulation, or a start pose already within the clearance.
        SolverUnavailableError: unknown or missing solver.
    """
    started = time.perf_counter()
    _check_arguments(boom, path, callback)
    q0 = boom.check_configuration(q0, "start configuration")
    optional_name("formulation", formulation)
    newton = _newton_settings(path, tolerance, max_iterations, max_step)
    policy = make_policy(boom, method, **options)  # checks the options before any pre-plan
    resolved = resolve_direction_rule(  # direction_rule="pre-plan": one unlocked run first
        plan, boom, q0, path, method, options, formulation=formulation, solver=solver,
        tolerance=tolerance, max_iterations=max_iterations, max_step=max_step,
        solver_settings=solver_settings, fallback=fallback, step_solver=step_solver,
        obstacles=obstacles, clearance=clearance,
    )  # fmt: skip
    if resolved is not options:
        policy = make_policy(boom, method, **resolved)
    if step_solver is not None:
        primary = as_step_solver(step_solver, "step_solver")
    else:
        chosen_formulation = formulation or method_spec(method).default_formulation
        primary = make_step_solver(chosen_formulation, solver, solver_settings)
    solvers = StepSolvers(
        primary, None if fallback is None else as_step_solver(fallback, "fallback")
    )
    for chosen in (solvers.primary, solvers.fallback):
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
    field = _clearance_field(boom, q0, obstacles, clearance, (solvers.primary, solvers.fallback))
    run = _PlanRun(boom, path, policy, solvers, newton, started, q0, field)
    run.events.extend(policy.start(q0, path.points[1]))
    try:
        run.plan_all(callback)
    except KeyboardInterrupt:
        run.interrupted()
    result = run.result()
    log_plan(result)  # the one place plans are logged (boomplan.logs)
    return result


def _check_arguments(boom: Any, path: Any, callback: Any) -> None:
    if not isinstance(boom, BoomModel):
        raise InvalidInputError(f"boom must be a BoomModel, got {type(boom).__name__}")
    if not isinstance(path, TipPath):
        raise InvalidInputError(
            f"path must be a TipPath (see boomplan.line), got {type(path).__name__}"
        )
    if callback is not None and not callable(callback):
        raise InvalidInputError(
            f"callback must be callable (progress, partial result), got {type(callback).__name__}"
        )


def _newton_settings(
    path: TipPath, tolerance: float, max_iterations: int, max_step: float
) -> NewtonSettings:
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
    return NewtonSettings(tolerance, max_iterations, max_step)


class _PlanRun:
    """The state of one plan() call: what was planned so far, and how it ends."""

    def __init__(
        self,
        boom: BoomModel,
        path: TipPath,
        policy: Policy,
        solvers: StepSolvers,
        newton: NewtonSettings,
        started: float,
        q0: np.ndarray,
        field: ClearanceField | None = None,
    ) -> None:
        self.boom, self.path, self.policy = boom, path, policy
        self.solvers, self.newton, self.started = solvers, newton, started
        self.q = q0
        self.field = field
        self.build = (
            policy.build_problem if field is None else field.constrain(policy.build_problem)
        )
        self.trajectory = _Rows(q0)
        self.tips = _Rows(boom.tip_position(q0))
        self.records = _Records()
        self.events: list[Event] = []
        self.status = PlanStatus.COMPLETED
        self.message = f"all {path.n_steps} sub-trajectories planned"
        self.k = 0
        #: Vertices between two segments (the start and end are no corners to turn at).
        self.inner_corners = frozenset(c for c in path.corners if 0 < c < path.n_steps)

    def where(self, k: int) -> str:
        done = self.path.distance[k - 1]
        return (
            f"sub-trajectory {k} of {self.path.n_steps} (after {done:.3f} m of "
            f"{self.path.length:.3f} m)"
        )

    def plan_all(self, callback: PlanCallback | None) -> None:
        """Plan k = 1…N until the path ends, a target is out of reach or the callback stops."""
        runner = None
        if callback is None and self.field is None:
            runner = kernel_runner(self.boom, self.policy, self.build, self.solvers.primary)
        if runner is not None:
            self.plan_runs(runner)
            return
        for k in range(1, self.path.n_steps + 1):
            self.k = k
            step_started = time.perf_counter()
            if not self.plan_one(k):
                return
            if callback is None:
                continue
            progress = PlanProgress(
                k,
                self.path.n_steps,
                float(self.path.distance[k]),
                self.path.length,
                time.perf_counter() - step_started,
                time.perf_counter() - self.started,
            )
            partial = self.result(
                PlanStatus.IN_PROGRESS, f"{k} of {self.path.n_steps} planned", partial=True
            )
            if callback(progress, partial) is False:
                self.cancel(f"cancelled by the callback after {self.where(k)}", k)
                return

    def plan_runs(self, runner: KernelRunner) -> None:
        """Plan k = 1…N as :meth:`plan_all` does, in runs of the compiled kernel
        (:mod:`boomplan.planning.kernel_run`); Python plans each target a run hands back."""
        n, newton = self.path.n_steps, self.newton
        # A run hands back at the vertices where the policy may start a new move, not at
        # the others (a polyline sampled finely, a spiral, turns a little at every one).
        acts = getattr(runner.policy, "acts_at_corner", None)
        corners = sorted(
            c for c in self.inner_corners if acts is None or acts(self.path.turn_at(c))
        )
        k = 1
        while k <= n:
            self.k = k
            following = bisect.bisect_left(corners, k)  # the next such vertex at or after k
            corner = corners[following] if following < len(corners) else -1
            # The targets up to that vertex only: a run never plans past it, and the
            # kernel copies what it is given (the whole rest of a long path, per run).
            last = corner if corner > 0 else n
            run = runner.run(
                k, self.q, self.path.points[k : last + 1], corner - k if corner > 0 else -1,
                newton.tolerance, newton.max_iterations, newton.max_step,
            )  # fmt: skip
            self._commit_run(k, run)
            k += run.quiet
            if k > n or not (run.deferred or run.policy_end):
                return
            self.k = k
            reached = run.outcome(run.quiet) if run.policy_end else None
            if not self.plan_one(k, reached, kernel_tried=run.deferred):
                return
            k += 1

    def _commit_run(self, k: int, run: KernelRun) -> None:
        """Record the quiet sub-trajectories k, k + 1, … of ``run``."""
        quiet = run.quiet
        if quiet == 0:
            return
        # The records as columns (the run's own arrays, the targets one copy): a
        # SubTrajectory object per row cost ~4 µs, a tenth of a plan (PlanResult builds
        # the objects when its ``steps`` are first read).
        events = [
            # A quiet end_target adds no event: the step's saturations are all (plan_one).
            tuple(self._saturated(k + j, run.saturated[j])) if run.saturated[j] else ()
            for j in range(quiet)
        ]
        block = StepColumns(
            np.arange(k, k + quiet),
            self.path.points[k : k + quiet].copy(),
            np.array(run.iterations[:quiet]),
            [self.policy.working_names] * quiet,
            run.weights[:quiet],
            np.array(run.residual[:quiet]),
            [StepStatus.SOLVED] * quiet,
            np.array(run.solve_time[:quiet]),
            events,
        )
        # The records last: an interrupt trims the rest to them (interrupted()).
        self.trajectory.extend(run.q[:quiet])
        self.tips.extend(run.tip[:quiet])
        self.q = run.q[quiet - 1]
        for row_events in events:
            self.events.extend(row_events)
        self.records.extend(block)

    def plan_one(
        self, k: int, reached: TargetOutcome | None = None, kernel_tried: bool = False
    ) -> bool:
        """Plan sub-trajectory k and record it; False (with the status set) if out of reach.

        ``reached``: its Newton loop, already run by a kernel run (the policy's
        ``begin_target`` sets the weights it ran with); ``kernel_tried``: a kernel run
        deferred at it.
        """
        target = self.path.points[k]
        if reached is not None:
            self.policy.begin_target(k, self.q)
            planned = TargetPlan(reached)
        else:
            planned = _plan_target(
                self.boom, self.policy, self.q, target, k, self.solvers, self.newton,
                self.build, kernel_tried,
            )  # fmt: skip
        outcome, step_events = planned.outcome, planned.events
        blocked = None if self.field is None else _blocked(self.field, self.q, outcome)
        if not planned.reached or blocked:
            if blocked:
                self.status, reason = PlanStatus.BLOCKED, blocked
            else:
                step_events.extend(_scaling_events(k, outcome))
                step_events.extend(lock_conflict_events(self.policy, self.q, target, outcome, k))
                self.status = _STATUS_OF_STEP.get(outcome.status, PlanStatus.SOLVER_FAILED)
                reason = outcome.message + "".join(
                    f"; {hint}"
                    for hint in explain_stop(self.policy, self.q, target, outcome.status)
                )
            self.message = f"stopped at {self.where(k)}: {reason}"
            step_events.append(Event(k, EventKind.STOP, None, self.message))
            self.events.extend(step_events)
            return False
        step_events.extend(self._saturation_events(k, outcome))
        step_events.extend(_scaling_events(k, outcome))
        next_target = self.path.points[k + 1] if k < self.path.n_steps else None
        working_during = self.policy.working_names
        switch_events = self.policy.end_target(k, self.q, outcome.q, next_target)
        if k in self.inner_corners and callable(new_move := getattr(self.policy, "new_move", None)):
            # A vertex of the polyline: the policy may start a new move (corner_new_move).
            switch_events.extend(new_move(k, outcome.q, next_target, self.path.turn_at(k)))
        record = SubTrajectory(
            index=k,
            target=target.copy(),
            iterations=outcome.iterations,
            working=working_during,
            weights=self.policy.weights.copy(),
            residual=outcome.residual,
            solver_status=outcome.status,
            solve_time=outcome.solve_time,
            events=tuple(step_events + switch_events),
        )
        # The record last: an interrupt trims the rest to the records (interrupted()), so
        # it leaves whole sub-trajectories only.
        self.trajectory.append(outcome.q)
        assert outcome.tip is not None  # a reached target has its tip
        self.tips.append(outcome.tip)  # computed by the Newton loop's last FK at q
        self.q = outcome.q
        self.events.extend(record.events)
        self.records.append(record)
        return True

    def _saturation_events(self, k: int, outcome: TargetOutcome) -> list[Event]:
        return self._saturated(k, outcome.saturated)

    def _saturated(self, k: int, joints: Iterable[int]) -> list[Event]:
        """The SATURATION events of sub-trajectory k: ``joints`` (indices) were held at a bound."""
        detail = f"held at a bound by the {self.solvers.primary.formulation} step"
        names = self.boom.joint_names
        return [Event(k, EventKind.SATURATION, names[i], detail) for i in sorted(joints)]

    def cancel(self, message: str, k: int) -> None:
        self.status, self.message = PlanStatus.CANCELLED, message
        self.events.append(Event(k, EventKind.STOP, None, message))

    def interrupted(self) -> None:
        """A KeyboardInterrupt: keep the whole sub-trajectories planned before it."""
        n = len(self.records)
        self.trajectory.trim(n + 1)
        self.tips.trim(n + 1)
        self.events = [e for e in self.events if e.step <= n]
        reset = getattr(self.solvers.primary, "reset", None)
        if callable(reset):  # a persistent solver may have been stopped mid-solve
            reset()
        k = min(n + 1, self.path.n_steps)
        self.cancel(f"{INTERRUPTED} during {self.where(k)}", k)

    def result(
        self, status: PlanStatus | None = None, message: str | None = None, partial: bool = False
    ) -> PlanResult:
        """The plan so far. ``partial`` (for the progress callback, after every
        sub-trajectory): ``q`` and ``tip`` are read-only views of the rows planned so far,
        not copies (the lists of records and events are still copied, k pointers each:
        a callback's cost grows with k, but no longer by k rows of arrays)."""
        settings = self.policy.settings
        columns = None if partial else self.records.columns()
        result = PlanResult(
            boom=self.boom,
            path=self.path,
            method=settings.name,
            formulation=self.solvers.primary.formulation,
            solver=self.solvers.primary.name,
            q=self.trajectory.rows() if partial else self.trajectory.rows().copy(),
            tip=self.tips.rows() if partial else self.tips.rows().copy(),
            steps=self.records.as_list() if columns is None else [],
            events=list(self.events),
            status=self.status if status is None else status,
            message=self.message if message is None else message,
            settings={
                "tolerance_m": self.newton.tolerance,
                "max_iterations": int(self.newton.max_iterations),
                "max_step_rad": self.newton.max_step,
                "fallback": None if self.solvers.fallback is None else self.solvers.fallback.name,
                **settings.as_dict(),
                **({} if self.field is None else self.field.settings()),
            },
            planning_time=time.perf_counter() - self.started,
        )
        return result if columns is None else with_step_columns(result, columns)


class _Records:
    """The sub-trajectory records of a plan, in order: single :class:`SubTrajectory`
    records (the Python path, :meth:`append`) and blocks of records as columns (a kernel
    run, :meth:`extend`), read as one list or as one set of columns."""

    def __init__(self) -> None:
        self._parts: list[SubTrajectory | StepColumns] = []
        self._count = 0
        self._blocks = 0

    def __len__(self) -> int:
        return self._count

    def append(self, record: SubTrajectory) -> None:
        self._parts.append(record)
        self._count += 1

    def extend(self, block: StepColumns) -> None:
        self._parts.append(block)
        self._count += len(block.k)
        self._blocks += 1

    def as_list(self) -> list[SubTrajectory]:
        """Every record as an object (a block's rebuilt from its columns)."""
        out: list[SubTrajectory] = []
        for part in self._parts:
            if isinstance(part, StepColumns):
                out.extend(steps_from_columns(part))
            else:
                out.append(part)
        return out

    def columns(self) -> StepColumns | None:
        """Every record as columns, or None when there is no block (the records are
        objects already: :meth:`as_list` gives them as they are)."""
        if self._blocks == 0 or self._count == 0:
            return None
        blocks: list[StepColumns] = []
        singles: list[SubTrajectory] = []
        for part in [*self._parts, None]:  # None: the end, after the last singles
            if not isinstance(part, SubTrajectory) and singles:
                block = step_columns(singles)
                assert isinstance(block, StepColumns)  # records there: not ()
                blocks.append(block)
                singles = []
            if isinstance(part, StepColumns):
                blocks.append(part)
            elif isinstance(part, SubTrajectory):
                singles.append(part)
        return blocks[0] if len(blocks) == 1 else StepColumns.concatenate(blocks)


class _Rows:
    """Rows of a growing table (joint angles, rad, or tip positions, m), appended one or
    many at a time into a buffer that doubles when full: amortised O(1) per row, and
    the rows so far read as an array without copying them (:meth:`rows`)."""

    def __init__(self, first: np.ndarray) -> None:
        self._buffer = np.empty((64, np.size(first)))
        self._buffer[0] = first
        self._count = 1

    def __len__(self) -> int:
        return self._count

    def _room(self, extra: int) -> None:
        needed = self._count + extra
        if needed > len(self._buffer):
            grown = np.empty((max(needed, 2 * len(self._buffer)), self._buffer.shape[1]))
            grown[: self._count] = self._buffer[: self._count]
            self._buffer = grown  # earlier views keep the old buffer, whose rows stay put

    def append(self, row: np.ndarray) -> None:
        self._room(1)
        self._buffer[self._count] = row
        self._count += 1

    def extend(self, rows: np.ndarray) -> None:
        self._room(len(rows))
        self._buffer[self._count : self._count + len(rows)] = rows
        self._count += len(rows)

    def trim(self, count: int) -> None:
        """Keep the first ``count`` rows (only before the plan's result is taken)."""
        self._count = min(self._count, count)

    def rows(self) -> np.ndarray:
        """The rows so far: a read-only view (rows are only ever added after it)."""
        view = self._buffer[: self._count]
        view.flags.writeable = False
        return view


def _scaling_events(k: int, outcome: TargetOutcome) -> list[Event]:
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
