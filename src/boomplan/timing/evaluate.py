"""Figures of a timed motion: the paper's E1 and E2 with the real time steps, and
the physical figures a hydraulic boom is judged by.

* **E1** (eq. 16) and **E2** (eq. 17) keep the paper's definitions over the plan's
  sub-trajectories: ω_t = Δθ_t / Δt_t, α_t = (ω_t − ω_{t−1}) / Δt_t,
  j_t = (α_t − α_{t−1}) / Δt_t from rest, but Δt_t is the time the timed motion
  really takes over sub-trajectory t (not ℓ_t / v at a constant tip speed).
* **Actuator work**: ∫ Σ_i |τ_i q̇_i| dt / Z, J/m, with τ = M(q)q̈ + C(q, q̇)q̇ + g(q)
  from RNEA (gravity, velocity and acceleration terms), on uniform samples.
* **Peak hydraulic power**: max_t Σ_i |τ_i q̇_i|, W.
* **Peaks** of |q̇|, |q̈| (exact, from the path and its profile) and |q⃛| per joint,
  and the fraction of each limit they use. Without a jerk limit q̈ jumps at the
  grid points, so the jerk peak is that of finite differences of q̈ at
  :data:`EVALUATION_RATE_HZ` and grows with the rate.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from boomplan.errors import InvalidInputError
from boomplan.planning.kernel import kernel_dynamics
from boomplan.timing.trajectory import TimedTrajectory

__all__ = ["EVALUATION_RATE_HZ", "TimedEvaluation", "evaluate_timed"]

#: Sampling rate of the work, power and peak figures, Hz.
EVALUATION_RATE_HZ = 100.0


@dataclass(frozen=True)
class TimedEvaluation:
    """Figures of merit of a timed motion (SI; per-joint arrays in ``joint_names`` order)."""

    E1: float
    E2: float
    mean_jerk: np.ndarray
    actuator_work: float
    peak_power: float
    duration: float
    path_length: float
    peak_speed: np.ndarray
    peak_acceleration: np.ndarray
    peak_jerk: np.ndarray
    speed_use: np.ndarray
    acceleration_use: np.ndarray
    jerk_use: np.ndarray | None
    step_times: np.ndarray
    complete: bool
    message: str
    joint_names: tuple[str, ...]

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready figures."""
        return {
            "E1": self.E1,
            "E2": self.E2,
            "mean_jerk": self.mean_jerk.tolist(),
            "actuator_work": self.actuator_work,
            "peak_power_W": self.peak_power,
            "duration_s": self.duration,
            "path_length_m": self.path_length,
            "peak_speed_rad_s": self.peak_speed.tolist(),
            "peak_acceleration_rad_s2": self.peak_acceleration.tolist(),
            "peak_jerk_rad_s3": self.peak_jerk.tolist(),
            "speed_limit_use": self.speed_use.tolist(),
            "acceleration_limit_use": self.acceleration_use.tolist(),
            "jerk_limit_use": None if self.jerk_use is None else self.jerk_use.tolist(),
            "complete": self.complete,
            "message": self.message,
            "joint_names": list(self.joint_names),
        }


def _paper_figures(
    q: np.ndarray, dt: np.ndarray, inertia: np.ndarray, length: float
) -> tuple[float, np.ndarray]:
    """E1 (eq. 16, J/m) and the mean jerks p_i of eq. (17) with step times ``dt``."""
    omega = np.diff(q, axis=0) / dt[:, None]
    alpha = np.diff(omega, axis=0, prepend=0.0) / dt[:, None]
    jerk = np.diff(alpha, axis=0, prepend=0.0) / dt[:, None]
    kinetic = 0.5 * inertia * omega**2
    E1 = float(np.abs(np.diff(kinetic, axis=0, prepend=0.0)).sum() / length)
    return E1, np.abs(jerk).mean(axis=0)


def evaluate_timed(timed: TimedTrajectory, rate_hz: float = EVALUATION_RATE_HZ) -> TimedEvaluation:
    """Evaluate a timed motion (E1, E2 with real time steps; work, power, peaks).

    Args:
        timed: From :func:`boomplan.time_parameterize`.
        rate_hz: Sampling rate of the work, power and peak figures, Hz.
    """
    if not isinstance(timed, TimedTrajectory):
        raise InvalidInputError(
            f"timed must be a TimedTrajectory (boomplan.time_parameterize), got "
            f"{type(timed).__name__}"
        )
    boom = timed.boom
    limits = timed.limits
    q_way = timed.waypoints
    dt = np.diff(timed.waypoint_times)
    distance = np.concatenate([seg.path.s[1:] for seg in timed.segments])
    length = float(distance[-1] - timed.segments[0].path.s[0])
    E1, mean_jerk = _paper_figures(q_way, np.maximum(dt, 1e-12), boom.axis_inertias, length)

    samples = timed.sample(rate_hz)
    h = np.diff(samples.t)
    # Σ_i |τ_i q̇_i| per sample (each row summed in joint order, as a 1-D sum would be).
    dynamics = kernel_dynamics(boom, samples.q, samples.qd, samples.qdd)
    if dynamics is None:  # the same RNEA, one Pinocchio call per sample
        torques = boom.joint_torques_many(samples.q, samples.qd, samples.qdd)
    else:
        torques = dynamics[1]
    power = np.abs(torques * samples.qd).sum(axis=1)
    work = float(np.sum(0.5 * (power[1:] + power[:-1]) * h))  # trapezoid rule, J
    # Exact peaks at the instants the timing was checked (only q̇, q̈ and, jerk-limited, q⃛).
    orders = (1, 2) if limits.jerk is None else (1, 2, 3)
    peak_speed, peak_acc, *exact_jerk = _exact_peaks(timed, orders)
    if limits.jerk is not None:
        peak_jerk = exact_jerk[0]
    else:
        peak_jerk = np.abs(np.diff(samples.qdd, axis=0) / h[:, None]).max(axis=0)
    return TimedEvaluation(
        E1=E1,
        E2=float(mean_jerk.max()),
        mean_jerk=mean_jerk,
        actuator_work=work / length,
        peak_power=float(power.max()),
        duration=timed.duration,
        path_length=length,
        peak_speed=peak_speed,
        peak_acceleration=peak_acc,
        peak_jerk=peak_jerk,
        speed_use=peak_speed / limits.velocity,
        acceleration_use=peak_acc / limits.acceleration,
        jerk_use=None if limits.jerk is None else peak_jerk / limits.jerk,
        step_times=dt,
        complete=timed.complete,
        message=timed.message,
        joint_names=timed.joint_names,
    )


def _dense_times(timed: TimedTrajectory) -> np.ndarray:
    """The instants at which the timing was checked (see ``check_times``)."""
    from boomplan.timing.parameterize import check_times

    return np.concatenate(
        [seg.start_time + check_times(seg.profile, len(seg.path.s)) for seg in timed.segments]
    )


def _exact_peaks(timed: TimedTrajectory, orders: tuple[int, ...]) -> list[np.ndarray]:
    """Peaks of the joints' derivatives of ``orders`` at :func:`_dense_times`.

    A single segment's instants are its own check times (its start is 0), and
    where its check's peaks are kept (the profile was not stretched since) they
    are these very values, so they are reused rather than evaluated again.
    """
    if len(timed.segments) == 1:
        checked = timed.segments[0]._current_checked_peaks()
        if checked is not None and len(checked) == len(orders):
            return list(checked)
    return timed._peaks(_dense_times(timed), orders)
