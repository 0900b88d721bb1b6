"""AWNI's direction × boundary readings (issue 11): the report's figures, recomputed.

The distances are recomputed here from each plan's q with a few lines of numpy against
the published Table 2 (``boomplan.paper.published``), on plans made through the public
``plan(direction_rule=..., boundary_rule=...)`` (the planner's own pre-plan, not the
module's shared one); the invariants of the favoured reading are checked on the joint
angles and tip positions directly.
"""

from __future__ import annotations

import numpy as np
import pytest

import boomplan
from boomplan.methods.paper import MethodSettings
from boomplan.methods.smooth import SmoothSettings
from boomplan.paper.cases import CASES
from boomplan.paper.experiments import TABLE_METHODS, run_reproduction
from boomplan.paper.published import PAPER_VARIATION_DEG
from boomplan.paper.readings import (
    DEFAULT_READINGS,
    LIMIT_STARTS,
    READING_METHODS,
    SMOOTH_MOVES,
    limit_start_moves,
    readings_document,
)
from boomplan.paper.report.data import ReportData
from boomplan.paper.report.readings import readings
from boomplan.planning.planner import plan

_CASES = (3, 4, 5, 6)


@pytest.fixture(scope="module")
def reproduction():
    methods = [m for m in TABLE_METHODS if m.key in READING_METHODS]
    return run_reproduction(cases=_CASES, methods=methods, sweep_cases=())


@pytest.fixture(scope="module")
def document(reproduction):
    return readings_document(reproduction)


def _reading(document, direction_rule, boundary_rule):
    return next(
        r
        for r in document["readings"]
        if (r["direction_rule"], r["boundary_rule"]) == (direction_rule, boundary_rule)
    )


def _replan(boom, key, case, direction_rule, boundary_rule):
    method, formulation = READING_METHODS[key]
    spec = CASES[case]
    return plan(
        boom, spec.start(boom), spec.path(boom), method=method, formulation=formulation,
        direction_rule=direction_rule, boundary_rule=boundary_rule,
    )  # fmt: skip


def _distance(boom, q, case):
    variation = np.degrees(np.sum(np.abs(np.diff(q, axis=0)), axis=0))[list(boom.boom_indices)]
    return np.abs(variation - np.array(PAPER_VARIATION_DEG[case]["AWNI"]))


@pytest.mark.parametrize(
    ("key", "direction_rule", "boundary_rule"),
    [("AWNI", "pre-plan", "nearest"), ("AWNI", "first-step", "nearest")],
)
def test_distances_recomputed_from_q(reproduction, document, key, direction_rule, boundary_rule):
    boom = reproduction.boom
    figures = _reading(document, direction_rule, boundary_rule)["methods"][key]
    gaps = [
        _distance(boom, _replan(boom, key, c, direction_rule, boundary_rule).q, c) for c in _CASES
    ]
    assert figures["mean_distance_deg"] == pytest.approx(np.mean([g.mean() for g in gaps]), 1e-9)
    assert figures["max_distance_deg"] == pytest.approx(max(g.max() for g in gaps), 1e-9)


def test_default_distance_is_the_table_rows(reproduction, document):
    boom = reproduction.boom
    for key in READING_METHODS:
        marked = [r for r in document["readings"] if key in r["default_for"]]
        assert len(marked) == 1, key
        assert (marked[0]["direction_rule"], marked[0]["boundary_rule"]) == DEFAULT_READINGS[key]
        gaps = [_distance(boom, reproduction.table[c][key].result.q, c).mean() for c in _CASES]
        assert marked[0]["methods"][key]["mean_distance_deg"] == pytest.approx(np.mean(gaps))


def test_package_defaults_are_the_recommended_readings(document):
    # The settings' defaults (what plan() uses without options) are the rule's choice.
    for key, settings in (("AWNI", MethodSettings("AWNI")), ("AWNI-smooth", SmoothSettings())):
        chosen = (settings.direction_rule, settings.boundary_rule)
        assert chosen == DEFAULT_READINGS[key]
        assert document["recommended"][key] == {
            "direction_rule": chosen[0],
            "boundary_rule": chosen[1],
        }
    assert document["default_changed"] == {"AWNI": False, "AWNI-smooth": False}


