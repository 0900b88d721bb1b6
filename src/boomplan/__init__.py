"""boomplan: trajectory planning for large redundant manipulators.

Plans the joint motion of truck-mounted concrete pump booms (5–7 sections on a
slewing base) along a Cartesian tip path, with the methods of Liu et al.,
"Trajectory planning of large redundant manipulator considering kinematic
constraints and energy efficiency", Robotica 41 (2023) 3524–3540: NI, WNI and
AWNI, each step solved in the paper's closed form or as a weighted QP.

    >>> import boomplan
    >>> boom = boomplan.paper_boom()
    >>> q0 = boom.q_from_degrees(slew=0, boom=[75, 140, 150, 150, 130, 90])
    >>> path = boomplan.line(boom.tip_position(q0), delta=[10.0, 0, 0])
    >>> result = boomplan.plan(boom, q0, path, method="awni", formulation="qp")
    >>> report = boomplan.evaluate(result)

``boomplan.plot_plan(result)`` and ``boomplan.animate(result, "move.gif")`` draw
it (matplotlib, the ``boomplan[plots]`` extra, imported only when drawing).
"""

from boomplan.control import ControlStatus, ControlStep, TipController, TipSpeedCap
from boomplan.errors import (
    BoomFileError,
    BoomModelError,
    BoomplanError,
    InvalidInputError,
    SolverInUseError,
    SolverUnavailableError,
    UnknownFrameError,
    UnknownJointError,
)
from boomplan.methods.paper import METHODS, MethodSettings, method_settings
from boomplan.methods.registry import MethodEntry, register_method
from boomplan.metrics import Evaluation, evaluate
from boomplan.model.boom import (
    BoomModel,
    bundled_urdf,
    load_boom,
    load_boom_xml,
    paper_boom,
    second_boom,
)
from boomplan.obstacles import Box, Capsule, Ground, HalfSpace, Obstacle, load_obstacles
from boomplan.paths import TipPath, line, polyline
from boomplan.planning.batch import BatchResults, plan_many, process_pool
from boomplan.planning.planner import PlanProgress, plan, plan_target
from boomplan.result import Event, EventKind, PlanResult, PlanStatus, SubTrajectory
from boomplan.solvers.registry import make_step_solver, register_solver
from boomplan.step.problem import StepProblem, StepSolution, StepStatus
from boomplan.timing.evaluate import TimedEvaluation, evaluate_timed
from boomplan.timing.parameterize import time_parameterize
from boomplan.timing.trajectory import TimedTrajectory
from boomplan.views import animate, plot_plan
from boomplan.views.meshcat import export_html, view

__version__ = "0.1.0"

__all__ = [
    "METHODS",
    "BatchResults",
    "BoomFileError",
    "BoomModel",
    "BoomModelError",
    "BoomplanError",
    "Box",
    "Capsule",
    "ControlStatus",
    "ControlStep",
    "Evaluation",
    "Event",
    "EventKind",
    "Ground",
    "HalfSpace",
    "InvalidInputError",
    "MethodEntry",
    "MethodSettings",
    "Obstacle",
    "PlanProgress",
    "PlanResult",
    "PlanStatus",
    "SolverInUseError",
    "SolverUnavailableError",
    "StepProblem",
    "StepSolution",
    "StepStatus",
    "SubTrajectory",
    "TimedEvaluation",
    "TimedTrajectory",
    "TipController",
    "TipPath",
    "TipSpeedCap",
    "UnknownFrameError",
    "UnknownJointError",
    "animate",
    "bundled_urdf",
    "evaluate",
    "evaluate_timed",
    "export_html",
    "line",
    "load_boom",
    "load_boom_xml",
    "load_obstacles",
    "make_step_solver",
    "method_settings",
    "paper_boom",
    "plan",
    "plan_many",
    "plan_target",
    "plot_plan",
    "polyline",
    "process_pool",
    "register_method",
    "register_solver",
    "second_boom",
    "time_parameterize",
    "view",
]
