"""Evaluation of a planned motion: the paper's E1 and E2, and physical figures beside them.

Timing (the paper's §3.3): the tip moves at a constant speed v, so
sub-trajectory t of length ℓ_t takes Δt_t = ℓ_t / v; the joint angular velocity
over it is the average ω_t = Δθ_t / Δt_t, and acceleration and jerk come from
backward differences. The motion starts from rest: ω_0 = 0 and α_0 = 0.

    α_t = (ω_t − ω_{t−1}) / Δt_t,        j_t = (α_t − α_{t−1}) / Δt_t,   t = 1…N

* E1, eq. (16): (1/Z) Σ_t Σ_i |½ J_i ω_{i,t}² − ½ J_i ω_{i,t−1}²|, J/m, with J_i
  the moment of inertia of link i about its own joint axis (from the URDF,
  parallel-axis) and Z the path length.
* E2, eq. (17): max_i p_i with p_i = (1/N) Σ_t |j_{i,t}|, the mean absolute
  jerk of joint i, rad/s³.

E1 counts only changes of each link's own kinetic energy and ignores gravity,
which dominates the cost of moving a 13 t boom. Two physical figures are given
beside it: E1 with the configuration-dependent composite inertia M_ii(q) (the
CRBA diagonal, at the middle of each step) in place of J_i, and the actuator
work Σ_t Σ_i |τ_{i,t} Δθ_{i,t}| / Z, J/m, with τ from RNEA (gravity included)
at the middle of each step with ω_t and α_t.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, overload

import numpy as np

from boomplan.errors import InvalidInputError
from boomplan.planning.kernel import kernel_dynamics
from boomplan.result import EventKind, PlanResult
from boomplan.tolerances import MOTION_EPSILON

if TYPE_CHECKING:
    from boomplan.model.boom import BoomModel
from boomplan.validation import tip_speed as checked_tip_speed

if TYPE_CHECKING:
    from boomplan.timing.evaluate import TimedEvaluation
    from boomplan.timing.trajectory import TimedTrajectory

__all__ = ["DEFAULT_TIP_SPEED", "MOTION_EPSILON", "Evaluation", "evaluate", "motion_profile"]

#: Tip speed used to time the sub-trajectories, m/s (Δt = 0.1 s per 0.1 m).
DEFAULT_TIP_SPEED = 1.0


@dataclass(frozen=True)
class Evaluation:
    """Figures of merit of a planned motion (all SI unless named otherwise).

    Attributes:
        E1: Eq. (16), J/m.
        E2: Eq. (17), rad/s³.
        mean_jerk: p_i per joint, rad/s³.
        variation_deg: Total angle travelled by each joint, Σ|Δθ|, deg (Table 2).
        net_change_deg: θ_end − θ_start per joint, deg.
        E1_composite: E1 with M_ii(q) for J_i, J/m.
        actuator_work: Σ|τ Δθ| per metre of path, J/m.
        peak_speed: Largest |ω| per joint, rad/s.
        reversals: Sign changes of the motion of each joint within the move.
        max_moving_boom_joints: Most boom joints moving in one sub-trajectory.
        joints_used: Joints that moved at all.
        switches: Joints switched on after the start (replacements, additions).
        path_length: Z, m. duration: planned motion time, s.
        joint_names: Order of the per-joint arrays.
    """

    E1: float
    E2: float
    mean_jerk: np.ndarray
    variation_deg: np.ndarray
    net_change_deg: np.ndarray
    E1_composite: float
    actuator_work: float
    peak_speed: np.ndarray
    reversals: np.ndarray
    max_moving_boom_joints: int
    joints_used: tuple[str, ...]
    switches: int
    path_length: float
    duration: float
    joint_names: tuple[str, ...]

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready figures."""
        return {
            "E1": self.E1,
            "E2": self.E2,
            "E1_composite": self.E1_composite,
            "actuator_work": self.actuator_work,
            "variation_deg": self.variation_deg.tolist(),
            "net_change_deg": self.net_change_deg.tolist(),
            "mean_jerk": self.mean_jerk.tolist(),
            "peak_speed_deg_s": np.degrees(self.peak_speed).tolist(),
            "reversals": self.reversals.tolist(),
            "max_moving_boom_joints": self.max_moving_boom_joints,
            "joints_used": list(self.joints_used),
            "switches": self.switches,
            "path_length_m": self.path_length,
            "duration_s": self.duration,
            "joint_names": list(self.joint_names),
        }


