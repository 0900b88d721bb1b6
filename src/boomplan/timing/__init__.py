"""Timed motion: a plan's waypoints as a trajectory within joint speed, acceleration
and jerk limits (:func:`time_parameterize`), its figures (:func:`evaluate_timed`)
and exporters (JointTrajectory dict, CSV, rosbag2)."""

from boomplan.timing.limits import (
    DEFAULT_ACCELERATION_TIME,
    DEFAULT_JERK_TIME,
    JointLimits,
    resolve_limits,
)
from boomplan.timing.parameterize import TimingError, time_parameterize
from boomplan.timing.trajectory import Samples, TimedTrajectory

__all__ = [
    "DEFAULT_ACCELERATION_TIME",
    "DEFAULT_JERK_TIME",
    "JointLimits",
    "Samples",
    "TimedTrajectory",
    "TimingError",
    "resolve_limits",
    "time_parameterize",
]
