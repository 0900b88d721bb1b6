"""The infeasibility test of a failed QP step (solvers.qp.out_of_reach) against the exact fit.

``out_of_reach`` decides most cases from two bounds of one DAQP fit and leaves the rest
to scipy's exact bounded least squares (``bounded_fit_residual``); its answer must be
the exact one's on every problem, and the reproduction's failed steps must not need
scipy.optimize at all (its import costs ~0.6 s)."""

from __future__ import annotations

import ast
import subprocess
import sys

import numpy as np
import pytest

from boomplan.solvers import qp
from boomplan.solvers.qp import _fit_bounds, bounded_fit_residual, out_of_reach
from boomplan.step.problem import StepProblem
from boomplan.tolerances import INFEASIBLE_FIT_RESIDUAL


def _problems(seed: int, count: int):
    """Boom-like step problems: a 3 × 7 Jacobian, boxes of a few mrad (a fifth of the
    joints pinned), targets from well inside the box's image to far outside it."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        J = rng.normal(size=(3, 7)) * rng.uniform(1.0, 30.0, size=7)
        lower = -rng.uniform(0.0, 0.01, size=7)
        upper = rng.uniform(0.0, 0.01, size=7)
        pinned = rng.random(7) < 0.2
        upper[pinned] = lower[pinned]
        e = rng.normal(size=3) * rng.choice([1e-3, 0.05, 0.3])
        yield StepProblem(J, e, np.ones(7), lower, upper)


def test_the_answer_is_the_exact_fits_and_the_bounds_bracket_it():
    decided = outside = 0
    for problem in _problems(seed=5, count=600):
        exact = bounded_fit_residual(problem)
        assert out_of_reach(problem) == (exact > INFEASIBLE_FIT_RESIDUAL)
        bounds = _fit_bounds(problem.jacobian, problem.error, problem.lower, problem.upper)
        assert bounds is not None
        most, least = bounds
        assert least <= exact + 1e-12 and exact <= most + 1e-12
        outside += exact > INFEASIBLE_FIT_RESIDUAL
        decided += most <= INFEASIBLE_FIT_RESIDUAL or least > INFEASIBLE_FIT_RESIDUAL
    assert 100 < outside < 550  # both kinds of problem are there
    assert decided >= 0.98 * 600  # the exact fit is the exception


def test_undecided_cases_go_to_the_exact_fit(monkeypatch):
    """An infinite bound gives no certificate: the exact fit answers (here: reachable)."""
    J = np.array([[1.0, 0.0, 0.0, 1.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]])
    problem = StepProblem(J, np.array([5.0, 0.0, 0.0]), np.ones(4), np.full(4, -1.0),
                          np.array([1.0, 1.0, 1.0, np.inf]))  # fmt: skip
    calls = []
    exact = qp.bounded_fit_residual
    monkeypatch.setattr(qp, "bounded_fit_residual", lambda p: calls.append(p) or exact(p))
    assert not out_of_reach(problem)
    assert len(calls) == 1
    # Within the finite box the target is 3 m out of reach: decided without the exact fit.
    problem.upper[3] = 1.0
    calls.clear()
    assert out_of_reach(problem)
    assert calls == []


@pytest.mark.parametrize("threshold", [1e-9, 1e-3])
def test_a_target_at_the_threshold_is_decided_like_the_exact_fit(threshold):
    """e placed just outside the image of the box (distance a hair above and below the
    threshold, along the box's outward normal at a face of its image)."""
    J = np.array([[1.0, 0.0, 0.0, 0.5], [0.0, 1.0, 0.0, 0.5], [0.0, 0.0, 1.0, 0.0]])
    lower, upper = np.full(4, -1.0), np.full(4, 1.0)
    for factor in (0.5, 2.0):
        e = np.array([0.0, 0.0, 1.0 + factor * threshold])  # the image's top face is z = 1
        problem = StepProblem(J, e, np.ones(4), lower, upper)
        assert out_of_reach(problem, threshold) == (factor > 1.0)


def test_a_failed_qp_step_needs_no_scipy_optimize():
    """A step the QP finds infeasible (a target 5 m beyond the limits of a held boom) is
    diagnosed without importing scipy.optimize."""
    script = (
        "import sys, numpy as np, boomplan\n"
        "from boomplan.solvers.registry import make_step_solver\n"
        "from boomplan.step.problem import StepProblem, StepStatus\n"
        "J = np.array([[1.0, 0, 0, 0.5], [0, 1.0, 0, 0.5], [0, 0, 1.0, 0]])\n"
        "p = StepProblem(J, np.array([0, 0, 5.0]), np.ones(4), -np.ones(4), np.ones(4))\n"
        "solution = make_step_solver('qp', 'daqp-native').solve(p)\n"
        "assert solution.status is StepStatus.INFEASIBLE, solution.status\n"
    )
    assert _optimize_modules_after(script) == []


def test_the_reproduction_needs_no_scipy_optimize():
    """The whole reproduction (its failed QP steps, awni-smooth's rate boxes, the report's
    E2 bound) runs without importing scipy.optimize, whose import costs ~0.6 s CPU:
    issue 14 counts it in the reproduction's 5 s."""
    script = (
        "import sys\nfrom boomplan.paper.experiments import reproduce\nreproduce(figures=False)\n"
    )
    assert _optimize_modules_after(script) == []


def _optimize_modules_after(script: str) -> list[str]:
    """The scipy.optimize modules a fresh interpreter has imported after ``script``."""
    report = "\nprint(sorted(m for m in sys.modules if m.startswith('scipy.optimize'))[:3])\n"
    out = subprocess.run([sys.executable, "-c", script + report], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return ast.literal_eval(out.stdout.strip())


def test_reachable_boxes_of_mixed_scales_are_in_reach():
    # Boxes with half-widths from 1e-6 to 1 rad, a sixth of the joints pinned, Jacobians
    # up to 1e8 conditioned, targets with a point of the box (HiGHS's, clipped into it)
    # within 1e-12 m: reachable. BVLS on the raw variables stopped above 1e-9 m on ~1.5 %
    # of them, and out_of_reach, where its certificates leave it to the exact fit, called
    # 4 of these 292 out of reach; the fit in the box's own scale finds them all.
    from scipy.optimize import linprog

    rng = np.random.default_rng(6)
    reachable = 0
    for _ in range(900):
        n = int(rng.integers(3, 9))
        U, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        V, _ = np.linalg.qr(rng.normal(size=(n, n)))
        s = np.array([1.0, 10.0 ** -rng.uniform(0, 3), 10.0 ** -rng.uniform(0, 8)])
        J = U @ np.diag(s * 10.0 ** rng.uniform(-1, 2)) @ V[:3]
        half = 10.0 ** rng.uniform(-6, 0, size=n)
        centre = rng.normal(size=n) * half * rng.uniform(0, 2)
        lower, upper = centre - half, centre + half
        pinned = rng.random(n) < 0.15
        lower[pinned] = upper[pinned] = centre[pinned]
        x = rng.uniform(lower, upper) * rng.uniform(0.5, 1.5)
        e = J @ x + rng.normal(size=3) * 10.0 ** rng.uniform(-14, -6)
        fit = linprog(np.zeros(n), A_eq=J, b_eq=e, bounds=list(zip(lower, upper, strict=True)))
        if fit.status != 0 or np.linalg.norm(J @ np.clip(fit.x, lower, upper) - e) > 1e-12:
            continue
        reachable += 1
        problem = StepProblem(J, e, np.ones(n), lower, upper)
        assert bounded_fit_residual(problem) <= INFEASIBLE_FIT_RESIDUAL
        assert not out_of_reach(problem)
    assert reachable > 250
