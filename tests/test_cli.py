"""The command line: summary, files, exit codes, one-line errors."""

from __future__ import annotations

import csv
import json
import subprocess
import sys

import pytest

from boomplan.cli import main


def test_plan_case_writes_csv_and_json(tmp_path, capsys):
    csv_file, json_file = tmp_path / "q.csv", tmp_path / "s.json"
    code = main(
        [
            "plan",
            "--case",
            "3",
            "--method",
            "awni",
            "--formulation",
            "qp",
            "--csv",
            str(csv_file),
            "--json",
            str(json_file),
        ]
    )
    assert code == 0
    out = capsys.readouterr().out
    assert "completed" in out and "E1" in out and "E2" in out and "boom6" in out
    rows = list(csv.reader(csv_file.open()))
    assert rows[0][:2] == ["step", "distance_m"] and len(rows) == 102
    assert float(rows[1][6]) == pytest.approx(75.0)  # boom1 in degrees
    summary = json.loads(json_file.read_text())
    assert summary["status"] == "completed" and summary["completed_steps"] == 100
    assert len(summary["evaluation"]["variation_deg"]) == 7


def test_plan_with_explicit_start_and_urdf(tmp_path, capsys):
    from boomplan import bundled_urdf

    code = main(
        [
            "plan",
            "--urdf",
            str(bundled_urdf("pump_boom_5")),
            "--start-deg",
            "30,60,130,140,140,90",
            "--move",
            "0,0,-3",
            "--method",
            "wni",
            "--formulation",
            "closed-form",
        ]
    )
    assert code == 0
    assert "pump_boom_5" in capsys.readouterr().out


def test_incomplete_plan_exits_1_and_keeps_files(tmp_path, capsys):
    csv_file = tmp_path / "q.csv"
    code = main(
        [
            "plan",
            "--start-deg",
            "0,75,140,150,150,130,90",
            "--move",
            "40,0,0",
            "--csv",
            str(csv_file),
        ]
    )
    assert code == 1
    assert "stopped at sub-trajectory" in capsys.readouterr().out
    assert len(list(csv.reader(csv_file.open()))) > 2


@pytest.mark.parametrize(
    "argv",
    [
        ["plan", "--urdf", "/no/such.urdf", "--start-deg", "0", "--move", "1,0,0"],
        ["plan", "--start-deg", "0,75,140", "--move", "1,0,0"],
        ["plan", "--start-deg", "0,75,140,150,150,130,nan", "--move", "1,0,0"],
        ["plan", "--start-deg", "0,95,140,150,150,130,90", "--move", "1,0,0"],
        ["plan", "--case", "3", "--method", "rrt"],
        ["plan", "--case", "3", "--solver", "nosuchsolver"],
        ["plan", "--case", "3", "--step-mm", "0"],
        ["plan", "--case", "3", "--tolerance-mm", "-1"],
        ["plan", "--case", "3", "--move", "1,0"],
        ["plan", "--case", "9"],
        ["plan", "--nonsense"],
    ],
)
def test_bad_input_is_one_line_and_exit_2(argv):
    run = subprocess.run(
        [sys.executable, "-m", "boomplan", *argv], capture_output=True, text=True, timeout=60
    )
    assert run.returncode == 2, run.stderr
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and "error" in lines[0], run.stderr
    assert "Traceback" not in run.stderr


def test_info_lists_joints(capsys):
    assert main(["info"]) == 0
    out = capsys.readouterr().out
    # Every joint with its limits in degrees: the reconstructed Table 1 (urdf/pump_boom_6.urdf).
    limits = {
        "slew": ("-270.00", "270.00"),
        "boom1": ("0.00", "90.00"),
        "boom2": ("0.00", "180.00"),
        "boom3": ("0.00", "180.00"),
        "boom4": ("0.00", "240.00"),
        "boom5": ("0.00", "240.00"),
        "boom6": ("0.00", "110.00"),
    }
    rows = {line.split()[0]: line.split() for line in out.splitlines() if line.strip()}
    for name, (lower, upper) in limits.items():
        assert rows[name][1] == ("slew" if name == "slew" else "boom"), name
        assert tuple(rows[name][2:4]) == (lower, upper), name
