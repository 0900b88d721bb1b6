"""Planner policies: which joints work, in which direction, with what weights.

NI, WNI and AWNI differ only in policy; they share the Newton iteration
(:mod:`boomplan.planning.newton`) and the step formulations. A policy turns the pose at
each Newton iteration into a step problem (weights and bounds), and after each
sub-trajectory decides which joints work next (Liu et al. 2023, Algorithms 1
and 2).

* **NI** (eqs. (6)–(7)): all joints, unit weights: the pseudo-inverse step.
* **WNI** (§3, Algorithm 1): all joints, constant weights W = [6, 5, 4, 3, 2, 1]
  on boom1…boom6. Algorithm 1's direction rule and working-link rule are
  options (``lock_directions``, ``max_working``); the paper's experiments run
  WNI without them, so they are off by default.
* **AWNI** (§4, Algorithm 2): adaptive weights of eq. (18), at most four working
  boom joints (initially the four distal ones), each moving one way only, and
  joint switching.

Choices the paper leaves open, and how they are made here:

* **Direction of a joint** (``direction_rule``, by default ``"first-step"``).
  Fixed when the joint starts working (at the start of the move for the initial
  working set): the sign of its weighted least-norm step, over the working
  joints, towards the next target. A joint whose step is below 1e-9 rad (the
  slew in an in-plane move) is left free and locked to the sign of its first
  sub-trajectory with motion. Directions are kept for the whole move, also when
  a joint stops working and is later switched on again, so that no joint
  reverses within a move. ``"pre-plan"`` (:mod:`boomplan.methods.directions`):
  one unlocked run of the whole path with the same method, then each joint locked,
  per move, to the sign of its net motion over that move in the run.
* **θ_boundary of eq. (18)** (``boundary_rule``, by default ``"direction"``): the
  limit the joint's locked direction moves it towards (the nearer limit while it is
  free); ``"nearest"``: always the nearer limit. Issue 11 measured all four readings
  (:mod:`boomplan.paper.readings`): ``"nearest"`` is closer to Table 2 in cases 3–6,
  but a joint resting on the limit behind it then has an infinite weight and is held
  for good, so moves that start on a limit fail where ``"direction"`` completes them.
  Since 2026-12-16 the rule (cost: issue 14's aim, pink / AWNI-QP ≥ 5×) picks
  pre-plan + direction (5.02° against 6.22°); the default has not been switched yet
  (the readings module says why).
* **Moves of a polyline** (``corner_new_move``, on by default). A vertex where the
  path turns by more than ``corner_angle`` (30° by default) starts a new move for
  the direction rule, as the TipController starts one per command: after the
  corner's target every direction is unlocked, the working joints are locked
  afresh from their weighted step towards the next target (a reversal at the
  corner is allowed and recorded as a ``direction_lock`` event), and joints
  switched off past a threshold may work again. "No reversal" then holds per
  segment. Under ``"pre-plan"`` each move's directions are the unlocked run's over
  that move (``move_directions``). A straight line has no such vertex, so nothing
  changes there; nor with ``directions`` given (they hold for the whole path).
* **S_i of eq. (18).** S_i = T_i (by default) while a joint accelerates (the
  first ``ramp_steps`` sub-trajectories after it starts working) and while it
  decelerates (past its threshold), else 0.
* **Switching off (Algorithm 2 with §4.1).** A working joint that passes its
  threshold θ_threshold = θ_boundary − Δθ_threshold in its direction of motion
  decelerates: it keeps working, S_i > 0, and eq. (18) raises its weight
  towards infinity at the boundary ("after reaching the threshold … the weight
  will increase rapidly, reducing the angular change of the joint until it
  stops", §4.1; "the joints' deceleration generates in the range of
  Δθ_threshold", §5.2). Once its motion over a sub-trajectory has fallen below
  ``stop_fraction`` of its motion at the crossing (or it stands on its limit),
  it stops working for the rest of the move, and the most distal non-working
  joint that still has room in its direction replaces it (so that no more than
  ``max_working`` joints ever work); without one, the others carry on.
  ``threshold_rule="switch"`` instead switches the joint off at the crossing.
* **Switching on demand (Algorithm 1, "switch working joints").** When no step
  within the bounds reaches a target, the planner tries, in order: adding the
  most distal alternate (if fewer than ``max_working`` work), then swapping one
  alternate (most distal first) for one working joint (the one that moved
  least in the last sub-trajectory first, then the most proximal). The first
  working set that reaches the target is kept.
* **The slew** is not one of the paper's links: it always works, is not
  counted in ``max_working``, has a constant weight (that of boom1 unless
  given) and follows the direction rule like the others.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from math import radians
from typing import NamedTuple

import numpy as np

from boomplan.errors import InvalidInputError
from boomplan.limits import (
    BoxBounds,
    DirectionLimit,
    JointRoomLimit,
    Limit,
    WorkingMaskLimit,
)
from boomplan.methods.alternative import Alternative
from boomplan.model.boom import BoomModel
from boomplan.result import Event, EventKind
from boomplan.solvers.closed_form import weighted_least_norm_step
from boomplan.step.problem import StepProblem
from boomplan.tolerances import DIRECTION_EPSILON, LOCK_EPSILON, ON_BOUNDARY, STALLED_MOTION
from boomplan.validation import boolean, finite_array, integer, names, positive_number, threshold
from boomplan.weights.adaptive import adaptive_weight, threshold_towards
from boomplan.weights.constant import constant_weights, default_weights

__all__ = [
    "DEFAULT_THRESHOLD",
    "METHODS",
    "KernelBox",
    "KernelPolicy",
    "MethodSettings",
    "WorkingSetPolicy",
    "default_weights",
    "method_settings",
]

#: Δθ_threshold default, rad (the paper recommends 4°–6°).
DEFAULT_THRESHOLD = radians(5.0)

#: Least turn of a polyline at a vertex that starts a new move, rad. A corner of 30°
#: or more changes the tip's direction enough for locked joint directions to stop
#: fitting (a 90° corner always can); gentler bends keep the move's directions.
DEFAULT_CORNER_ANGLE = radians(30.0)


@dataclass(frozen=True)
class MethodSettings:
    """The policy of a planner method.

    Attributes:
        name: Method key ("NI", "WNI", "AWNI").
        weights: T_i per boom joint, base to tip (WNI's constant W_i, eq. (18)'s
            T_i). None means the default: the paper's [6, 5, 4, 3, 2, 1] for a
            six-section boom, n…1 for n sections.
        slew_weight: Weight of the slew joint (None: the first boom weight).
        adaptive: Use eq. (18).
        adaptive_joints: Boom joints whose weight follows eq. (18) (None: all);
            the others keep T_i (the paper's §5.2 threshold study).
        state_weights: S_i per boom joint (None: S_i = T_i).
        ramp_steps: Sub-trajectories after switch-on during which S_i applies.
        threshold: Δθ_threshold, rad.
        max_working: Most boom joints working at once (None: all of them).
        initial_working: Boom joints working at the start (None: the
            ``max_working`` most distal ones, or all).
        lock_directions: Each joint moves one way only during the move.
        unit_weights: Weight 1 on every joint (NI).
        threshold_rule: What a working joint does past its threshold:
            ``"decelerate"`` (default, §4.1): it keeps working with S_i > 0 while
            eq. (18) raises its weight, and is switched off once it has all but
            stopped; ``"switch"``: it is switched off at once (Algorithm 2 read
            literally).
        stop_fraction: With ``"decelerate"``, a joint counts as stopped when its
            motion over a sub-trajectory falls below this fraction of its motion
            when it crossed the threshold.
        stall_steps: A working boom joint that its direction bound has held still
            (motion ≤ ``STALLED_MOTION``) for this many consecutive sub-trajectories,
            outside its ramp window, is switched off and replaced like a joint at
            its threshold (None, the default: never; awni-smooth turns it on).
        direction_rule: How directions are chosen: ``"first-step"`` (default, the
            module docstring) or ``"pre-plan"`` (per move, the net motion of each joint
            in an unlocked run of the whole path, :mod:`boomplan.methods.directions`;
            resolved by :func:`boomplan.plan` into ``move_directions``).
        boundary_rule: θ_boundary of eq. (18): ``"direction"`` (default: the limit
            the joint's locked direction moves it towards) or ``"nearest"`` (the
            nearer limit). The default pair is first-step + direction; issue 11's rule
            (:func:`boomplan.paper.readings.recommended`; REPORT.md, "AWNI's direction
            and boundary readings") now picks pre-plan + direction.
        directions: Given directions, +1/−1/0 per joint (q order), locked at the start
            and kept for the whole path (no new move at a corner).
        move_directions: Directions per move, one tuple like ``directions`` for each
            move of the path (split where ``corner_new_move`` starts one), locked at the
            move's start; set by :func:`boomplan.plan` from the ``"pre-plan"`` rule.
        corner_new_move: A polyline vertex turning by more than ``corner_angle``
            starts a new move for the direction rule (module docstring).
        corner_angle: Least turn of the path at a vertex, rad, that starts a new move.
    """

    name: str
    weights: tuple[float, ...] | None = None
    slew_weight: float | None = None
    adaptive: bool = False
    adaptive_joints: tuple[str, ...] | None = None
    state_weights: tuple[float, ...] | None = None
    ramp_steps: int = 3
    threshold: float = DEFAULT_THRESHOLD
    max_working: int | None = None
    initial_working: tuple[str, ...] | None = None
    lock_directions: bool = False
    unit_weights: bool = False
    threshold_rule: str = "decelerate"
    stop_fraction: float = 0.1
    stall_steps: int | None = None
    direction_rule: str = "first-step"
    boundary_rule: str = "direction"
    directions: tuple[int, ...] | None = None
    move_directions: tuple[tuple[int, ...], ...] | None = None
    corner_new_move: bool = True
    corner_angle: float = DEFAULT_CORNER_ANGLE

    def as_dict(self) -> dict:
        out = {k: v for k, v in self.__dict__.items()}
        out["threshold_deg"] = float(np.degrees(out.pop("threshold")))
        out["corner_angle_deg"] = float(np.degrees(out.pop("corner_angle")))
        return out


#: Default settings of each method.
METHODS: dict[str, MethodSettings] = {
    "NI": MethodSettings("NI", unit_weights=True),
    "WNI": MethodSettings("WNI"),
    "AWNI": MethodSettings("AWNI", adaptive=True, max_working=4, lock_directions=True),
}


def method_settings(method: str | MethodSettings, **overrides: object) -> MethodSettings:
    """Settings of ``method`` (a key of :data:`METHODS`, any case) with ``overrides``."""
    if isinstance(method, MethodSettings):
        base = method
    else:
        key = str(method).upper()
        if key not in METHODS:
            raise InvalidInputError(
                f"unknown method {method!r}; choose one of {', '.join(METHODS)}"
            )
        base = METHODS[key]
    unknown = set(overrides) - set(MethodSettings.__dataclass_fields__)
    if unknown:
        raise InvalidInputError(
            f"unknown option(s) for method {base.name}: {', '.join(sorted(unknown))}"
        )
    for key in ("weights", "state_weights"):
        if overrides.get(key) is not None:
            values = finite_array(key, overrides[key])
            if values.ndim != 1:
                raise InvalidInputError(f"{key} must be a sequence of numbers, one per boom joint")
            overrides[key] = tuple(float(v) for v in values)
    if overrides.get("directions") is not None:
        values = finite_array("directions", overrides["directions"])
        overrides["directions"] = tuple(int(v) if v in (-1, 0, 1) else 2 for v in values)
    if overrides.get("move_directions") is not None:
        overrides["move_directions"] = _move_directions(overrides["move_directions"])
    for key in ("adaptive_joints", "initial_working"):
        if key in overrides:
            overrides[key] = names(key, overrides[key])  # type: ignore[arg-type]
    return replace(base, **overrides)  # type: ignore[arg-type]


def _move_directions(value: object) -> tuple[tuple[int, ...], ...]:
    """``move_directions`` as a tuple of per-move tuples (values other than −1/0/+1 kept
    as 2, for the check against the boom)."""
    try:
        moves = [finite_array("move_directions", move) for move in value]  # type: ignore[attr-defined]
    except TypeError:
        raise InvalidInputError("move_directions must be a sequence of direction tuples") from None
    if not moves or any(m.ndim != 1 for m in moves):
        raise InvalidInputError("move_directions must be a non-empty sequence of direction tuples")
    return tuple(tuple(int(v) if v in (-1, 0, 1) else 2 for v in m) for m in moves)


@dataclass
class WorkingState:
    """The switchable part of a policy, copied when alternatives are tried.

    Attributes:
        working: Joints allowed to move (the slew always is), shape (nq,).
        direction: +1, −1, or 0 (free) per joint.
        activated_at: Sub-trajectory at which each joint last started working
            (0: at the start; −1: never).
        retired: Joints switched off for the rest of the move (past threshold).
        crossing_motion: For a joint decelerating past its threshold, its
            motion (rad) over the sub-trajectory in which it crossed; 0 otherwise.
        still_for: Consecutive sub-trajectories a working joint has not moved.
    """

    working: np.ndarray
    direction: np.ndarray
    activated_at: np.ndarray
    retired: np.ndarray
    crossing_motion: np.ndarray
    still_for: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))

    @property
    def decelerating(self) -> np.ndarray:
        """Working joints past their threshold, slowing down."""
        return self.working & (self.crossing_motion > 0.0)

    def copy(self) -> WorkingState:
        return WorkingState(
            self.working.copy(),
            self.direction.copy(),
            self.activated_at.copy(),
            self.retired.copy(),
            self.crossing_motion.copy(),
            self.still_for.copy(),
        )


@dataclass
class _TargetSetup:
    """What stays constant over the Newton iterations of one sub-trajectory."""

    q_start: np.ndarray
    weights: np.ndarray
    limits: list[Limit]
    blocked: list[int] = field(default_factory=list)


class KernelBox(NamedTuple):
    """The weights and the constant parts of the bounds of one sub-trajectory's step problems.

    :meth:`WorkingSetPolicy.build_problem` at pose q (rad) poses
    lb = min(room_lower − q, 0), ub = max(room_upper − q, 0); with ``locked``,
    lb = max(lb, min(q_start − q, 0) + lower_free), ub = min(ub, max(q_start − q, 0)
    + upper_free); with ``held``, lb = max(lb, mask_lower), ub = min(ub, mask_upper).
    """

    weights: np.ndarray
    room_lower: np.ndarray
    room_upper: np.ndarray
    lower_free: np.ndarray
    upper_free: np.ndarray
    mask_lower: np.ndarray
    mask_upper: np.ndarray
    locked: bool
    held: bool


class KernelPolicy(NamedTuple):
    """The constant part of a :class:`WorkingSetPolicy`, for the kernel's runs of
    sub-trajectories (:mod:`boomplan.planning.kernel_run`): what :meth:`~WorkingSetPolicy.
    begin_target` (eq. (18)) and :meth:`~WorkingSetPolicy.end_target` read besides the
    :class:`WorkingState`.

    Attributes:
        T, S: T_i and S_i of eq. (18) per joint (q order).
        adaptive: Joints whose weight follows eq. (18).
        is_boom: Boom joints (not the slew).
        threshold: Δθ_threshold, rad.
        ramp_steps: Sub-trajectories after switch-on during which S_i applies.
        nearest: ``boundary_rule == "nearest"``.
        lock_directions: Free directions lock at the first motion.
        switching: Algorithm 2's switching is on (``max_working`` set).
        stop_fraction: A decelerating joint's stop rule.
    """

    T: np.ndarray
    S: np.ndarray
    adaptive: np.ndarray
    is_boom: np.ndarray
    threshold: float
    ramp_steps: int
    nearest: bool
    lock_directions: bool
    switching: bool
    stop_fraction: float


def _check_switching_settings(boom: BoomModel, settings: MethodSettings) -> None:
    """Refuse a threshold, working-set size or switching option that cannot work on ``boom``."""
    boom_idx = list(boom.boom_indices)
    for flag in ("adaptive", "lock_directions", "unit_weights", "corner_new_move"):
        boolean(flag, getattr(settings, flag))  # "False" must not lock
    if settings.adaptive or settings.max_working is not None:
        ranges = boom.upper[boom_idx] - boom.lower[boom_idx]
        threshold("threshold", settings.threshold, ranges, boom.boom_joint_names)
    else:
        positive_number("threshold", settings.threshold, "rad")
    if settings.max_working is not None:
        integer("max_working", settings.max_working, 1, len(boom_idx))
    integer("ramp_steps", settings.ramp_steps, 0)
    positive_number("corner_angle", settings.corner_angle, "rad")
    if settings.stall_steps is not None:
        integer("stall_steps", settings.stall_steps, 1)
    for key, allowed in (
        ("direction_rule", ("first-step", "pre-plan")),
        ("boundary_rule", ("direction", "nearest")),
    ):
        if getattr(settings, key) not in allowed:
            raise InvalidInputError(
                f"{key} must be {' or '.join(map(repr, allowed))}, got {getattr(settings, key)!r}"
            )
    given = settings.directions
    if given is not None and (len(given) != boom.nq or any(d not in (-1, 0, 1) for d in given)):
        raise InvalidInputError(
            f"directions must be {boom.nq} values of -1, 0 or +1 (one per joint "
            f"{', '.join(boom.joint_names)}), got {given}"
        )
    for move in settings.move_directions or ():
        if len(move) != boom.nq or any(d not in (-1, 0, 1) for d in move):
            raise InvalidInputError(
                f"each move of move_directions must be {boom.nq} values of -1, 0 or +1 "
                f"(one per joint {', '.join(boom.joint_names)}), got {move}"
            )
    if settings.threshold_rule not in ("decelerate", "switch"):
        raise InvalidInputError(
            f"threshold_rule must be 'decelerate' or 'switch', got {settings.threshold_rule!r}"
        )
    stop_fraction = positive_number("stop_fraction", settings.stop_fraction, "")
    if not stop_fraction < 1.0:
        raise InvalidInputError(f"stop_fraction must be below 1, got {stop_fraction}")


class WorkingSetPolicy:
    """NI / WNI / AWNI policy for one boom (see the module docstring).

    Args:
        boom: The boom.
        settings: Method settings (:func:`method_settings`).
    """

    def __init__(self, boom: BoomModel, settings: MethodSettings) -> None:
        self.boom = boom
        self.settings = settings
        nq = boom.nq
        boom_idx = list(boom.boom_indices)
        n_boom = len(boom_idx)
        self.is_boom = np.zeros(nq, dtype=bool)
        self.is_boom[boom_idx] = True
        if settings.unit_weights:
            self.T = np.ones(nq)
        else:
            given = settings.weights if settings.weights is not None else default_weights(n_boom)
            self.T = constant_weights(boom, given, settings.slew_weight)
        T_boom = self.T[boom_idx]
        S_boom = (
            T_boom
            if settings.state_weights is None
            else finite_array("state_weights", settings.state_weights)
        )
        if S_boom.shape != (n_boom,) or np.any(S_boom < 0) or not np.all(np.isfinite(S_boom)):
            raise InvalidInputError(f"state_weights must be {n_boom} non-negative numbers")
        self.S = np.zeros(nq)
        self.S[boom_idx] = S_boom
        self.adaptive = np.zeros(nq, dtype=bool)
        if settings.adaptive:
            adaptive_names = settings.adaptive_joints or boom.boom_joint_names
            for name in adaptive_names:
                index = boom.index(name)
                if not self.is_boom[index]:
                    raise InvalidInputError(f"adaptive joint {name!r} is not a boom joint")
                self.adaptive[index] = True
        _check_switching_settings(boom, settings)
        self.switching = settings.max_working is not None
        self.state = WorkingState(
            working=np.zeros(nq, dtype=bool),
            direction=np.zeros(nq, dtype=np.int8),
            activated_at=np.full(nq, -1),
            retired=np.zeros(nq, dtype=bool),
            crossing_motion=np.zeros(nq),
            still_for=np.zeros(nq, dtype=int),
        )
        self._setup: _TargetSetup | None = None
        self._last_motion = np.zeros(nq)
        self._room = JointRoomLimit(boom.lower, boom.upper)
        # Plain-float copies for the per-sub-trajectory eq. (18) (begin_target).
        self._T_list, self._S_list = self.T.tolist(), self.S.tolist()
        self._lower_list, self._upper_list = boom.lower.tolist(), boom.upper.tolist()
        self._box_cache: dict[tuple[bytes, bytes], tuple[DirectionLimit, WorkingMaskLimit]] = {}
        #: The constant parts of the direction and mask boxes of the sub-trajectory.
        self._fused: tuple[tuple[np.ndarray, np.ndarray], BoxBounds] | None = None
        self._fused_active = (True, True)  # (some joint locked, some joint held)
        #: The state before the alternatives tried at a sub-trajectory (None: none tried).
        self._saved_state: WorkingState | None = None
        #: Moves started so far (the index into ``move_directions`` of the current one).
        self._move = 0

    # ------------------------------------------------------------- queries
    @property
    def working_names(self) -> tuple[str, ...]:
        names = self.boom.joint_names
        return tuple(names[i] for i in np.flatnonzero(self.state.working).tolist())

    @property
    def weights(self) -> np.ndarray:
        """Weights of the current sub-trajectory (all joints)."""
        assert self._setup is not None
        return self._setup.weights

    def _name(self, i: int | np.integer) -> str:
        return self.boom.joint_names[i]

    def _initial_working(self) -> np.ndarray:
        s, boom = self.settings, self.boom
        working = ~self.is_boom.copy()  # the slew, if any
        if s.initial_working is not None:
            chosen = [boom.index(n) for n in s.initial_working]
            for i in chosen:
                if not self.is_boom[i]:
                    raise InvalidInputError(
                        f"initial working joint {self._name(i)!r} is not a boom joint"
                    )
            if s.max_working is not None and len(chosen) > s.max_working:
                raise InvalidInputError(
                    f"{len(chosen)} initial working joints exceed max_working = {s.max_working}"
                )
        elif s.max_working is not None:
            chosen = list(boom.boom_indices)[-s.max_working :]
        else:
            chosen = list(boom.boom_indices)
        working[chosen] = True
        return working

    # ------------------------------------------------------------- directions
    def _preferred_steps(
        self, q: np.ndarray, target: np.ndarray, working: np.ndarray
    ) -> np.ndarray:
        """Weighted least-norm step over ``working`` joints towards ``target`` (no bounds)."""
        tip, J = self.boom.tip_kinematics(q)
        step = np.zeros(self.boom.nq)
        columns = np.flatnonzero(working)
        with contextlib.suppress(np.linalg.LinAlgError):  # singular: no preferred direction
            step[columns] = weighted_least_norm_step(J[:, columns], target - tip, self.T[columns])
        if not np.all(np.isfinite(step)):
            step[:] = 0.0
        return step

    def _past_threshold(self, q: np.ndarray, i: int | np.integer, direction: int) -> bool:
        if direction == 0:
            return False
        th = threshold_towards(
            q[i], self.boom.lower[i], self.boom.upper[i], direction, self.settings.threshold
        )
        return bool(q[i] >= th) if direction > 0 else bool(q[i] <= th)

    def _switch_on(
        self, state: WorkingState, i: int, k: int, q: np.ndarray, target: np.ndarray | None
    ) -> bool:
        """Make joint i work in ``state``; False if it has no room in its direction."""
        state.working[i] = True
        state.activated_at[i] = k
        if self.settings.lock_directions and state.direction[i] == 0 and target is not None:
            step = self._preferred_steps(q, target, state.working)[i]
            state.direction[i] = 0 if abs(step) <= DIRECTION_EPSILON else int(np.sign(step))
        if self.switching and self._past_threshold(q, i, int(state.direction[i])):
            state.working[i] = False
            return False
        return True

    # ------------------------------------------------------------- planner hooks
    def start(self, q0: np.ndarray, first_target: np.ndarray) -> list[Event]:
        """Set the initial working set and directions (Algorithm 1's first lines)."""
        state = self.state
        state.working[:] = self._initial_working()
        state.activated_at[state.working] = 0
        events: list[Event] = []
        if self.switching:
            for i in np.flatnonzero(state.working & self.is_boom):
                events.append(Event(0, EventKind.SWITCH_ON, self._name(i), "initial working set"))
        given = self.settings.directions or (self.settings.move_directions or (None,))[0]
        if self.settings.lock_directions and given is not None:
            state.direction[:] = np.asarray(given, dtype=np.int8)
            events.extend(self._lock_event(0, i) for i in np.flatnonzero(state.direction))
        elif self.settings.lock_directions:
            steps = self._preferred_steps(q0, first_target, state.working)
            for i in np.flatnonzero(state.working):
                if abs(steps[i]) > DIRECTION_EPSILON:
                    state.direction[i] = int(np.sign(steps[i]))
                    events.append(self._lock_event(0, i))
        return events

    def acts_at_corner(self, turn: float) -> bool:
        """Whether :meth:`new_move` starts a new move at a vertex where the path turns by
        ``turn`` rad; at any other vertex it does nothing (and a kernel run plans on
        through it as through any point of a segment)."""
        s = self.settings
        return bool(
            s.lock_directions
            and s.corner_new_move
            and s.directions is None
            and turn > s.corner_angle
        )

    def new_move(self, k: int, q: np.ndarray, next_target: np.ndarray, turn: float) -> list[Event]:
        """After sub-trajectory k, at a vertex where the path turns by ``turn`` rad: start
        a new move for the direction rule (``corner_new_move``, module docstring)."""
        s, state = self.settings, self.state
        if not self.acts_at_corner(turn):
            return []
        before = state.direction.copy()
        state.direction[:] = 0
        state.retired[:] = False  # retired in the old direction; may work in the new one
        state.still_for[:] = 0
        events = [
            Event(
                k, EventKind.DIRECTION_LOCK, None,
                f"new move: the path turns {np.degrees(turn):.1f} deg at this corner "
                f"(> {np.degrees(s.corner_angle):.4g} deg); directions unlocked",
            )
        ]  # fmt: skip
        self._move += 1
        given = s.move_directions
        if given is not None:  # the pre-plan's directions of this move, for every joint
            if self._move < len(given):
                state.direction[:] = np.asarray(given[self._move], dtype=np.int8)
            locking = np.flatnonzero(state.direction | before)
        else:  # from the weighted step of the working joints towards the next target
            steps = self._preferred_steps(q, next_target, state.working)
            moving = np.abs(steps) > DIRECTION_EPSILON
            state.direction[moving & state.working] = np.sign(steps[moving & state.working])
            locking = np.flatnonzero(state.working)
        for i in locking:
            if state.direction[i] != before[i]:
                state.crossing_motion[i] = 0.0  # heading away from the limit it slowed for
            if state.direction[i] == 0:
                continue  # locked to its first motion (end_target)
            event = self._lock_event(k, i)
            if state.direction[i] == -before[i]:
                event = replace(event, detail=f"reverses at the corner: {event.detail}")
            events.append(event)
        return events

    def direction_conflicts(self, q: np.ndarray, target: np.ndarray) -> list[tuple[int, int]]:
        """(joint, sign) of each locked working joint that the weighted least-norm step
        over the working joints (the sub-trajectory's eq. (18) weights, no bounds) towards
        ``target`` would move against its locked direction; [] with directions unlocked."""
        state = self.state
        if not self.settings.lock_directions:
            return []
        weights = self._setup.weights if self._setup is not None else self.T
        tip, J = self.boom.tip_kinematics(q)
        columns = np.flatnonzero(state.working)
        step = np.zeros(self.boom.nq)
        with contextlib.suppress(np.linalg.LinAlgError, ValueError):
            w = np.where(np.isfinite(weights[columns]), weights[columns], 1e12)  # on a boundary
            step[columns] = weighted_least_norm_step(J[:, columns], target - tip, w)
        return [
            (int(i), int(np.sign(step[i])))
            for i in columns
            if state.direction[i] != 0 and step[i] * state.direction[i] < -DIRECTION_EPSILON
        ]

    def idle_joints(self) -> list[int]:
        """Boom joints that could still be switched in (not working, not retired)."""
        return self._alternates(self.state)

    def _lock_event(self, k: int, i: int | np.integer) -> Event:
        sign = "increasing" if self.state.direction[i] > 0 else "decreasing"
        return Event(k, EventKind.DIRECTION_LOCK, self._name(i), f"moves {sign} only")

    def begin_target(self, k: int, q: np.ndarray) -> None:
        """Weights (eq. (18) from θ_original = q) and masks for sub-trajectory k.

        Computed once per sub-trajectory, in plain floats over the adaptive joints
        (:func:`~boomplan.weights.adaptive.adaptive_weight`, the same arithmetic as
        the vectorised eq. (18)), so that the Newton iterations only read them.
        """
        state, s = self.state, self.settings
        weights = self.T.copy()
        blocked: list[int] = []
        adaptive = np.flatnonzero(self.adaptive & state.working).tolist()
        if adaptive:
            T, S, lower, upper = self._T_list, self._S_list, self._lower_list, self._upper_list
            angles, activated = q.tolist(), state.activated_at.tolist()
            direction, crossing = state.direction.tolist(), state.crossing_motion.tolist()
            if s.boundary_rule == "nearest":  # eq. (18) read with the nearer limit
                direction = [0] * len(direction)
            for i in adaptive:
                # S_i while accelerating (ramp) or decelerating (past the threshold).
                active = k - activated[i] <= s.ramp_steps or crossing[i] > 0.0
                w = adaptive_weight(
                    T[i], S[i] if active else 0.0, angles[i], lower[i], upper[i],
                    direction[i], s.threshold,
                )  # fmt: skip
                if math.isfinite(w):
                    weights[i] = w
                else:
                    blocked.append(i)  # on its boundary: cannot move on
        fixed = ~state.working
        if blocked:
            fixed[blocked] = True
        direction_limit, mask = self._box_limits(state.direction, fixed)
        self._setup = _TargetSetup(
            q_start=q.copy(),
            weights=weights,
            limits=[self._room, direction_limit, mask],
            blocked=blocked,
        )
        # The three boxes' constant parts, read by build_problem's fused intersection.
        self._fused = (direction_limit.free_bounds, mask.bounds(q, q))
        self._fused_active = (bool(state.direction.any()), bool(fixed.any()))

    def _box_limits(
        self, direction: np.ndarray, fixed: np.ndarray
    ) -> tuple[DirectionLimit, WorkingMaskLimit]:
        """The direction and mask limits for these directions and held joints.

        They change only when a joint switches or locks, so they are kept by value
        (the limits copy what they are given) instead of being rebuilt per sub-trajectory.
        """
        key = (direction.tobytes(), fixed.tobytes())
        limits = self._box_cache.get(key)
        if limits is None:
            if len(self._box_cache) >= 64:
                self._box_cache.clear()
            limits = self._box_cache[key] = (DirectionLimit(direction), WorkingMaskLimit(fixed))
        return limits

    def build_problem(self, q: np.ndarray, jacobian: np.ndarray, error: np.ndarray) -> StepProblem:
        """The step problem at one Newton iteration: limit room, directions, mask.

        The limits (:mod:`boomplan.limits`) are those set by :meth:`begin_target`;
        the direction bound applies to the net motion of the sub-trajectory. Their
        intersection is computed in two fresh arrays with in-place operations, in
        the order and with the operations of :func:`~boomplan.limits.compose_bounds`
        (so the bounds are bitwise the same), without its temporaries.
        """
        setup, fused = self._setup, self._fused
        assert setup is not None and fused is not None, "begin_target() must be called first"
        (lower_free, upper_free), (mask_lower, mask_upper) = fused
        room = self._room
        lower = np.subtract(room.lower, q)  # JointRoomLimit
        np.minimum(lower, 0.0, out=lower)
        upper = np.subtract(room.upper, q)
        np.maximum(upper, 0.0, out=upper)
        locked, held = self._fused_active
        # A box that bounds nothing (no joint locked, none held) is ±inf throughout, and
        # max(x, −inf) = x: skipping it gives the same bounds.
        if locked:
            back = np.subtract(setup.q_start, q)  # DirectionLimit
            part = np.minimum(back, 0.0)
            part += lower_free
            np.maximum(lower, part, out=lower)
            np.maximum(back, 0.0, out=back)
            back += upper_free
            np.minimum(upper, back, out=upper)
        if held:
            np.maximum(lower, mask_lower, out=lower)  # WorkingMaskLimit
            np.minimum(upper, mask_upper, out=upper)
        return StepProblem(jacobian, error, setup.weights, lower, upper)

    def kernel_box(self) -> KernelBox | None:
        """What :meth:`build_problem` poses at this sub-trajectory, for the compiled kernel.

        The kernel (:mod:`boomplan.planning.kernel`) computes the same bounds from
        these with the same operations. None when a subclass poses its problems otherwise.
        """
        if type(self).build_problem is not _BUILD_PROBLEM or "build_problem" in vars(self):
            return None  # overridden by a subclass, patched on the class or on this policy
        return self._kernel_box_parts()

    def _kernel_box_parts(self) -> KernelBox | None:
        """:meth:`kernel_box`'s answer whoever poses the problems (a subclass that adds to
        this box, :meth:`boomplan.methods.smooth.SmoothPolicy.kernel_smooth`), or None."""
        setup, fused = self._setup, self._fused
        if setup is None or fused is None or setup.weights.ndim != 1:
            return None
        (lower_free, upper_free), (mask_lower, mask_upper) = fused
        locked, held = self._fused_active
        room = self._room
        return KernelBox(
            setup.weights, room.lower, room.upper, lower_free, upper_free,
            mask_lower, mask_upper, locked, held,
        )  # fmt: skip

    def kernel_policy(self) -> KernelPolicy | None:
        """The policy's constants for the kernel's runs of sub-trajectories, or None where a
        run could not reproduce it (a subclass or a patched hook, the stall rule).

        A run (:mod:`boomplan.planning.kernel_run`) does in C++ what :meth:`begin_target`
        does, and plans on while :meth:`end_target` would only record the motion
        (:meth:`quiet_end_target`); it hands every other sub-trajectory back.
        """
        s = self.settings
        if s.stall_steps is not None or any(
            getattr(type(self), name) is not original or name in vars(self)
            for name, original in _RUN_HOOKS.items()
        ):  # a hook overridden by a subclass, patched on the class or wrapped on the policy
            return None
        return self._kernel_constants()

    def _kernel_constants(self) -> KernelPolicy:
        """:meth:`kernel_policy`'s constants without its guards (a subclass's own runs,
        :meth:`boomplan.methods.smooth.SmoothPolicy.kernel_smooth_run`, guard their hooks)."""
        s = self.settings
        return KernelPolicy(
            self.T, self.S, self.adaptive, self.is_boom, float(s.threshold), int(s.ramp_steps),
            s.boundary_rule == "nearest", bool(s.lock_directions), self.switching,
            float(s.stop_fraction),
        )  # fmt: skip

    def quiet_end_target(self, q_before: np.ndarray, q_after: np.ndarray) -> None:
        """What :meth:`end_target` does after a sub-trajectory the kernel found quiet
        (no direction to lock, no switching): it records the motion, rad."""
        self._last_motion = np.abs(q_after - q_before)

    def end_target(
        self, k: int, q_before: np.ndarray, q_after: np.ndarray, next_target: np.ndarray | None
    ) -> list[Event]:
        """Lock free directions and apply Algorithm 2's switching after sub-trajectory k."""
        state = self.state
        events: list[Event] = []
        motion = q_after - q_before
        self._last_motion = np.abs(motion)
        if self.settings.lock_directions:
            free = (state.direction == 0) & (np.abs(motion) > LOCK_EPSILON)
            for i in np.flatnonzero(free):
                state.direction[i] = int(np.sign(motion[i]))
                events.append(self._lock_event(k, i))
        if not self.switching:
            return events
        for i in np.flatnonzero(state.working & self.is_boom):
            # Unlocked directions (lock_directions=False): the threshold is the one the
            # joint is moving towards, so that switching still works.
            direction = int(state.direction[i]) or int(np.sign(motion[i]))
            if state.crossing_motion[i] > 0.0:
                stopped = self._stopped(i, motion[i], state.crossing_motion[i])
                # Within ON_BOUNDARY, not exactly on it: a 1e-19 rad rounding of q must
                # not decide a switch-off (the kernel's quiet_end tests the same).
                on_limit = (
                    min(q_after[i] - self.boom.lower[i], self.boom.upper[i] - q_after[i])
                    <= ON_BOUNDARY
                )
                if not (stopped or on_limit):
                    continue
                reason = (
                    f"stopped at {np.degrees(q_after[i]):.2f} deg after decelerating past "
                    "its threshold"
                )
            elif not self._past_threshold(q_after, i, direction):
                if not self._stalled(k, i, motion[i]):
                    continue
                reason = f"stalled for {self.settings.stall_steps} sub-trajectories"
            elif self.settings.threshold_rule == "decelerate" and abs(motion[i]) > LOCK_EPSILON:
                state.crossing_motion[i] = abs(motion[i])
                events.append(
                    Event(
                        k,
                        EventKind.THRESHOLD,
                        self._name(i),
                        f"past its threshold at {np.degrees(q_after[i]):.2f} deg: decelerating",
                    )
                )
                continue
            else:
                reason = f"past its threshold at {np.degrees(q_after[i]):.2f} deg"
            state = self.state
            state.working[i] = False
            state.retired[i] = True
            state.crossing_motion[i] = 0.0
            events.append(Event(k, EventKind.SWITCH_OFF, self._name(i), reason))
            for j in self._alternates(state):
                trial = state.copy()
                if self._switch_on(trial, j, k, q_after, next_target):
                    self.state = trial
                    events.append(
                        Event(k, EventKind.SWITCH_ON, self._name(j), f"replaces {self._name(i)}")
                    )
                    if self.settings.lock_directions and trial.direction[j] != 0:
                        events.append(self._lock_event(k, j))
                    break
        return events

    def _stopped(self, i: int | np.integer, motion: float, crossing_motion: float) -> bool:
        """A decelerating joint has all but stopped (``stop_fraction`` of its crossing motion)."""
        return abs(motion) <= self.settings.stop_fraction * crossing_motion

    def _stalled(self, k: int, i: int | np.integer, motion: float) -> bool:
        """The stall rule (``stall_steps``): joint i held still k sub-trajectories in a row."""
        state, steps = self.state, self.settings.stall_steps
        if steps is None:
            return False
        ramping = k - state.activated_at[i] <= self.settings.ramp_steps
        if abs(motion) > STALLED_MOTION or ramping:
            state.still_for[i] = 0
            return False
        state.still_for[i] += 1
        return bool(state.still_for[i] >= steps)

    def _alternates(self, state: WorkingState) -> list[int]:
        """Non-working boom joints that may still work, most distal first."""
        candidates = self.is_boom & ~state.working & ~state.retired
        return [int(i) for i in np.flatnonzero(candidates)[::-1]]

    def try_alternative(self, alternative: Alternative) -> None:
        """Work with ``alternative``'s working set (the one before is kept to go back to)."""
        if self._saved_state is None:
            self._saved_state = self.state
        self.state = alternative.state

    def keep_alternative(self) -> None:
        """Keep the alternative tried last: it reached the target."""
        self._saved_state = None

    def drop_alternatives(self) -> None:
        """Go back to the working set before the alternatives were tried."""
        if self._saved_state is not None:
            self.state = self._saved_state
            self._saved_state = None

    def alternatives(self, k: int, q: np.ndarray, target: np.ndarray) -> Iterator[Alternative]:
        """Other working sets to try when sub-trajectory k cannot be reached.

        Yields them in order of preference; the planner keeps the first with
        which the target is reached (:meth:`try_alternative`, :meth:`keep_alternative`).
        """
        if not self.switching:
            return
        base = self.state
        working_boom = [int(i) for i in np.flatnonzero(base.working & self.is_boom)]
        alternates = self._alternates(base)
        if len(working_boom) < self.settings.max_working:  # type: ignore[operator]
            for j in alternates:
                trial = base.copy()
                if self._switch_on(trial, j, k, q, target):
                    events = self._change_events(k, trial, j, None)
                    yield Alternative(f"add {self._name(j)}", tuple(events), trial)
        # Drop first a joint already slowing down past its threshold, then a stalled one,
        # then the most proximal.
        drop_order = sorted(
            working_boom,
            key=lambda i: (not base.decelerating[i], self._last_motion[i] > STALLED_MOTION, i),
        )
        for j in alternates:
            for d in drop_order:
                trial = base.copy()
                trial.working[d] = False
                if trial.crossing_motion[d] > 0.0:  # past its threshold: done for this move
                    trial.retired[d] = True
                    trial.crossing_motion[d] = 0.0
                if self._switch_on(trial, j, k, q, target):
                    events = self._change_events(k, trial, j, d)
                    yield Alternative(
                        f"swap {self._name(d)} for {self._name(j)}", tuple(events), trial
                    )

    def _change_events(self, k: int, state: WorkingState, on: int, off: int | None) -> list[Event]:
        events = []
        if off is not None:
            events.append(
                Event(k, EventKind.SWITCH_OFF, self._name(off), f"swapped out for {self._name(on)}")
            )
        detail = "added" if off is None else f"replaces {self._name(off)}"
        events.append(Event(k, EventKind.SWITCH_ON, self._name(on), detail))
        if self.settings.lock_directions and state.direction[on] != 0:
            sign = "increasing" if state.direction[on] > 0 else "decreasing"
            events.append(Event(k, EventKind.DIRECTION_LOCK, self._name(on), f"moves {sign} only"))
        return events


#: The build_problem the compiled kernel reproduces (kernel_box answers None for any other).
_BUILD_PROBLEM = WorkingSetPolicy.build_problem

#: The hooks a kernel run reproduces (kernel_policy answers None if any is overridden).
_RUN_HOOKS = {
    name: getattr(WorkingSetPolicy, name)
    for name in (
        "begin_target", "build_problem", "end_target", "kernel_box", "_past_threshold",
        "_stopped", "_stalled", "quiet_end_target", "new_move", "acts_at_corner",
    )
}  # fmt: skip
