"""Baseline planner methods: WLN, SNS and MinKE — classic redundancy resolution, not the paper's.

None of these is part of Liu et al. (2023); they put the methods users already
know on the same boom, path, Newton iteration (tolerance ξ, iteration cap),
timing and metrics as NI/WNI/AWNI. All joints work (no working set, no
direction rule, no switching); every step keeps the joint-limit room
lb = θ_min − θ ≤ Δθ ≤ θ_max − θ = ub.

* **WLN** — weighted least norm joint-limit avoidance, T. F. Chan and R. V.
  Dubey, "A weighted least-norm solution based scheme for avoiding joint limits
  for redundant joint manipulators", IEEE Trans. Robotics and Automation
  11(2):286–292, 1995. With the performance criterion

      H(θ) = Σ_i (θ_max,i − θ_min,i)² / (4 (θ_max,i − θ_i)(θ_i − θ_min,i))

  (1 at mid-range, ∞ at a limit), joint i gets the weight w_i = 1 + |∂H/∂θ_i|
  while |∂H/∂θ_i| grows (Δ|∂H/∂θ_i| ≥ 0: moving towards a limit) and w_i = 1
  otherwise, and the step is W⁻¹Jᵀ(JW⁻¹Jᵀ)⁻¹e. Discrete reading used here: the
  weights are set once per sub-trajectory (constant over its Newton
  iterations, as WNI's and AWNI's are) from θ at its start, and "grows" means
  |∂H/∂θ_i| at the start of this sub-trajectory ≥ its value at the start of
  the previous one. For the first sub-trajectory, which has no previous one, the
  motion is predicted by the pseudo-inverse step towards the first target
  (|∂H/∂θ_i| grows iff the joint moves away from mid-range). A joint moving
  towards a limit it is within 1e-6 rad of, or whose weight would pass 1e6, is
  held still for the sub-trajectory instead (the hold rule shared with AWNI,
  :mod:`boomplan.weights.hold`; weights of ~1e12 made DAQP fail, issue 13).
  Option ``proximal_weights=True`` multiplies w_i by the constant
  proximal-heavy weights T_i (WNI's [6, 5, 4, 3, 2, 1]; ``weights=`` to change
  them); the result's settings say so. Formulations: closed form (both
  variants) and QP.
* **SNS** — saturation in the null space, Flacco, De Luca and Khatib (ICRA
  2012; IEEE T-RO 31(3), 2015), unit weights, at the position-step level
  (:mod:`boomplan.solvers.sns`). Its own step algorithm: formulation ``"sns"`` only.
  Bounds: the joint-limit room and, with ``step_limit`` (rad, one number or
  one per joint), the net motion of each joint over one sub-trajectory,
  |θ − θ_start| ≤ step_limit (a joint-speed limit ω_max is
  step_limit = ω_max·ℓ/v for sub-trajectories of length ℓ at tip speed v).
  A step that cannot reach the whole tip error is scaled (task scale s < 1)
  and recorded as a ``task_scaling`` event.
* **MinKE** — the minimum kinetic energy step M⁻¹Jᵀ(JM⁻¹Jᵀ)⁻¹e, the minimiser of
  ½ΔθᵀMΔθ subject to JΔθ = e, with M(θ) the joint-space mass matrix (CRBA,
  :meth:`BoomModel.mass_matrix`) at the current configuration, re-evaluated
  at every Newton iteration. M is divided by its largest diagonal entry (the
  minimiser does not change; QP backends see numbers near 1). Formulations:
  closed form (the ``"wln"`` variant, which takes a full matrix; the paper's
  variant takes diagonal weights only) and QP.

A sub-trajectory's record holds the weights: WLN's w_i; SNS's ones; MinKE's
diagonal of the scaled M at the start of the sub-trajectory.

The compiled Newton kernel (:mod:`boomplan.planning.kernel`) plans their targets from
:meth:`AllJointsPolicy.kernel_box` (WLN and SNS: the weights and the box of the
sub-trajectory) and :meth:`MinKEPolicy.kernel_mass` (the box; the kernel evaluates M(θ) by
CRBA at every Newton iteration); a hook overridden by a subclass or patched answers None,
and the Python path plans.
"""

from __future__ import annotations

import contextlib
import functools
from collections.abc import Iterator
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from boomplan.errors import InvalidInputError
from boomplan.limits import JointRoomLimit, Limit, StepLimit, WorkingMaskLimit, compose_bounds
from boomplan.methods.alternative import Alternative
from boomplan.methods.paper import KernelBox
from boomplan.model.boom import BoomModel
from boomplan.result import Event
from boomplan.solvers.closed_form import weighted_least_norm_step
from boomplan.step.problem import StepProblem
from boomplan.validation import boolean
from boomplan.weights import mass as _mass
from boomplan.weights.constant import constant_weights, default_weights
from boomplan.weights.mass import scaled_mass_matrix
from boomplan.weights.wln import limit_criterion, limit_criterion_gradient, wln_weights

