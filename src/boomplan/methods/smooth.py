"""awni-smooth: AWNI with ramped switches, a stall rule and task scaling (not the paper's).

**Beyond Liu et al. (2023).** The policy is AWNI's (:mod:`boomplan.methods.paper`:
eq. (18) weights, at most four working boom joints, directions locked, Algorithm 2's
switching with §4.1's deceleration), plus what only a QP can express:

* **Ramps.** From the second sub-trajectory on, the mean speed ω_k = d_k / Δt_k of
  every joint (d_k its net motion, Δt_k the sub-trajectory's length over
  ``tip_speed``) may change by at most ā_i Δt_k from ω_k−1, i.e.
  |d_k − ω_k−1 Δt_k| ≤ ā_i Δt_k² (:class:`~boomplan.limits.RateLimit`; ā_i the
  boom's acceleration limits). A joint switched on starts from rest, so it ramps
  up; a joint past its threshold is switched off only once its motion is within
  one rate step of zero (it has ramped down), so the mask does not stop it dead.
* **Task scaling.** Where the rate box leaves no step that reaches the target
  (J Δθ = e within the box), a linear programme finds the least widening β > 1 of
  the rate box that does (lexicographic: the largest feasible task within the rate
  bound is s < 1; rather than leave the tip behind its path point, which the
  planner's Newton loop does not accept, the bound is widened just enough). The
  QP is then an ordinary step problem, solved by the plan's backend (the
  persistent DAQP by default). Each widening is recorded as a ``task_scaling``
  event naming β and s.
* **Smoothness** (``smoothness`` = ρ): from the second sub-trajectory on the loss
  gains the inertia-weighted change of motion, ½ λ (d_k − d̂_k)ᵀ M(θ) (d_k − d̂_k),
  with d̂_k the motion that repeats the previous mean speed (the rate box's centre)
  and M(θ) the joint-space inertia (Pinocchio's CRBA) at the start of the
  sub-trajectory. On the Newton step Δθ (d_k = θ − θ_start + Δθ, so d_k − d̂_k =
  Δθ − c) this is ½ΔθᵀλMΔθ − (λMc)ᵀΔθ + const: H = W + λM (dense) and the linear
  term −λMc (:attr:`~boomplan.step.problem.StepProblem.linear`). **λ's rule**
  (units): W is dimensionless per rad², M is in kg·m²/rad², so λ is in 1/(kg·m²);
  λ = ρ · Σ_i T_i / tr M(θ_0), the constant weights T_i (eq. (18)) and M at the
  start pose, over all joints: with ρ = 1 (the default) the inertia term weighs, on
  average per joint, as much as the paper's weights. ρ = 0 switches it off. It is
  fixed by this rule, not fitted to a table.
* **No stalls** (``stall_steps``): a working joint held still by its direction for
  that many sub-trajectories outside its ramp window is replaced like a joint at
  its threshold.
* **Physical weights** (``physical_weights="inertia"`` or ``"gravity"``, optional):
  T_i ∝ M_ii(θ) (CRBA) or |g_i(θ)| (RNEA gravity torque) at the start of each
  sub-trajectory, scaled so the largest boom weight equals the largest of
  [6, 5, 4, 3, 2, 1], instead of those constants.

The closed form cannot express a rate box that excludes zero or the widening LP:
the method takes the QP formulation only.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, NamedTuple

import numpy as np

from boomplan.errors import InvalidInputError
from boomplan.limits import RateLimit, compose_bounds
from boomplan.methods.paper import (
    KernelBox,
    KernelPolicy,
    MethodSettings,
    WorkingSetPolicy,
    method_settings,
)
from boomplan.model.boom import BoomModel
from boomplan.result import Event, EventKind
from boomplan.solvers.closed_form import weighted_least_norm_step
from boomplan.step.problem import StepProblem
from boomplan.tolerances import INFEASIBLE_FIT_RESIDUAL
from boomplan.validation import positive_number

__all__ = [
    "KernelSmooth",
    "KernelSmoothRun",
    "SmoothPolicy",
    "SmoothSettings",
    "smooth_settings",
]

#: Relative margin on the least widening β, so that the QP's box is not degenerate.
_WIDEN_MARGIN = 1e-6

#: Slack (rad) within which the quick feasibility test accepts a step.
_FIT_SLACK = 1e-12


@dataclass(frozen=True)
class SmoothSettings(MethodSettings):
    """AWNI's settings (:class:`MethodSettings`) plus the ramps'.

    Attributes:
        acceleration: ā_i, rad/s²: one value, one per joint, or None (the boom's
            ``acceleration_limits``).
        tip_speed: Tip speed that sets Δt = sub-trajectory length / tip_speed, m/s.
        physical_weights: None (T_i as given), ``"inertia"`` (M_ii) or
            ``"gravity"`` (|g_i|).
        smoothness: ρ ≥ 0, dimensionless: the weight of the inertia-weighted
            smoothness term relative to the paper's weights (module docstring; 0: off).

    ``boundary_rule`` is AWNI's default, ``"direction"``: issue 11's rule, applied to
    this method with its own jerk target, keeps it (with the nearer limit as θ_boundary
    the peak jerk after the start transient rises above the start's on the unseen
    up-back move, 10.8 against 7.3 rad/s³ at 1 m/s; :mod:`boomplan.paper.readings`).
    """

    name: str = "AWNI-smooth"
    adaptive: bool = True
    max_working: int | None = 4
    lock_directions: bool = True
    stall_steps: int | None = 3
    acceleration: float | tuple[float, ...] | None = None
    tip_speed: float = 1.0
    physical_weights: str | None = None
    smoothness: float = 1.0

    def as_dict(self) -> dict[str, Any]:
        out = super().as_dict()
        acceleration = out.pop("acceleration")
        out["acceleration_deg"] = (
            None if acceleration is None else np.degrees(acceleration).tolist()
        )
        out["beyond_paper"] = True
        out["source"] = "boomplan: AWNI with rate-limited switches (issue 11), not Liu et al."
        return out


_OWN_OPTIONS = ("acceleration", "tip_speed", "physical_weights", "smoothness")


def smooth_settings(method: Any = "awni-smooth", **options: Any) -> SmoothSettings:
    """awni-smooth's settings with ``options`` (AWNI's options and the ramps')."""
    base = method if isinstance(method, SmoothSettings) else SmoothSettings()
    own = {k: options.pop(k) for k in _OWN_OPTIONS if k in options}
    if "tip_speed" in own:
        own["tip_speed"] = positive_number("tip_speed", own["tip_speed"], "m/s")
    if "smoothness" in own:
        rho = own["smoothness"]
        if isinstance(rho, bool) or not isinstance(rho, (int, float)) or not rho >= 0.0:
            raise InvalidInputError(f"smoothness must be a number >= 0, got {rho!r}")
        own["smoothness"] = float(rho)
    if own.get("physical_weights") not in (None, "inertia", "gravity"):
        raise InvalidInputError(
            "physical_weights must be None, 'inertia' or 'gravity', "
            f"got {own['physical_weights']!r}"
        )
    if own.get("acceleration") is not None:
        values = np.atleast_1d(np.asarray(own["acceleration"], dtype=float))
        if not np.all(np.isfinite(values)) or np.any(values <= 0):
            raise InvalidInputError(
                f"acceleration must be positive rad/s², got {own['acceleration']}"
            )
        own["acceleration"] = tuple(float(v) for v in values)
    settings = method_settings(base, **options)
    return replace(settings, **own)  # type: ignore[arg-type,return-value]


