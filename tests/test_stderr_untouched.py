"""Loading booms never touches the process's stderr (issue 13, defect 3).

urdfdom prints its diagnostics on file descriptor 2; capturing them by pointing
fd 2 at a temporary file lost other threads' output, and concurrent loads left
fd 2 on a deleted file. Loads now leave fd 2 alone.
"""

from __future__ import annotations

import os
import tempfile
import threading
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

import boomplan
from boomplan.errors import BoomFileError
from boomplan.model import urdf_check

LOADS = 8


def _identity(fd: int) -> tuple[int, int]:
    info = os.fstat(fd)
    return info.st_dev, info.st_ino


def test_parallel_loads_leave_fd2_and_other_threads_output_alone():
    with tempfile.TemporaryFile() as sink:
        saved = os.dup(2)
        os.dup2(sink.fileno(), 2)  # the test's own stderr, so that every line can be counted
        try:
            before = _identity(2)
            stop = threading.Event()
            written = []

            def writer() -> None:
                while not stop.is_set() or len(written) < 200:
                    line = f"writer line {len(written)}\n"
                    os.write(2, line.encode())
                    written.append(line)

            thread = threading.Thread(target=writer)
            thread.start()
            with ThreadPoolExecutor(LOADS) as pool:
                booms = list(pool.map(lambda _: boomplan.paper_boom(), range(4 * LOADS)))
            stop.set()
            thread.join(timeout=30)
            after = _identity(2)
        finally:
            os.dup2(saved, 2)
            os.close(saved)
        sink.seek(0)
        received = sink.read().decode()
    assert after == before
    assert all(b.nq == 7 for b in booms)
    assert received == "".join(written)  # not one line of the writer's went astray


def test_a_refused_document_still_gets_urdfdoms_detail(tmp_path, monkeypatch):
    # A joint whose child link does not exist passes expat but not urdfdom; the
    # pre-checks would refuse it first, so they are bypassed here.
    monkeypatch.setattr(urdf_check, "check_urdf_text", lambda data, path, locked=(): data.decode())
    path = Path(tmp_path) / "orphan.urdf"
    path.write_text(
        '<robot name="r"><link name="a"/><joint name="j" type="revolute"><parent link="a"/>'
        '<child link="zz"/><axis xyz="0 0 1"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>'
    )
    before = _identity(2)
    with pytest.raises(BoomFileError, match=r"child link \[zz\] of joint \[j\] not found"):
        urdf_check.build_pinocchio_model(path)
    assert _identity(2) == before