def motion_profile(
    q: np.ndarray, step_lengths: np.ndarray, tip_speed: float = DEFAULT_TIP_SPEED
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Step times, average velocities, accelerations and jerks of a joint trajectory.

    Args:
        q: Joint trajectory, rad, (N+1, n).
        step_lengths: Tip path length of each step, m, (N,).
        tip_speed: Tip speed, m/s.

    Returns:
        (dt (N,), ω (N, n), α (N, n), j (N, n)), from rest (ω_0 = α_0 = 0).
    """
    if not (np.isfinite(tip_speed) and tip_speed > 0):
        raise InvalidInputError(f"tip_speed must be a positive speed in m/s, got {tip_speed}")
    dt = np.asarray(step_lengths, dtype=float) / tip_speed
    if np.any(dt <= 0):
        raise InvalidInputError("every step of the path must have a positive length")
    omega = np.diff(q, axis=0) / dt[:, None]
    alpha = np.diff(omega, axis=0, prepend=0.0) / dt[:, None]
    jerk = np.diff(alpha, axis=0, prepend=0.0) / dt[:, None]
    return dt, omega, alpha, jerk


def _reversals(dq: np.ndarray) -> np.ndarray:
    counts = []
    for column in dq.T:
        signs = np.sign(column[np.abs(column) > MOTION_EPSILON])
        counts.append(int(np.count_nonzero(np.diff(signs))))
    return np.array(counts, dtype=int)


def _nothing_planned(boom: BoomModel) -> Evaluation:
    """The evaluation of a plan that stopped at its first sub-trajectory: all zero."""
    zeros = np.zeros(boom.nq)
    return Evaluation(
        0.0,
        0.0,
        zeros,
        zeros,
        zeros,
        0.0,
        0.0,
        zeros,
        np.zeros(boom.nq, dtype=int),
        0,
        (),
        0,
        0.0,
        0.0,
        boom.joint_names,
    )


@overload
def evaluate(result: PlanResult, tip_speed: float = DEFAULT_TIP_SPEED) -> Evaluation: ...
@overload
def evaluate(result: TimedTrajectory, tip_speed: float = DEFAULT_TIP_SPEED) -> TimedEvaluation: ...
def evaluate(
    result: PlanResult | TimedTrajectory, tip_speed: float = DEFAULT_TIP_SPEED
) -> Evaluation | TimedEvaluation:
    """Evaluate the planned part of ``result`` (eqs. (16)–(17) and more).

    Args:
        result: A plan (complete or stopped; only what was planned counts), or
            a timed trajectory (:func:`boomplan.time_parameterize`), which is
            evaluated with its real time steps by
            :func:`boomplan.timing.evaluate.evaluate_timed` (``tip_speed`` unused).
        tip_speed: Constant tip speed v, m/s, within
            [:data:`boomplan.validation.MIN_TIP_SPEED`, :data:`~boomplan.validation.MAX_TIP_SPEED`].

    Raises:
        InvalidInputError: ``result`` is not a plan, or the tip speed is out of range.
    """
    if not isinstance(result, PlanResult):
        from boomplan.timing.evaluate import evaluate_timed
        from boomplan.timing.trajectory import TimedTrajectory

        if isinstance(result, TimedTrajectory):
            return evaluate_timed(result)
        raise InvalidInputError(
            f"evaluate needs a PlanResult or a TimedTrajectory, got {type(result).__name__}"
        )
    tip_speed = checked_tip_speed("tip_speed", tip_speed)
    boom = result.boom
    q = result.q
    m = result.completed_steps
    names = boom.joint_names
    if m == 0:
        return _nothing_planned(boom)
    lengths = result.path.step_lengths[:m]
    Z = float(lengths.sum())
    dt, omega, alpha, jerk = motion_profile(q, lengths, tip_speed)

    J = boom.axis_inertias
    kinetic = 0.5 * J * omega**2
    E1 = float(np.abs(np.diff(kinetic, axis=0, prepend=0.0)).sum() / Z)
    mean_jerk = np.abs(jerk).mean(axis=0)
    E2 = float(mean_jerk.max())

    midpoints = 0.5 * (q[:-1] + q[1:])
    dynamics = kernel_dynamics(boom, midpoints, omega, alpha)
    if dynamics is None:  # the same CRBA and RNEA, two Pinocchio calls per row
        dynamics = (
            boom.mass_matrix_diagonals(midpoints),
            boom.joint_torques_many(midpoints, omega, alpha),
        )
    diagonals, tau = dynamics
    composite_kinetic = 0.5 * diagonals * omega**2
    dq = np.diff(q, axis=0)
    work = 0.0
    for row in np.abs(tau * dq).sum(axis=1):  # summed step by step, in order
        work += float(row)
    E1_composite = float(np.abs(np.diff(composite_kinetic, axis=0, prepend=0.0)).sum() / Z)

    moving = np.abs(dq) > MOTION_EPSILON
    boom_moving = moving[:, list(boom.boom_indices)].sum(axis=1)
    used = tuple(n for n, u in zip(names, np.asarray(moving.any(axis=0)), strict=True) if u)
    switches = sum(1 for e in result.events if e.kind is EventKind.SWITCH_ON and e.step > 0)
    return Evaluation(
        E1=E1,
        E2=E2,
        mean_jerk=mean_jerk,
        variation_deg=np.degrees(np.abs(dq).sum(axis=0)),
        net_change_deg=np.degrees(q[-1] - q[0]),
        E1_composite=E1_composite,
        actuator_work=work / Z,
        peak_speed=np.abs(omega).max(axis=0),
        reversals=_reversals(dq),
        max_moving_boom_joints=int(boom_moving.max()),
        joints_used=used,
        switches=switches,
        path_length=Z,
        duration=float(dt.sum()),
        joint_names=names,
    )