class KernelSmooth(NamedTuple):
    """What :meth:`SmoothPolicy.build_problem` poses at one sub-trajectory, for the kernel.

    ``box``: AWNI's weights and hard bounds (:class:`~boomplan.methods.paper.KernelBox`).
    ``rated``: from the second sub-trajectory on (k ≥ 2), the rate box c ± ``rate``
    (rad), c = ``previous`` − (q − q_start), is intersected with them; ``inertia`` is
    λM (1/(kg·m²) · kg·m², dimensionless per rad², (n, n)) when the smoothness term is
    on (H = λM + diag(w), f = −λM c), else None. Without ``rated`` the problem is AWNI's.
    """

    box: KernelBox
    rated: bool
    previous: np.ndarray
    rate: np.ndarray
    inertia: np.ndarray | None


class KernelSmoothRun(NamedTuple):
    """The constant part of a :class:`SmoothPolicy`, for the kernel's runs of awni-smooth
    sub-trajectories (:class:`~boomplan.planning.kernel_run.SmoothKernelRunner`).

    ``policy``: AWNI's constants (:class:`~boomplan.methods.paper.KernelPolicy`);
    ``acceleration``: ā_i, rad/s²; ``scale``: λ of the smoothness term, 1/(kg·m²) (0: off);
    ``stall_steps``: the stall rule's count (−1: none); ``tip_speed``: m/s.
    """

    policy: KernelPolicy
    acceleration: np.ndarray
    scale: float
    stall_steps: int
    tip_speed: float


