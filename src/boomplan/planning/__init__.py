"""Planning a tip path: the sub-trajectory loop (Algorithms 1 and 2) and the Newton iterations.

* :mod:`~boomplan.planning.planner`: :func:`plan_target` (one sub-trajectory) and the
  :func:`plan` loop around it (with a progress callback).
* :mod:`~boomplan.planning.batch`: :func:`plan_many`, many plans on a process pool or cluster.
* :mod:`~boomplan.planning.newton`: Newton iterations towards one target (eqs. (6), (7)).
* :mod:`~boomplan.result`: :class:`PlanResult` and its records.
* :mod:`~boomplan.planning.diagnostics`: why a plan stopped.
"""

from boomplan.planning.batch import plan_many
from boomplan.planning.planner import (
    NewtonSettings,
    PlanProgress,
    StepSolvers,
    TargetPlan,
    plan,
    plan_target,
)

__all__ = [
    "NewtonSettings",
    "PlanProgress",
    "StepSolvers",
    "TargetPlan",
    "plan",
    "plan_many",
    "plan_target",
]