def test_nearest_reading_is_replanned_with_its_options(reproduction, document):
    # Not a table row: its figures come from plans made with boundary_rule="nearest".
    boom = reproduction.boom
    near = _reading(document, "first-step", "nearest")["methods"]["AWNI"]
    gaps = [_distance(boom, _replan(boom, "AWNI", c, "first-step", "nearest").q, c) for c in _CASES]
    assert near["mean_distance_deg"] == pytest.approx(np.mean([g.mean() for g in gaps]), 1e-9)


def test_limit_start_moves_recomputed(reproduction, document):
    """The limit-start figures, replanned here: the starts put joints exactly on their
    limits, and a move that the nearer-limit reading fails but the direction reading
    completes is counted against it."""
    boom = reproduction.boom
    moves = limit_start_moves(boom)
    assert len(moves) == LIMIT_STARTS
    on_limit = [np.any((q0 == boom.lower) | (q0 == boom.upper)) for q0, _ in moves]
    assert sum(on_limit) >= LIMIT_STARTS // 2
    done = {}
    for rule in ("direction", "nearest"):
        done[rule] = {
            i
            for i, (q0, path) in enumerate(moves)
            if plan(boom, q0, path, method="awni", formulation="closed-form", boundary_rule=rule).ok
        }
        figures = _reading(document, "first-step", rule)["methods"]["AWNI"]["limit_starts"]
        assert set(figures["completed"]) == done[rule]
    near = _reading(document, "first-step", "nearest")["methods"]["AWNI"]
    assert near["limit_starts"]["missed_where_the_other_boundary_completes"] == sorted(
        done["direction"] - done["nearest"]
    )
    assert near["targets_hold"] == (not (done["direction"] - done["nearest"]))


def test_nearest_holds_a_joint_resting_on_the_limit_behind_it(boom5):
    # boom4 a hair (4e-12 rad) above its lower limit and locked to move up: with the
    # nearer limit as θ_boundary, eq. (18)'s weight is infinite there and the joint is
    # held, so the move cannot start; the direction reading plans it.
    q0 = np.array([boom5.lower[0], boom5.lower[1], boom5.upper[2], 2.13802833, 4.276e-12, 0.0])
    path = boomplan.line(boom5.tip_position(q0), [-0.9899925, 0.14112, 0.0])
    assert boomplan.plan(boom5, q0, path, "awni", "qp", boundary_rule="direction").ok
    near = boomplan.plan(boom5, q0, path, "awni", "qp", boundary_rule="nearest")
    assert not near.ok and near.completed_steps == 0


def _jerks_by_hand(q, step_lengths):
    """Peak jerk in sub-trajectories 1–3 and after, at 1 m/s from rest (backward
    differences with ω_0 = α_0 = 0), as tests/test_awni_smooth.py computes it."""
    dt = step_lengths[: len(q) - 1][:, None]
    omega = np.diff(q, axis=0) / dt
    alpha = np.diff(np.vstack([np.zeros((1, q.shape[1])), omega]), axis=0) / dt
    jerk = np.abs(np.diff(np.vstack([np.zeros((1, q.shape[1])), alpha]), axis=0) / dt)
    return jerk[:3].max(), jerk[3:].max()


@pytest.mark.parametrize("boundary_rule", ["direction", "nearest"])
def test_smooth_jerk_target_recomputed_on_the_unseen_moves(reproduction, document, boundary_rule):
    boom = reproduction.boom
    row = _reading(document, "first-step", boundary_rule)["methods"]["AWNI-smooth"]
    holds = []
    for name, (case, move) in SMOOTH_MOVES.items():
        q0 = CASES[case].start(boom)
        path = boomplan.line(boom.tip_position(q0), move)
        result = plan(boom, q0, path, method="awni-smooth", boundary_rule=boundary_rule)
        start, after = _jerks_by_hand(result.q, path.step_lengths)
        assert row["unseen_moves"][name]["jerk_start"] == pytest.approx(start, rel=1e-9)
        assert row["unseen_moves"][name]["jerk_after"] == pytest.approx(after, rel=1e-9)
        holds.append(after <= start)
    for figures in row["cases"].values():
        holds.append(figures["jerk_after"] <= figures["jerk_start"])
    assert row["targets_hold"] == all(holds)