class SmoothPolicy(WorkingSetPolicy):
    """The awni-smooth policy (see the module docstring)."""

    settings: SmoothSettings

    def __init__(self, boom: BoomModel, settings: SmoothSettings) -> None:
        super().__init__(boom, settings)
        acceleration = (
            boom.acceleration_limits
            if settings.acceleration is None
            else np.asarray(settings.acceleration, dtype=float)
        )
        if acceleration.size == 1:
            acceleration = np.full(boom.nq, float(acceleration.reshape(-1)[0]))
        if acceleration.shape != (boom.nq,):
            raise InvalidInputError(
                f"acceleration must be one value or {boom.nq} (one per joint "
                f"{', '.join(boom.joint_names)}), got {settings.acceleration}"
            )
        self.acceleration = acceleration
        self.rate = np.full(boom.nq, np.inf)
        self._previous = np.zeros(boom.nq)
        self._target = np.zeros(3)
        self._step_time = 0.0
        self._k = 0
        self._widened: list[tuple[float, float]] = []  # (β, s) of this sub-trajectory
        self.smoothness_scale = 0.0  # λ, 1/(kg·m²), set by start()
        self._inertia: np.ndarray | None = None  # λ M(θ) of this sub-trajectory

    @property
    def step_time(self) -> float:
        """Δt of the current sub-trajectory, s (its length over the tip speed)."""
        return self._step_time

    @property
    def previous_motion(self) -> np.ndarray:
        """The last sub-trajectory's joint motion carried over to the current one's
        duration, rad: the centre of its rate box (read it, do not modify it)."""
        return self._previous

    def start(self, q0: np.ndarray, first_target: np.ndarray) -> list[Event]:
        """AWNI's start; Δt of the first sub-trajectory from its length."""
        self._target = np.array(first_target, dtype=float)
        self._step_time = self._time_to(self.boom.tip_position(q0), first_target)
        self.rate = self.acceleration * self._step_time**2
        if self.settings.smoothness > 0.0:
            trace = float(np.trace(self.boom.mass_matrix(q0)))
            self.smoothness_scale = self.settings.smoothness * float(self.T.sum()) / trace
        return super().start(q0, first_target)

    def _time_to(self, start: np.ndarray, target: np.ndarray) -> float:
        """Δt of a sub-trajectory: its length over the tip speed, s."""
        return float(np.linalg.norm(np.asarray(target) - start)) / self.settings.tip_speed

    def begin_target(self, k: int, q: np.ndarray) -> None:
        if self.settings.physical_weights is not None:
            self._physical_weights(q)
        super().begin_target(k, q)
        self._k = k
        self._widened = []
        self._inertia = None
        if self.smoothness_scale > 0.0 and k >= 2:
            self._inertia = self.smoothness_scale * self.boom.mass_matrix(q)

    def _physical_weights(self, q: np.ndarray) -> None:
        """T_i ∝ M_ii(θ) or |g_i(θ)| on the boom joints (S_i = T_i unless given)."""
        idx = list(self.boom.boom_indices)
        if self.settings.physical_weights == "inertia":
            raw = np.diag(self.boom.mass_matrix(q))[idx]
        else:
            zero = np.zeros(self.boom.nq)
            raw = np.abs(self.boom.joint_torques(q, zero, zero))[idx]
        raw = np.maximum(raw, 1e-9 * float(raw.max()) + 1e-300)
        self.T[idx] = raw / float(raw.max()) * float(max(_default_max(len(idx)), 1.0))
        if self.settings.state_weights is None:
            self.S[idx] = self.T[idx]
        # eq. (18) in begin_target reads these plain-float copies, not T and S.
        self._T_list, self._S_list = self.T.tolist(), self.S.tolist()

    def build_problem(self, q: np.ndarray, jacobian: np.ndarray, error: np.ndarray) -> StepProblem:
        """AWNI's bounds intersected with the rate box (widened where it must be), and the
        smoothness term (:meth:`_smoothed`)."""
        setup = self._setup
        assert setup is not None, "begin_target() must be called first"
        hard = compose_bounds(setup.limits, q, setup.q_start)
        if self._k < 2:  # the start transient: the first sub-trajectory has no predecessor
            return StepProblem(jacobian, error, setup.weights, hard.lower, hard.upper)
        rate = RateLimit(self._previous, self.rate)
        centre, box = rate.centre(q, setup.q_start), rate.bounds(q, setup.q_start)
        lower, upper = np.maximum(hard.lower, box.lower), np.minimum(hard.upper, box.upper)
        if _fits(jacobian, error, setup.weights, lower, upper):
            return self._smoothed(jacobian, error, lower, upper, centre)
        beta = least_widening(jacobian, error, hard.lower, hard.upper, centre, self.rate)
        if beta is None:  # out of reach within the hard bounds: AWNI's alternatives decide
            return self._smoothed(jacobian, error, hard.lower, hard.upper, centre)
        if beta > 1.0:
            self._widened.append((beta, largest_task_scale(jacobian, error, lower, upper)))
            beta *= 1.0 + _WIDEN_MARGIN
            wide = RateLimit(self._previous, self.rate, beta).bounds(q, setup.q_start)
            lower = np.maximum(hard.lower, wide.lower)
            upper = np.maximum(np.minimum(hard.upper, wide.upper), lower)
        return self._smoothed(jacobian, error, lower, upper, centre)

    def kernel_smooth(self) -> KernelSmooth | None:
        """What :meth:`build_problem` poses at this sub-trajectory, for the compiled kernel
        (:func:`boomplan.planning.kernel.kernel_reach`), or None where the kernel could not
        reproduce it (a hook overridden by a subclass or patched on the class or the policy).

        The kernel computes the rate box and the smoothness term from these with the
        operations of :meth:`build_problem`; wherever the quick test :func:`_fits` does not
        show the rate box feasible it defers, so the widening LP, its ``task_scaling``
        events and AWNI's alternatives stay this class's.
        """
        if any(
            getattr(type(self), name) is not original or name in vars(self)
            for name, original in _KERNEL_HOOKS.items()
        ):
            return None
        box = self._kernel_box_parts()
        if box is None or self._setup is None:
            return None
        limits = self._setup.limits
        if len(limits) != 3 or limits[0] is not self._room:  # not the box kernel_box describes
            return None
        rated = self._k >= 2
        inertia = self._inertia if rated else None
        if inertia is not None and inertia.shape != (self.boom.nq, self.boom.nq):
            return None
        return KernelSmooth(box, rated, self._previous, self.rate, inertia)

    def _smoothed(
        self,
        jacobian: np.ndarray,
        error: np.ndarray,
        lower: np.ndarray,
        upper: np.ndarray,
        centre: np.ndarray,
    ) -> StepProblem:
        """The step problem with the smoothness term ½(Δθ − c)ᵀλM(Δθ − c), c the centre."""
        assert self._setup is not None
        weights = self._setup.weights
        if self._inertia is None:
            return StepProblem(jacobian, error, weights, lower, upper)
        hessian = self._inertia + np.diag(weights)
        linear = -(self._inertia @ centre)
        return StepProblem(jacobian, error, hessian, lower, upper, linear=linear)

    def end_target(
        self, k: int, q_before: np.ndarray, q_after: np.ndarray, next_target: np.ndarray | None
    ) -> list[Event]:
        events = super().end_target(k, q_before, q_after, next_target)
        if self._widened:
            beta = max(b for b, _ in self._widened)
            s = min(s for _, s in self._widened)
            events.append(
                Event(
                    k,
                    EventKind.TASK_SCALING,
                    None,
                    f"rate bound widened x{beta:.3g} in {len(self._widened)} Newton steps "
                    f"(within it the task reaches only s = {s:.3g} of e)",
                )
            )
        if next_target is not None:
            # The next motion d_k+1 must keep |d_k+1/Δt_k+1 − d_k/Δt_k| ≤ ā Δt_k+1 (the mean
            # acceleration between the two sub-trajectories, as metrics.motion_profile has it).
            next_time = self._time_to(self._target, next_target)
            self._previous = (q_after - q_before) * (next_time / self._step_time)
            self.rate = self.acceleration * next_time**2
            self._target = np.array(next_target, dtype=float)
            self._step_time = next_time
        return events

    def _stopped(self, i: int | np.integer, motion: float, crossing_motion: float) -> bool:
        """Ramped down: its motion is within one rate step of zero (the mask then holds it)."""
        return abs(motion) <= self.rate[i]

    # ------------------------------------------------------- kernel runs (additive)
    def kernel_smooth_run(self) -> KernelSmoothRun | None:
        """The policy's constants for the kernel's runs of sub-trajectories, or None where a
        run could not reproduce it: a hook overridden by a subclass or patched on a class
        or the policy, or ``physical_weights`` (T_i and S_i change per sub-trajectory:
        those plans stay per target).

        A run does in C++ what :meth:`begin_target` does (AWNI's eq. (18) weights and box;
        from k ≥ 2 the rate box and λM(θ) by CRBA) and plans on while :meth:`end_target`
        would only record the motion and carry it over (:meth:`quiet_smooth_end`); it
        hands back the rest (a lock, a threshold, a ramped-down or stalled joint, a corner,
        a rate box ``_fits`` cannot show feasible, any other deferral).
        """
        s = self.settings
        if s.physical_weights is not None or any(
            getattr(cls, name) is not original or name in vars(self)
            for cls, hooks in ((type(self), _SMOOTH_RUN_HOOKS), (WorkingSetPolicy, _PARENT_HOOKS))
            for name, original in hooks.items()
        ):
            return None
        return KernelSmoothRun(
            self._kernel_constants(), self.acceleration, float(self.smoothness_scale),
            -1 if s.stall_steps is None else int(s.stall_steps), float(s.tip_speed),
        )  # fmt: skip

    def quiet_smooth_end(
        self,
        q_before: np.ndarray,
        q_after: np.ndarray,
        still_for: np.ndarray,
        target: np.ndarray,
        step_time: float,
        next_target: np.ndarray | None,
    ) -> None:
        """What :meth:`end_target` did after the last quiet sub-trajectory of a kernel run
        (towards ``target``, m, lasting ``step_time``, s): record the motion, rad, and the
        stall counts, and carry the motion over to the next sub-trajectory (its own
        operations, so the state is bitwise the one the per-target path leaves)."""
        self.quiet_end_target(q_before, q_after)
        self.state.still_for[:] = still_for
        if next_target is not None:
            next_time = self._time_to(target, next_target)
            self._previous = (q_after - q_before) * (next_time / step_time)
            self.rate = self.acceleration * next_time**2
            self._target = np.array(next_target, dtype=float)
            self._step_time = next_time


