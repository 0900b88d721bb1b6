"""Bad plan input: a BoomplanError that names the argument, never a ValueError or TypeError."""

from __future__ import annotations

import numpy as np
import pytest

import boomplan
from boomplan import InvalidInputError, SolverUnavailableError, UnknownJointError
from boomplan.cli import main
from boomplan.paths import TipPath


@pytest.fixture(scope="module")
def setup(boom, q_paper):
    return boom, q_paper, boomplan.line(boom.tip_position(q_paper), [1.0, 0.0, 0.0])


def _tip(boom, q):
    return boom.tip_position(q)


#: (id, keyword arguments of plan() replacing the defaults, error class, message regex)
BAD_PLAN_INPUT = [
    ("q0 too short", {"q0": lambda q: q[:3]}, InvalidInputError, "7 joint angles"),
    ("q0 2-D", {"q0": lambda q: np.tile(q, (2, 1))}, InvalidInputError, "got shape \\(2, 7\\)"),
    ("q0 None", {"q0": lambda q: None}, InvalidInputError, "7 joint angles"),
    ("q0 text", {"q0": lambda q: "abc"}, InvalidInputError, "real joint angles"),
    ("q0 strings", {"q0": lambda q: ["a"] * 7}, InvalidInputError, "real joint angles"),
    ("q0 objects", {"q0": lambda q: [object()] * 7}, InvalidInputError, "real joint angles"),
    ("q0 complex", {"q0": lambda q: q + 0j}, InvalidInputError, "real joint angles"),
    ("q0 NaN", {"q0": lambda q: np.r_[q[:6], np.nan]}, InvalidInputError, "boom6 is nan"),
    ("q0 inf", {"q0": lambda q: np.r_[np.inf, q[1:]]}, InvalidInputError, "slew is inf"),
    (
        "q0 outside limits",
        {"q0": lambda q: np.r_[q[:1], np.radians(95), q[2:]]},
        InvalidInputError,
        "boom1 = 95 deg is outside its limits \\[0, 90\\] deg",
    ),
    ("tolerance 0", {"tolerance": 0.0}, InvalidInputError, "tolerance must be a positive"),
    ("tolerance < 0", {"tolerance": -1e-4}, InvalidInputError, "tolerance must be a positive"),
    ("tolerance NaN", {"tolerance": np.nan}, InvalidInputError, "tolerance must be a positive"),
    ("tolerance text", {"tolerance": "x"}, InvalidInputError, "tolerance must be a positive"),
    ("tolerance None", {"tolerance": None}, InvalidInputError, "tolerance must be a positive"),
    ("tolerance >= step / 2", {"tolerance": 0.06}, InvalidInputError, "not below half"),
    ("max_iterations 0", {"max_iterations": 0}, InvalidInputError, "between 1 and 1000"),
    ("max_iterations 2.5", {"max_iterations": 2.5}, InvalidInputError, "must be an integer"),
    ("max_iterations NaN", {"max_iterations": np.nan}, InvalidInputError, "must be an integer"),
    ("max_iterations None", {"max_iterations": None}, InvalidInputError, "must be an integer"),
    ("max_iterations 1e12", {"max_iterations": 10**12}, InvalidInputError, "between 1 and"),
    ("max_step 0", {"max_step": 0}, InvalidInputError, "max_step must be a positive"),
    ("method unknown", {"method": "rrt"}, InvalidInputError, "unknown method 'rrt'"),
    ("method None", {"method": None}, InvalidInputError, "method must be a name"),
    ("formulation unknown", {"formulation": "magic"}, InvalidInputError, "unknown formulation"),
    (
        "closed form with a QP backend",
        {"formulation": "closed-form", "solver": "daqp"},
        InvalidInputError,
        "closed-form variant 'daqp'",
    ),
    (
        "solver not installed",
        {"solver": "clarabel"},
        SolverUnavailableError,
        "not installed; install it with `pip install clarabel`",
    ),
    ("solver unknown", {"solver": "nosuch"}, SolverUnavailableError, "unknown QP solver"),
    ("solver number", {"solver": 3}, SolverUnavailableError, "unknown QP solver 3"),
    (
        "settings on the closed form",
        {"formulation": "closed-form", "solver_settings": {"a": 1}},
        InvalidInputError,
        "QP formulation only",
    ),
    ("fallback number", {"fallback": 3}, InvalidInputError, "fallback must be a step solver"),
    ("fallback unknown", {"fallback": "nosuch"}, SolverUnavailableError, "unknown QP solver"),
    (
        "step_solver object",
        {"step_solver": object()},
        InvalidInputError,
        "step_solver must be a step solver",
    ),
    ("option unknown", {"foo": 1}, InvalidInputError, "unknown option\\(s\\) for method AWNI: foo"),
    ("threshold < 0", {"threshold": -0.1}, InvalidInputError, "threshold must be a positive"),
    ("threshold text", {"threshold": "x"}, InvalidInputError, "threshold must be a positive"),
    (
        "threshold too wide",
        {"threshold": np.radians(50)},
        InvalidInputError,
        "leaves joint boom1 \\(range 90 deg\\) no working range",
    ),
    ("max_working 0", {"max_working": 0}, InvalidInputError, "between 1 and 6"),
    ("max_working 7", {"max_working": 7}, InvalidInputError, "between 1 and 6"),
    ("max_working 2.5", {"max_working": 2.5}, InvalidInputError, "must be an integer"),
    ("max_working text", {"max_working": "4"}, InvalidInputError, "must be an integer"),
    ("weights too few", {"weights": [1, 2, 3]}, InvalidInputError, "6 positive numbers"),
    ("weights text", {"weights": ["a"] * 6}, InvalidInputError, "weights must be numbers"),
    ("weights NaN", {"weights": [np.nan] * 6}, InvalidInputError, "weights must be finite"),
    ("weights scalar", {"weights": 3.0}, InvalidInputError, "one per boom joint"),
    ("weights negative", {"weights": [-1] * 6}, InvalidInputError, "6 positive numbers"),
    ("ramp_steps 1.5", {"ramp_steps": 1.5}, InvalidInputError, "ramp_steps must be an integer"),
    ("ramp_steps < 0", {"ramp_steps": -1}, InvalidInputError, "at least 0"),
    ("slew_weight 0", {"slew_weight": 0}, InvalidInputError, "slew_weight must be a positive"),
    ("slew_weight text", {"slew_weight": "x"}, InvalidInputError, "slew_weight must be a positive"),
    ("state_weights < 0", {"state_weights": [-1] * 6}, InvalidInputError, "non-negative"),
    ("initial joint unknown", {"initial_working": ["boom9"]}, UnknownJointError, "boom9"),
    ("initial joint slew", {"initial_working": ["slew"]}, InvalidInputError, "not a boom joint"),
    ("initial joint number", {"initial_working": [3]}, InvalidInputError, "joint names"),
    (
        "too many initial joints",
        {"initial_working": ["boom2", "boom3", "boom4", "boom5", "boom6"]},
        InvalidInputError,
        "exceed max_working = 4",
    ),
    ("boom None", {"boom": None}, InvalidInputError, "boom must be a BoomModel"),
    ("path None", {"path": None}, InvalidInputError, "path must be a TipPath"),
    (
        "path away from the tip",
        {"path": lambda boom, q: boomplan.line(_tip(boom, q) + 5.0, [1.0, 0, 0])},
        InvalidInputError,
        "the path starts 8.66 m from the tip",
    ),
    (
        "path without sub-trajectories",
        {"path": lambda boom, q: TipPath(_tip(boom, q)[None, :], (0,))},
        InvalidInputError,
        "no sub-trajectory",
    ),
]


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [case[1:] for case in BAD_PLAN_INPUT],
    ids=[case[0] for case in BAD_PLAN_INPUT],
)
def test_bad_plan_input_is_refused(setup, kwargs, error, match):
    boom, q_paper, path = setup
    args = {"boom": boom, "q0": q_paper, "path": path, "method": "awni"} | kwargs
    if callable(args["q0"]):
        args["q0"] = args["q0"](q_paper)
    if callable(args["path"]):
        args["path"] = args["path"](boom, q_paper)
    with pytest.raises(error, match=match) as info:
        boomplan.plan(args.pop("boom"), args.pop("q0"), args.pop("path"), **args)
    assert isinstance(info.value, boomplan.BoomplanError)


