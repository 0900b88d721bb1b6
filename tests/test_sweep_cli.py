"""boomplan sweep on a tiny grid: one row per plan, the same figures as plan() gives."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

import boomplan
from boomplan.cli import main


def _rows(path):
    with path.open() as handle:
        return list(csv.DictReader(handle))


def test_tiny_grid(tmp_path, capsys):
    out = tmp_path / "out"
    code = main(
        ["sweep", "--grid-deg", "boom1=70:75:2", "--move", "1,0,0", "--move", "0,0,-0.5",
         "--workers", "1", "--out", str(out), "--quiet"]
    )  # fmt: skip
    assert code == 0, capsys.readouterr()
    rows = _rows(out / "sweep.csv")
    assert len(rows) == 4  # 2 starts x 2 moves
    assert {r["boom1_start_deg"] for r in rows} == {"70.0", "75.0"}
    # Every row is the plan that plan() makes for that start and move, independently rebuilt.
    boom = boomplan.paper_boom()
    for row in rows:
        q0 = np.radians([float(row[f"{n}_start_deg"]) for n in boom.joint_names])
        move = [float(row[f"move_{a}_m"]) for a in "xyz"]
        tip = boom.tip_position(q0)
        assert np.allclose(tip, [float(row[f"tip_{a}_m"]) for a in "xyz"])
        result = boomplan.plan(boom, q0, boomplan.line(tip, move, step=0.1), method="awni")
        report = boomplan.evaluate(result)
        assert row["status"] == str(result.status)
        assert int(row["completed_steps"]) == result.completed_steps
        assert math.isclose(float(row["E1_J_per_m"]), report.E1, rel_tol=1e-12)
        assert math.isclose(float(row["E2_rad_per_s3"]), report.E2, rel_tol=1e-12)
        assert math.isclose(
            float(row["actuator_work_J_per_m"]), report.actuator_work, rel_tol=1e-12
        )
    assert (out / "sweep.png").stat().st_size > 1000
    assert not [p for p in out.iterdir() if p.name.startswith(".")]  # no temporary left
    if pytest.importorskip("pyarrow.parquet", reason="Parquet needs pyarrow"):
        import pyarrow.parquet as pq

        table = pq.read_table(out / "sweep.parquet")
        assert table.num_rows == 4
        assert table.column("status").to_pylist() == [r["status"] for r in rows]


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["--grid-deg", "boom1=70:75"], "JOINT=FROM:TO:COUNT"),
        (["--grid-deg", "boom9=70:75:2"], "boom9"),
        (["--grid-deg", "boom1=80:100:2"], "boom1"),
        (["--move", "1,0"], "--move"),
        (["--workers", "0"], "--workers"),
    ],
)
def test_bad_input_is_one_line(tmp_path, capsys, args, expected):
    code = main(["sweep", "--out", str(tmp_path), "--quiet", "--move", "0.5,0,0", *args])
    err = capsys.readouterr().err
    assert code == 2
    assert err.startswith("boomplan: error:") and expected in err and err.count("\n") == 1


def test_a_grid_over_booms_of_different_section_counts(tmp_path, capsys):
    """--urdf of the 6- and the 5-section boom in one sweep (one plan_many batch with
    starts of 7 and 6 joint angles): the batch refused the unequal starts, exit 2."""
    out = tmp_path / "out"
    code = main(
        ["sweep", "--urdf", str(boomplan.bundled_urdf("pump_boom_6")),
         "--urdf", str(boomplan.bundled_urdf("pump_boom_5")), "--grid-deg", "boom1=60:70:2",
         "--move", "0.5,0,0", "--workers", "1", "--out", str(out), "--quiet", "--no-figure"]
    )  # fmt: skip
    assert code == 0, capsys.readouterr()
    rows = _rows(out / "sweep.csv")
    assert [r["boom"] for r in rows] == ["pump_boom_6"] * 2 + ["pump_boom_5"] * 2
    five = boomplan.second_boom()
    for row in rows[2:]:  # the 5-section boom's rows: its own joints, as plan() plans them
        assert row["boom6_start_deg"] == ""
        q0 = np.radians([float(row[f"{n}_start_deg"]) for n in five.joint_names])
        result = boomplan.plan(five, q0, boomplan.line(five.tip_position(q0), [0.5, 0, 0]))
        assert row["status"] == str(result.status) == "completed"
        assert int(row["completed_steps"]) == result.completed_steps
