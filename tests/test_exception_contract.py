"""The exception contract: for bad input, boomplan raises BoomplanError subclasses only.

Every public function of ``boomplan.__all__`` (and the BoomModel methods) is
called with each argument in turn replaced by a value from a table of bad
inputs (None, wrong types, wrong shapes, NaN); whatever comes out must be a
result or a :class:`boomplan.BoomplanError`, never a TypeError, an IndexError
or a Boost.Python.ArgumentError.

Plain records (``PlanResult``, ``SubTrajectory``, ``Event``, ``StepSolution``,
``StepProblem``, ``Evaluation``, ``MethodSettings``) and the enums are data
holders that check nothing on construction; they are checked where they are
used (``plan``, ``evaluate``, the step solvers), which this table covers.
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np
import pytest

import boomplan

BAD_VALUES: list[Any] = [
    None,
    "x",
    b"x",
    3,
    -1,
    1.5,
    float("nan"),
    float("inf"),
    True,
    [],
    [float("nan")] * 3,
    [1.0, 2.0],
    np.zeros((2, 2)),
    np.full(7, np.nan),
    object(),
    {"a": 1},
    1 + 2j,
]

#: Public callables not yet in the table (each addition to boomplan.__all__ must
#: either be covered below or listed here, with the reason).
NOT_YET_COVERED: set[str] = set()

#: Names of boomplan.__all__ that are records or enums (see the module docstring);
#: Obstacle is the abstract base of the shapes; BatchResults, TimedTrajectory and
#: TimedEvaluation are what plan_many, time_parameterize and evaluate_timed return
#: (the trajectory's methods that take arguments are in the table).
RECORDS = {
    "BatchResults",
    "TimedEvaluation",
    "TimedTrajectory",
    "Obstacle",
    "ControlStatus",
    "ControlStep",
    "TipSpeedCap",
    "MethodEntry",
    "PlanProgress",
    "Evaluation",
    "Event",
    "EventKind",
    "MethodSettings",
    "PlanResult",
    "PlanStatus",
    "StepProblem",
    "StepSolution",
    "StepStatus",
    "SubTrajectory",
    "METHODS",
}


@pytest.fixture(scope="module")
def registries() -> Iterator[None]:
    """The method and solver registries as they were: valid calls register entries."""
    from boomplan.methods.registry import METHOD_SPECS
    from boomplan.solvers.registry import SOLVERS

    methods, solvers = dict(METHOD_SPECS), dict(SOLVERS)
    yield
    METHOD_SPECS.clear()
    METHOD_SPECS.update(methods)
    SOLVERS.clear()
    SOLVERS.update(solvers)


def _target_calls(boom, q_paper, path) -> dict[str, tuple[Callable[..., Any], list[Any], dict]]:
    """plan_target, with the policy and solvers plan() would make."""
    from boomplan.methods.registry import make_policy
    from boomplan.planning.planner import NewtonSettings, StepSolvers

    policy = make_policy(boom, "wni")
    policy.start(q_paper, path.points[1])
    solvers = StepSolvers(boomplan.make_step_solver("qp", "daqp-native"))
    return {
        "plan_target": (
            boomplan.plan_target,
            [boom, policy, q_paper, path.points[1], 1, solvers, NewtonSettings(), None],
            {},
        )
    }


def _view_calls(result, folder) -> dict[str, tuple[Callable[..., Any], list[Any], dict]]:
    """The views: matplotlib's and Meshcat's (a recording window: no server, no browser)."""
    calls: dict[str, tuple[Callable[..., Any], list[Any], dict]] = {
        "plot_plan": (boomplan.plot_plan, [result, None], {"every": 1.0, "tip_speed": 1.0}),
        "animate": (boomplan.animate, [result, folder / "move.gif"], {"fps": 10, "stride": 1}),
        "export_html": (boomplan.export_html, [result, folder / "page.html", 25.0], {}),
    }
    try:
        import meshcat

        from boomplan.views.meshcat import _RecordingWindow
    except ImportError:  # view() then says what to install: a BoomplanError
        recording = None
    else:
        recording = meshcat.Visualizer(window=_RecordingWindow())
    # ``viewer`` and ``open_browser`` stay fixed: None starts a Meshcat server and True
    # opens a browser (valid values with side effects); the checks of both are below.
    view = functools.partial(boomplan.view, viewer=recording, open_browser=False)
    calls["view"] = (view, [result, folder / "view.html"], {"fps": 25.0})
    return calls


@pytest.fixture(scope="module")
def valid_calls(
    boom, q_paper, tmp_path_factory, registries
) -> dict[str, tuple[Callable[..., Any], list[Any], dict[str, Any]]]:
    """A valid call of every public callable: (function, positional args, keyword args)."""
    path = boomplan.line(boom.tip_position(q_paper), [0.2, 0.0, 0.0])
    result = boomplan.plan(boom, q_paper, path, method="wni", formulation="closed-form")
    timed = boomplan.time_parameterize(result)
    zeros = np.zeros(boom.nq)
    folder = tmp_path_factory.mktemp("outputs")
    obstacles = tmp_path_factory.mktemp("obstacles") / "obstacles.json"
    obstacles.write_text('[{"type": "box", "lower": [40, -15, 0], "upper": [60, 15, 30]}]')
    from boomplan.methods.registry import method_spec

    wni = method_spec("wni")  # registered again as it is
    threads = ThreadPoolExecutor(1)
    return {
        **_target_calls(boom, q_paper, path),
        **_view_calls(result, folder),
        "register_method": (boomplan.register_method, [wni], {}),
        "register_solver": (
            boomplan.register_solver,
            ["contract-test", "qp", lambda settings: None, "a test entry"],
            {},
        ),
        "time_parameterize": (
            boomplan.time_parameterize,
            [result],
            {"v_max": None, "a_max": None, "j_max": None, "tip_speed_max": None},
        ),
        "time_parameterize (engine)": (boomplan.time_parameterize, [result], {"engine": "toppra"}),
        "evaluate_timed": (boomplan.evaluate_timed, [timed, 100.0], {}),
        "TimedTrajectory.at": (timed.at, [[0.0, 0.1]], {}),
        "TimedTrajectory.sample": (timed.sample, [100.0], {}),
        "TimedTrajectory.to_joint_trajectory": (timed.to_joint_trajectory, [10.0], {}),
        "TimedTrajectory.to_csv": (timed.to_csv, [folder / "q.csv", 10.0], {}),
        "plan_many": (
            boomplan.plan_many,
            [boom, q_paper, [path]],
            {"executor": threads, "progress": False, "method": "wni"},
        ),
        "bundled_urdf": (boomplan.bundled_urdf, ["pump_boom_6"], {}),
        "evaluate": (boomplan.evaluate, [result, 1.0], {}),
        "line": (boomplan.line, [[1.0, 2.0, 3.0], [0.2, 0.0, 0.0], 0.1], {}),
        "polyline": (boomplan.polyline, [[[0, 0, 0], [0.2, 0, 0]], 0.1], {}),
        "load_boom": (
            boomplan.load_boom,
            [boomplan.bundled_urdf("pump_boom_6"), "tip", "slew"],
            {},
        ),
        "make_step_solver": (boomplan.make_step_solver, ["qp", "daqp-native", None], {}),
        "method_settings": (boomplan.method_settings, ["awni"], {"threshold": 0.05}),
        "paper_boom": (boomplan.paper_boom, [], {}),
        "second_boom": (boomplan.second_boom, [], {}),
        "plan": (
            boomplan.plan,
            [boom, q_paper, path, "wni", "closed-form", None],
            {
                "tolerance": 1e-4,
                "max_iterations": 50,
                "max_step": 0.1,
                "solver_settings": None,
                "fallback": None,
                "step_solver": None,
            },
        ),
        "plan (QP options)": (
            boomplan.plan,
            [boom, q_paper, path, "awni", "qp", "daqp-native"],
            {"threshold": 0.05, "max_working": 4, "lock_directions": True, "weights": None},
        ),
        "BoomModel": (boomplan.BoomModel, [boom.pinocchio_model, "tip", "slew"], {}),
        "TipPath": (boomplan.TipPath, [np.array([[0.0, 0, 0], [0.1, 0, 0]]), (0, 1)], {}),
        "BoomModel.tip_position": (boom.tip_position, [q_paper], {}),
        "BoomModel.tip_kinematics": (boom.tip_kinematics, [q_paper], {}),
        "BoomModel.position_jacobian": (boom.position_jacobian, [q_paper], {}),
        "BoomModel.mass_matrix": (boom.mass_matrix, [q_paper], {}),
        "BoomModel.joint_torques": (boom.joint_torques, [q_paper, zeros, zeros], {}),
        "BoomModel.joint_torques_many": (
            boom.joint_torques_many,
            [np.tile(q_paper, (3, 1)), np.zeros((3, 7)), np.zeros((3, 7))],
            {},
        ),
        "BoomModel.mass_matrix_diagonals": (
            boom.mass_matrix_diagonals,
            [np.tile(q_paper, (3, 1))],
            {},
        ),
        "BoomModel.gravity_torques": (boom.gravity_torques, [q_paper], {}),
        "BoomModel.check_configuration": (boom.check_configuration, [q_paper], {}),
        "BoomModel.check_configurations": (
            boom.check_configurations,
            [np.tile(q_paper, (3, 1))],
            {},
        ),
        "process_pool": (boomplan.process_pool, [2], {}),
        "BoomModel.within_limits": (boom.within_limits, [q_paper], {}),
        "BoomModel.index": (boom.index, ["boom1"], {}),
        "BoomModel.q_from_degrees": (boom.q_from_degrees, [0.0, [75, 140, 150, 150, 130, 90]], {}),
        "BoomModel.q_from_degrees_vector": (
            boom.q_from_degrees_vector,
            [[0, 75, 140, 150, 150, 130, 90]],
            {},
        ),
        "BoomModel.to_degrees": (boom.to_degrees, [q_paper], {}),
        "HalfSpace": (boomplan.HalfSpace, [[0.0, 0.0, 1.0], 0.0], {"name": "floor"}),
        "Ground": (boomplan.Ground, [0.0], {"name": "ground"}),
        "Box": (boomplan.Box, [[40, -15, 0], [60, 15, 30]], {"name": "building"}),
        "Capsule": (boomplan.Capsule, [[0, 0, 0], [1, 0, 0], 0.5], {"name": "line"}),
        "load_obstacles": (boomplan.load_obstacles, [obstacles], {}),
        "TipController": (boomplan.TipController, [boom, q_paper], {}),
        "load_boom_xml": (
            boomplan.load_boom_xml,
            [boomplan.bundled_urdf("pump_boom_6").read_text(), "tip", "slew"],
            {},
        ),
    }


def test_every_public_callable_is_in_the_table(valid_calls):
    covered = {name.split(" ")[0] for name in valid_calls}
    public = {
        name
        for name in boomplan.__all__
        if callable(getattr(boomplan, name))
        and not (
            inspect.isclass(getattr(boomplan, name))
            and issubclass(getattr(boomplan, name), Exception)
        )
    }
    assert public - RECORDS - NOT_YET_COVERED <= covered, sorted(
        public - RECORDS - NOT_YET_COVERED - covered
    )


def _calls(valid_calls):
    for name, (function, args, kwargs) in valid_calls.items():
        for i in range(len(args)):
            for bad in BAD_VALUES:
                yield name, f"arg {i}", function, [*args[:i], bad, *args[i + 1 :]], kwargs
        for key in kwargs:
            for bad in BAD_VALUES:
                yield name, key, function, args, {**kwargs, key: bad}


def _parameter(function: Callable[..., Any], where: str) -> str:
    """The name of the argument ``where`` ("arg i" or a keyword) of ``function``."""
    if not where.startswith("arg "):
        return where
    target = function.func if isinstance(function, functools.partial) else function
    try:
        names = list(inspect.signature(target).parameters)
    except (TypeError, ValueError):  # a builtin without a signature
        return where
    return names[int(where.split()[1])]


def _names_the_fault(message: str, parameter: str, bad: Any) -> bool:
    """The message names the argument, or shows what it was given (its value or type, the
    file it names, the key or entry at fault), or says what it got."""
    shown = [parameter, parameter.replace("_", " "), type(bad).__name__, repr(bad)[:12], "got "]
    if isinstance(bad, str):
        shown.append(bad)
    elif isinstance(bad, dict):
        shown += [repr(key) for key in bad]
    elif isinstance(bad, list | np.ndarray) and not isinstance(bad, str):
        shown += [str(item) for item in np.ravel(np.asarray(bad, dtype=object))[:3]]
    return any(text in message for text in shown)


def test_bad_inputs_raise_only_boomplan_errors(valid_calls, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # a bad value such as "x" is a valid output file name
    leaks, unnamed = [], []
    for name, where, function, args, kwargs in _calls(valid_calls):
        try:
            function(*args, **kwargs)
        except boomplan.BoomplanError as error:
            bad = args[int(where.split()[1])] if where.startswith("arg") else kwargs[where]
            if not _names_the_fault(str(error), _parameter(function, where), bad):
                unnamed.append(f"{name}({where}={_short(args, kwargs, where)}): {error}")
        except Exception as error:  # anything else is a leak: the point of the test
            leaks.append(
                f"{name}({where}={_short(args, kwargs, where)}): {type(error).__name__}: {error}"
            )
    assert not leaks, "\n".join(leaks[:40]) + f"\n({len(leaks)} in all)"
    assert not unnamed, "\n".join(unnamed[:40]) + f"\n({len(unnamed)} in all)"


def test_the_arguments_kept_fixed_in_the_table_are_checked_too(boom, q_paper, tmp_path):
    """view()'s viewer and open_browser (a valid value starts a server or a browser)."""
    path = boomplan.line(boom.tip_position(q_paper), [0.2, 0.0, 0.0])
    result = boomplan.plan(boom, q_paper, path, method="wni", formulation="closed-form")
    pytest.importorskip("meshcat")
    for bad in ("x", 3, object()):
        with pytest.raises(boomplan.InvalidInputError, match="viewer must be"):
            boomplan.view(result, viewer=bad)
    for bad in ("x", 2, None):
        with pytest.raises(boomplan.InvalidInputError, match="open_browser"):
            boomplan.view(result, viewer=None, open_browser=bad)


def _short(args, kwargs, where) -> str:
    value = args[int(where.split()[1])] if where.startswith("arg") else kwargs[where]
    return repr(value)[:40]
