"""The benchmark figures in the READMEs agree with the committed results files.

benchmarks/README.md and README.md keep every measured figure in blocks generated
by benchmarks/readme_figures.py from benchmarks/results/*.md; these tests fail
when a block differs from what the results files give, and when a timing, ratio
or share figure appears outside the blocks (where nothing would check it).
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
BENCHMARKS = ROOT / "benchmarks"
sys.path.insert(0, str(BENCHMARKS))
try:
    import readme_figures
finally:
    sys.path.remove(str(BENCHMARKS))

#: A timing or share figure: a number followed by a unit of the benchmark tables.
FIGURE = re.compile(r"\d[\d.,]*\s*(?:µs|ms|×|%)")
#: Figures outside the blocks that are settings, not measurements (and why).
SETTINGS = {
    "10 µs": "the shift of the shifted geometric mean",
    "10 ms": "HiGHS' time limit, also the time charged to a failure",
    "2×": "the AWNI-QP target of the issue",
    "3 ×": "a 3 × 3 matrix",
}
#: The same for README.md.
TOP_SETTINGS = {
    "3 ×": "a 3 × n Jacobian, a 3 × 3 solve",
    "0.3×": "the pace below which a blend becomes a stop (a setting of the timing)",
    "1.5×": "the obstacle-cost target of the issue",
}


@pytest.fixture(scope="module")
def readme() -> str:
    return (BENCHMARKS / "README.md").read_text(encoding="utf-8")


def test_every_generated_block_matches_the_results_files():
    names = []
    for path in readme_figures.READMES:
        text = path.read_text(encoding="utf-8")
        names += readme_figures.block_names(text)
        for m in readme_figures.BLOCK.finditer(text):
            expected = readme_figures.BLOCKS[m.group("name")]()
            assert m.group("body").strip() == expected.strip(), (path.name, m.group("name"))
    assert sorted(names) == sorted(readme_figures.BLOCKS)  # each block once, none missing


def _outside_blocks(text: str) -> str:
    outside = readme_figures.BLOCK.sub("", text)
    return re.sub(r"```.*?```", "", outside, flags=re.S)  # commands and code


def test_no_timing_figure_outside_the_generated_blocks(readme):
    stray = [f for f in FIGURE.findall(_outside_blocks(readme)) if f not in SETTINGS]
    assert stray == []


def test_no_timing_figure_outside_the_generated_blocks_of_the_top_readme():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    stray = [f for f in FIGURE.findall(_outside_blocks(text)) if f not in TOP_SETTINGS]
    assert stray == []


def test_the_boom_travels_to_a_worker_in_about_the_size_the_readme_says():
    """README.md: "its Pinocchio model, about N kB compressed" (plan_many)."""
    import boomplan
    from boomplan.planning.batch import _BoomSpec

    text = (ROOT / "README.md").read_text(encoding="utf-8")
    said = float(re.search(r"about ([\d.]+) kB compressed", text).group(1))
    size = len(_BoomSpec.of(boomplan.paper_boom()).model_bytes) / 1000
    assert round(size) == said, size


def test_the_tables_are_the_results_files_own(readme):
    solvers = (BENCHMARKS / "results" / "solvers.md").read_text(encoding="utf-8")
    planning = (BENCHMARKS / "results" / "planning.md").read_text(encoding="utf-8")
    assert readme_figures.block_solvers_tight() in solvers
    assert readme_figures.block_planning_table() in planning
    # The strict judge's columns, and median-of-rounds beside best-of.
    assert "time/iteration limits" in readme_figures.block_solvers_tight()
    assert "median of rounds" in readme_figures.block_planning_table()


def test_the_top_level_readme_leaves_benchmark_figures_to_benchmarks_readme():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text.split("## Benchmarks", 1)[1].split("\n## ", 1)[0]
    assert "benchmarks/README.md" in section
    assert FIGURE.findall(section) == []


def test_the_counts_in_the_benchmark_readme_are_those_of_the_data(readme):
    """The plans of the test set and the solvers of the table, counted in the files."""
    plans = np.load(BENCHMARKS / "data" / "step_problems.npz")["plans"]
    said = int(re.search(r"from (\d+) plans:", readme).group(1))
    assert said == len(set(plans.tolist()))
    names = {r["solver"].split(" (")[0] for r in readme_figures.solver_rows("Tight")}
    persistent = {n for n in names if n.endswith("-persistent") or n.endswith("-native")}
    m = re.search(r"with (\d+) qpsolvers backends \+ (\d+) persistent ones", readme)
    assert (int(m.group(1)), int(m.group(2))) == (len(names - persistent), len(persistent))
