"""Bad boom files end in a BoomplanError that names the file, line and joint or link."""

from __future__ import annotations

import os

import pytest
from bad_urdfs import BAD_URDFS, BASE_TEXT, BadUrdf

import boomplan
from boomplan import BoomFileError, BoomplanError


@pytest.mark.parametrize("case", BAD_URDFS, ids=lambda case: case.name)
def test_bad_boom_file_is_refused_with_a_clear_error(tmp_path, case: BadUrdf):
    data = case.build()
    path = tmp_path / "boom.urdf"
    path.write_bytes(data)
    with pytest.raises(case.error, match=case.match) as info:
        boomplan.load_boom(path, **case.load)
    error = info.value
    assert isinstance(error, BoomplanError)
    assert str(path) in str(error)
    expected_line = case.expected_line(data)
    if expected_line is not None:
        assert isinstance(error, BoomFileError)
        assert error.line == expected_line
        assert f"{path}:{expected_line}: " in str(error)


def test_the_unmutated_base_document_loads(tmp_path):
    # Every mutation above is a single fault: the document they start from is fine.
    path = tmp_path / "boom.urdf"
    path.write_text(BASE_TEXT)
    assert boomplan.load_boom(path).nq == 7


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(BoomFileError, match="no such file"):
        boomplan.load_boom(tmp_path / "nope.urdf")
    with pytest.raises(BoomFileError, match="is a directory"):
        boomplan.load_boom(tmp_path)


def test_device_and_fifo_are_not_read(tmp_path):
    # /dev/zero never ends and a FIFO without a writer blocks: neither may be read.
    with pytest.raises(BoomFileError, match="not a regular file"):
        boomplan.load_boom("/dev/zero")
    fifo = tmp_path / "boom.fifo"
    os.mkfifo(fifo)
    with pytest.raises(BoomFileError, match="not a regular file"):
        boomplan.load_boom(fifo)


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads any file")
def test_unreadable_file(tmp_path):
    path = tmp_path / "boom.urdf"
    path.write_text(BASE_TEXT)
    path.chmod(0)
    with pytest.raises(BoomFileError, match="cannot read"):
        boomplan.load_boom(path)


def test_a_chain_longer_than_the_joint_cap_never_reaches_pinocchio(tmp_path):
    # Pinocchio 4.1's URDF reader recurses per link and segfaults on a chain of
    # ~3,700 links (8 MiB stack); boomplan refuses long chains before that.
    links = ['<link name="l0"/>']
    for i in range(1, 5001):
        links.append(
            f'<link name="l{i}"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" '
            f'iyy="1" iyz="0" izz="1"/></inertial></link><joint name="j{i}" type="revolute">'
            f'<parent link="l{i - 1}"/><child link="l{i}"/><origin xyz="0.1 0 0"/>'
            '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        )
    path = tmp_path / "chain.urdf"
    path.write_text('<robot name="chain">\n' + "\n".join(links) + "\n</robot>\n")
    cap = boomplan.model.urdf_check.MAX_JOINTS
    with pytest.raises(BoomFileError, match=f"more than {cap} joints") as info:
        boomplan.load_boom(path)
    # Line 1 is <robot>, line 2 the root link, joint i on line 2 + i: joint cap + 1 is refused.
    assert info.value.line == 2 + cap + 1


def test_urdf_text_check_returns_the_text():
    assert boomplan.model.urdf_check.check_urdf_text(BASE_TEXT.encode()) == BASE_TEXT