__all__ = [
    "AllJointsPolicy",
    "MinKEPolicy",
    "MinKESettings",
    "SNSPolicy",
    "SNSSettings",
    "WLNPolicy",
    "WLNSettings",
    "baseline_settings",
    "limit_criterion",
    "limit_criterion_gradient",
    "wln_weights",
]

_CHAN_DUBEY = (
    "Chan & Dubey 1995, IEEE Trans. Robotics and Automation 11(2):286-292 (not in the paper)"
)
_FLACCO = "Flacco, De Luca & Khatib, ICRA 2012 and IEEE T-RO 31(3) 2015 (not in the paper)"
_MINKE = "minimum kinetic energy inverse, M from CRBA (not in the paper)"


# --------------------------------------------------------------------- settings
@dataclass(frozen=True)
class WLNSettings:
    """Options of WLN (Chan & Dubey 1995).

    Attributes:
        name: Method key shown in results.
        proximal_weights: Multiply the weights by the constant T_i.
        weights: T_i per boom joint, base to tip (None: WNI's defaults).
        slew_weight: T of the slew (None: that of the first boom joint).
    """

    name: str = "WLN"
    proximal_weights: bool = False
    weights: tuple[float, ...] | None = None
    slew_weight: float | None = None

    def as_dict(self) -> dict[str, Any]:
        return {**_fields(self), "baseline": True, "source": _CHAN_DUBEY}


@dataclass(frozen=True)
class SNSSettings:
    """Options of SNS (Flacco, De Luca, Khatib).

    Attributes:
        name: Method key shown in results.
        step_limit: Largest net motion of each joint over one sub-trajectory,
            rad: one number, or one per joint (None: joint limits only).
    """

    name: str = "SNS"
    step_limit: float | tuple[float, ...] | None = None

    def as_dict(self) -> dict[str, Any]:
        out = {**_fields(self), "baseline": True, "source": _FLACCO}
        limit = out.pop("step_limit")
        out["step_limit_deg"] = None if limit is None else np.degrees(limit).tolist()
        return out


@dataclass(frozen=True)
class MinKESettings:
    """Options of MinKE (none but the name)."""

    name: str = "MinKE"

    def as_dict(self) -> dict[str, Any]:
        return {**_fields(self), "baseline": True, "source": _MINKE}


BaselineSettings = WLNSettings | SNSSettings | MinKESettings


def _fields(settings: object) -> dict[str, Any]:
    return {f.name: getattr(settings, f.name) for f in fields(settings)}  # type: ignore[arg-type]


def baseline_settings(base: BaselineSettings, **overrides: Any) -> BaselineSettings:
    """``base`` with ``overrides``, refusing options the method does not have."""
    known = {f.name for f in fields(base)}
    unknown = set(overrides) - known
    if unknown:
        raise InvalidInputError(
            f"unknown option(s) for method {base.name}: {', '.join(sorted(unknown))} "
            f"(it takes {', '.join(sorted(known - {'name'})) or 'none'})"
        )
    flags = {f.name for f in fields(base) if f.type in ("bool", bool)}
    for key, value in overrides.items():
        if key in flags:
            overrides[key] = boolean(key, value)  # "False" must not switch it on
        elif isinstance(value, list | np.ndarray):
            overrides[key] = tuple(float(v) for v in value)
    return replace(base, **overrides)


