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

from boomplan.methods.paper import MethodSettings
from boomplan.paper.cases import CASES
from boomplan.paper.experiments import TABLE_METHODS, run_reproduction
from boomplan.paper.published import PAPER_VARIATION_DEG
from boomplan.paper.readings import DEFAULT_READING, READING_METHODS, readings_document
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
    default = _reading(document, "first-step", "nearest")
    assert default["default"] and document["default_changed"] is True
    assert [r["default"] for r in document["readings"]].count(True) == 1
    for key in READING_METHODS:
        gaps = [_distance(boom, reproduction.table[c][key].result.q, c).mean() for c in _CASES]
        assert default["methods"][key]["mean_distance_deg"] == pytest.approx(np.mean(gaps))


def test_package_default_is_the_recommended_reading(document):
    # The settings' defaults (what plan() uses without options) are the rule's choice.
    settings = MethodSettings("AWNI")
    chosen = (settings.direction_rule, settings.boundary_rule)
    assert chosen == DEFAULT_READING
    assert document["recommended"] == {"direction_rule": chosen[0], "boundary_rule": chosen[1]}


def test_old_default_is_replanned_with_its_options(reproduction, document):
    # The previous default is no longer the table's rows: its figures come from plans
    # made with boundary_rule="direction" given explicitly.
    boom = reproduction.boom
    old = _reading(document, "first-step", "direction")["methods"]["AWNI"]
    gaps = [
        _distance(boom, _replan(boom, "AWNI", c, "first-step", "direction").q, c) for c in _CASES
    ]
    assert old["mean_distance_deg"] == pytest.approx(np.mean([g.mean() for g in gaps]), 1e-9)
    assert (
        old["mean_distance_deg"]
        > _reading(document, "first-step", "nearest")["methods"]["AWNI"]["mean_distance_deg"]
    )


def test_recommended_reading_keeps_the_invariants(reproduction, document):
    best = document["recommended"]
    assert best is not None
    boom = reproduction.boom
    idx = list(boom.boom_indices)
    for key in READING_METHODS:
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


def _score(reading):
    return np.mean([m["mean_distance_deg"] for m in reading["methods"].values()])


def _cost(reading):
    return sum(m["newton_iterations"] for m in reading["methods"].values())


def _fair(reading):
    return all(m["invariants_hold"] for m in reading["methods"].values())


def test_closest_is_the_closest_fair_reading(document):
    best = _reading(document, **document["closest"])
    assert _fair(best)
    for reading in document["readings"]:
        if _fair(reading):
            assert _score(best) <= _score(reading)


def test_recommended_is_the_closest_fair_reading_within_the_cost_bound(document):
    budget = _cost(_reading(document, **document["cost_reference"]))
    best = _reading(document, **document["recommended"])
    assert _fair(best) and _cost(best) <= budget
    for reading in document["readings"]:
        if _fair(reading) and _cost(reading) <= budget:
            assert _score(best) <= _score(reading)
    # Cheaper readings exist only without a pre-plan (a second plan of the whole path).
    assert document["recommended"]["direction_rule"] == "first-step"


def test_preplan_cost_is_counted(document):
    default = _reading(document, "first-step", "nearest")["methods"]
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
    assert "**Default: first-step + nearest** (issue 11)" in text
    assert "**first-step + nearest** (the default)" in text
    assert "Without the cost bound **pre-plan + nearest** would be closer" in text
    assert "pending" not in text
    assert text.count("| AWNI |") == 4 and text.count("| AWNI-smooth |") == 4
    empty = ReportData(
        settings=None, boom=None, cases={}, sweep={}, sweep_setup={}, claims=[], runtime_s=0.0
    )
    assert readings(empty) == []
