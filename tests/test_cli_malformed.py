"""Malformed command-line values: exit 2 and exactly one line on stderr (issue 13, 6-8).

Before, ``--move "1 0,0,0"`` planned 10 m, ``1,,2,3`` became (1, 2, 3), ``1_0``
and Arabic-Indic digits were read as numbers, ``--csv X --json X`` replaced the
CSV silently, a FIFO output hung and ``--tip-speed 1e308`` wrote NaN to the JSON.
"""

from __future__ import annotations

import os

import pytest

from boomplan.cli import main
from boomplan.cli.common import float_list, int_list
from boomplan.errors import InvalidInputError

START = "0,75,140,150,150,130,90"

#: (flag, malformed value): each run on an otherwise valid ``boomplan plan`` command.
PLAN_VALUES = [
    ("--move", "1 0,0,0"),
    ("--move", "1,,2,3"),
    ("--move", "1,,2"),
    ("--move", ",1,2,3"),
    ("--move", "1,2,3,"),
    ("--move", "1_0,0,0"),
    ("--move", "\u0661,0,0"),  # Arabic-Indic one
    ("--move", "\u06f1,0,0"),  # extended Arabic-Indic one
    ("--move", "１,0,0"),  # fullwidth one
    ("--move", "nan,0,0"),
    ("--move", "inf,0,0"),
    ("--move", "-inf,0,0"),
    ("--move", "1e999,0,0"),
    ("--move", "0x10,0,0"),
    ("--move", "1,2"),
    ("--move", "1,2,3,4"),
    ("--move", ""),
    ("--move", " "),
    ("--move", "1;2;3"),
    ("--move", "1.2.3,0,0"),
    ("--move", "--1,0,0"),
    ("--move", "1e,0,0"),
    ("--move", "+-1,0,0"),
    ("--move", "1\t,0,0"),
    ("--move", "1\n,0,0"),
    ("--move", "a,b,c"),
    ("--via", "1,2"),
    ("--via", "1,,2,3"),
    ("--via", "1 2,3,4"),
    ("--start-deg", "0,75,140,150,150,130"),
    ("--start-deg", "0,75,140,150,150,130,90,1"),
    ("--start-deg", "0,75,,140,150,150,130,90"),
    ("--start-deg", "0,7_5,140,150,150,130,90"),
    ("--start-deg", "0,75,140,150,150,130,9\u0660"),
    ("--start-deg", "0,75,140,150,150,130,nan"),
    ("--start-deg", "0,75,140,150,150,130,900"),
    ("--step-mm", "1_0"),
    ("--step-mm", "nan"),
    ("--step-mm", "inf"),
    ("--step-mm", "0"),
    ("--step-mm", "-100"),
    ("--step-mm", "\u0661\u0660\u0660"),
    ("--step-mm", "1 00"),
    ("--tolerance-mm", "0"),
    ("--tolerance-mm", "nan"),
    ("--tolerance-mm", "-0.1"),
    ("--tolerance-mm", "1e-400"),
    ("--threshold-deg", "nan"),
    ("--threshold-deg", "-5"),
    ("--threshold-deg", "1_0"),
    ("--max-working", "2.5"),
    ("--max-working", "1_0"),
    ("--max-working", "\u0663"),
    ("--max-working", "0"),
    ("--max-working", "99"),
    ("--tip-speed", "1e308"),
    ("--tip-speed", "0"),
    ("--tip-speed", "-1"),
    ("--tip-speed", "nan"),
    ("--tip-speed", "1e-9"),
    ("--tip-speed", "1000"),
    ("--method", "nope"),
    ("--formulation", "nope"),
    ("--solver", "nope"),
    ("--case", "7"),
    ("--case", "\u0663"),
    ("--case", "3.0"),
    ("--slew", "no_such_joint"),
    ("--tip", "no_such_frame"),
]


def _plan_args(flag: str, value: str) -> list[str]:
    if flag == "--case":
        return ["plan", "--case", value]
    args = ["plan", "--start-deg", START, "--move", "0.3,0,0"]
    if flag in ("--start-deg", "--move"):
        args[args.index(flag) + 1] = value
    else:
        args += [f"{flag}={value}"]
    return args


def _run(args: list[str], capsys) -> tuple[int, list[str]]:
    try:
        code = main(args)
    except SystemExit as stop:  # argparse's own errors
        code = stop.code
    err = capsys.readouterr().err
    return code, err.splitlines()


def test_the_table_is_large_enough():
    assert len(PLAN_VALUES) >= 50


@pytest.mark.parametrize(("flag", "value"), PLAN_VALUES, ids=[f"{f}={v!r}" for f, v in PLAN_VALUES])
def test_malformed_plan_value_exits_2_with_one_line(flag, value, capsys):
    code, err = _run(_plan_args(flag, value), capsys)
    assert code == 2
    assert len(err) == 1 and err[0].startswith("boomplan"), err
    assert "error" in err[0]


