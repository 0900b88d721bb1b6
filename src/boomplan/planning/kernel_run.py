"""Runs of sub-trajectories in the compiled kernel: the policy between targets below Python.

Where the compiled kernel plans a sub-trajectory's Newton loop
(:mod:`boomplan.planning.kernel`) and the policy is a plain
:class:`~boomplan.methods.paper.WorkingSetPolicy` (NI, WNI, AWNI, with any boundary or
direction rule but the stall rule), most sub-trajectories need no decision: the policy
only sets the eq. (18) weights W_i = (T_i + S_i)(θ_boundary − θ_threshold)/(θ_boundary −
θ_original) and the box bounds (``begin_target``), and afterwards finds no free
direction to lock and no joint at its threshold (``end_target``). One kernel call
(``NewtonKernel.run``) plans such a run of sub-trajectories, computing the weights and
bounds with the Python code's operations (so bitwise the same) and testing
``end_target``'s conditions, and hands back to Python:

* after a sub-trajectory whose ``end_target`` would act (a direction locks, a joint
  passes its threshold or stops decelerating), or that ends at a corner of the path:
  Python takes that sub-trajectory's Newton loop as it is and runs its own policy;
* before a sub-trajectory whose Newton loop deferred (anything doubtful): Python
  plans it on its reference path, as it would after the kernel's single-target call.

The Newton loops are the single-target kernel's, in the same order on the same DAQP
workspace, so plans are those of the per-target kernel to the bit, and of the Python
path to rounding (tests/test_kernel.py). A plan with a callback or obstacles plans
target by target. ``BOOMPLAN_KERNEL_RUNS=0`` turns the runs off (the per-target kernel
stays on).

awni-smooth (:class:`~boomplan.methods.smooth.SmoothPolicy`, QP only) has runs of its own
(:class:`SmoothKernelRunner`, ``run_smooth`` in the kernel): AWNI's begin_target plus,
from the second sub-trajectory on, the rate box around the previous motion and λM(θ) by
CRBA; its end_target is quiet as AWNI's is, with its own ``_stopped`` (ramped down
within one rate step) and the stall rule; after a quiet one the kernel carries the motion
over, d·(Δt_k+1/Δt_k), and sets the rate ā·Δt_k+1², the ratios and Δt² computed here with
:meth:`~boomplan.methods.smooth.SmoothPolicy.end_target`'s operations. A rate box the
quick test ``_fits`` cannot show feasible defers (the widening LP is Python's), as in the
single-target call. Physical weights (``physical_weights``) plan per target.
"""

from __future__ import annotations

import itertools
import math
import os
from typing import Any, NamedTuple

import numpy as np

from boomplan.model.boom import BoomModel
from boomplan.planning.kernel import _native, claimed, kernel_workspace
from boomplan.planning.newton import ProblemBuilder, TargetOutcome
from boomplan.step.problem import StepSolver, StepStatus

__all__ = ["RUNS_ENV", "KernelRun", "KernelRunner", "SmoothKernelRunner", "kernel_runner"]

#: Environment variable that turns the runs off ("0", "off", "false", "no").
RUNS_ENV = "BOOMPLAN_KERNEL_RUNS"


class KernelRun(NamedTuple):
    """What one run planned, from sub-trajectory k0 on.

    Attributes:
        q, tip: Joint angles (rad) and tip positions (m) after each planned
            sub-trajectory, rows in order.
        weights: The weights W of each (all joints).
        iterations, residual, solve_time: Newton iterations, final ‖e‖ (m) and
            step-solver time (s) of each.
        saturated: The joints the closed form held at a bound in some Newton iteration
            of each (indices, ascending; none for the QP step), as
            :func:`~boomplan.planning.newton.reach_target` collects them.
        deferred: The run stopped before sub-trajectory ``k0 + len(q)``, whose Newton
            loop the kernel left to the Python path.
        policy_end: The last row's ``end_target`` is Python's (it is not quiet, or
            the row ends at a corner of the path).
    """

    q: np.ndarray
    tip: np.ndarray
    weights: np.ndarray
    iterations: list[int]
    residual: list[float]
    solve_time: list[float]
    saturated: list[list[int]]
    deferred: bool
    policy_end: bool

    @property
    def quiet(self) -> int:
        """Rows whose ``end_target`` only records the motion."""
        return len(self.q) - int(self.policy_end)

    def outcome(self, row: int) -> TargetOutcome:
        """The Newton loop of ``row`` as :func:`~boomplan.planning.kernel.kernel_reach` gives it."""
        return TargetOutcome(
            True, self.q[row], self.iterations[row], self.residual[row], StepStatus.SOLVED,
            "", self.solve_time[row], set(self.saturated[row]), [], self.tip[row],
        )  # fmt: skip


