"""One-lever tip control: a tip-velocity command in, the next joint motion out, every cycle.

:class:`TipController` is the streaming form of the planner step: at each
control cycle (``rate_hz``, 100 Hz by default) it turns the operator's tip
velocity command into joint velocities by one small QP (:mod:`boomplan.control.qp`,
DAQP called directly, warm-started) under

* the joint position limits (a viable speed bound, :func:`~boomplan.control.limits.viable_speed`),
  speed limits and acceleration limits |q̇ − q̇_prev| ≤ a_max dt, as bounds on q̇;
* AWNI's rules (Liu et al. 2023, §4; :mod:`boomplan.control.working`): at most
  four boom sections working, eq. (18) weights, switching, no reversal within a move;
* the hydraulic budget Σ c_i |q̇_i| ≤ Q_pump (:mod:`boomplan.control.budget`);
* obstacle rows in velocity-damper form (Faverjon & Tournassoud 1987):
  n·J_p q̇ ≥ −ξ (d − d_safe)/dt for every section–obstacle pair near the
  clearance, with coal's distances (:mod:`boomplan.control.rows`: the field's rows on
  this cycle's kinematics, coal called only for pairs that can be within the band);
* a slow-down near singularities and an optional tip-speed cap (:mod:`boomplan.control.caps`).

The tip velocity is a task with a scale: J q̇ = s·u with s ∈ [0, 1] as large as
the constraints allow, so a command that cannot be met is met as far as the
limits allow, in its direction, never by leaving them. u, the *target*, is the
command's component along the move's line (a deadband on direction): a move
keeps one line, fixed at its start, while the command stays within
``direction_tolerance`` of it, so a hand's tremor across the line is not
followed and cannot start a new move; it is followed along the line (speed).
A stop, or a command turned by more than ``direction_tolerance``, brakes the
boom to rest along the line it was moving on (J q̇ = s·v_last with s as small
as the limits allow) and then starts a new move. Only where the limits allow
no velocity on the line at all does the slack form of the QP take the tip
velocity nearest to it (status ``accel_limited``).

Units: SI and radians; the command in m/s, world frame (z up).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum, StrEnum
from typing import Any

import numpy as np
import pinocchio as pin

from boomplan.control import kernel as compiled
from boomplan.control.budget import DEFAULT_PUMP_FLOW, default_cylinder_flows
from boomplan.control.caps import ASME_B30_27, SingularitySlowdown, TipSpeedCap, condition_number
from boomplan.control.limits import joint_rate_limits, viable_speed
from boomplan.control.qp import CycleQP
from boomplan.control.rows import DamperRows
from boomplan.control.working import MoveRules
from boomplan.errors import InvalidInputError
from boomplan.model.boom import BoomModel
from boomplan.obstacles import DEFAULT_CLEARANCE, ClearanceField, Obstacle

__all__ = ["ControlStatus", "ControlStep", "TipController"]

#: Default Δθ_threshold of eq. (18), rad (the paper recommends 4°–6°).
DEFAULT_THRESHOLD = math.radians(5.0)

#: A command turned by more than this from the move's direction starts a new move, rad.
DEFAULT_DIRECTION_TOLERANCE = math.radians(5.0)

#: Commands slower than this count as "stop", m/s.
DEFAULT_DEADBAND = 1e-3

#: AWNI's default cap on the boom sections working at once (the paper's four); a boom
#: with fewer sections lets all of them work (the planner's default, methods/registry.py).
DEFAULT_MAX_WORKING = 4


class _DefaultCap:
    """``max_working`` left at its default: :data:`DEFAULT_MAX_WORKING`, or all the sections."""

    def __repr__(self) -> str:
        return f"min({DEFAULT_MAX_WORKING}, sections)"


_DEFAULT_CAP = _DefaultCap()

#: ξ of the velocity damper is dt / this (s): the approach to d_safe slows with this time constant.
DEFAULT_DAMPER_TIME = 1.0

#: Distance beyond d_safe within which a section–obstacle pair gets a row, m.
OBSTACLE_BAND = 2.0

#: How fast a cap (tip speed, singularity) may take the commanded speed down, m/s².
DEFAULT_CAP_DECELERATION = 0.5

#: The default singularity slow-down (condition numbers 20 → 60).
DEFAULT_SINGULARITY = SingularitySlowdown()

#: Relative tolerance for "a bound is active" in the slow-down reasons.
_ACTIVE = 1e-7

#: Largest part of the command, relative to its size, that may go unmet in a cycle
#: reported as TRACKING (issue 15's 1 %); the move line's deadband can leave more.
TRACKING_TOLERANCE = 0.01

#: Largest command accepted, m/s: far beyond any boom, small enough that its square
#: stays finite.
MAX_COMMAND = 1e6


class ControlStatus(StrEnum):
    """What a control cycle did."""

    IDLE = "idle"  #: no command, the boom at rest
    TRACKING = "tracking"  #: the command met in full (s = 1, within TRACKING_TOLERANCE)
    LIMITED = "limited"  #: met in its direction at s < 1; ``reason`` says why
    BRAKING = "braking"  #: stopping along the last line, before a new move or at rest
    ACCEL_LIMITED = "accel_limited"  #: no velocity on the line within the acceleration limits
    LIMIT_CONFLICT = "limit_conflict"  #: obstacle rows needed more than a_max (relaxed)
    HELD = "held"  #: no velocity satisfies the rows within the limits: braking at a_max


@dataclass(frozen=True, slots=True)
class ControlStep:
    """One control cycle's result.

    Attributes:
        time: Time at the end of the cycle, s.
        q: Joint angles at the end of the cycle, rad.
        velocity: Joint velocities over the cycle, rad/s.
        acceleration: (velocity − previous velocity) / dt, rad/s².
        tip_velocity: The tip velocity achieved, J(q) q̇ at the cycle's start, m/s.
        command: The command of this cycle, m/s.
        target: The tip velocity aimed at, m/s: the command's component along the
            move's direction while moving (0 otherwise).
        scale: s of J q̇ = s·v (moving), or of the braking line.
        working: Joints free to move in this move, in ``q`` order.
        status: :class:`ControlStatus`.
        reason: Why the command was not met in full ('' if it was).
        move: Number of the current move (0 before the first).
        flow: Σ c_i |q̇_i|, m³/s.
        events: Move starts, threshold crossings, switches of this cycle.
    """

    time: float
    q: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    tip_velocity: np.ndarray
    command: np.ndarray
    target: np.ndarray
    scale: float
    working: tuple[str, ...]
    status: ControlStatus
    reason: str
    move: int
    flow: float
    events: tuple[str, ...]


#: Which bound holds a joint (the codes of TipController._reason_codes 1-4), in words.
_BOUND_WORDS = (
    "",
    "at its speed limit",
    "at its acceleration limit",
    "held by its direction",
    "braking for its position limit",
)

#: The compiled step's status codes (boomplan.control.kernel: IDLE … BRAKING).
_KERNEL_STATUS = (
    ControlStatus.IDLE,
    ControlStatus.TRACKING,
    ControlStatus.TRACKING,  # DEADBAND: _deadband_verdict decides
    ControlStatus.BRAKING,
    ControlStatus.LIMITED,
)


class _Phase(Enum):
    IDLE = 0
    MOVING = 1
    BRAKING = 2


def _number(what: str, value: Any, low: float = 0.0, strict: bool = True) -> float:
    ok = isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
    if not ok or (value <= low if strict else value < low):
        sign = ">" if strict else "≥"
        raise InvalidInputError(f"{what} must be a finite number {sign} {low:g}, got {value!r}")
    return float(value)


class TipController:
    """Streaming tip-velocity control of a boom (see the module docstring).

    Args:
        boom: The boom (only read; one controller per control loop).
        q0: Start configuration, rad; the boom is at rest there.
        method: ``"awni"`` (eq. (18) weights, switching, ``max_working``), ``"wni"``
            (constant weights [6, 5, 4, 3, 2, 1]) or ``"ni"`` (unit weights); all
            lock each joint's direction for a move.
        rate_hz: Control rate, Hz.
        v_max, a_max: Joint speed (rad/s) and acceleration (rad/s²) limits, one value
            or one per joint (see :func:`~boomplan.control.limits.joint_rate_limits`).
        obstacles: :class:`~boomplan.obstacles.Obstacle` instances, world frame.
        clearance: Smallest section–obstacle distance, m.
        pump_flow: Q_pump, m³/s (None: :data:`~boomplan.control.budget.DEFAULT_PUMP_FLOW`,
            200 L/min; ``math.inf``: no budget).
        cylinder_flows: c_i, m³/rad per joint (None: the stated default sizing).
        max_working: Most boom sections working at once (AWNI; None: all; default
            :data:`DEFAULT_MAX_WORKING`, or all the boom's sections if it has fewer; an
            explicit value above the number of sections is refused).
        tip_speed_cap: None (no cap), ``"asme"`` or a :class:`TipSpeedCap`.
        threshold: Δθ_threshold of eq. (18), rad.
        direction_tolerance: Largest turn of the command within one move, rad.
        deadband: Commands below this speed are a stop, m/s.
        damper_gain: ξ of the obstacle rows (None: dt / 1 s).
        singularity: Condition-number slow-down (None: off).
        cap_deceleration: How fast caps may lower the commanded speed, m/s².
        ramp_time: S_i of eq. (18) applies this long after a switch-on, s.
        max_obstacle_rows: Damper rows per cycle (the closest pairs).
    """

    def __init__(
        self,
        boom: BoomModel,
        q0: np.ndarray,
        *,
        method: str = "awni",
        rate_hz: float = 100.0,
        v_max: Any = None,
        a_max: Any = None,
        obstacles: tuple[Obstacle, ...] | list[Obstacle] = (),
        clearance: float = DEFAULT_CLEARANCE,
        pump_flow: float | None = None,
        cylinder_flows: Any = None,
        max_working: int | _DefaultCap | None = _DEFAULT_CAP,
        tip_speed_cap: TipSpeedCap | str | None = None,
        threshold: float = DEFAULT_THRESHOLD,
        direction_tolerance: float = DEFAULT_DIRECTION_TOLERANCE,
        deadband: float = DEFAULT_DEADBAND,
        damper_gain: float | None = None,
        singularity: SingularitySlowdown | None = DEFAULT_SINGULARITY,
        cap_deceleration: float = DEFAULT_CAP_DECELERATION,
        ramp_time: float = 0.3,
        max_obstacle_rows: int = 8,
    ) -> None:
        if not isinstance(boom, BoomModel):
            raise InvalidInputError(f"boom must be a BoomModel, got {type(boom).__name__}")
        self.boom = boom
        self._q = boom.check_configuration(q0, "q0")
        self.dt = 1.0 / _number("rate_hz", rate_hz)
        self.v_max, self.a_max = joint_rate_limits(boom, v_max, a_max)
        self._a_dt = self.a_max * self.dt
        self._setup_rules(method, max_working, threshold, ramp_time)
        self._setup_budget(pump_flow, cylinder_flows)
        self._setup_caps(tip_speed_cap, singularity, cap_deceleration)
        self.direction_tolerance = _number("direction_tolerance", direction_tolerance)
        if self.direction_tolerance >= math.pi / 2:
            raise InvalidInputError("direction_tolerance must be below π/2 rad")
        self._cos_tolerance = math.cos(self.direction_tolerance)
        self.deadband = _number("deadband", deadband, strict=False)
        self._setup_obstacles(obstacles, clearance, damper_gain, max_obstacle_rows)
        self._qp = CycleQP(boom.nq, self._m_rows)
        self._setup_state()
        # The compiled step (boomplan.control.kernel), None where it does not apply.
        self._compiled = compiled.new_compiled_step(self, TRACKING_TOLERANCE, _ACTIVE)
        self._last_compiled = False
        self._python_cycles = 0

    # ------------------------------------------------------------------ set-up
    def _setup_rules(
        self, method: str, max_working: int | _DefaultCap | None, threshold: float, ramp: float
    ) -> None:
        key = str(method).lower()
        if key not in ("awni", "wni", "ni"):
            raise InvalidInputError(f"unknown method {method!r}; choose awni, wni or ni")
        n_boom = len(self.boom.boom_indices)
        if isinstance(max_working, _DefaultCap):
            max_working = min(DEFAULT_MAX_WORKING, n_boom)
        if key != "awni":
            max_working = None
        if max_working is not None and (
            isinstance(max_working, bool)
            or not isinstance(max_working, int)
            or not 1 <= max_working <= n_boom
        ):
            raise InvalidInputError(
                f"max_working must be an integer 1…{n_boom} or None, got {max_working!r}"
            )
        threshold = _number("threshold (rad)", threshold)
        ranges = (self.boom.upper - self.boom.lower)[list(self.boom.boom_indices)]
        if 2.0 * threshold >= ranges.min():
            raise InvalidInputError(
                f"threshold {math.degrees(threshold):.4g} deg must be below half of "
                "every boom joint's range"
            )
        self.method = key
        self.rules = MoveRules(
            self.boom,
            key == "awni",
            max_working,
            threshold,
            _number("ramp_time", ramp, strict=False),
            unit_weights=key == "ni",
        )

    def _setup_budget(self, pump_flow: float | None, cylinder_flows: Any) -> None:
        if pump_flow is None:
            pump_flow = DEFAULT_PUMP_FLOW
        if pump_flow != math.inf:
            pump_flow = _number("pump_flow (m³/s)", pump_flow)
        self.pump_flow = float(pump_flow)
        if cylinder_flows is None:
            self.cylinder_flows = default_cylinder_flows(self.boom, self.a_max)
        else:
            values = np.broadcast_to(
                np.asarray(cylinder_flows, dtype=float), (self.boom.nq,)
            ).copy()
            for name, c in zip(self.boom.joint_names, values, strict=True):
                _number(f"cylinder flow of joint {name} (m³/rad)", float(c), strict=False)
            self.cylinder_flows = values

    def _setup_caps(
        self, cap: TipSpeedCap | str | None, singularity: Any, deceleration: float
    ) -> None:
        if isinstance(cap, str):
            if cap.lower() not in ("asme", "asme-b30.27"):
                raise InvalidInputError(
                    f"tip_speed_cap must be None, 'asme' or a TipSpeedCap, got {cap!r}"
                )
            cap = ASME_B30_27
        if cap is not None and not isinstance(cap, TipSpeedCap):
            raise InvalidInputError(
                f"tip_speed_cap must be None, 'asme' or a TipSpeedCap, got {cap!r}"
            )
        if singularity is not None and not isinstance(singularity, SingularitySlowdown):
            raise InvalidInputError("singularity must be a SingularitySlowdown or None")
        self.tip_speed_cap = cap
        self.singularity = singularity
        self.cap_deceleration = _number("cap_deceleration (m/s²)", deceleration)

    def _setup_obstacles(
        self, obstacles: Any, clearance: float, gain: float | None, rows: int
    ) -> None:
        obstacles = tuple(obstacles) if isinstance(obstacles, list) else obstacles
        self.field = (
            ClearanceField(self.boom, obstacles, clearance, band=OBSTACLE_BAND)
            if obstacles
            else None
        )
        if self.field is not None:
            self.field.check_start(self._q)
        self.damper_gain = (
            self.dt / DEFAULT_DAMPER_TIME if gain is None else _number("damper_gain", gain)
        )
        if self.damper_gain > 1.0:
            raise InvalidInputError(f"damper_gain must be in (0, 1], got {gain!r}")
        if isinstance(rows, bool) or not isinstance(rows, int) or rows < 1:
            raise InvalidInputError(f"max_obstacle_rows must be a positive integer, got {rows!r}")
        self._m_rows = rows if self.field is not None else 0
        self._row_scale = self.damper_gain / self.dt
        self._damper = (
            DamperRows(self.boom, self.field, self._m_rows) if self.field is not None else None
        )

    def _setup_state(self) -> None:
        n, boom = self.boom.nq, self.boom
        self._model = boom.pinocchio_model
        self._data = self._model.createData()  # this controller's own
        self._tip_id = self._model.getFrameId(boom.tip_frame)
        self._J = np.zeros((3, n))
        self._Jw = np.zeros((3, n))
        self._gram = np.zeros((3, 3))
        self._qd = np.zeros(n)
        self._lo, self._hi = np.empty(n), np.empty(n)
        self._room, self._viable = np.empty(2 * n), np.empty(2 * n)
        self._a_dt2 = np.concatenate((self._a_dt, self._a_dt))
        self._minus_v_max = -self.v_max
        self._rules_version = -1
        self._held = np.ones(n, dtype=bool)
        self._any_held = True
        self._pending = np.zeros(n, dtype=bool)
        self._any_pending = False
        self._wake = False
        self._masks: dict[bool, tuple] = {}
        self._loaded: tuple[int, float, bool] | None = None
        self._budget_row = np.zeros(n)
        self._c_held = np.zeros(n)
        self._c_pending = np.zeros(n)
        # Farther than this from a limit, a joint braking from v_max at a_max stops
        # before it (the viable bound exceeds v_max), rad.
        stop = self.v_max + np.zeros(n)
        travel = np.zeros(n)
        while np.any(stop > 0.0):
            travel += np.maximum(stop, 0.0) * self.dt
            stop -= self._a_dt
        self._free_lo = boom.lower + travel * (1.0 + 1e-9)
        self._free_hi = boom.upper - travel * (1.0 + 1e-9)
        self._v_achieved = np.zeros(3)
        self._brake = np.zeros(3)
        self._move_dir = np.zeros(3)
        self._target = np.zeros(3)
        self._phase = _Phase.IDLE
        self._move = 0
        self._t = 0.0
        self._s = 0.0
        self._kappa = 0.0
        self._rows: tuple[np.ndarray, np.ndarray, list] = (np.empty((0, n)), np.empty(0), [])

    # ------------------------------------------------------------------ state
    @property
    def q(self) -> np.ndarray:
        """Current joint angles, rad (a copy)."""
        return self._q.copy()

    @property
    def velocity(self) -> np.ndarray:
        """Joint velocities of the last cycle, rad/s (a copy)."""
        return self._qd.copy()

    @property
    def time(self) -> float:
        """Time since the start, s."""
        return self._t

    # ------------------------------------------------------------------ cycle
    def step(self, tip_velocity: Any) -> ControlStep:
        """One control cycle: the joint motion for the command ``tip_velocity`` (m/s, world).

        The QP data live in buffers set up once (only numpy's small temporaries
        and the result are allocated).

        Raises:
            InvalidInputError: the command is not three finite numbers of at most
                MAX_COMMAND m/s.
        """
        v = np.array(tip_velocity, dtype=float)
        # Bounded, not only finite: a huge finite command would overflow v @ v.
        if v.shape != (3,) or not math.hypot(v[0], v[1], v[2]) <= MAX_COMMAND:
            raise InvalidInputError(
                f"tip_velocity must be 3 finite numbers in m/s (speed ≤ {MAX_COMMAND:g}), "
                f"got {tip_velocity!r}"
            )
        if self._compiled is not None:
            done = self._compiled.cycle(self, v)
            self._last_compiled = done is not None
            if done is not None:
                return self._commit(v, *done)
        return self._step_python(v)

    def cycle_constraints(self) -> tuple:
        """The last cycle's QP constraints, as solved (white box, for tests): (lo, hi in
        rad/s, s_hi, the budget row in m³/rad and its bound in m³/s, G and h in m/s of the
        obstacle rows in use), from the compiled step if it ran the cycle."""
        if self._compiled is not None and self._last_compiled:
            return self._compiled.constraints()
        G, h, _pairs = self._rows
        return (
            self._lo.copy(),
            self._hi.copy(),
            self._s_hi,
            self._budget_row.copy(),
            self._qp.budget,
            G,
            h,
        )

    @property
    def compiled(self) -> bool:
        """Whether cycles run in the compiled step (:mod:`boomplan.control.kernel`)."""
        return self._compiled is not None

    @property
    def cycle_counts(self) -> tuple[int, int]:
        """(cycles run in the compiled step, cycles run in Python) so far."""
        return (0 if self._compiled is None else self._compiled.cycles), self._python_cycles

    def _step_python(self, v: np.ndarray) -> ControlStep:
        """The cycle in Python: the reference, and every cycle the compiled step leaves."""
        self._python_cycles += 1
        model, data = self._model, self._data
        pin.computeJointJacobians(model, data, self._q)
        pin.updateFramePlacement(model, data, self._tip_id)
        self._J[:] = pin.getFrameJacobian(model, data, self._tip_id, pin.LOCAL_WORLD_ALIGNED)[:3]
        events = self._advance_phase(v)
        qd_prev = self._qd.copy()
        target = self._target
        if self._phase is _Phase.MOVING:
            # The move's line: the command's component along the move's direction (the
            # tremor across it, within direction_tolerance, is not followed).
            np.multiply(self._move_dir, float(v @ self._move_dir), out=target)
        else:
            target[:] = 0.0
        if self._phase is _Phase.IDLE:
            qd, s, status, reason = np.zeros(self.boom.nq), 0.0, ControlStatus.IDLE, ""
        else:
            qd, s, status, reason = self._solve_cycle(target)
            if status is ControlStatus.TRACKING:
                status, reason = self._deadband_status(v, target)
        return self._finish(v, qd, qd_prev, s, status, reason, events)

    def _commit(
        self,
        v: np.ndarray,
        code: int,
        s: float,
        kappa: float,
        share: float,
        flags: int,
        flow: float,
    ) -> ControlStep:
        """A cycle done in the compiled step: its results into the state, the rules' due
        calls (as _finish makes them), the result."""
        kernel = self._compiled
        assert kernel is not None
        status, reason = _KERNEL_STATUS[code], ""
        if code == compiled.DEADBAND:
            status, reason = self._deadband_verdict(share)
        elif code == compiled.BRAKING:
            reason = "braking to rest"
        elif code == compiled.LIMITED:
            words = self._reason_words(kernel.reason, share, kernel.pair_facts(self))
            status, reason = ControlStatus.LIMITED, words
        q, qd = kernel.q.copy(), kernel.qd.copy()
        self._q, self._qd = q, qd
        self._v_achieved[:] = kernel.tip
        self._s, self._kappa = s, kappa
        self._t += self.dt
        events: list[str] = []
        if flags & compiled.LOCK:
            self.rules.lock_moved(qd)
        if flags & compiled.SWITCH:
            events.extend(self.rules.switch(self._t, q, qd, self._a_dt, self._J, v))
        return ControlStep(
            time=self._t,
            q=q.copy(),
            velocity=qd.copy(),
            acceleration=kernel.acc.copy(),
            tip_velocity=kernel.tip.copy(),
            command=v,
            target=self._target.copy(),
            scale=s,
            working=self.rules.working_names,
            status=status,
            reason=reason,
            move=self._move,
            flow=flow,
            events=tuple(events),
        )

    def _deadband_status(self, v: np.ndarray, target: np.ndarray) -> tuple[ControlStatus, str]:
        """TRACKING, or LIMITED where the move line's deadband leaves more than
        TRACKING_TOLERANCE of the command (its part across the line) unmet."""
        across = v - target
        return self._deadband_verdict(math.sqrt(float(across @ across) / float(v @ v)))

    @staticmethod
    def _deadband_verdict(share: float) -> tuple[ControlStatus, str]:
        """The status for ``share``, the part of the command across the move's line."""
        if share <= TRACKING_TOLERANCE:
            return ControlStatus.TRACKING, ""
        return ControlStatus.LIMITED, (
            f"direction deadband: {100 * share:.1f} % of the command lies across the "
            "move's line (a turn beyond direction_tolerance starts a new move)"
        )

    def _at_rest(self) -> bool:
        return bool(np.all(np.abs(self._qd) <= self._a_dt * (1.0 + 1e-9)))

    def _advance_phase(self, v: np.ndarray) -> list[str]:
        """Move bookkeeping: a stop or a turned command brakes; at rest a new move starts."""
        events: list[str] = []
        speed = float(np.sqrt(v @ v))
        if self._phase is _Phase.MOVING:
            turned = v @ self._move_dir < speed * self._cos_tolerance
            if speed <= self.deadband or turned:
                self._phase = _Phase.BRAKING
                self._brake[:] = self._v_achieved
                events.append(
                    "stop: braking" if speed <= self.deadband else "new direction: braking"
                )
        if self._phase is _Phase.BRAKING and self._at_rest():
            self._phase = _Phase.IDLE
            self.rules.end_move()
            events.append("at rest")
        if self._phase is _Phase.IDLE and speed > self.deadband and self._at_rest():
            self._phase = _Phase.MOVING
            self._move += 1
            self._s = 0.0
            events.extend(self.rules.start_move(self._t, self._q, self._J, v))
            self._move_dir[:] = self.rules.line
        return events

    def _bounds(self, accelerate: bool = True, wake: bool = False) -> None:
        """lo ≤ q̇ ≤ hi: speed, viable position bound, acceleration, direction locks, held joints.

        ``wake``: the dormant joints are free (either sign) instead of held.
        """
        boom, lo, hi, qd, a_dt, q = self.boom, self._lo, self._hi, self._qd, self._a_dt, self._q
        if self.rules.version != self._rules_version:
            self._masks = {False: self._lock_masks(False), True: self._lock_masks(True)}
            self._rules_version = self.rules.version
        masks = self._masks[wake]
        dir_lo, dir_hi, held, self._pending, self._any_held, self._any_pending = masks[:6]
        self._c_held, self._c_pending, self._budget_row = masks[6:9]
        self._wake = wake
        if accelerate and (q > self._free_lo).all() and (q < self._free_hi).all():
            # Every joint farther from its limits than it travels braking from v_max:
            # the viable bound is above v_max (viable_speed is monotone in the room), so
            # the bounds are the acceleration step within ±v_max and the direction locks.
            np.add(qd, a_dt, out=hi)
            np.minimum(hi, masks[9], out=hi)
            np.subtract(qd, a_dt, out=lo)
            np.maximum(lo, masks[10], out=lo)
        else:
            n, room, viable = boom.nq, self._room, self._viable
            np.subtract(boom.upper, q, out=room[:n])
            np.subtract(q, boom.lower, out=room[n:])
            viable_speed(room, self._a_dt2, self.dt, viable)
            np.minimum(self.v_max, viable[:n], out=hi)
            np.maximum(self._minus_v_max, np.negative(viable[n:], out=viable[n:]), out=lo)
            if accelerate:
                np.minimum(hi, qd + a_dt, out=hi)
                np.maximum(lo, qd - a_dt, out=lo)
            np.maximum(lo, dir_lo, out=lo)
            np.minimum(hi, dir_hi, out=hi)
        if self._any_held:
            # A held joint stops as fast as its acceleration limit allows (0 once at rest).
            if accelerate:
                value = np.minimum(np.maximum(0.0, qd - a_dt), qd + a_dt)
                np.copyto(lo, value, where=held)
                np.copyto(hi, value, where=held)
            else:
                np.copyto(lo, 0.0, where=held)
                np.copyto(hi, 0.0, where=held)
        cap, slew = self.tip_speed_cap, boom.slew_index
        if cap is not None and slew is not None and not held[slew]:
            reach = float(np.sqrt(self._J[:, slew] @ self._J[:, slew]))
            limit = cap.slew / max(reach, 1e-9)
            hi[slew] = min(hi[slew], max(limit, qd[slew] - a_dt[slew]))
            lo[slew] = max(lo[slew], min(-limit, qd[slew] + a_dt[slew]))
        np.minimum(lo, hi, out=lo)  # rounding only: the bounds are consistent by construction
        self._held = held

    def _lock_masks(self, wake: bool) -> tuple:
        """Bounds of the direction locks, and the held and pending joints, of this move."""
        rules = self.rules
        open_sign = rules.pending | rules.dormant if wake else rules.pending
        held = ~rules.working | ((rules.direction == 0) & ~rules.dormant)
        if not wake:
            held = held | rules.dormant
        direction = np.where(open_sign, 0.0, rules.direction)
        c = self.cylinder_flows
        # Budget row: c_i d_i for the joints with a locked direction (|q̇_i| = d_i q̇_i).
        row = np.where(held | open_sign, 0.0, c * rules.direction)
        return (
            np.where(direction > 0, 0.0, -np.inf),
            np.where(direction < 0, 0.0, np.inf),
            held,
            open_sign,
            bool(held.any()),
            bool(open_sign.any()),
            np.where(held, c, 0.0),
            np.where(open_sign, c, 0.0),
            row,
            np.minimum(self.v_max, np.where(direction < 0, 0.0, np.inf)),
            np.maximum(-self.v_max, np.where(direction > 0, 0.0, -np.inf)),
        )

    def _rows_and_budget(self, fresh: bool = True) -> None:
        """The budget row (directions locked) and the obstacle damper rows, into the QP.

        ``fresh=False``: the obstacle rows of this cycle are already known (a second solve).
        """
        lo, hi = self._lo, self._hi
        held_flow = float(self._c_held @ np.abs(lo)) if self._any_held else 0.0
        if self._any_pending:
            # A pending joint's sign is open: its flow |q̇| is not linear, so its largest
            # flow this cycle is set aside and it stays out of the row.
            row = self._budget_row
            floor = float(np.minimum(row * lo, row * hi).sum())
            spare = max(0.0, self.pump_flow - held_flow - floor)
            want = float(self._c_pending @ np.maximum(np.abs(lo), np.abs(hi)))
            if want > spare and (lo[self._pending] <= 0).all() and (hi[self._pending] >= 0).all():
                f = spare / want
                lo[self._pending] *= f
                hi[self._pending] *= f
                want = spare
            held_flow += want
        budget = min(self.pump_flow - held_flow, 1e30)
        if self.field is None or not fresh:
            key = (self.rules.version, budget, self._wake)
            if self.field is None and self._loaded == key:
                return  # nothing changed since the last cycle
            self._loaded = key
            G, h = self._rows[0], self._rows[1]
        else:
            G, h, pairs = self._obstacle_rows()
            self._rows = (G, h, pairs)
        self._qp.load_rows(self._budget_row, budget, G, h)

    def _obstacle_rows(self) -> tuple[np.ndarray, np.ndarray, list]:
        """The damper rows at q, (G, h in m/s, pairs): :class:`~boomplan.control.rows.DamperRows`
        on this cycle's kinematics, h scaled by ξ / dt."""
        assert self._damper is not None
        G, h, pairs = self._damper.rows(self._q, self._data)
        return G, h * self._row_scale, pairs

    def _scale_limit(self, v: np.ndarray) -> float:
        """s_hi of a move: the tip-speed cap and the singularity slow-down, rate-limited."""
        speed = float(np.sqrt(v @ v))
        target = 1.0
        if self.tip_speed_cap is not None:
            moving = int(np.count_nonzero(~self._held))
            limit = self.tip_speed_cap.single if moving <= 1 else self.tip_speed_cap.combined
            target = min(target, limit / speed)
        if self.singularity is not None:
            # J W Jᵀ over the working columns (the mask zeroes the others).
            np.multiply(self._J, self.rules.working, out=self._Jw)
            np.matmul(self._Jw, self._J.T, out=self._gram)
            kappa = condition_number(self._gram)
            target = min(target, self.singularity.scale(kappa, kappa > self._kappa))
            self._kappa = kappa
        self._cap_target = target
        floor = self._s - self.cap_deceleration * self.dt / speed
        return min(1.0, max(target, floor, 0.0))

    def _solve_cycle(self, u: np.ndarray) -> tuple[np.ndarray, float, ControlStatus, str]:
        """The task QP for target ``u`` (m/s), waking dormant joints if the line needs them;
        else its slack form; then with the acceleration relaxed; else held still."""
        moving = self._phase is _Phase.MOVING
        self._bounds()
        self._rows_and_budget()
        line = u if moving else self._brake
        s_hi = self._scale_limit(u) if moving else 1.0
        self._s_hi = s_hi
        weights = self.rules.update_weights(self._t, self._q)
        qp, n = self._qp, self.boom.nq
        ok, x = qp.solve_task(self._J, line, weights, self._lo, self._hi, s_hi, moving)
        if moving and self.rules.dormant.any() and not (ok and x[n] >= s_hi - 1e-9):
            ok, x = self._wake_dormant(line, weights, s_hi, ok, x)
        if ok:
            qd, s = x[:n], float(x[n])
            if not moving:
                return qd, s, ControlStatus.BRAKING, "braking to rest"
            if s >= 1.0 - 1e-9:
                return qd, s, ControlStatus.TRACKING, ""
            return qd, s, ControlStatus.LIMITED, self._reason(qd, s, s_hi)
        ok, x = qp.solve_task(self._J, line, weights, self._lo, self._hi, s_hi, moving, True)
        status = ControlStatus.ACCEL_LIMITED
        reason = (
            "the acceleration limits allow no tip velocity on the "
            f"{'commanded' if moving else 'braking'} line"
        )
        if not ok:
            # Only the budget or obstacle rows make the slack form infeasible: they need
            # more than the acceleration limits allow.
            self._bounds(accelerate=False, wake=self._wake)
            self._rows_and_budget(fresh=False)
            ok, x = qp.solve_task(self._J, line, weights, self._lo, self._hi, s_hi, moving, True)
            status = ControlStatus.LIMIT_CONFLICT
            reason = "the obstacle rows needed more than the acceleration limits: relaxed"
        if not ok:
            return self._brake_at_a_max()
        return x[:n], float(x[n]), status, reason

    def _brake_at_a_max(self) -> tuple[np.ndarray, float, ControlStatus, str]:
        """Last resort: every joint slows by a_max·dt towards rest.

        A stop within one cycle would break the acceleration limit the hydraulics
        cannot exceed; braking only lowers every |q̇_i|, so position room (the viable
        speed bound of the last cycle assumes this braking) and the pump budget stay kept.
        """
        qd = np.sign(self._qd) * np.maximum(np.abs(self._qd) - self._a_dt, 0.0)
        rows = "the obstacle rows" if self.field is not None else "the pump budget"
        return qd, 0.0, ControlStatus.HELD, f"{rows} left no velocity within the limits: braking"

    def _wake_dormant(
        self, line: np.ndarray, weights: np.ndarray, s_hi: float, ok: bool, x: np.ndarray
    ) -> tuple[bool, np.ndarray]:
        """The task QP again with the dormant joints free; kept if it reaches a larger s."""
        n = self.boom.nq
        first = x.copy() if ok else x
        self._bounds(wake=True)
        self._rows_and_budget(fresh=False)
        ok_woken, woken = self._qp.solve_task(
            self._J, line, weights, self._lo, self._hi, s_hi, True
        )
        if ok_woken and (not ok or woken[n] > first[n] + 1e-9):
            return True, woken
        if ok:
            self._bounds()
            self._rows_and_budget(fresh=False)
        return ok, first

    def _reason(self, qd: np.ndarray, s: float, s_hi: float) -> str:
        """Which constraints hold the scale below 1, in words."""
        pairs = self._damper._rows[2] if self._damper is not None else []
        facts = [(p.section, p.obstacle, p.distance) for p in pairs]
        return self._reason_words(self._reason_codes(qd, s, s_hi), self._cap_target, facts)

    def _reason_codes(self, qd: np.ndarray, s: float, s_hi: float) -> np.ndarray:
        """The facts of the reason (the compiled step gives the same): per joint 0 (no
        bound active), 1 speed, 2 acceleration, 3 direction, 4 position limit; then the
        speed cap, the pump flow and each obstacle row (1: active)."""
        n, m = self.boom.nq, self._m_rows
        codes = np.zeros(n + 2 + m)
        tol = _ACTIVE * (1.0 + self.v_max)
        for i in np.flatnonzero(~self._held):
            at_hi, at_lo = qd[i] >= self._hi[i] - tol[i], qd[i] <= self._lo[i] + tol[i]
            if not (at_hi or at_lo):
                continue
            bound = self._hi[i] if at_hi else self._lo[i]
            step = self._qd[i] + (self._a_dt[i] if at_hi else -self._a_dt[i])
            if abs(bound) >= self.v_max[i] - tol[i]:
                codes[i] = 1
            elif abs(bound - step) <= tol[i]:
                codes[i] = 2
            elif abs(bound) <= tol[i]:
                codes[i] = 3
            else:
                codes[i] = 4
        codes[n] = s >= s_hi - _ACTIVE and s_hi < 1.0
        codes[n + 1] = self._budget_row @ qd >= self._qp.budget * (1 - 1e-7)
        G, h, _pairs = self._rows
        if len(h):
            codes[n + 2 : n + 2 + len(h)] = G @ qd >= h - 1e-7 * (1.0 + np.abs(h))
        return codes

    def _reason_words(
        self, codes: np.ndarray, cap_target: float, pairs: list[tuple[int, int, float]]
    ) -> str:
        """The reason of :meth:`_reason_codes`'s facts, in words; ``pairs``: (section,
        obstacle, distance in m) of each obstacle row."""
        names, n, found = self.boom.joint_names, self.boom.nq, []
        if codes[n]:
            found.append(f"speed cap (s ≤ {cap_target:.3g})")
        for i in np.flatnonzero(codes[:n]):
            found.append(f"{names[i]} {_BOUND_WORDS[int(codes[i])]}")
        if codes[n + 1]:
            found.append("pump flow")
        for k in np.flatnonzero(codes[n + 2 :]):
            section, obstacle, distance = pairs[k]
            label = self.field.obstacles[obstacle].label if self.field else ""
            found.append(f"section {section + 1} {distance:.2f} m from {label}")
        return "; ".join(dict.fromkeys(found)) or "limits"

    def _finish(
        self,
        v: np.ndarray,
        qd: np.ndarray,
        qd_prev: np.ndarray,
        s: float,
        status: ControlStatus,
        reason: str,
        events: list[str],
    ) -> ControlStep:
        """Integrate q, apply Algorithm 2's switching, and build the result."""
        boom, dt = self.boom, self.dt
        tip = self._J @ qd
        q = self._q + qd * dt
        np.minimum(q, boom.upper, out=q)
        np.maximum(q, boom.lower, out=q)  # rounding only: the viable bound keeps q inside
        self._q = q
        self._qd = qd = np.array(qd)
        self._v_achieved[:] = tip
        self._s = s
        self._t += dt
        if self._phase is _Phase.MOVING:
            self.rules.lock_moved(qd)
            events.extend(self.rules.switch(self._t, q, qd, self._a_dt, self._J, v))
        return ControlStep(
            time=self._t,
            q=q.copy(),
            velocity=qd.copy(),
            acceleration=(qd - qd_prev) / dt,
            tip_velocity=tip,
            command=v,
            target=self._target.copy(),
            scale=s,
            working=self.rules.working_names,
            status=status,
            reason=reason,
            move=self._move,
            flow=float(self.cylinder_flows @ np.abs(qd)),
            events=tuple(events),
        )
