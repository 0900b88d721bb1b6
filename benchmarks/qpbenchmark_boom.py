"""The boom's step problems as a qpbenchmark test set.

`qpbenchmark <https://github.com/qpsolvers/qpbenchmark>`_ compares QP solvers
on test sets with its own runner, metrics (success rate, shifted geometric
means of runtime and residuals) and Markdown report. This file is such a test
set: the feasible step problems recorded in ``data/step_problems.npz`` (the
QPs WNI-QP and AWNI-QP pose along the paper's cases 1–6, see
``step_problems.py``), each a small dense QP

    minimise ½ xᵀPx + qᵀx  subject to  Ax = b,  lb ≤ x ≤ ub

with 7 variables (slew and six boom joints, rad), the 3 rows of the tip's
position Jacobian as equality constraints and the joint-limit, direction and
working-set bounds as box bounds. The 113 infeasible problems of the file are
left out: qpbenchmark scores a solver on finding the optimum.

Run it (``pip install qpbenchmark``), from the repository root::

    python benchmarks/qpbenchmark_boom.py            # run + report, all settings
    python benchmarks/qpbenchmark_boom.py run --solver daqp --settings default
    python benchmarks/qpbenchmark_boom.py report --author me

Without arguments it runs every installed solver with every settings group
and writes ``benchmarks/results/qpbenchmark_boom.md`` (results in
``qpbenchmark_boom.csv`` beside it); any arguments are qpbenchmark's own
command line (``run``, ``report``, ``plot``, ``list_problems``, ...).
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from pathlib import Path

import qpbenchmark
from qpbenchmark.benchmark import main as qpbenchmark_main
from qpbenchmark.problem import Problem
from step_problems import DEFAULT_PATH, load

__all__ = ["QpbenchmarkBoom"]

RESULTS = Path(__file__).resolve().parent / "results" / "qpbenchmark_boom.csv"


class QpbenchmarkBoom(qpbenchmark.TestSet):
    """Step problems of boomplan's WNI-QP and AWNI-QP plans (cases 1–6 of Liu et al. 2023)."""

    @property
    def description(self) -> str:
        return (
            "Step problems of a concrete-pump boom's trajectory planner (boomplan): "
            "for each Newton iteration of WNI-QP and AWNI-QP along the six cases of "
            "Liu et al., Robotica 41 (2023), minimise sum_i W_i dtheta_i^2 subject to "
            "J dtheta = e (3 rows) and box bounds (joint limits, direction locks, "
            "non-working joints). Dense, 7 variables; only feasible problems."
        )

    @property
    def title(self) -> str:
        return "boomplan step problems (pump boom, 7 joints)"

    @property
    def sparse_only(self) -> bool:
        return False

    def __iter__(self) -> Iterator[Problem]:
        for record in load(DEFAULT_PATH):
            if not record.feasible:
                continue
            name = (
                f"{record.plan.replace(' ', '_')}_k{record.k:03d}_a{record.attempt}"
                f"_{record.index:04d}"
            )
            yield Problem.from_qpsolvers(record.problem, name)


def main(argv: list[str] | None = None) -> int:
    """Run qpbenchmark on the test set; without arguments ``run --author boomplan``."""
    args = sys.argv[1:] if argv is None else argv
    sys.argv = [sys.argv[0], *(args or ["run", "--author", "boomplan"])]
    RESULTS.parent.mkdir(exist_ok=True)
    qpbenchmark_main(test_set_path=Path(__file__).resolve(), results_path=RESULTS)
    return 0


if __name__ == "__main__":
    sys.exit(main())