class KernelRunner:
    """Runs of one plan: the kernel workspace of its step solver and its policy's constants."""

    def __init__(
        self, boom: BoomModel, policy: Any, solver: StepSolver, kernel: Any, mode: int, native: Any
    ) -> None:
        self.boom, self.policy, self.solver = boom, policy, solver
        self._kernel, self._mode, self._native = kernel, mode, native
        self._max_condition = float(getattr(solver, "max_condition", math.inf))

    def run(
        self,
        k0: int,
        q: np.ndarray,
        targets: np.ndarray,
        policy_row: int,
        tolerance: float,
        max_iterations: int,
        max_step: float,
    ) -> KernelRun:
        """Plan sub-trajectories k0, k0 + 1, … from ``q`` (rad) towards the rows of
        ``targets`` (m) while the policy takes no decision (module docstring); row
        ``policy_row`` (−1: none) ends at a corner, where Python's ``end_target`` runs."""
        state = self.policy.state
        with claimed(self.solver):
            answer = self._kernel.run(
                self._native, _floats(q), _floats(targets), k0, policy_row,
                np.ascontiguousarray(state.working, dtype=np.bool_),
                np.ascontiguousarray(state.direction, dtype=np.int8),
                np.ascontiguousarray(state.activated_at, dtype=np.int64),
                _floats(state.crossing_motion), _floats(self.boom.lower),
                _floats(self.boom.upper), tolerance, max_iterations, max_step,
                self._max_condition, self._mode,
            )  # fmt: skip
        end, qs, tips, weights, iterations, residual, solve_time = answer[:7]
        # An extension built before the kernel's saturation rule answers 7 items (its
        # closed form deferred every saturating step): no row has a saturated joint.
        saturated = answer[7] if len(answer) > 7 else [[] for _ in iterations]
        run = KernelRun(
            qs, tips, weights, iterations, residual, solve_time, saturated,
            end == _native.RUN_DEFERRED, end == _native.RUN_POLICY,
        )  # fmt: skip
        if run.quiet > 0:  # what end_target did after the last quiet sub-trajectory
            before = q if run.quiet == 1 else qs[run.quiet - 2]
            self.policy.quiet_end_target(before, qs[run.quiet - 1])
        return run


class SmoothKernelRunner(KernelRunner):
    """Runs of one awni-smooth plan (module docstring): ``run_smooth`` in the kernel."""

    def __init__(
        self, boom: BoomModel, policy: Any, solver: StepSolver, kernel: Any, native: Any
    ) -> None:
        super().__init__(boom, policy, solver, kernel, _native.STEP_QP, native)  # type: ignore[union-attr]
        self._tip_speed = float(policy.settings.tip_speed)
        self._times: dict[int, float] = {}  # Δt_k of sub-trajectory k ≥ 2, s (the path's)

    def _step_times(self, k0: int, targets: np.ndarray) -> list[float]:
        """Δt of each row's sub-trajectory, s, as SmoothPolicy.end_target computes them
        (``_time_to`` between consecutive path points; the first row's the policy's)."""
        times, tip_speed = [float(self.policy.step_time)], self._tip_speed
        for j in range(1, len(targets)):
            t = self._times.get(k0 + j)
            if t is None:
                t = float(np.linalg.norm(targets[j] - targets[j - 1])) / tip_speed
                self._times[k0 + j] = t
            times.append(t)
        return times

    def run(
        self,
        k0: int,
        q: np.ndarray,
        targets: np.ndarray,
        policy_row: int,
        tolerance: float,
        max_iterations: int,
        max_step: float,
    ) -> KernelRun:
        """:meth:`KernelRunner.run` for awni-smooth."""
        policy, state = self.policy, self.policy.state
        times = self._step_times(k0, targets)
        # end_target's Δt_k+1/Δt_k and Δt_k+1² per row (the last row has no successor here).
        ratio = [b / a for a, b in itertools.pairwise(times)] + [math.nan]
        time2 = [b**2 for b in times[1:]] + [math.nan]
        with claimed(self.solver):
            answer = _native.run_smooth(  # type: ignore[union-attr]
                self._kernel, self._native, _floats(q), _floats(targets), k0, policy_row,
                np.ascontiguousarray(state.working, dtype=np.bool_),
                np.ascontiguousarray(state.direction, dtype=np.int8),
                np.ascontiguousarray(state.activated_at, dtype=np.int64),
                _floats(state.crossing_motion),
                np.ascontiguousarray(state.still_for, dtype=np.int64),
                _floats(policy.previous_motion), _floats(policy.rate), np.array(ratio),
                np.array(time2), _floats(self.boom.lower), _floats(self.boom.upper),
                tolerance, max_iterations, max_step, self._max_condition,
            )  # fmt: skip
        end, qs, tips, weights, iterations, residual, solve_time, saturated, still = answer
        run = KernelRun(
            qs, tips, weights, iterations, residual, solve_time, saturated,
            end == _native.RUN_DEFERRED, end == _native.RUN_POLICY,  # type: ignore[union-attr]
        )  # fmt: skip
        quiet = run.quiet
        if quiet > 0:  # what end_target did after the last quiet sub-trajectory
            before = q if quiet == 1 else qs[quiet - 2]
            following = targets[quiet] if quiet < len(targets) else None
            policy.quiet_smooth_end(
                before, qs[quiet - 1], np.array(still), targets[quiet - 1], times[quiet - 1],
                following,
            )  # fmt: skip
        return run


