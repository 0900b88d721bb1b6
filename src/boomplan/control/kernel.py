"""The compiled control step: :meth:`TipController.step`'s plain cycle below Python.

``boomplan._control_kernel`` (``kernel/control_kernel.cpp``, built with the package
like the Newton kernel: nanobind, Pinocchio's C++ API, the vendored DAQP) runs a
whole control cycle: FK and the tip Jacobian, the bounds on q̇ (viable position
bound, speed, acceleration, direction locks, held joints, the slew cap), the
pump-budget row, the obstacle damper rows while the last measurement may be
reused (the rule of :class:`~boomplan.control.rows.DamperRows`), the speed cap and
singularity slow-down, eq. (18)'s weights, the task QP (DAQP, warm-started, its
answer checked against every bound and row), the status and the integration of q.

Python keeps what is rare, and the reference: the kernel changes nothing and
answers "fall back" whenever a cycle needs more (a move's start, a stop, a new
direction, at rest; an obstacle distance refresh by coal; a failed or doubtful
solve; waking dormant joints; a scale held below 1 by the limits, whose reason is
put in words; the slack form), and the Python path then runs that cycle as it
always does. After a cycle done in the kernel, Python makes only the rules' calls
it flags (:meth:`~boomplan.control.working.MoveRules.lock_moved`,
:meth:`~boomplan.control.working.MoveRules.switch`) and builds the result. The
rules and the obstacle measurements are loaded into the kernel when they change
(``MoveRules.version``, ``DamperRows.measurements``). The two paths agree to
DAQP's tolerance (tests/test_control_kernel.py compares them cycle by cycle).

Switch: ``BOOMPLAN_KERNEL=0`` (the planner's switch, :data:`~boomplan.planning.kernel.KERNEL_ENV`)
turns it off; without the compiled extension the Python path runs.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any

import coal
import numpy as np

from boomplan.control import qp as cycle_qp
from boomplan.control.working import MAX_WEIGHT
from boomplan.obstacles.clearance import REUSE_MOTION, Proximity
from boomplan.planning.kernel import KERNEL_ENV, model_parts
from boomplan.tolerances import LOCK_SPEED, ON_BOUNDARY

if TYPE_CHECKING:  # pragma: no cover
    from boomplan.control.controller import TipController
    from boomplan.control.rows import DamperRows

__all__ = ["CompiledStep", "control_kernel_available", "new_compiled_step"]


try:  # built by `pip install .`; a bare source tree has none
    import boomplan._control_kernel as _native
except ImportError:  # pragma: no cover - depends on the installation
    _native = None


def control_kernel_available() -> bool:
    """True when the compiled control step is importable and ``BOOMPLAN_KERNEL`` allows it."""
    if _native is None:
        return False
    return os.environ.get(KERNEL_ENV, "1").strip().lower() not in ("0", "off", "false", "no")


#: Codes of the kernel's cycle: idle, tracking, met in full but the move line's deadband
#: decides (TipController._deadband_verdict), braking, limited (the facts of its reason in
#: :attr:`CompiledStep.reason`); negative: the Python path runs it.
IDLE, TRACKING, DEADBAND, BRAKING, LIMITED = 0, 1, 2, 3, 4

#: Flags of a cycle: MoveRules.lock_moved, MoveRules.switch are due; the kernel measured
#: the obstacle distances (coal) and DamperRows' copy is behind.
LOCK, SWITCH, MEASURED = 1, 2, 4


def new_compiled_step(
    ctrl: TipController, tracking_tolerance: float, active: float
) -> CompiledStep | None:
    """The compiled step for ``ctrl``, or None (no extension, switched off, other joints).

    ``tracking_tolerance`` and ``active`` are the controller's TRACKING_TOLERANCE and _ACTIVE.
    """
    if not control_kernel_available():
        return None
    parts = model_parts(ctrl.boom)
    return None if parts is None else CompiledStep(ctrl, parts, tracking_tolerance, active)


def _constants(ctrl: TipController, tracking_tolerance: float, active: float) -> dict[str, Any]:
    """The controller's fixed settings, as the kernel reads them."""
    boom, rules, cap, sing, damper = (
        ctrl.boom,
        ctrl.rules,
        ctrl.tip_speed_cap,
        ctrl.singularity,
        ctrl._damper,
    )
    n = boom.nq
    return {
        "dt": ctrl.dt,
        "v_max": ctrl.v_max,
        "a_dt": ctrl._a_dt,
        "free_lo": ctrl._free_lo,
        "free_hi": ctrl._free_hi,
        "cylinder_flows": ctrl.cylinder_flows,
        "pump_flow": ctrl.pump_flow,
        "deadband": ctrl.deadband,
        "cos_tolerance": ctrl._cos_tolerance,
        "tracking_tolerance": tracking_tolerance,
        "has_cap": float(cap is not None),
        "cap_single": cap.single if cap else 0.0,
        "cap_combined": cap.combined if cap else 0.0,
        "cap_slew": cap.slew if cap else 0.0,
        "slew": -1 if boom.slew_index is None else boom.slew_index,
        "has_singularity": float(sing is not None),
        "singularity_lower": sing.lower if sing else 0.0,
        "singularity_upper": sing.upper if sing else 0.0,
        "cap_deceleration": ctrl.cap_deceleration,
        "adaptive": float(rules.adaptive),
        "T": rules.T,
        "ramp_time": rules.ramp_time,
        "on_boundary": ON_BOUNDARY,
        "lock_speed": LOCK_SPEED,
        "max_weight": MAX_WEIGHT,
        "active": active,
        "scale_price": cycle_qp.SCALE_PRICE,
        "scale_curvature": cycle_qp.SCALE_CURVATURE,
        "bound_slack": cycle_qp.BOUND_SLACK,
        "primal_tol": cycle_qp.SETTINGS["primal_tol"],
        "has_field": float(damper is not None),
        "m_rows": ctrl._m_rows,
        "row_scale": ctrl._row_scale,
        "reuse_motion": REUSE_MOTION,
        "within": damper._within if damper else 0.0,
        "radius": damper._radius if damper else 0.0,
        "lever": damper._lever if damper else np.zeros(n),
        "section_joints": [int(j) for j in boom.section_frames.joint_ids],
        **_geometry(damper),
    }


