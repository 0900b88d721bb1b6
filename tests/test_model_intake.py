"""Loading booms the way robotics users hold them: URDF text, pin.Model, locked joints."""

from __future__ import annotations

import importlib.metadata
import logging
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from bad_urdfs import BAD_URDFS, BASE_TEXT, BadUrdf

import boomplan
from boomplan import BoomFileError, BoomModelError, InvalidInputError, UnknownJointError
from boomplan.model.urdf_builder import boom_urdf, uniform_boom_sections


def _robots() -> Path | None:
    """example-robot-data's robots folder, or None without the package."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        return None
    root = Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots")))
    return root if root.is_dir() else None


ROBOTS = _robots()
needs_robots = pytest.mark.skipif(ROBOTS is None, reason="example-robot-data is not installed")


def _case3(boom: boomplan.BoomModel):
    q0 = boom.q_from_degrees(slew=0, boom=[75, 140, 150, 150, 130, 90])
    return q0, boomplan.line(boom.tip_position(q0), delta=[10.0, 0, 0], step=0.1)


# ------------------------------------------------------------------ URDF text
def test_urdf_text_plans_exactly_as_the_file():
    from_file = boomplan.paper_boom()
    from_text = boomplan.load_boom_xml(BASE_TEXT)
    assert from_text.source is None and from_text.urdf_text == BASE_TEXT
    assert from_text.joint_names == from_file.joint_names
    q0, path = _case3(from_file)
    for method, formulation in (("awni", "qp"), ("wni", "closed-form")):
        a = boomplan.plan(from_file, q0, path, method=method, formulation=formulation)
        b = boomplan.plan(from_text, q0, path, method=method, formulation=formulation)
        assert a.status == b.status == boomplan.PlanStatus.COMPLETED
        np.testing.assert_array_equal(a.q, b.q)  # the same document, the same model
        assert [e.as_dict() for e in a.events] == [e.as_dict() for e in b.events]


@pytest.mark.parametrize("case", BAD_URDFS, ids=lambda c: c.name)
def test_urdf_text_gets_every_check_of_the_file(case: BadUrdf):
    data = case.build()
    with pytest.raises(case.error, match=case.match) as caught:
        boomplan.load_boom_xml(data, **case.load)
    line = case.expected_line(data)
    if line is not None:
        assert caught.value.line == line
        assert str(caught.value).startswith(f"<URDF text>:{line}: ")


def test_load_boom_given_text_or_a_non_path_says_what_to_call():
    with pytest.raises(InvalidInputError, match="load_boom_xml") as caught:
        boomplan.load_boom(BASE_TEXT)
    assert len(str(caught.value)) < 200  # not the whole document
    with pytest.raises(InvalidInputError, match="load_boom_xml"):
        boomplan.load_boom(BASE_TEXT.encode())  # type: ignore[arg-type]
    model = boomplan.paper_boom().pinocchio_model
    with pytest.raises(InvalidInputError, match="from_pinocchio"):
        boomplan.load_boom(model)  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="file path"):
        boomplan.load_boom(42)  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="text"):
        boomplan.load_boom_xml(Path("boom.urdf"))  # type: ignore[arg-type]


# ------------------------------------------------------------------ pin.Model
def test_from_pinocchio_copies_the_model():
    reference = boomplan.paper_boom()
    source = pin.buildModelFromXML(BASE_TEXT)
    boom = boomplan.BoomModel.from_pinocchio(source, tip="tip", slew="slew")
    q0, _ = _case3(reference)
    source.upperPositionLimit[:] = 0.1
    source.lowerPositionLimit[:] = -0.1
    source.jointPlacements[2] = pin.SE3(np.eye(3), np.array([5.0, 0, 0]))
    np.testing.assert_array_equal(boom.upper, reference.upper)
    np.testing.assert_array_equal(boom.lower, reference.lower)
    np.testing.assert_array_equal(boom.tip_position(q0), reference.tip_position(q0))
    assert boom.pinocchio_model is not source


def test_from_pinocchio_runs_the_model_checks():
    model = pin.buildModelFromXML(BASE_TEXT)
    with pytest.raises(boomplan.UnknownFrameError, match="no frame 'nib'"):
        boomplan.BoomModel.from_pinocchio(model, tip="nib")
    model.inertias[3] = pin.Inertia.Zero()
    with pytest.raises(BoomModelError, match="'boom2' carries no mass"):
        boomplan.BoomModel.from_pinocchio(model)
    with pytest.raises(InvalidInputError, match=r"pinocchio\.Model"):
        boomplan.BoomModel.from_pinocchio(BASE_TEXT)  # type: ignore[arg-type]


# ------------------------------------------------------------ zero-mass links
def _with_tool_flange(mass: str, inertia: str = 'ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"'):
    """The paper's boom with a link 'nozzle' fixed 0.5 m beyond the tip."""
    flange = (
        f'  <link name="nozzle"><inertial><mass value="{mass}"/>'
        f"<inertia {inertia}/></inertial></link>\n"
        '  <joint name="nozzle_mount" type="fixed"><parent link="tip"/><child link="nozzle"/>'
        '<origin xyz="0.5 0 0"/></joint>\n</robot>'
    )
    return BASE_TEXT.replace("</robot>", flange)