#: The hooks :meth:`SmoothPolicy.kernel_smooth`'s data stand for (None if one is overridden).
_KERNEL_HOOKS = {
    name: getattr(SmoothPolicy, name)
    for name in (
        "begin_target", "build_problem", "_smoothed", "kernel_smooth", "_kernel_box_parts",
        "_physical_weights", "_box_limits",
    )
}  # fmt: skip


#: The hooks a kernel run of awni-smooth reproduces (kernel_smooth_run: None if one is
#: overridden), and those of WorkingSetPolicy that SmoothPolicy's call through super().
_SMOOTH_RUN_HOOKS = {
    name: getattr(SmoothPolicy, name)
    for name in (
        *_KERNEL_HOOKS, "start", "end_target", "_stopped", "_stalled", "_past_threshold",
        "_time_to", "quiet_end_target", "quiet_smooth_end", "kernel_smooth_run", "new_move",
        "acts_at_corner",
    )
}  # fmt: skip
_PARENT_HOOKS = {
    name: getattr(WorkingSetPolicy, name)
    for name in ("start", "begin_target", "end_target", "quiet_end_target")
}


def _default_max(n_boom: int) -> float:
    from boomplan.weights.constant import default_weights

    return float(np.max(default_weights(n_boom)))


def _fits(
    J: np.ndarray, e: np.ndarray, w: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> bool:
    """A quick sufficient test that some step in the box reaches e (else the widening LP
    decides, :func:`least_widening`).

    Two candidates, each refined by §4.2's saturation rule (the joints that leave the box
    are held at the bound they cross and the rest re-solved, pass by pass, until a step
    lies exactly inside the box; :func:`_saturated_fit`):

    1. the box's midpoint on pinned joints and the weighted least-norm step of the rest
       (within ``_FIT_SLACK`` on its first pass): the step AWNI's weights favour;
    2. failing that, the least-norm step from the box's midpoint in the box's own scale
       (the weights 1/half-width²), which the tight rate boxes of awni-smooth fit where
       the first misses: every rate box of the 2026-12-16 reproduction whose first
       candidate failed (83, all of LP widening β < 1).

    Only the answer True/False is used, and a True is a point of the box that solves
    J Δθ = e, so the LP (whose β ≤ 1 leaves the box as it is) is needed only where no
    such point is found.
    """
    if np.any(lower > upper):
        return False
    free = upper - lower > 0.0
    midpoint = 0.5 * (lower + upper)
    if _saturated_fit(J, e, w, np.where(free, 0.0, midpoint), free, lower, upper, _FIT_SLACK):
        return True
    half = 0.5 * (upper - lower)
    scale = np.divide(1.0, half * half, out=np.ones_like(half), where=free)
    return _saturated_fit(J, e, scale, midpoint, free, lower, upper, 0.0)


def _saturated_fit(
    J: np.ndarray,
    e: np.ndarray,
    w: np.ndarray,
    base: np.ndarray,
    free: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    slack: float,
) -> bool:
    """Whether base + the w-weighted least-norm correction of the ``free`` joints (the
    rest at ``base``), with §4.2's saturation passes, lies in [lower, upper] (``slack`` on
    the first pass, exact after) and solves J Δθ = e."""
    free = free.copy()
    step = base.copy()
    for _ in range(J.shape[1]):
        if np.count_nonzero(free) < J.shape[0]:
            return False
        try:
            rest = e - J @ np.where(free, base, step)
            step[free] = base[free] + weighted_least_norm_step(J[:, free], rest, w[free])
        except np.linalg.LinAlgError:
            return False
        too_low, too_high = step < lower - slack, step > upper + slack
        if not (np.any(too_low) or np.any(too_high)):
            # The step must reach e: where the free joints' columns span less than the
            # task (the pitch joints' columns of a boom, in one vertical plane, once the
            # slew is held) the near-singular solve returns a step that misses it; a NaN
            # step (an infinite box's midpoint or weight) fails here too.
            return bool(np.linalg.norm(J @ step - e) <= INFEASIBLE_FIT_RESIDUAL)
        step = np.where(too_low, lower, np.where(too_high, upper, step))
        free &= ~(too_low | too_high)
        slack = 0.0  # a held joint sits on its bound: the rest must be inside, exactly
    return False


def _bounds_list(lower: np.ndarray, upper: np.ndarray) -> list[tuple[float | None, float | None]]:
    return [
        (None if not np.isfinite(lo) else float(lo), None if not np.isfinite(hi) else float(hi))
        for lo, hi in zip(lower, upper, strict=True)
    ]


def least_widening(
    J: np.ndarray,
    e: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    centre: np.ndarray,
    rate: np.ndarray,
) -> float | None:
    """Least β ≥ 0 such that some Δθ in [lower, upper] with |Δθ − c| ≤ β r solves J Δθ = e.

    A linear programme in (Δθ, β) (HiGHS through scipy); None when no Δθ in
    [lower, upper] solves J Δθ = e at all.
    """
    n = J.shape[1]
    rated = np.flatnonzero(np.isfinite(rate))
    rows = np.zeros((2 * rated.size, n + 1))
    rows[np.arange(rated.size), rated] = 1.0
    rows[rated.size + np.arange(rated.size), rated] = -1.0
    rows[:, n] = -np.concatenate([rate[rated], rate[rated]])
    rhs = np.concatenate([centre[rated], -centre[rated]])
    cost = np.zeros(n + 1)
    cost[n] = 1.0
    from scipy.optimize import linprog  # on use: it sets a warnings filter

    result = linprog(
        cost,
        A_ub=rows,
        b_ub=rhs,
        A_eq=np.hstack([J, np.zeros((J.shape[0], 1))]),
        b_eq=e,
        bounds=[*_bounds_list(lower, upper), (0.0, None)],
        method="highs",
    )
    return float(result.x[n]) if result.status == 0 else None


def largest_task_scale(J: np.ndarray, e: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> float:
    """Largest s ∈ [0, 1] with J Δθ = s e for some Δθ in the box (0 for an empty box)."""
    if np.any(lower > upper):
        return 0.0
    n = J.shape[1]
    cost = np.zeros(n + 1)
    cost[n] = -1.0
    from scipy.optimize import linprog  # on use: it sets a warnings filter

    result = linprog(
        cost,
        A_eq=np.hstack([J, -e[:, None]]),
        b_eq=np.zeros(J.shape[0]),
        bounds=[*_bounds_list(lower, upper), (0.0, 1.0)],
        method="highs",
    )
    return float(result.x[n]) if result.status == 0 else 0.0