def _masks(masks: tuple) -> dict[str, Any]:
    """TipController._lock_masks's tuple as the kernel reads it."""
    dir_lo, dir_hi, held, pending, any_held, any_pending, c_held, c_pending, row, hi, lo = masks
    return {
        "dir_lo": dir_lo,
        "dir_hi": dir_hi,
        "held": held.astype(float),
        "pending": pending.astype(float),
        "c_held": c_held,
        "c_pending": c_pending,
        "budget_row": row,
        "v_hi": hi,
        "v_lo": lo,
        "any_held": float(any_held),
        "any_pending": float(any_pending),
    }


def _geometry(damper: DamperRows | None) -> dict[str, Any]:
    """The sections' capsules and the obstacles' coal shapes, for the kernel's own
    measurements; ``can_measure`` 0 where a shape is of a kind it does not build."""
    if damper is None:
        return {"can_measure": 0.0}
    kinds, params, rotations, translations = [], [], [], []
    for shape, where in damper._shapes:
        if isinstance(shape, coal.Box):
            kinds.append(0)
            params.append([*(2.0 * np.asarray(shape.halfSide)), 0.0])
        elif isinstance(shape, coal.Capsule):
            kinds.append(1)
            params.append([shape.radius, 2.0 * shape.halfLength, 0.0, 0.0])
        elif isinstance(shape, coal.Halfspace):
            kinds.append(2)
            params.append([*np.asarray(shape.n), shape.d])
        else:
            return {"can_measure": 0.0}
        rotations.append(np.asarray(where.getRotation()).ravel())
        translations.append(np.asarray(where.getTranslation()))
    return {
        "can_measure": 1.0,
        "capsule_radius": np.array([c.radius for c in damper._capsules]),
        "capsule_length": np.array([2.0 * c.halfLength for c in damper._capsules]),
        "obstacle_kinds": kinds,
        "obstacle_params": np.ravel(params),
        "obstacle_rotation": np.ravel(rotations),
        "obstacle_translation": np.ravel(translations),
        "safe_distance": damper.field.safe_distance,
        "max_rows": damper.max_rows,
        "carried": damper._carried.astype(float).ravel(),
    }


