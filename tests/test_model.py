"""The URDF boom on Pinocchio against the paper's eq. (1) and independent physics."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import random_configurations

import boomplan
from boomplan.errors import BoomFileError, BoomplanError, UnknownFrameError, UnknownJointError

# The reconstructed Table 1 (shared/boom-parameters.md), written here independently of the URDF.
LENGTHS = np.array([12.0, 10.8, 10.7, 10.0, 9.5, 6.3])
MASSES = np.array([4800.0, 3240.0, 2354.0, 1500.0, 950.0, 410.0])


def paper_eq1(theta0: float, theta: np.ndarray, lengths: np.ndarray = LENGTHS) -> np.ndarray:
    """Eq. (1) of Liu et al. (2023), in the paper's frame (y up): (p_x, p_y, p_z)."""
    cumulative = np.cumsum(theta)
    signs = np.array([(-1.0) ** i for i in range(len(lengths))])  # + − + − + −
    r = np.sum(signs * lengths * np.cos(cumulative))
    height = np.sum(signs * lengths * np.sin(cumulative))
    return np.array([np.cos(theta0) * r, height, np.sin(theta0) * r])


def paper_to_world(p: np.ndarray) -> np.ndarray:
    """Paper (x, y, z) = world (x, z, y)."""
    return np.array([p[0], p[2], p[1]])


def test_tip_matches_paper_eq1_at_random_configurations(boom):
    assert boom.joint_names == ("slew", "boom1", "boom2", "boom3", "boom4", "boom5", "boom6")
    worst = 0.0
    for q in random_configurations(boom, 200, seed=1):
        expected = paper_to_world(paper_eq1(q[0], q[1:]))
        worst = max(worst, float(np.max(np.abs(boom.tip_position(q) - expected))))
    assert worst <= 1e-9


def test_paper_pose_gives_the_papers_tip_point(boom, q_paper):
    # §5.3: the initial end point is (28 048, 3685, 0) mm in the paper's frame.
    np.testing.assert_allclose(boom.tip_position(q_paper), [28.048, 0.0, 3.685], atol=1e-3)


def test_jacobian_matches_central_differences(boom):
    h = 1e-6
    for q in random_configurations(boom, 20, seed=2, margin=1e-3):
        numeric = np.empty((3, boom.nq))
        for i in range(boom.nq):
            dq = np.zeros(boom.nq)
            dq[i] = h
            numeric[:, i] = (boom.tip_position(q + dq) - boom.tip_position(q - dq)) / (2 * h)
        analytic = boom.position_jacobian(q)
        # Central differences: truncation h²/6 · |third derivative| ≤ 1e-12/6 · 60 m ≈ 1e-11
        # m/rad; roundoff of a tip coordinate (a few ε · 60 m of boom) over 2h ≈ 1e-8 m/rad
        # (6.4e-9 seen on these configurations). A wrong column is off by metres.
        np.testing.assert_allclose(analytic, numeric, rtol=0.0, atol=5e-8)
        tip, jacobian = boom.tip_kinematics(q)
        np.testing.assert_array_equal(jacobian, analytic)
        np.testing.assert_array_equal(tip, boom.tip_position(q))


def test_limits_match_the_reconstructed_table(boom):
    limits = boom.limits_degrees()
    expected = {
        "slew": (-270, 270),
        "boom1": (0, 90),
        "boom2": (0, 180),
        "boom3": (0, 180),
        "boom4": (0, 240),
        "boom5": (0, 240),
        "boom6": (0, 110),
    }
    for name, (lo, hi) in expected.items():
        assert limits[name] == pytest.approx((lo, hi), abs=1e-12)
    assert boom.slew_index == 0
    assert boom.boom_indices == (1, 2, 3, 4, 5, 6)


def test_axis_inertias_are_rods_about_their_joint(boom):
    # Uniform rod about one end: m l² / 3.
    np.testing.assert_allclose(boom.axis_inertias[1:], MASSES * LENGTHS**2 / 3, rtol=1e-12)
    assert boom.axis_inertias[0] == pytest.approx(5000.0)


def test_mass_matrix_and_torques_against_hand_physics(boom):
    rng = np.random.default_rng(3)
    for q in random_configurations(boom, 10, seed=4):
        M = boom.mass_matrix(q)
        np.testing.assert_allclose(M, M.T, atol=1e-9)
        assert np.linalg.eigvalsh(M).min() > 0
        # The tip link alone moves about joint 6: M_66 = m6 l6² / 3.
        assert M[6, 6] == pytest.approx(MASSES[5] * LENGTHS[5] ** 2 / 3, rel=1e-9)
        # Holding torque of joint 6 against gravity: m6 g (l6/2) cos(φ6), φ6 = link 6 elevation.
        phi = np.cumsum(q[1:]) - np.pi * np.arange(6)
        expected = MASSES[5] * 9.81 * LENGTHS[5] / 2 * np.cos(phi[5])
        # Axis −y: a positive torque raises the link, so it balances gravity with this sign.
        assert boom.gravity_torques(q)[6] == pytest.approx(expected, rel=1e-9, abs=1e-6)
        v, a = rng.normal(size=7) * 0.05, rng.normal(size=7) * 0.05
        tau = boom.joint_torques(q, v, a)
        # RNEA with zero velocity is M a + g.
        np.testing.assert_allclose(
            boom.joint_torques(q, np.zeros(7), a),
            M @ a + boom.gravity_torques(q),
            rtol=1e-9,
            atol=1e-6,
        )
        assert np.all(np.isfinite(tau))