# --------------------------------------------------------------------- policies
class AllJointsPolicy:
    """All joints work, no direction rule, no switching; bounds: the joint-limit room.

    Implements the planner's policy hooks (see :mod:`boomplan.methods.registry`).
    A method built on it sets :attr:`step_weights` in :meth:`begin_target` and
    may append limits to :attr:`limits` (see README, "Extending boomplan").
    """

    def __init__(self, boom: BoomModel, settings: BaselineSettings) -> None:
        self.boom = boom
        self.settings = settings
        self._q_start = np.zeros(boom.nq)
        self.step_weights = np.ones(boom.nq)
        self._held = np.zeros(boom.nq, dtype=bool)
        #: The limits of every step (a subclass adds its own before the held mask).
        self.limits: list[Limit] = [JointRoomLimit(boom.lower, boom.upper)]

    @property
    def working_names(self) -> tuple[str, ...]:
        return self.boom.joint_names

    @property
    def weights(self) -> np.ndarray:
        """Weights recorded for the current sub-trajectory (all joints)."""
        return self.step_weights

    def start(self, q0: np.ndarray, first_target: np.ndarray) -> list[Event]:
        return []

    def begin_target(self, k: int, q: np.ndarray) -> None:
        self._q_start = q.copy()

    def bounds(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The bounds of a step from ``q``, rad: the limits, held joints still."""
        limits = [*self.limits, WorkingMaskLimit(self._held)] if self._held.any() else self.limits
        box = compose_bounds(limits, q, self._q_start)
        return box.lower, box.upper

    def build_problem(self, q: np.ndarray, jacobian: np.ndarray, error: np.ndarray) -> StepProblem:
        lower, upper = self.bounds(q)
        return StepProblem(jacobian, error, self.step_weights, lower, upper)

    def end_target(
        self, k: int, q_before: np.ndarray, q_after: np.ndarray, next_target: np.ndarray | None
    ) -> list[Event]:
        return []

    def kernel_box(self) -> KernelBox | None:
        """What :meth:`build_problem` poses at this sub-trajectory, for the compiled kernel:
        the weights and the box of :meth:`bounds`, lb = max(min(θ_min − θ, 0), mask_lower),
        ub = min(max(θ_max − θ, 0), mask_upper) (JointRoomLimit, then WorkingMaskLimit of
        the held joints), rad, which the kernel computes with these same operations.

        None when it could not reproduce them: :meth:`build_problem` or :meth:`bounds`
        overridden by a subclass or patched on the class or this policy, limits other than
        the joint-limit room alone (SNS's ``step_limit``), weights that are not a vector.
        """
        if _overridden(self, _KERNEL_BOX_HOOKS):
            return None
        return self._kernel_box_parts()

    def _kernel_box_parts(self) -> KernelBox | None:
        """:meth:`kernel_box`'s answer whoever poses the problems (:meth:`MinKEPolicy.
        kernel_mass`), or None where the limits are not the joint-limit room alone."""
        weights = self.step_weights
        if len(self.limits) != 1 or type(self.limits[0]) is not JointRoomLimit:
            return None
        if weights.ndim != 1 or weights.shape != (self.boom.nq,):
            return None
        room = self.limits[0]
        held = bool(self._held.any())
        # WorkingMaskLimit's box (only read when some joint is held).
        below, above, free = _unbounded(self.boom.nq)
        mask_lower = np.where(self._held, 0.0, -np.inf) if held else below
        mask_upper = np.where(self._held, 0.0, np.inf) if held else above
        return KernelBox(
            np.ascontiguousarray(weights, dtype=float), np.ascontiguousarray(room.lower),
            np.ascontiguousarray(room.upper), free, free, mask_lower, mask_upper, False, held,
        )  # fmt: skip

    def alternatives(self, k: int, q: np.ndarray, target: np.ndarray) -> Iterator[Alternative]:
        return iter(())  # all joints work: nothing to switch

    def try_alternative(self, alternative: Alternative) -> None:
        raise AssertionError("a baseline offers no alternatives")

    def keep_alternative(self) -> None:
        pass

    def drop_alternatives(self) -> None:
        pass


class WLNPolicy(AllJointsPolicy):
    """Chan & Dubey's weighted least norm (see the module docstring)."""

    def __init__(self, boom: BoomModel, settings: WLNSettings) -> None:
        super().__init__(boom, settings)
        self.T = np.ones(boom.nq)
        if settings.proximal_weights:
            n_boom = len(boom.boom_indices)
            given = settings.weights if settings.weights is not None else default_weights(n_boom)
            self.T = constant_weights(boom, given, settings.slew_weight)
        elif settings.weights is not None or settings.slew_weight is not None:
            raise InvalidInputError(
                "WLN takes weights= and slew_weight= only with proximal_weights"
            )
        #: Per joint: |∂H/∂θ| grew over the last sub-trajectory (towards a limit).
        self.growing = np.ones(boom.nq, dtype=bool)
        #: (θ, |∂H/∂θ| there) of the last evaluation: each sub-trajectory's end pose is the
        #: next one's start, where begin_target and end_target read the gradient again.
        self._last_gradient: tuple[np.ndarray, np.ndarray] | None = None

    def start(self, q0: np.ndarray, first_target: np.ndarray) -> list[Event]:
        """Predict the first sub-trajectory's motion by the pseudo-inverse step."""
        tip, J = self.boom.tip_kinematics(q0)
        step = np.zeros(self.boom.nq)
        with contextlib.suppress(np.linalg.LinAlgError):  # singular: no prediction
            step = weighted_least_norm_step(J, first_target - tip, np.ones(self.boom.nq))
        gradient = limit_criterion_gradient(q0, self.boom.lower, self.boom.upper)
        # |∂H/∂θ| grows iff θ moves away from mid-range (H is convex in each θ_i).
        self.growing = np.sign(gradient) * step >= 0.0
        return []

    def begin_target(self, k: int, q: np.ndarray) -> None:
        super().begin_target(k, q)
        w = wln_weights(q, self.boom.lower, self.boom.upper, self.growing, self._magnitude(q))
        self._held = ~np.isfinite(w)  # on the limit it moves towards: cannot move on
        self.step_weights = np.where(self._held, 1.0, w) * self.T

    def end_target(
        self, k: int, q_before: np.ndarray, q_after: np.ndarray, next_target: np.ndarray | None
    ) -> list[Event]:
        """Δ|∂H/∂θ| over sub-trajectory k decides the next weights."""
        before = self._magnitude(q_before)
        after = self._magnitude(q_after)
        with np.errstate(invalid="ignore"):  # inf − inf: still on the limit
            self.growing = ~(after - before < 0.0)
        return []

    def _magnitude(self, q: np.ndarray) -> np.ndarray:
        """|∂H/∂θ| at ``q``, 1/rad: the last one again when ``q`` is the last pose asked
        (read only: it is shared between the calls)."""
        last = self._last_gradient
        if last is not None and np.array_equal(last[0], q):
            return last[1]
        magnitude = np.abs(limit_criterion_gradient(q, self.boom.lower, self.boom.upper))
        magnitude.flags.writeable = False
        self._last_gradient = (q.copy(), magnitude)
        return magnitude


class SNSPolicy(AllJointsPolicy):
    """Bounds and unit weights for the SNS step (:mod:`boomplan.solvers.sns`)."""

    def __init__(self, boom: BoomModel, settings: SNSSettings) -> None:
        super().__init__(boom, settings)
        self.step_limit: np.ndarray | None = None
        if settings.step_limit is not None:
            limit = StepLimit(settings.step_limit, boom.joint_names)
            self.step_limit = limit.step_limit
            self.limits.append(limit)  # joint-limit room, cut to the step limit


class MinKEPolicy(AllJointsPolicy):
    """Minimum kinetic energy: W = M(θ) at every Newton iteration (see the module docstring)."""

    def begin_target(self, k: int, q: np.ndarray) -> None:
        super().begin_target(k, q)
        self.step_weights = scaled_mass_matrix(self.boom, q).diagonal().copy()

    def build_problem(self, q: np.ndarray, jacobian: np.ndarray, error: np.ndarray) -> StepProblem:
        lower, upper = self.bounds(q)
        return StepProblem(jacobian, error, scaled_mass_matrix(self.boom, q), lower, upper)

    def kernel_box(self) -> KernelBox | None:
        """None: W is not constant over the sub-trajectory (see :meth:`kernel_mass`)."""
        return None

    def kernel_mass(self) -> KernelBox | None:
        """The box of :meth:`AllJointsPolicy.kernel_box` for the compiled kernel, which
        evaluates W = M(θ)/max_i M_ii (:func:`~boomplan.weights.mass.scaled_mass_matrix`, by
        CRBA) at every Newton iteration as :meth:`build_problem` does; its ``weights`` are
        not read. None where a hook (build_problem, bounds, kernel_mass) is overridden or
        patched, or ``scaled_mass_matrix`` replaced."""
        if _overridden(self, _KERNEL_MASS_HOOKS) or scaled_mass_matrix is not _SCALED_MASS:
            return None
        return self._kernel_box_parts()


def _overridden(policy: object, hooks: dict[str, Any]) -> bool:
    """True when one of ``hooks`` (name: the original function) is not the original on
    ``policy``'s class, or is set on ``policy`` itself."""
    return any(
        getattr(type(policy), name) is not original or name in vars(policy)
        for name, original in hooks.items()
    )


@functools.cache
def _unbounded(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """−∞, +∞ and 0 per joint, read only (the kernel copies what it is given): the mask of
    no held joint, and the direction box a baseline never has (KernelBox.locked False)."""
    out = (np.full(n, -np.inf), np.full(n, np.inf), np.zeros(n))
    for array in out:
        array.flags.writeable = False
    return out


#: The hooks whose problems :meth:`AllJointsPolicy.kernel_box` stands for.
_KERNEL_BOX_HOOKS = {
    name: getattr(AllJointsPolicy, name)
    for name in ("build_problem", "bounds", "kernel_box", "_kernel_box_parts")
}
#: The hooks whose problems :meth:`MinKEPolicy.kernel_mass` stands for.
_KERNEL_MASS_HOOKS = {
    name: getattr(MinKEPolicy, name)
    for name in ("build_problem", "bounds", "kernel_mass", "_kernel_box_parts")
}
_SCALED_MASS = _mass.scaled_mass_matrix
