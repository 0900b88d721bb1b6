"""BoomModel and load_boom name the argument at fault (issue 13, defect 10).

Pinocchio's bindings raise Boost.Python.ArgumentError, ValueError or TypeError
for a malformed configuration; boomplan raises InvalidInputError instead.
"""

from __future__ import annotations

import numpy as np
import pytest

import boomplan
from boomplan.errors import InvalidInputError
from boomplan.paper.cases import paper_case

BAD_VECTORS = [None, "abc", b"xyz", [1.0, 2.0], np.zeros(3), np.zeros((7, 1)), [object()] * 7]


@pytest.mark.parametrize("value", BAD_VECTORS, ids=repr)
@pytest.mark.parametrize(
    "call",
    [
        lambda b, v: b.tip_position(v),
        lambda b, v: b.tip_kinematics(v),
        lambda b, v: b.position_jacobian(v),
        lambda b, v: b.mass_matrix(v),
        lambda b, v: b.gravity_torques(v),
        lambda b, v: b.joint_torques(v, np.zeros(b.nq), np.zeros(b.nq)),
        lambda b, v: b.joint_torques(np.zeros(b.nq), v, np.zeros(b.nq)),
        lambda b, v: b.joint_torques(np.zeros(b.nq), np.zeros(b.nq), v),
        lambda b, v: b.within_limits(v),
        lambda b, v: b.to_degrees(v),
        lambda b, v: b.check_configuration(v),
        lambda b, v: b.q_from_degrees_vector(v),
        lambda b, v: b.q_from_degrees(slew=0, boom=[v] * 6),
    ],
)
def test_model_methods_raise_invalid_input(boom, call, value):
    with pytest.raises(InvalidInputError):
        call(boom, value)


@pytest.mark.parametrize("path", [None, b"urdf/pump_boom_6.urdf", 3, 2.5, ["a.urdf"]], ids=repr)
def test_load_boom_refuses_what_is_not_a_path(path):
    with pytest.raises(InvalidInputError, match="URDF file path"):
        boomplan.load_boom(path)


@pytest.mark.parametrize("kwargs", [{"tip": None}, {"tip": 3}, {"slew": 1}], ids=repr)
def test_load_boom_refuses_names_that_are_not_strings(kwargs):
    with pytest.raises(InvalidInputError, match="must be"):
        boomplan.load_boom(boomplan.bundled_urdf("pump_boom_6"), **kwargs)


@pytest.mark.parametrize("bad", [None, 6, ("x",)], ids=repr)
def test_names_that_are_not_strings(boom, bad):
    with pytest.raises(InvalidInputError):
        boom.index(bad)
    with pytest.raises(InvalidInputError):
        boomplan.bundled_urdf(bad)
    with pytest.raises(InvalidInputError):
        boomplan.BoomModel(bad)


@pytest.mark.parametrize("side", ["lower", "upper"])
@pytest.mark.parametrize("excess", [1e-12, 5e-10, 1e-9])
def test_a_start_just_outside_a_limit_is_put_on_it(boom, side, excess):
    case = paper_case(3)
    q0 = case.start(boom)
    i = boom.index("boom2")
    q0[i] = boom.lower[i] - excess if side == "lower" else boom.upper[i] + excess
    checked = boom.check_configuration(q0)
    assert checked[i] == getattr(boom, side)[i]
    path = boomplan.line(boom.tip_position(q0), [0.0, 0.0, 0.3])
    result = boomplan.plan(boom, q0, path, method="wni", formulation="closed-form")
    assert np.all(result.q[0] >= boom.lower) and np.all(result.q[0] <= boom.upper)
    with pytest.raises(InvalidInputError, match="outside its limits"):
        q0[i] += 2e-9 if side == "upper" else -2e-9
        boom.check_configuration(q0)


def test_configurations_are_checked_as_each_row_would_be(boom):
    """check_configurations (plan_many's starts, in one pass) gives what check_configuration
    gives row by row: the same rows bit for bit (a row within LIMIT_TOLERANCE of a limit
    put on it), and for a bad row the error check_configuration raises, naming the row."""
    rng = np.random.default_rng(7)
    rows = rng.uniform(boom.lower, boom.upper, size=(20, boom.nq))
    i = boom.index("boom2")
    rows[3, i] = boom.upper[i] + 5e-10
    rows[5, i] = boom.lower[i] - 1e-12
    checked = boom.check_configurations(rows)
    expected = np.array([boom.check_configuration(q) for q in rows])
    assert checked.tobytes() == expected.tobytes() and checked[3, i] == boom.upper[i]
    for k, value, fault in ((4, boom.upper[i] + 2e-9, "outside its limits"), (9, np.nan, "nan")):
        bad = rows.copy()
        bad[k, i] = value
        with pytest.raises(InvalidInputError, match=rf"starts\[{k}\]: joint boom2 .*{fault}"):
            boom.check_configurations(bad)
    bad = rows.copy()
    bad[2, 0] = np.inf  # the slew's limits may be wide; inf is never a configuration
    with pytest.raises(InvalidInputError, match=r"starts\[2\]: joint slew is inf"):
        boom.check_configurations(bad)
    for shape in ((boom.nq,), (3, boom.nq + 1)):
        with pytest.raises(InvalidInputError, match="got shape"):
            boom.check_configurations(np.zeros(shape))