def test_a_single_joint_name_is_one_name_not_its_letters(setup):
    boom, q_paper, path = setup
    result = boomplan.plan(boom, q_paper, path, method="awni", initial_working="boom6")
    initial = [e.joint for e in result.events_of(boomplan.EventKind.SWITCH_ON) if e.step == 0]
    assert initial == ["boom6"]


@pytest.mark.parametrize(
    ("build", "match"),
    [
        (lambda p: boomplan.line(p, [1.0, 0, 0], step=0.0), "path step must be a positive"),
        (lambda p: boomplan.line(p, [1.0, 0, 0], step=-0.1), "path step must be a positive"),
        (lambda p: boomplan.line(p, [1.0, 0, 0], step=np.nan), "path step must be a positive"),
        (lambda p: boomplan.line(p, [0.0, 0, 0]), "zero length"),
        (lambda p: boomplan.line(p, [np.nan, 0, 0]), "move must be finite"),
        (lambda p: boomplan.line(p, [1.0, 0]), "3 numbers"),
        (lambda p: boomplan.line([np.inf, 0, 0], [1.0, 0, 0]), "start must be finite"),
        (lambda p: boomplan.polyline([p]), "at least two points"),
        (lambda p: boomplan.polyline([p, p, p + 1.0]), "segment 0 .* zero length"),
        (lambda p: TipPath(np.array([p, [np.nan, 0, 0]]), (0, 1)), "path points must be finite"),
        (lambda p: TipPath(np.array([p, p]), (0, 1)), "sub-trajectory 1 has zero length"),
        (lambda p: TipPath(np.array([p[:2], p[:2] + 1]), (0, 1)), "array \\(N\\+1, 3\\)"),
        (lambda p: TipPath(np.array([p, p + 1]), (0, 5)), "corners"),
        # 10 m in 1e-12 m steps would be 1e13 targets: refused before any memory is taken.
        (lambda p: boomplan.line(p, [10.0, 0, 0], step=1e-12), "more than 100000 sub-traj"),
    ],
)
def test_bad_paths_are_refused(q_paper, boom, build, match):
    with pytest.raises(InvalidInputError, match=match):
        build(boom.tip_position(q_paper))