@pytest.mark.parametrize(
    "args",
    [
        ["--cases", "3,,4"],
        ["--cases", "3 4"],
        ["--cases", "3_4"],
        ["--cases", "\u0663"],
        ["--cases", "3.5"],
        ["--sweep-cases", "1,"],
        ["--thresholds-deg", "4,,5"],
        ["--thresholds-deg", "nan"],
        ["--thresholds-deg", "4_0"],
    ],
    ids=repr,
)
def test_malformed_reproduce_value_exits_2_with_one_line(args, tmp_path, capsys):
    code, err = _run(["reproduce", "--json", str(tmp_path / "r.json"), *args], capsys)
    assert code == 2
    assert len(err) == 1 and err[0].startswith("boomplan: error:"), err
    assert not (tmp_path / "r.json").exists()


def test_same_file_for_two_outputs_is_refused(tmp_path, capsys):
    target = tmp_path / "x"
    code, err = _run(
        [*_plan_args("--move", "0.3,0,0"), "--csv", str(target), "--json", str(target)], capsys
    )
    assert code == 2 and len(err) == 1 and "name the same file" in err[0]
    assert not target.exists()
    # The same file by another spelling, too.
    other = tmp_path / "sub" / ".." / "x"
    (tmp_path / "sub").mkdir()
    args = [*_plan_args("--move", "0.3,0,0"), "--csv", str(target), "--json", str(other)]
    code, err = _run(args, capsys)
    assert code == 2 and len(err) == 1 and "name the same file" in err[0]


@pytest.mark.parametrize("flag", ["--csv", "--json"])
def test_a_fifo_or_folder_output_is_refused(flag, tmp_path, capsys):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    for target in (fifo, tmp_path, tmp_path / "missing" / "x.csv"):
        code, err = _run([*_plan_args("--move", "0.3,0,0"), flag, str(target)], capsys)
        assert code == 2 and len(err) == 1, err


def test_negative_first_values_need_no_equals_sign(tmp_path, capsys):
    csv_file = tmp_path / "q.csv"
    args = ["plan", "--start-deg", START, "--move", "-0.3,0,0", "--csv", str(csv_file)]
    assert main(args) == 0
    rows = csv_file.read_text().splitlines()
    first, last = rows[1].split(","), rows[-1].split(",")
    assert float(last[2]) - float(first[2]) == pytest.approx(-0.3, abs=2e-4)  # tip x moved -0.3 m
    assert main(["plan", "--start-deg", START, "--via", "-1,0,20", "--move", "-0.2,0,0"]) in (0, 1)


@pytest.mark.parametrize(
    ("text", "values"),
    [
        ("1,2,3", [1.0, 2.0, 3.0]),
        (" -1, +2.5 ,3e-1", [-1.0, 2.5, 0.3]),
        (".5,5.,-.5", [0.5, 5.0, -0.5]),
    ],
)
def test_well_formed_number_lists(text, values):
    assert float_list(text, "x") == values


def test_int_lists():
    assert int_list("3,4, 5") == [3, 4, 5]
    for bad in ("3,,4", "3 4", "\u0663", "", "3,", "1_0", "3.0"):
        with pytest.raises(InvalidInputError):
            int_list(bad)


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["plan", "--move"], "argument --move: expected one argument"),
        (["plan", "--no-such-flag"], "unrecognized arguments: --no-such-flag"),
        (["sweep", "--workers", "x"], "argument --workers: invalid int value: 'x'"),
        (["reproduce", "--cases"], "argument --cases: expected one argument"),
        (["info", "--urdf"], "argument --urdf: expected one argument"),
        (["no-such-command"], "invalid choice: 'no-such-command'"),
        ([], "the following arguments are required: command"),
    ],
    ids=repr,
)
def test_argparse_errors_are_the_projects_one_line(args, expected, capsys):
    """argparse's own errors, of the main parser and of every sub-command's, read
    ``boomplan: error: ...`` (not ``boomplan plan: error:``), one line, no usage, exit 2."""
    code, err = _run(args, capsys)
    assert code == 2
    assert len(err) == 1 and err[0].startswith("boomplan: error: "), err
    assert expected in err[0] and "usage" not in err[0]


def test_an_argparse_error_in_a_real_process():
    """The same through ``python -m boomplan``: stderr one line, stdout empty, exit 2."""
    import subprocess
    import sys

    run = subprocess.run(
        [sys.executable, "-m", "boomplan", "plan", "--move"],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
    )
    assert (run.returncode, run.stdout) == (2, "")
    assert run.stderr == "boomplan: error: argument --move: expected one argument\n"
