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

from __future__ import annotations

import importlib
import importlib.util
import threading
from typing import TYPE_CHECKING, Any

# The errors are light and come at once; the rest is imported when first used
# (PEP 562): Pinocchio, the compiled kernels and scipy take ~1 s, and the command
# line must catch a Ctrl-C during that time (a traceback otherwise, before ``main``
# runs).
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

if TYPE_CHECKING:  # what static tools see: the same names, imported
    from boomplan.control import ControlStatus, ControlStep, TipController, TipSpeedCap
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

#: Where each public name lives, imported on first use.
_LAZY: dict[str, tuple[str, ...]] = {
    "boomplan.control": ("ControlStatus", "ControlStep", "TipController", "TipSpeedCap"),
    "boomplan.methods.paper": ("METHODS", "MethodSettings", "method_settings"),
    "boomplan.methods.registry": ("MethodEntry", "register_method"),
    "boomplan.metrics": ("Evaluation", "evaluate"),
    "boomplan.model.boom": (
        "BoomModel",
        "bundled_urdf",
        "load_boom",
        "load_boom_xml",
        "paper_boom",
        "second_boom",
    ),
    "boomplan.obstacles": ("Box", "Capsule", "Ground", "HalfSpace", "Obstacle", "load_obstacles"),
    "boomplan.paths": ("TipPath", "line", "polyline"),
    "boomplan.planning.batch": ("BatchResults", "plan_many", "process_pool"),
    "boomplan.planning.planner": ("PlanProgress", "plan", "plan_target"),
    "boomplan.result": ("Event", "EventKind", "PlanResult", "PlanStatus", "SubTrajectory"),
    "boomplan.solvers.registry": ("make_step_solver", "register_solver"),
    "boomplan.step.problem": ("StepProblem", "StepSolution", "StepStatus"),
    "boomplan.timing.evaluate": ("TimedEvaluation", "evaluate_timed"),
    "boomplan.timing.parameterize": ("time_parameterize",),
    "boomplan.timing.trajectory": ("TimedTrajectory",),
    "boomplan.views": ("animate", "plot_plan"),
    "boomplan.views.meshcat": ("export_html", "view"),
}
_HOME = {name: module for module, names in _LAZY.items() for name in names}

# One first use at a time: boomplan's modules import each other in cycles, and two
# threads' first uses at once, each importing a different module of a cycle, met
# Python's import deadlock detection (_DeadlockError, or an ImportError from a
# partially initialised module). Reentrant: a module imported here may use a name too.
_IMPORTING = threading.RLock()


def __getattr__(name: str) -> Any:
    """A public name, imported from its module on first use (then kept here), or a
    subpackage, imported (the import system keeps it here)."""
    module = _HOME.get(name)
    if module is None:
        # A subpackage (boomplan.planning, ...): ``import boomplan`` imported most of
        # them, so ``boomplan.planning.batch`` worked after it; it still does.
        if (
            name.isidentifier()
            and not name.startswith("__")
            and importlib.util.find_spec(f"{__name__}.{name}")
        ):
            with _IMPORTING:
                return importlib.import_module(f"{__name__}.{name}")
        raise AttributeError(f"module 'boomplan' has no attribute {name!r}")
    with _IMPORTING:
        value = getattr(importlib.import_module(module), name)
        globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))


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
