"""The baselines WLN, SNS and MinKE (not the paper's): formulas, bounds, the paper's cases."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import random_configurations
from invariants import assert_plan_invariants
from scipy.optimize import linprog

import boomplan
from boomplan.cli import main
from boomplan.methods.baselines import (
    MinKEPolicy,
    MinKESettings,
    SNSPolicy,
    SNSSettings,
    wln_weights,
)
from boomplan.paper.cases import CASES
from boomplan.solvers.closed_form import ClosedFormSolver
from boomplan.solvers.qp import QPStepSolver
from boomplan.solvers.sns import SNSStepSolver
from boomplan.step.problem import StepProblem, StepStatus

BASELINES = [
    ("wln", "closed-form"),
    ("wln", "qp"),
    ("sns", None),
    ("minke", "closed-form"),
    ("minke", "qp"),
]


def chan_dubey_gradient(q, lower, upper, h=1e-6):
    """∂H/∂θ by central differences of H_i = (u − l)² / (4 (u − θ)(θ − l)), written out here."""

    def criterion(theta):
        return (upper - lower) ** 2 / (4.0 * (upper - theta) * (theta - lower))

    return (criterion(q + h) - criterion(q - h)) / (2.0 * h)


# --------------------------------------------------------------------- WLN
def test_wln_weight_by_hand():
    # boom1 of the paper's pose: θ = 75° in [0°, 90°]. With R = π/2, 2θ − u − l = π/3,
    # u − θ = π/12, θ − l = 5π/12:  ∂H/∂θ = (π²/4)(π/3) / (4 (π/12)² (5π/12)²) = 17.28/π.
    lower, upper, q = np.array([0.0]), np.array([np.pi / 2]), np.radians([75.0])
    assert wln_weights(q, lower, upper, np.array([True]))[0] == pytest.approx(1 + 17.28 / np.pi)
    assert wln_weights(q, lower, upper, np.array([False]))[0] == 1.0
    # Mid-range: ∂H/∂θ = 0, so the weight is 1 whichever way the joint moves.
    mid = np.array([np.pi / 4])
    assert wln_weights(mid, lower, upper, np.array([True]))[0] == pytest.approx(1.0, abs=1e-12)
    # On the limit it moves towards the weight is infinite (the joint stops).
    assert wln_weights(upper, lower, upper, np.array([True]))[0] == np.inf


def test_wln_weights_follow_the_discrete_rule_along_a_plan(boom):
    case = CASES[4]
    result = boomplan.plan(boom, case.start(boom), case.path(boom), method="wln")
    assert result.ok and result.method == "WLN"
    lo, up = boom.lower, boom.upper
    # Sub-trajectory 1: the pseudo-inverse step raises boom1 from 75° towards its 90°
    # limit, so boom1 starts with the hand-computed weight 1 + 17.28/π.
    tip, J = boom.tip_kinematics(result.q[0])
    assert (np.linalg.pinv(J) @ (result.path.points[1] - tip))[1] > 0
    assert result.steps[0].weights[1] == pytest.approx(1 + 17.28 / np.pi)
    # Later: w_i = 1 + |∂H/∂θ_i(θ_k)| if |∂H/∂θ_i| did not decrease over sub-trajectory k − 1.
    checked_both = [False, False]
    for k in range(2, len(result.steps) + 1):
        before = np.abs(chan_dubey_gradient(result.q[k - 2], lo, up))
        now = np.abs(chan_dubey_gradient(result.q[k - 1], lo, up))
        growing = now - before >= 0.0
        expected = np.where(growing, 1.0 + now, 1.0)
        np.testing.assert_allclose(result.steps[k - 1].weights, expected, rtol=1e-6)
        checked_both[0] |= bool(growing.any())
        checked_both[1] |= bool((~growing).any())
    assert all(checked_both)  # both branches of the rule occurred


def test_wln_proximal_option_multiplies_by_the_constant_weights(boom, q_paper):
    path = boomplan.line(boom.tip_position(q_paper), [2.0, 0, 0])
    plain = boomplan.plan(boom, q_paper, path, method="wln", formulation="qp")
    heavy = boomplan.plan(boom, q_paper, path, method="wln", proximal_weights=True)
    T = np.array([6.0, 6, 5, 4, 3, 2, 1])  # slew takes boom1's weight
    np.testing.assert_allclose(heavy.steps[0].weights, T * plain.steps[0].weights)
    assert heavy.settings["proximal_weights"] is True and heavy.settings["baseline"] is True
    assert "Chan & Dubey" in heavy.settings["source"]


# --------------------------------------------------------------------- SNS
def _box(J, e, lower, upper):
    n = J.shape[1]
    return StepProblem(np.asarray(J, float), np.asarray(e, float), np.ones(n), lower, upper)


def test_sns_by_hand():
    # Joints 0 and 3 both move the task along x; joints 1 and 2 carry y and z.
    J = np.array([[1.0, 0, 0, 1], [0, 1, 0, 0], [0, 0, 1, 0]])
    wide = np.full(4, 1.5)
    solver = SNSStepSolver()
    free = solver.solve(_box(J, [2, 0, 0], -wide, wide))
    np.testing.assert_allclose(free.dtheta, [1, 0, 0, 1])  # J⁺e, no bound active
    assert free.task_scale == 1.0 and free.saturated == ()
    tight = np.array([0.5, 1.5, 1.5, 1.5])
    # J⁺e = (1, 0, 0, 1) breaks joint 0's bound 0.5: hold it there, joint 3 takes the rest.
    held = solver.solve(_box(J, [2, 0, 0], -tight, tight))
    np.testing.assert_allclose(held.dtheta, [0.5, 0, 0, 1.5])
    assert held.task_scale == 1.0 and held.saturated == (0,)
    # e = (4, 0, 0): joints 0 and 3 give at most 0.5 + 1.5 = 2 along x, so s = 2/4 = 0.5.
    scaled = solver.solve(_box(J, [4, 0, 0], -tight, tight))
    assert scaled.ok and scaled.task_scale == pytest.approx(0.5)
    np.testing.assert_allclose(scaled.dtheta, [0.5, 0, 0, 1.5])
    assert scaled.saturated == (0,)  # held; joint 3 meets its bound through the scale


def test_sns_equals_the_pseudo_inverse_step_when_no_bound_is_active(boom):
    rng = np.random.default_rng(3)
    policy = SNSPolicy(boom, SNSSettings())
    solver = SNSStepSolver()
    for q in random_configurations(boom, 20, seed=4, margin=np.radians(10)):
        policy.begin_target(1, q)
        J = boom.position_jacobian(q)
        e = rng.normal(size=3) * 0.05
        reference = np.linalg.pinv(J) @ e
        problem = policy.build_problem(q, J, e)
        assert np.all(reference > problem.lower) and np.all(reference < problem.upper)
        solution = solver.solve(problem)
        assert solution.ok and solution.task_scale == 1.0 and solution.saturated == ()
        np.testing.assert_allclose(solution.dtheta, reference, rtol=0, atol=1e-12)


def test_sns_never_exceeds_a_bound_and_never_overstates_its_scale():
    rng = np.random.default_rng(5)
    solver = SNSStepSolver()
    outcomes = {"full": 0, "scaled": 0}
    for _ in range(150):
        n = 7
        J = rng.normal(size=(3, n)) * 20.0
        e = rng.normal(size=3) * 0.1
        lower, upper = -rng.uniform(0, 0.005, n), rng.uniform(0, 0.005, n)
        pinned = rng.random(n) < 0.15
        lower[pinned] = upper[pinned] = 0.0
        solution = solver.solve(_box(J, e, lower, upper))
        # Independent reference: the largest scale any step within the bounds reaches (an LP).
        lp = linprog(
            np.r_[np.zeros(n), -1.0],
            A_eq=np.hstack([J, -e[:, None]]),
            b_eq=np.zeros(3),
            bounds=[*zip(lower, upper, strict=True), (0.0, 1.0)],
            method="highs",
        )
        if not solution.ok:
            assert solution.status in (StepStatus.INFEASIBLE, StepStatus.SINGULAR)
            continue
        x, s = solution.dtheta, solution.task_scale
        assert np.all(x >= lower) and np.all(x <= upper)
        assert np.all(x[pinned] == 0.0)
        assert 0.0 < s <= 1.0
        np.testing.assert_allclose(J @ x, s * e, rtol=0, atol=1e-9)
        assert s <= lp.x[-1] + 1e-9
        outcomes["full" if s == 1.0 else "scaled"] += 1
    assert outcomes["full"] > 20 and outcomes["scaled"] > 20  # both regimes exercised


def test_sns_plan_equals_ni_when_no_bound_is_hit(boom):
    case = CASES[3]
    ni = boomplan.plan(boom, case.start(boom), case.path(boom), "ni", "closed-form")
    assert not ni.events_of(boomplan.EventKind.SATURATION)  # NI never meets a bound here
    sns = boomplan.plan(boom, case.start(boom), case.path(boom), method="sns")
    assert sns.method == "SNS" and sns.formulation == "sns" and sns.settings["baseline"]
    np.testing.assert_allclose(sns.q, ni.q, rtol=0, atol=1e-9)


def test_sns_step_limit_saturates_and_is_never_exceeded(boom):
    case = CASES[6]
    ni = boomplan.plan(boom, case.start(boom), case.path(boom), "ni", "closed-form")
    limit = np.radians(0.1)
    # NI moves boom1 by more than 0.1° in some sub-trajectory, so the limit binds.
    assert np.abs(np.diff(ni.q, axis=0)).max() > limit
    result = boomplan.plan(boom, case.start(boom), case.path(boom), "sns", step_limit=limit)
    assert_plan_invariants(result)
    assert np.abs(np.diff(result.q, axis=0)).max() <= limit + 1e-12
    assert result.events_of(boomplan.EventKind.SATURATION)
    assert result.settings["step_limit_deg"] == pytest.approx(0.1)


def test_sns_scales_then_stops_when_the_step_limit_forbids_the_target(boom):
    case = CASES[6]
    q0 = case.start(boom)
    path = case.path(boom)
    tip, J = boom.tip_kinematics(q0)
    direction = (path.points[1] - tip) / np.linalg.norm(path.points[1] - tip)
    limit = np.radians(0.02)
    # To first order, |Δθ_i| ≤ δ moves the tip at most δ Σ|Jᵀu| along u: well short of 0.1 m.
    assert limit * np.abs(J.T @ direction).sum() < 0.8 * path.step_lengths[0]
    result = boomplan.plan(boom, q0, path, "sns", step_limit=limit)
    assert result.status is boomplan.PlanStatus.INFEASIBLE
    assert result.completed_steps == 0 and "sub-trajectory 1 of 100" in result.message
    scaling = result.events_of(boomplan.EventKind.TASK_SCALING)
    assert scaling and "task scale s =" in scaling[0].detail


def test_baselines_stop_with_a_status_beyond_reach(boom, q_paper):
    path = boomplan.line(boom.tip_position(q_paper), [40.0, 0, 0])
    for method, formulation in BASELINES:
        result = boomplan.plan(boom, q_paper, path, method, formulation)
        assert not result.ok and 0 < result.completed_steps < result.n_targets
        assert result.status in (
            boomplan.PlanStatus.INFEASIBLE,
            boomplan.PlanStatus.SINGULAR,
            boomplan.PlanStatus.NOT_CONVERGED,
        )
        assert f"sub-trajectory {result.stopped_at} of 400" in result.message
        assert_plan_invariants(result)


# --------------------------------------------------------------------- MinKE
def kkt_minimum_kinetic_energy(M, J, e):
    """min ½ΔθᵀMΔθ s.t. JΔθ = e from its KKT system [[M, Jᵀ], [J, 0]] [Δθ; λ] = [0; e]."""
    n = M.shape[0]
    kkt = np.block([[M, J.T], [J, np.zeros((3, 3))]])
    return np.linalg.solve(kkt, np.r_[np.zeros(n), e])[:n]


@pytest.mark.parametrize("solver", [ClosedFormSolver("wln"), QPStepSolver("daqp")])
def test_minke_step_is_the_kkt_solution(boom, q_paper, solver):
    rng = np.random.default_rng(8)
    policy = MinKEPolicy(boom, MinKESettings())
    configurations = [q_paper, *random_configurations(boom, 6, seed=9, margin=np.radians(10))]
    for q in configurations:
        policy.begin_target(1, q)
        J = boom.position_jacobian(q)
        e = rng.normal(size=3) * 0.05
        M = boom.mass_matrix(q)  # kg m², unscaled
        reference = kkt_minimum_kinetic_energy(M, J, e)
        problem = policy.build_problem(q, J, e)
        assert np.all(reference > problem.lower) and np.all(reference < problem.upper)
        solution = solver.solve(problem)
        assert solution.ok
        np.testing.assert_allclose(solution.dtheta, reference, rtol=1e-7, atol=1e-12)
        # Any other step with JΔθ = e has more kinetic energy.
        null = np.linalg.svd(J)[2][3:].T
        for _ in range(5):
            other = reference + null @ rng.normal(size=null.shape[1]) * 1e-3
            assert other @ M @ other > reference @ M @ reference


# --------------------------------------------------------------------- the paper's cases
@pytest.mark.parametrize("number", [3, 4, 5, 6])
@pytest.mark.parametrize(("method", "formulation"), BASELINES)
def test_paper_cases_with_the_baselines(boom, number, method, formulation):
    case = CASES[number]
    result = boomplan.plan(boom, case.start(boom), case.path(boom), method, formulation)
    assert_plan_invariants(result)
    assert result.ok, result.message
    assert result.method in ("WLN", "SNS", "MinKE") and result.settings["baseline"] is True
    report = boomplan.evaluate(result)
    assert np.isfinite([report.E1, report.E2, report.actuator_work]).all()


# --------------------------------------------------------------------- errors and the CLI
def test_baseline_input_errors(boom, q_paper):
    path = boomplan.line(boom.tip_position(q_paper), [1.0, 0, 0])
    bad = [
        dict(method="sns", formulation="qp"),
        dict(method="sns", formulation="closed-form"),
        dict(method="sns", solver="daqp"),
        dict(method="minke", formulation="closed-form", solver="paper"),
        dict(method="wln", formulation="sns"),
        dict(method="awni", formulation="sns"),
        dict(method="wln", threshold=0.1),
        dict(method="wln", weights=[1, 2, 3], proximal_weights=True),
        dict(method="wln", weights=[6, 5, 4, 3, 2, 1]),  # weights need proximal_weights
        dict(method="sns", step_limit=-0.01),
        dict(method="sns", step_limit=[0.01, 0.02]),
        dict(method="minke", max_working=4),
        dict(method="mke"),
    ]
    for kwargs in bad:
        with pytest.raises(boomplan.InvalidInputError):
            boomplan.plan(boom, q_paper, path, **kwargs)
    for name in ("MinKE", "minke", "MINKE"):
        assert boomplan.plan(boom, q_paper, path, method=name).method == "MinKE"


def test_cli_plans_with_a_baseline(capsys):
    assert main(["plan", "--case", "3", "--method", "sns"]) == 0
    out = capsys.readouterr().out
    assert "SNS, sns (sns)" in out and "completed" in out
    assert main(["plan", "--case", "5", "--method", "minke", "--formulation", "closed-form"]) == 0
    assert "MinKE, closed-form" in capsys.readouterr().out
    assert main(["plan", "--case", "3", "--method", "sns", "--formulation", "qp"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "SNS" in err and "Traceback" not in err