def _floats(values: np.ndarray) -> np.ndarray:
    """``values`` as the kernel takes them: C-contiguous float64 (no copy when they are)."""
    return np.ascontiguousarray(values, dtype=np.float64)


def runs_enabled() -> bool:
    """False when :data:`RUNS_ENV` turns the runs off."""
    return os.environ.get(RUNS_ENV, "1").strip().lower() not in ("0", "off", "false", "no")


def kernel_runner(
    boom: BoomModel, policy: object, build: ProblemBuilder, solver: StepSolver
) -> KernelRunner | None:
    """The runner of a plan with ``policy`` and ``solver``, or None where runs do not apply
    (no kernel for the solver, a policy other than a plain WorkingSetPolicy, the problems
    posed otherwise, e.g. with obstacles, or :data:`RUNS_ENV` off)."""
    # An extension built before the runs existed (no RunPolicy) still plans per target.
    if _native is None or not hasattr(_native, "RunPolicy") or not runs_enabled():
        return None
    if hasattr(policy, "kernel_smooth_run"):  # awni-smooth: its own runs, or per target
        return _smooth_runner(boom, policy, build, solver)
    kernel_policy = getattr(policy, "kernel_policy", None)
    if kernel_policy is None or build != getattr(policy, "build_problem", None):
        return None
    constants = kernel_policy()
    if constants is None:
        return None
    kernel, mode = kernel_workspace(solver, boom)
    if kernel is None or mode == getattr(_native, "STEP_SNS", -1):
        return None  # SNS's step: per target only (kernel_reach), its scaled steps Python's
    native = _native.RunPolicy(*constants)
    return KernelRunner(boom, policy, solver, kernel, mode, native)


def _smooth_runner(
    boom: BoomModel, policy: Any, build: ProblemBuilder, solver: StepSolver
) -> SmoothKernelRunner | None:
    """:func:`kernel_runner` for awni-smooth: the QP step (daqp-native) only, an extension
    with ``run_smooth``, and the policy's hooks its own (``kernel_smooth_run``)."""
    if not hasattr(_native, "run_smooth") or build != getattr(policy, "build_problem", None):
        return None
    constants = policy.kernel_smooth_run()
    if constants is None:
        return None
    kernel, mode = kernel_workspace(solver, boom)
    if kernel is None or mode != _native.STEP_QP:  # type: ignore[union-attr]
        return None
    native = _native.SmoothRunPolicy(  # type: ignore[union-attr]
        _native.RunPolicy(*constants.policy), _floats(constants.acceleration),  # type: ignore[union-attr]
        constants.scale, constants.stall_steps,
    )  # fmt: skip
    return SmoothKernelRunner(boom, policy, solver, kernel, native)
