"""The compiled dynamics rows that :func:`boomplan.evaluate` reads
(:func:`boomplan.planning.kernel.kernel_dynamics`): the diagonal of M(q) by CRBA and the
RNEA torques at many states in one C++ call. They must be what Pinocchio's Python
bindings give row by row (``BoomModel.mass_matrix_diagonals``, ``joint_torques_many``),
to the bit, and evaluate must not depend on which of the two ran."""

from __future__ import annotations

import dataclasses
import os

import numpy as np
import pinocchio as pin
import pytest
from conftest import random_configurations

import boomplan
from boomplan.paper.cases import CASES
from boomplan.planning import kernel as kernel_module

if not kernel_module.kernel_available() or not hasattr(kernel_module._native, "dynamics_rows"):
    if os.environ.get("CI"):
        pytest.fail("the compiled kernel boomplan._newton_kernel is not built", pytrace=False)
    pytest.skip("the compiled kernel is not built (or BOOMPLAN_KERNEL)", allow_module_level=True)


def _states(boom: boomplan.BoomModel, rows: int, seed: int) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)
    q = random_configurations(boom, rows, seed)
    return q, rng.normal(0.0, 0.3, q.shape), rng.normal(0.0, 2.0, q.shape)


@pytest.mark.parametrize("which", ["paper", "second"])
def test_the_kernels_dynamics_rows_are_pinocchios_row_by_row_to_the_bit(boom, boom5, which):
    """Poses over the joints' whole range, speeds and accelerations well past a boom's
    (gravity, Coriolis and inertia terms all count), on the 7- and the 6-joint boom."""
    model = boom if which == "paper" else boom5
    q, v, a = _states(model, 60, seed=11)
    diagonals, torques = kernel_module.kernel_dynamics(model, q, v, a)
    assert diagonals.shape == torques.shape == q.shape
    assert np.array_equal(diagonals, model.mass_matrix_diagonals(q))
    assert np.array_equal(torques, model.joint_torques_many(q, v, a))
    # Not a constant: each row is its own state's.
    assert np.unique(torques[:, 1]).size == len(q)


def test_evaluate_gives_the_same_figures_with_the_kernel_off(boom, monkeypatch):
    result = boomplan.plan(boom, CASES[3].start(boom), CASES[3].path(boom))
    with_kernel = boomplan.evaluate(result)
    monkeypatch.setenv(kernel_module.KERNEL_ENV, "0")
    midpoints = 0.5 * (result.q[:-1] + result.q[1:])
    assert kernel_module.kernel_dynamics(boom, midpoints, midpoints, midpoints) is None
    without = boomplan.evaluate(result)
    for field in dataclasses.fields(with_kernel):
        mine, python = getattr(with_kernel, field.name), getattr(without, field.name)
        if isinstance(mine, np.ndarray):
            assert np.array_equal(mine, python), field.name
        else:
            assert mine == python, field.name


def test_a_boom_under_another_gravity_is_not_given_the_kernels(boom, q_paper):
    """The kernel's models keep Pinocchio's default gravity: a boom with its own (here the
    Moon's) gets None, and evaluate's torques are its own, not Earth's."""
    model = pin.Model(boom.pinocchio_model)
    model.gravity = pin.Motion(np.array([0.0, 0.0, -1.62]), np.zeros(3))
    moon = boomplan.BoomModel(model, tip=boom.tip_frame)
    q, v, a = _states(moon, 5, seed=3)
    assert kernel_module.kernel_dynamics(moon, q, v, a) is None
    assert kernel_module.kernel_dynamics(boom, q, v, a) is not None
    # Still: q at rest with no acceleration holds against 1.62 m/s², not 9.81.
    still = np.zeros_like(q)
    earth = boom.joint_torques_many(q, still, still)
    assert np.allclose(moon.joint_torques_many(q, still, still), earth * 1.62 / 9.81, rtol=1e-9)

    path = boomplan.line(moon.tip_position(q_paper), [1.0, 0.0, 0.0])
    result = boomplan.plan(moon, q_paper, path)
    assert result.ok
    work = boomplan.evaluate(result).actuator_work
    on_earth = boomplan.evaluate(dataclasses.replace(result, boom=boom)).actuator_work
    assert work < 0.5 * on_earth