def test_a_path_from_a_list_is_read_only_floats(boom, q_paper):
    p = boom.tip_position(q_paper)
    path = TipPath([list(p), list(p + 1.0)], (0, 1))
    assert path.points.dtype == float and not path.points.flags.writeable


@pytest.mark.parametrize(
    "argv",
    [
        ["plan", "--case", "3", "--tolerance-mm", "100"],
        ["plan", "--case", "3", "--threshold-deg", "60"],
        ["plan", "--case", "3", "--max-working", "0"],
        ["plan", "--case", "3", "--formulation", "closed-form", "--solver", "daqp"],
        ["plan", "--case", "3", "--solver", "clarabel"],
        ["plan", "--start-deg", "0,75,140,150,150,130,90", "--move", "0,0,0"],
        ["plan", "--start-deg", "a,b", "--move", "1,0,0"],
        ["plan", "--case", "3", "--tip-speed", "0"],
        ["plan", "--case", "3", "--step-mm", "1e-9"],
        ["info", "--tip", "nozzle"],
        ["info", "--slew", "boom3"],
    ],
)
def test_cli_bad_input_is_one_line_and_exit_2(argv, capsys):
    # In process (test_cli.py runs the command in a subprocess): an exception other than
    # a BoomplanError would escape main() and fail the test.
    assert main(argv) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("boomplan: error: "), err
