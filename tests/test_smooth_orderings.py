"""AWNI-smooth's orderings and the LP bound on E2 (boomplan.paper.smooth_orderings).

The bound is checked against a second method (a derivative-free search over the
steps that meet the task, in null-space coordinates) and against every sampled
feasible pair of steps; the plans of AWNI and AWNI-smooth, which start with that
working set, must respect it (to first order).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import null_space
from scipy.optimize import minimize

import boomplan
from boomplan.paper.cases import CASES
from boomplan.paper.smooth_orderings import orderings, start_jerk_bound

JOINTS = ("slew", "boom3", "boom4", "boom5", "boom6")


def _objective_parts(boom, case):
    q0, path = CASES[case].start(boom), CASES[case].path(boom)
    cols = [boom.index(n) for n in JOINTS]
    J = boom.position_jacobian(q0)[:, cols]
    e1, e2 = path.points[1] - boom.tip_position(q0), path.points[2] - path.points[1]
    dt = path.step_lengths[0]  # 1 m/s; the paper's chords are equal
    base1, base2 = np.linalg.lstsq(J, e1, rcond=None)[0], np.linalg.lstsq(J, e2, rcond=None)[0]
    N = null_space(J)

    def objective(z):
        a = base1 + N @ z[:2]
        b = base2 + N @ z[2:]
        return np.max(np.abs(a) + np.abs(b - 2 * a)) / dt**3 / len(path.step_lengths)

    return q0, path, objective


@pytest.mark.parametrize("case", [3, 5])
def test_bound_is_the_minimum_over_feasible_steps(boom, case):
    q0, path, objective = _objective_parts(boom, case)
    bound = start_jerk_bound(boom, q0, path, JOINTS)
    rng = np.random.default_rng(case)
    samples = [objective(z) for z in rng.normal(scale=0.01, size=(2000, 4))]
    assert min(samples) >= bound * (1 - 1e-9)
    best = min(
        (minimize(objective, z0, method="Powell", options={"xtol": 1e-12, "ftol": 1e-14})
         for z0 in rng.normal(scale=0.002, size=(5, 4))),
        key=lambda r: r.fun,
    )  # fmt: skip
    assert best.fun == pytest.approx(bound, rel=1e-3)


def test_plans_that_start_with_boom3_to_6_respect_the_bound(boom):
    for case in (3, 6):
        q0, path = CASES[case].start(boom), CASES[case].path(boom)
        bound = start_jerk_bound(boom, q0, path, JOINTS)
        for method in ("awni", "awni-smooth"):
            plan = boomplan.plan(boom, q0, path, method=method, formulation="qp")
            assert boomplan.evaluate(plan).E2 >= 0.98 * bound, (case, method)  # first order
        everything = start_jerk_bound(boom, q0, path, boom.joint_names)
        assert everything < bound  # more joints, more room


def test_orderings_count():
    figures = {"E1": 1.0, "E2": 1.0, "actuator_work": 1.0}
    cases = {
        "3": {
            "AWNI-smooth": figures,
            "WNI": {k: 2.0 for k in figures},
            "NI": {k: 3.0 for k in figures},
        },
        "4": {
            "AWNI-smooth": {**figures, "E2": 5.0},
            "WNI": {k: 2.0 for k in figures},
            "NI": {**{k: 3.0 for k in figures}, "actuator_work": 1.5},
        },
        "5": {"WNI": figures, "NI": figures},  # no AWNI-smooth row: not counted
    }
    result = orderings(cases)
    assert (result["held"], result["of"]) == (10, 12)
    assert result["by_case"]["4"]["E2"] == {"smooth_below_WNI": False, "WNI_below_NI": True}
    assert result["by_case"]["4"]["work"] == {"smooth_below_WNI": True, "WNI_below_NI": False}