class CompiledStep:
    """One controller's compiled cycle (its own Pinocchio Data and DAQP workspace)."""

    def __init__(
        self, ctrl: TipController, parts: tuple, tracking_tolerance: float, active: float
    ) -> None:
        assert _native is not None
        n = ctrl.boom.nq
        self._native = _native.ControlKernel(*parts, _constants(ctrl, tracking_tolerance, active))
        #: The kernel's results of the last cycle: q, q̇, acceleration, tip velocity.
        self.q, self.qd, self.acc, self.tip = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(3)
        #: A limited cycle's facts (TipController._reason_codes): per joint 0-4, the
        #: speed cap, the pump flow, each obstacle row.
        self.reason = np.zeros(n + 2 + ctrl._m_rows)
        self._native.bind(
            self.q,
            self.qd,
            self.acc,
            self.tip,
            ctrl._target,
            ctrl._J,
            ctrl._lo,
            ctrl._hi,
            ctrl.rules.weights,
            self.reason,
        )
        self._version = -1
        self._measured = -1
        #: The kernel measured since DamperRows' state was last copied from it.
        self._rows_behind = False
        #: Cycles run here, and handed to the Python path (counts, for reports).
        self.cycles = 0
        self.fallbacks = 0

    def _load_rules(self, ctrl: TipController) -> None:
        rules = ctrl.rules
        self._native.load_rules(
            {
                "base": _masks(ctrl._lock_masks(False)),
                "wake": _masks(ctrl._lock_masks(True)),
                "working": rules.working.astype(float),
                "watch_lock": (rules.pending | rules.dormant).astype(float),
                "switched_on": rules.switched_on,
                "boundary": np.ascontiguousarray(rules.boundary, dtype=float),
                "span": rules._span,
                "decelerating": rules.decelerating.astype(float),
                "watch_at": rules._watch_at,
                "watch_sign": rules._watch_sign,
                "any_dormant": float(rules.dormant.any()),
                "ramp_end": rules._ramp_end,
            }
        )
        self._version = rules.version

    def _load_rows(self, ctrl: TipController) -> None:
        damper = ctrl._damper
        assert damper is not None and damper._q_ref is not None
        G, h, _pairs = damper._rows
        self._native.load_rows(
            {
                "q_ref": damper._q_ref,
                "G": np.ascontiguousarray(G, dtype=float).reshape(len(h), ctrl.boom.nq),
                "h": np.ascontiguousarray(h, dtype=float),
                "points_ref": damper._points_ref.ravel(),
                "distance_ref": damper._distance_ref.ravel(),
                "covered": damper._covered.ravel().astype(float),
                "watch": [int(k) for k in damper._watch],
                "sections": [int(k) for k in damper._sections],
                "room_others": damper._room_others,
                "obstacles": float(damper._distance_ref.shape[1]),
            }
        )
        self._measured = damper.measurements

    def _pull_rows(self, ctrl: TipController) -> None:
        """The kernel's last obstacle measurement into DamperRows (as its _measure leaves it)."""
        damper = ctrl._damper
        assert damper is not None
        q_ref, points, distances, covered, sections, watch, room, G, h, *pairs = (
            self._native.rows_state()
        )
        damper._q_ref = q_ref
        damper._points_ref[:] = points.reshape(damper._points_ref.shape)
        damper._distance_ref[:] = distances.reshape(damper._distance_ref.shape)
        damper._covered[:] = covered.reshape(damper._covered.shape) != 0.0
        damper._sections = np.array(sections, dtype=int)
        damper._watch = list(watch)
        damper._room_others = float(room)
        section, obstacle, distance, point, normal = pairs
        damper._rows = (
            G,
            h,
            [
                Proximity(int(s), int(o), float(d), p, m)
                for s, o, d, p, m in zip(section, obstacle, distance, point, normal, strict=True)
            ],
        )
        damper.measurements += 1
        self._measured = damper.measurements
        self._rows_behind = False

    def constraints(self) -> tuple:
        """The last cycle's constraints (see TipController.cycle_constraints)."""
        return tuple(self._native.constraints())

    def pair_facts(self, ctrl: TipController) -> list[tuple[int, int, float]]:
        """(section, obstacle, distance in m) of each obstacle row of this cycle."""
        if not self._rows_behind:
            damper = ctrl._damper
            pairs = damper._rows[2] if damper is not None else []
            return [(p.section, p.obstacle, p.distance) for p in pairs]
        return list(zip(*self._native.pair_facts(), strict=True))

    def sync(self, ctrl: TipController) -> None:
        """Load what changed since the last cycle: the rules, an obstacle measurement."""
        if ctrl.rules.version != self._version:
            self._load_rules(ctrl)
        damper = ctrl._damper
        if (
            damper is not None
            and damper.measurements != self._measured
            and damper._q_ref is not None
        ):
            self._load_rows(ctrl)

    def cycle(self, ctrl: TipController, v: np.ndarray) -> tuple | None:
        """The cycle for command ``v`` (checked, m/s) in the kernel: (status code, s, κ,
        share across the move's line, flags, flow), the arrays in :attr:`q`, :attr:`qd`,
        :attr:`acc`, :attr:`tip`; or None: the Python path runs the cycle."""
        self.sync(ctrl)
        out = self._native.cycle(
            v, ctrl._q, ctrl._qd, ctrl._move_dir, ctrl._brake, ctrl._s, ctrl._t, ctrl._kappa,
            ctrl._phase.value,
        )  # fmt: skip
        if out[4] & MEASURED:
            self._rows_behind = True
        if self._rows_behind and out[0] < 0:
            self._pull_rows(ctrl)  # the Python path goes on from the kernel's measurement
        if out[0] < 0:
            self.fallbacks += 1
            return None
        self.cycles += 1
        return out
