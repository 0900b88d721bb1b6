"""Smoke tests of the benchmark scripts at tiny sizes: they run and write their tables.

The figures themselves are measured by running the scripts (benchmarks/README.md),
never asserted here.
"""

from __future__ import annotations

import importlib
import itertools
import sys
import time
from pathlib import Path

import numpy as np
import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.fixture(scope="module")
def scripts():
    sys.path.insert(0, str(BENCHMARKS))
    try:
        yield {
            name: importlib.import_module(name)
            for name in (
                "record_problems",
                "step_problems",
                "solvers",
                "planning",
                "scaling",
                "breakdown",
                "speed",
                "throughput_parts",
                "machine_steadiness",
            )
        }
    finally:
        sys.path.remove(str(BENCHMARKS))


def test_record_problems_keeps_bound_active_and_infeasible_problems(scripts, tmp_path, capsys):
    out = tmp_path / "problems.npz"
    assert scripts["record_problems"].main(["--out", str(out), "--thresholds-deg", "1"]) == 0
    records = scripts["step_problems"].load(out)
    assert len(records) > 1000
    assert any(not r.feasible for r in records)
    assert any(r.feasible and r.active_bounds > 0 for r in records)
    # The stored data is the qpsolvers problem of the step problem.
    problem = records[0].problem
    np.testing.assert_array_equal(problem.A, records[0].step.jacobian)
    assert "infeasible" in capsys.readouterr().out


def test_solvers_benchmark_writes_its_table(scripts, tmp_path):
    out = tmp_path / "solvers.md"
    argv = ["--limit", "40", "--repeats", "1", "--solvers", "daqp,daqp-native", "--out", str(out)]
    assert scripts["solvers"].main(argv) == 0
    text = out.read_text()
    for expected in ("## Default settings", "## Tight settings", "daqp-native (warm)", "CPU"):
        assert expected in text


def test_planning_benchmark_writes_its_table(scripts, tmp_path):
    out = tmp_path / "planning.md"
    argv = [
        *("--cases", "3", "--steps", "3", "--repeats", "1", "--methods", "wni,awni"),
        *("--solvers", "daqp-native", "--no-reproduction", "--out", str(out)),
    ]
    assert scripts["planning"].main(argv) == 0
    text = out.read_text()
    for expected in ("## Floor", "× floor", "AWNI QP", "WNI closed form"):
        assert expected in text


def test_scaling_benchmark_writes_its_table_and_plot(scripts, tmp_path):
    out, plot = tmp_path / "scaling.md", tmp_path / "scaling.png"
    argv = ["--sections", "4,5", "--lengths", "1,2", "--repeats", "1"]
    assert scripts["scaling"].main([*argv, "--out", str(out), "--plot", str(plot)]) == 0
    assert "Fitted growth" in out.read_text()
    assert plot.stat().st_size > 1000


def test_breakdown_prints_its_parts(scripts, capsys):
    assert scripts["breakdown"].main(["--case", "4", "--number", "20"]) == 0
    out = capsys.readouterr().out
    assert "check_solution" in out and "daqp-native" in out


def test_qpbenchmark_test_set_holds_the_feasible_step_problems():
    pytest.importorskip("qpbenchmark", reason="pip install qpbenchmark")
    sys.path.insert(0, str(BENCHMARKS))
    try:
        module = importlib.import_module("qpbenchmark_boom")
        records = importlib.import_module("step_problems").load()
    finally:
        sys.path.remove(str(BENCHMARKS))
    problems = list(module.QpbenchmarkBoom())
    feasible = [r for r in records if r.feasible]
    assert len(problems) == len(feasible) and len({p.name for p in problems}) == len(problems)
    first, record = problems[0], feasible[0]
    np.testing.assert_array_equal(first.P, record.problem.P)
    np.testing.assert_array_equal(first.ub, record.problem.ub)


def test_timing_benchmark_runs(capsys):
    sys.path.insert(0, str(BENCHMARKS))
    try:
        timing = importlib.import_module("timing")
        assert timing.main(["--repeats", "1", "--cases", "6", "--output", ""]) == 0
    finally:
        sys.path.remove(str(BENCHMARKS))
    out = capsys.readouterr().out
    assert "cost per 100-waypoint plan" in out and "duration / plain TOPP-RA's" in out


def test_throughput_parts_times_each_part(scripts, tmp_path):
    out = tmp_path / "parts.md"
    assert scripts["throughput_parts"].main(["--rounds", "1", "--output", str(out)]) == 0
    text = out.read_text()
    for run in ("| serial |", "| plan_many |", "| plans + results |", "| plans only |"):
        assert run in text
    assert "the results' trip" in text


def test_machine_steadiness_writes_its_rates(scripts, tmp_path):
    out = tmp_path / "steadiness.md"
    assert scripts["machine_steadiness"].main(["--seconds", "0.5", "--output", str(out)]) == 0
    rates = out.read_text().split("## Rates", 1)[1]
    assert rates.count("\n| 1 |") == 1 and rates.count("\n| 2 |") == 2  # 1 process, then 2
    assert "| CPU share: median |" in rates and "CPU share: " in rates.split("## Samples")[1]


@pytest.mark.parametrize("n", [2, 3, 4, 5, 6, 7])
def test_throughput_parts_orders_balance_what_precedes_each_kind(scripts, n):
    # Counted here, not taken from the design's construction: every row a permutation,
    # each kind in each position and straight after each other kind equally often.
    orders = scripts["throughput_parts"].balanced_orders(n)
    assert all(sorted(row) == list(range(n)) for row in orders)
    positions = {(k, row.index(k)) for row in orders for k in row}
    assert len(positions) == n * n
    follows: dict[tuple[int, int], int] = {}
    for row in orders:
        for before, after in itertools.pairwise(row):
            follows[before, after] = follows.get((before, after), 0) + 1
    assert len(follows) == n * (n - 1) and len(set(follows.values())) == 1


def test_executor_floor_units_are_cpu_time_and_calibrated_in_cpu_time(scripts):
    # The floor's units spin on this process's CPU time, so their length must be a
    # plan's CPU time too: a sleep costs wall time, almost no CPU time.
    speed = scripts["speed"]
    assert speed.cpu_timed(time.sleep, 0.05) < 0.02
    assert speed.cpu_timed(speed.cpu_units, 2, 0.01, 5) >= 0.02
    assert speed.cpu_units(2, 0.0, 5) == [bytes(5), bytes(5)]