def test_zero_mass_frame_links_are_accepted():
    boom = boomplan.load_boom_xml(_with_tool_flange("0"), tip="nozzle")
    reference = boomplan.paper_boom()
    q0, _ = _case3(reference)
    # The flange sits 0.5 m along the tip frame's x axis (independent FK on the reference).
    pin.forwardKinematics(
        reference.pinocchio_model, data := reference.pinocchio_model.createData(), q0
    )
    tip = pin.updateFramePlacement(reference.pinocchio_model, data, reference._tip_id)
    np.testing.assert_allclose(boom.tip_position(q0), tip.act(np.array([0.5, 0, 0])), atol=1e-12)
    np.testing.assert_allclose(boom.mass_matrix(q0), reference.mass_matrix(q0), rtol=1e-12)


def test_zero_mass_with_inertia_and_negative_mass_are_refused():
    text = _with_tool_flange("0", 'ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"')
    with pytest.raises(BoomFileError, match="'nozzle': mass 0 kg with a non-zero inertia"):
        boomplan.load_boom_xml(text)
    with pytest.raises(BoomFileError, match=r"'nozzle': mass -1\.0 kg must be positive"):
        boomplan.load_boom_xml(_with_tool_flange("-1"))


@needs_robots
def test_ur5_loads_with_zero_mass_frames_and_plans_a_wni_line():
    assert ROBOTS is not None
    boom = boomplan.load_boom(ROBOTS / "ur_description/urdf/ur5_robot.urdf", tip="tool0", slew=None)
    assert boom.nq == 6
    q0 = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.3])
    path = boomplan.line(boom.tip_position(q0), delta=[0.1, 0.05, -0.05], step=0.01)
    result = boomplan.plan(boom, q0, path, method="wni", formulation="qp")
    assert result.status == boomplan.PlanStatus.COMPLETED, result.message
    tips = np.array([boom.tip_position(q) for q in result.q])  # fresh FK, not the planner's
    assert np.max(np.linalg.norm(tips - path.points, axis=1)) <= 1e-4


# ------------------------------------------------------------- locked joints
PANDA_FINGERS = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}
PANDA_HOME = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


@needs_robots
def test_panda_is_refused_with_its_prismatic_fingers_and_plans_with_them_locked():
    assert ROBOTS is not None
    urdf = ROBOTS / "panda_description/urdf/panda.urdf"
    with pytest.raises(BoomFileError, match="'panda_finger_joint1' is of type 'prismatic'"):
        boomplan.load_boom(urdf, tip="panda_hand_tcp", slew=None)
    boom = boomplan.load_boom(urdf, tip="panda_hand_tcp", slew=None, locked_joints=PANDA_FINGERS)
    assert boom.nq == 7 and dict(boom.locked_joints) == PANDA_FINGERS
    path = boomplan.line(boom.tip_position(PANDA_HOME), delta=[0.05, 0.05, 0.05], step=0.01)
    result = boomplan.plan(boom, PANDA_HOME, path, method="wni", formulation="qp")
    assert result.status == boomplan.PlanStatus.COMPLETED, result.message
    tips = np.array([boom.tip_position(q) for q in result.q])
    assert np.max(np.linalg.norm(tips - path.points, axis=1)) <= 1e-4


