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

import os as _os
import signal as _signal
import sys as _sys


def _the_command_is_starting() -> bool:
    """True in the process of the ``boomplan`` command (its console script, or
    ``python -m boomplan``, whose ``argv[0]`` is ``-m`` while the package imports),
    False in any program that imports boomplan as a library."""
    if _os.path.basename(_sys.argv[0]) in ("boomplan", "boomplan.exe"):
        return True
    arguments = list(getattr(_sys, "orig_argv", ()))
    return (
        _sys.argv[0] == "-m"
        and "-m" in arguments
        and arguments[arguments.index("-m") + 1 :][:1] == ["boomplan"]
    )


class _CtrlCWatch:
    """In the command's own process, while the package imports: a Ctrl-C, noted. One
    that lands inside a C extension's import can come out as an ImportError, the
    KeyboardInterrupt lost (NumPy's ``PyCapsule_Import`` of ``datetime``, seen in CI)."""

    seen = False

    @classmethod
    def note(cls, signum: int, frame: object) -> None:
        cls.seen = True
        raise KeyboardInterrupt

    @classmethod
    def start(cls) -> bool:
        """Watch, where Python's own handler would raise the KeyboardInterrupt (not where
        Ctrl-C is ignored, nor outside the main thread); True if watching."""
        if _signal.getsignal(_signal.SIGINT) is not _signal.default_int_handler:
            return False
        try:
            _signal.signal(_signal.SIGINT, cls.note)
        except ValueError:  # not the main thread
            return False
        return True


# Everything at once, in the importing thread: the modules import one another, and
# threads that first imported parts of them at once, each on its own, met Python's
# import deadlock detection (partially initialised modules, NumPy's among them, and
# crashes). The ~1 s this takes (Pinocchio, the compiled kernels, scipy) is the
# command's start-up too: a Ctrl-C then ends it with its one-line message, not a
# traceback; a library's caller gets its KeyboardInterrupt as usual.
_command = _the_command_is_starting()
_watching = _command and _CtrlCWatch.start()
try:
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
except BaseException as _error:
    if not (_command and (isinstance(_error, KeyboardInterrupt) or _CtrlCWatch.seen)):
        raise
    print("boomplan: interrupted", file=_sys.stderr)
    raise SystemExit(130) from None  # boomplan.cli.EXIT_INTERRUPTED
finally:
    if _watching:
        _signal.signal(_signal.SIGINT, _signal.default_int_handler)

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
