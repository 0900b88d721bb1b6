"""Outputs are atomic and survive a broken stdout (issue 13, defects 6 and 8).

Before, ``boomplan plan ... | true`` or ``> /dev/full`` died with a traceback
before writing the CSV/JSON, a write failure destroyed the previous file and
left half a row, and an interrupted ``reproduce`` could leave a new REPORT.md
beside an old JSON.
"""

from __future__ import annotations

import errno
import functools
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from boomplan import io as boom_io
from boomplan.cli import main
from boomplan.errors import InvalidInputError
from boomplan.paper import experiments
from boomplan.paper.report import render as report

PLAN = ["plan", "--case", "3", "--move", "0.3,0,0"]


def _cli(args: list[str], **kwargs) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[1] / "src")}
    return subprocess.run(
        [sys.executable, "-m", "boomplan", *args], env=env, stderr=subprocess.PIPE, **kwargs
    )


def _leftovers(folder: Path) -> list[str]:
    return [p.name for p in folder.iterdir() if p.name.endswith(".tmp")]


def test_a_closed_stdout_keeps_the_files_and_shows_no_traceback(tmp_path):
    csv_file, json_file = tmp_path / "q.csv", tmp_path / "s.json"
    args = [*PLAN, "--csv", str(csv_file), "--json", str(json_file)]
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[1] / "src")}
    child = subprocess.Popen(
        [sys.executable, "-m", "boomplan", *args],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    child.stdout.close()  # the reader is gone before anything is printed (| true)
    err = child.stderr.read().decode()
    assert child.wait(timeout=120) == 0
    assert err == ""
    assert len(csv_file.read_text().splitlines()) == 5  # header + start + 3 targets
    assert json.loads(json_file.read_text())["status"] == "completed"


def test_a_full_stdout_keeps_the_files_and_says_so_in_one_line(tmp_path):
    csv_file, json_file = tmp_path / "q.csv", tmp_path / "s.json"
    with open("/dev/full", "w") as full:
        done = _cli([*PLAN, "--csv", str(csv_file), "--json", str(json_file)], stdout=full)
    err = done.stderr.decode().splitlines()
    assert done.returncode == 0
    assert len(err) == 1 and "No space left on device" in err[0], err
    assert json.loads(json_file.read_text())["completed_steps"] == 3


class _ClosedAfterOneLine:
    """A stdout whose reader left after the first line (``| head -1``)."""

    def __init__(self) -> None:
        self.lines = 0

    def write(self, text: str) -> int:
        if self.lines >= 1:
            raise BrokenPipeError(errno.EPIPE, os.strerror(errno.EPIPE))
        self.lines += text.count("\n")
        return len(text)

    def flush(self) -> None:
        pass

    def fileno(self) -> int:
        raise OSError("not a real file")


def test_reproduce_into_a_closed_pipe_still_writes_its_json(tmp_path, monkeypatch, capsys):
    json_file = tmp_path / "r.json"
    monkeypatch.setattr(sys, "stdout", _ClosedAfterOneLine())
    one_method = functools.partial(experiments.reproduce, methods=experiments.TABLE_METHODS[:1])
    monkeypatch.setattr("boomplan.cli.reproduce.reproduce", one_method)
    args = ["reproduce", "--cases", "3", "--sweep-cases", "1", "--thresholds-deg", "5"]
    assert main([*args, "--json", str(json_file)]) == 0
    assert capsys.readouterr().err == ""
    assert set(json.loads(json_file.read_text())["cases"]) == {"3"}


def _no_space_after(limit: int, monkeypatch) -> None:
    """Let os.write in boomplan.io write ``limit`` bytes, then fail with ENOSPC."""
    real_write = os.write
    budget = [limit]

    def write(fd: int, data) -> int:
        if budget[0] <= 0:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        n = real_write(fd, bytes(data[: budget[0]]))
        budget[0] -= n
        return n

    monkeypatch.setattr(boom_io.os, "write", write)


def test_a_full_disk_leaves_the_previous_file_intact(tmp_path, monkeypatch):
    target = tmp_path / "out.json"
    target.write_text("previous\n")
    _no_space_after(10, monkeypatch)
    with pytest.raises(InvalidInputError, match="No space left on device"):
        boom_io.atomic_write_text(target, "x" * 100_000)
    assert target.read_text() == "previous\n"
    assert _leftovers(tmp_path) == []


def test_an_interrupt_mid_write_leaves_the_previous_file_intact(tmp_path, monkeypatch):
    target = tmp_path / "fig.png"
    target.write_bytes(b"old image")

    def interrupted(fd: int) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(boom_io.os, "fsync", interrupted)
    with pytest.raises(KeyboardInterrupt):
        boom_io.atomic_write_bytes(target, b"new image" * 1000)
    assert target.read_bytes() == b"old image"
    assert _leftovers(tmp_path) == []


def test_the_cli_on_a_full_disk_exits_2_and_keeps_the_previous_csv(tmp_path, monkeypatch, capsys):
    csv_file = tmp_path / "q.csv"
    csv_file.write_text("previous,row\n")
    _no_space_after(100, monkeypatch)
    assert main([*PLAN, "--csv", str(csv_file)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "No space left on device" in err[0]
    assert csv_file.read_text() == "previous,row\n"
    assert _leftovers(tmp_path) == []


def test_written_files_keep_the_permissions_of_the_one_they_replace(tmp_path):
    target = tmp_path / "report.md"
    target.write_text("old")
    target.chmod(0o640)
    boom_io.atomic_write_text(target, "new")
    assert target.read_text() == "new" and (target.stat().st_mode & 0o777) == 0o640


def test_dev_full_and_fifos_are_refused_as_outputs(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    for target in (Path("/dev/full"), fifo, tmp_path):
        with pytest.raises(InvalidInputError, match=r"not a regular file|is a folder"):
            boom_io.atomic_write_text(target, "x")


def test_reproduce_writes_the_report_last(tmp_path, monkeypatch):
    """Interrupted while writing REPORT.md, the folder holds the new JSON and the old report."""
    out, json_file = tmp_path / "report", tmp_path / "r.json"
    out.mkdir()
    (out / "REPORT.md").write_text("old report\n")
    json_file.write_text('{"old": true}\n')

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(report, "atomic_write_text", interrupted)
    with pytest.raises(KeyboardInterrupt):
        experiments.reproduce(
            out,
            json_file,
            cases=[3],
            methods=experiments.TABLE_METHODS[:1],
            sweep_cases=[],
            figures=False,
        )
    assert set(json.loads(json_file.read_text())["cases"]) == {"3"}
    assert (out / "REPORT.md").read_text() == "old report\n"


def test_reproduce_refuses_its_json_on_the_report(tmp_path):
    with pytest.raises(InvalidInputError, match="same file"):
        experiments.reproduce(tmp_path, tmp_path / "REPORT.md", cases=[3], sweep_cases=[])
