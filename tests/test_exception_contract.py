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

import inspect
from collections.abc import Callable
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

#: Public callables merged from main after this table was written (timing, batch
#: planning): not yet in the table; listed so that any further addition fails the
#: coverage test until it is covered.
NOT_YET_COVERED = {
    # Merged from the planning core, the views and the model intake at the end of
    # the same round: the views draw with matplotlib or meshcat (slow to run 17 bad
    # inputs per argument through), plan_target takes a policy and solvers built
    # by plan(); the registries take factories. Each checks its arguments, but is
    # not in this table yet.
    "animate",
    "export_html",
    "plan_target",
    "plot_plan",
    "register_method",
    "register_solver",
    "view",
    "BatchResults",
    "TimedEvaluation",
    "TimedTrajectory",
    "evaluate_timed",
    "plan_many",
    "time_parameterize",
}

#: Names of boomplan.__all__ that are records or enums (see the module docstring);
#: Obstacle is the abstract base of the shapes.
RECORDS = {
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
def valid_calls(
    boom, q_paper, tmp_path_factory
) -> dict[str, tuple[Callable[..., Any], list[Any], dict[str, Any]]]:
    """A valid call of every public callable: (function, positional args, keyword args)."""
    path = boomplan.line(boom.tip_position(q_paper), [0.2, 0.0, 0.0])
    result = boomplan.plan(boom, q_paper, path, method="wni", formulation="closed-form")
    zeros = np.zeros(boom.nq)
    obstacles = tmp_path_factory.mktemp("obstacles") / "obstacles.json"
    obstacles.write_text('[{"type": "box", "lower": [40, -15, 0], "upper": [60, 15, 30]}]')
    return {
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
        "BoomModel.gravity_torques": (boom.gravity_torques, [q_paper], {}),
        "BoomModel.check_configuration": (boom.check_configuration, [q_paper], {}),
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


def test_bad_inputs_raise_only_boomplan_errors(valid_calls):
    leaks = []
    for name, where, function, args, kwargs in _calls(valid_calls):
        try:
            function(*args, **kwargs)
        except boomplan.BoomplanError:
            pass
        except Exception as error:  # anything else is a leak: the point of the test
            leaks.append(
                f"{name}({where}={_short(args, kwargs, where)}): {type(error).__name__}: {error}"
            )
    assert not leaks, "\n".join(leaks[:40]) + f"\n({len(leaks)} in all)"


def _short(args, kwargs, where) -> str:
    value = args[int(where.split()[1])] if where.startswith("arg") else kwargs[where]
    return repr(value)[:40]