def test_torques_of_many_states_are_each_states_torques(boom):
    rng = np.random.default_rng(3)
    q = np.array(random_configurations(boom, 5, seed=3))
    v, a = rng.normal(size=(5, 7)) * 0.05, rng.normal(size=(5, 7)) * 0.05
    many = boom.joint_torques_many(q, v, a)
    for k in range(5):  # the same RNEA, state by state
        np.testing.assert_array_equal(many[k], boom.joint_torques(q[k], v[k], a[k]))
    with pytest.raises(boomplan.InvalidInputError, match="velocity must have shape"):
        boom.joint_torques_many(q, v[:3], a)
    with pytest.raises(boomplan.InvalidInputError, match="acceleration"):
        boom.joint_torques_many(q, v, np.full((5, 7), np.nan))


def test_mass_diagonals_of_many_configurations_are_each_mass_matrix_diagonal(boom):
    q = np.array(random_configurations(boom, 5, seed=4))
    many = boom.mass_matrix_diagonals(q)
    for k in range(5):  # the same CRBA, configuration by configuration
        np.testing.assert_array_equal(many[k], np.diag(boom.mass_matrix(q[k])))
    with pytest.raises(boomplan.InvalidInputError, match="q must have shape"):
        boom.mass_matrix_diagonals(q[:, :3])
    with pytest.raises(boomplan.InvalidInputError, match="q"):
        boom.mass_matrix_diagonals(np.full((2, 7), np.inf))


def test_degree_conversions(boom, q_paper):
    assert boom.to_degrees(q_paper)["boom4"] == pytest.approx(150.0)
    np.testing.assert_allclose(
        boom.q_from_degrees_vector([0, 75, 140, 150, 150, 130, 90]), q_paper, atol=0
    )
    q = boom.q_from_degrees(slew=10, boom=[75, 140, 150, 150, 130, 90], boom6=100)
    assert np.degrees(q[0]) == pytest.approx(10) and np.degrees(q[6]) == pytest.approx(100)
    with pytest.raises(boomplan.InvalidInputError, match="boom1"):
        boom.q_from_degrees(boom=[95, 140, 150, 150, 130, 90])
    with pytest.raises(UnknownJointError, match="nosuch"):
        boom.q_from_degrees(boom=[75, 140, 150, 150, 130, 90], nosuch=1)


def test_second_boom_has_a_turret_offset_and_five_sections(boom5):
    assert boom5.boom_joint_names == ("boom1", "boom2", "boom3", "boom4", "boom5")
    lengths = np.array([10.0, 9.0, 8.6, 8.2, 6.2])
    assert lengths.sum() == pytest.approx(42.0)
    for q in random_configurations(boom5, 50, seed=5):
        r_and_h = paper_eq1(0.0, q[1:], lengths)  # in the boom plane, from joint boom1
        r, h = r_and_h[0] + 0.9, r_and_h[1] + 2.1  # boom1 sits 0.9 m ahead, 2.1 m up
        expected = np.array([np.cos(q[0]) * r, np.sin(q[0]) * r, h])
        np.testing.assert_allclose(boom5.tip_position(q), expected, atol=1e-9)


def test_bundled_files_are_found(boom):
    assert boomplan.bundled_urdf("pump_boom_6").name == "pump_boom_6.urdf"
    with pytest.raises(boomplan.InvalidInputError):
        boomplan.bundled_urdf("pump_boom_99")


def test_missing_file(tmp_path):
    with pytest.raises(BoomFileError, match="no such file") as info:
        boomplan.load_boom(tmp_path / "nope.urdf")
    assert isinstance(info.value, BoomplanError)
    assert "nope.urdf" in str(info.value)


def test_malformed_xml_names_file_and_line(tmp_path):
    text = Path(boomplan.bundled_urdf("pump_boom_6")).read_text()
    broken = tmp_path / "broken.urdf"
    lines = text.splitlines()
    lines[60] = lines[60].replace(">", "", 1)  # break one element mid-file
    broken.write_text("\n".join(lines))
    with pytest.raises(BoomFileError, match=r"broken\.urdf:\d+: not well-formed") as info:
        boomplan.load_boom(broken)
    assert info.value.line is not None and 55 <= info.value.line <= 65


def test_unknown_tip_frame(tmp_path):
    with pytest.raises(UnknownFrameError, match="nozzle"):
        boomplan.load_boom(boomplan.bundled_urdf("pump_boom_6"), tip="nozzle")


def test_unknown_slew_joint():
    with pytest.raises(UnknownJointError, match="slew=None"):
        boomplan.load_boom(boomplan.bundled_urdf("pump_boom_6"), slew="turntable")


def test_mass_matrix_columns_are_the_torques_of_unit_accelerations(boom):
    """Every entry of M(q), the mirrored lower triangle included, against RNEA (another
    Pinocchio algorithm): column i is τ(q, 0, e_i) − τ(q, 0, 0)."""
    zero = np.zeros(boom.nq)
    for q in random_configurations(boom, 5, seed=11):
        M = boom.mass_matrix(q)
        gravity = boom.joint_torques(q, zero, zero)
        columns = np.column_stack(
            [boom.joint_torques(q, zero, unit) - gravity for unit in np.eye(boom.nq)]
        )
        np.testing.assert_allclose(M, columns, rtol=1e-9, atol=1e-6 * np.abs(M).max())