@needs_robots
def test_a_locked_revolute_joint_holds_its_value():
    assert ROBOTS is not None
    urdf = ROBOTS / "panda_description/urdf/panda.urdf"
    locked = {**PANDA_FINGERS, "panda_joint7": 0.5}
    boom = boomplan.load_boom(urdf, tip="panda_hand_tcp", slew=None, locked_joints=locked)
    assert "panda_joint7" not in boom.joint_names
    # Independent: the full model's FK with joint 7 at 0.5 and the fingers at 0.
    full = pin.buildModelFromUrdf(str(urdf))
    data = full.createData()
    q_full = pin.neutral(full)
    q_full[:7] = [*PANDA_HOME[:6], 0.5]
    pin.framesForwardKinematics(full, data, q_full)
    expected = data.oMf[full.getFrameId("panda_hand_tcp")].translation
    np.testing.assert_allclose(boom.tip_position(PANDA_HOME[:6]), expected, atol=1e-12)


def test_locked_joints_are_checked():
    with pytest.raises(UnknownJointError, match="locked joint 'boom9'"):
        boomplan.load_boom_xml(BASE_TEXT, locked_joints={"boom9": 0.0})
    with pytest.raises(InvalidInputError, match="'boom6' = 9 is outside its limits"):
        boomplan.load_boom_xml(BASE_TEXT, locked_joints={"boom6": 9.0})
    with pytest.raises(InvalidInputError, match="finite"):
        boomplan.load_boom_xml(BASE_TEXT, locked_joints={"boom6": float("nan")})
    with pytest.raises(InvalidInputError, match="mapping"):
        boomplan.load_boom_xml(BASE_TEXT, locked_joints=["boom6"])  # type: ignore[arg-type]
    boom = boomplan.load_boom_xml(BASE_TEXT, locked_joints={"boom6": np.radians(90)})
    assert boom.boom_joint_names == ("boom1", "boom2", "boom3", "boom4", "boom5")


# ------------------------------------------------------- 3-joint AWNI default
def test_a_three_joint_boom_plans_awni_with_default_options():
    boom = boomplan.load_boom_xml(boom_urdf("short", uniform_boom_sections(3, total_length=30.0)))
    assert len(boom.boom_indices) == 3
    q0 = boom.q_from_degrees(slew=0, boom=[40, 100, 100])
    path = boomplan.line(boom.tip_position(q0), delta=[0, 0, 1.0], step=0.1)
    result = boomplan.plan(boom, q0, path, method="awni")
    assert result.status == boomplan.PlanStatus.COMPLETED, result.message
    assert result.settings["max_working"] == 3
    with pytest.raises(InvalidInputError, match="between 1 and 3"):
        boomplan.plan(boom, q0, path, method="awni", max_working=4)  # asked for: still refused


# ------------------------------------------------------------------- logging
def test_plans_are_logged_not_printed(caplog, capfd):
    logger = logging.getLogger("boomplan")
    root_handlers = list(logging.getLogger().handlers)
    boom = boomplan.paper_boom()
    q0, path = _case3(boom)
    with caplog.at_level(logging.DEBUG, logger="boomplan"):
        result = boomplan.plan(boom, q0, path, method="awni")
    records = [r for r in caplog.records if r.name == "boomplan"]
    logged = [r.boomplan_event for r in records if hasattr(r, "boomplan_event")]
    assert logged == list(result.events) and len(logged) > 0
    kinds = {e.kind for e in logged}
    assert boomplan.EventKind.SWITCH_OFF in kinds or boomplan.EventKind.SWITCH_ON in kinds
    for record in records:
        if hasattr(record, "boomplan_event"):
            kind = record.boomplan_event.kind
            info = kind in (
                "switch_on",
                "switch_off",
                "direction_lock",
                "stop",
                "threshold",
                "working_set_change",
            )
            assert record.levelno == (logging.INFO if info else logging.DEBUG)
    assert "completed" in records[-1].getMessage()
    out, err = capfd.readouterr()
    assert out == "" and err == ""
    assert all(isinstance(h, logging.NullHandler) for h in logger.handlers)
    assert logging.getLogger().handlers == root_handlers


def test_a_file_name_with_a_less_than_sign_is_still_a_path(tmp_path):
    odd = tmp_path / "boom<6>.urdf"
    odd.write_text(BASE_TEXT)
    assert boomplan.load_boom(str(odd)).nq == 7