def _other_boom(boom: boomplan.BoomModel, which: str) -> boomplan.BoomModel:
    """Booms whose models hold what the bundled ones leave at zero or aligned: rotor
    armature (a diagonal term of CRBA and RNEA), boom axes off x/y/z (RevoluteUnaligned),
    a locked joint (buildReducedModel merges its body into its parent's inertia)."""
    if which == "armature":
        model = pin.Model(boom.pinocchio_model)
        model.armature[:] = np.linspace(5.0, 400.0, model.nv)
        return boomplan.BoomModel.from_pinocchio(model, tip=boom.tip_frame)
    if which == "locked":
        return boomplan.load_boom_xml(boom.urdf_text, locked_joints={"boom3": 0.4})
    assert boom.urdf_text is not None and boom.urdf_text.count('<axis xyz="0 -1 0"/>') >= 3
    tilted = boom.urdf_text.replace('<axis xyz="0 -1 0"/>', '<axis xyz="0.28 -0.96 0"/>')
    return boomplan.load_boom_xml(tilted)


@pytest.mark.parametrize("which", ["armature", "locked", "unaligned"])
def test_the_rows_are_pinocchios_on_a_model_with_more_in_it(boom, which):
    other = _other_boom(boom, which)
    model = other.pinocchio_model
    if which == "armature":
        assert np.all(model.armature > 0)
    elif which == "locked":
        assert other.nq == boom.nq - 1
    else:
        assert "JointModelRevoluteUnaligned" in {j.shortname() for j in model.joints}
    q, v, a = _states(other, 30, seed=13)
    diagonals, torques = kernel_module.kernel_dynamics(other, q, v, a)
    assert np.array_equal(diagonals, other.mass_matrix_diagonals(q))
    assert np.array_equal(torques, other.joint_torques_many(q, v, a))


def test_rows_of_different_shapes_are_refused(boom):
    q, v, a = _states(boom, 4, seed=5)
    model = kernel_module.kernel_model(boom)
    with pytest.raises(ValueError, match=r"\(K, nq\)"):
        kernel_module._native.dynamics_rows(model, q, v[:3], a)
    with pytest.raises(ValueError, match=r"\(K, nq\)"):
        narrow = [np.ascontiguousarray(x[:, :5]) for x in (q, v, a)]
        kernel_module._native.dynamics_rows(model, *narrow)


@pytest.mark.parametrize("setting", ["0", "1"])
def test_a_plan_with_a_non_finite_row_is_refused_with_the_kernel_as_without(
    boom, monkeypatch, setting
):
    """A PlanResult is not checked when made (dataclasses.replace, a user's own): evaluate's
    CRBA and RNEA refuse a NaN pose (InvalidInputError naming q), whichever runs them; the
    kernel's rows must not turn it into NaN figures."""
    result = boomplan.plan(boom, CASES[1].start(boom), CASES[1].path(boom))
    q = result.q.copy()
    q[3, 2] = np.nan
    monkeypatch.setenv(kernel_module.KERNEL_ENV, setting)
    with (
        np.errstate(invalid="ignore"),
        pytest.raises(boomplan.InvalidInputError, match="q must be finite"),
    ):
        boomplan.evaluate(dataclasses.replace(result, q=q))


def test_the_kernels_dynamics_refuse_what_the_python_rows_refuse(boom):
    q, v, a = _states(boom, 4, seed=7)
    with pytest.raises(boomplan.InvalidInputError, match=r"shape \(K, 7\)"):
        kernel_module.kernel_dynamics(boom, q[0], v[0], a[0])
    v[2, 1] = np.inf
    with pytest.raises(boomplan.InvalidInputError, match="velocity must be finite"):
        kernel_module.kernel_dynamics(boom, q, v, a)