def test_recommended_reading_keeps_the_invariants(reproduction, document):
    boom = reproduction.boom
    idx = list(boom.boom_indices)
    for key in READING_METHODS:
        best = document["recommended"][key]
        assert best is not None
        for case in (3, 6):
            result = _replan(boom, key, case, best["direction_rule"], best["boundary_rule"])
            q, path = result.q, CASES[case].path(boom)
            assert len(q) == len(path.points)  # every target reached
            dq = np.diff(q, axis=0)[:, idx]
            assert (np.abs(dq) > 1e-9).sum(axis=1).max() <= 4
            signs = np.sign(np.where(np.abs(dq) > 1e-9, dq, 0.0))
            assert not np.any((signs > 0).any(axis=0) & (signs < 0).any(axis=0))  # no reversal
            assert np.all(q[:, idx] >= boom.lower[idx] - 1e-9)
            assert np.all(q[:, idx] <= boom.upper[idx] + 1e-9)
            tips = np.array([boom.tip_position(row) for row in q])
            assert np.linalg.norm(tips - path.points, axis=1).max() <= 1e-4  # 0.1 mm


def _fair(reading, key):
    m = reading["methods"][key]
    return m["invariants_hold"] and m["targets_hold"]


def _score(reading, key):
    return reading["methods"][key]["mean_distance_deg"]


@pytest.mark.parametrize("key", list(READING_METHODS))
def test_closest_is_the_closest_fair_reading(document, key):
    best = _reading(document, **document["closest"][key])
    assert _fair(best, key)
    for reading in document["readings"]:
        if _fair(reading, key):
            assert _score(best, key) <= _score(reading, key)


@pytest.mark.parametrize("key", list(READING_METHODS))
def test_recommended_is_the_closest_fair_reading_within_the_cost_bound(document, key):
    cost = _reading(document, **document["cost_reference"])["methods"][key]["newton_iterations"]
    best = _reading(document, **document["recommended"][key])
    assert _fair(best, key) and best["methods"][key]["newton_iterations"] <= cost
    for reading in document["readings"]:
        if _fair(reading, key) and reading["methods"][key]["newton_iterations"] <= cost:
            assert _score(best, key) <= _score(reading, key)
    # Within the bound only readings without a pre-plan (a second plan of the path) fit.
    assert document["recommended"][key]["direction_rule"] == "first-step"


def test_preplan_cost_is_counted(document):
    default = _reading(document, "first-step", "direction")["methods"]
    for boundary in ("direction", "nearest"):
        preplanned = _reading(document, "pre-plan", boundary)["methods"]
        for key in READING_METHODS:
            # The pre-plan is a whole extra plan: its Newton iterations are in the count.
            assert preplanned[key]["newton_iterations"] > 1.5 * default[key]["newton_iterations"]


def test_section_states_the_default_and_why(document):
    data = ReportData(
        settings=None, boom=None, cases={}, sweep={}, sweep_setup={}, claims=[],
        runtime_s=0.0, readings=document,
    )  # fmt: skip
    text = "\n".join(readings(data))
    assert "**AWNI: first-step + direction** (the rule's choice)" in text
    assert "**AWNI-smooth: first-step + direction** (the rule's choice)" in text
    assert "Without the cost bound **pre-plan + direction** would be closer" in text
    assert "first-step + nearest misses" in text and "fails: up-back" in text
    assert "pending" not in text
    assert text.count("| AWNI |") + text.count("| AWNI (default) |") == 4
    assert text.count("| AWNI-smooth |") + text.count("| AWNI-smooth (default) |") == 4
    assert text.count("(default) |") == 2
    empty = ReportData(
        settings=None, boom=None, cases={}, sweep={}, sweep_setup={}, claims=[], runtime_s=0.0
    )
    assert readings(empty) == []
