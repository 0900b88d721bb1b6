"""Options are validated by type and range (issue 13, defect 9).

Before, ``lock_directions="False"`` locked (a non-empty string is truthy), a
threshold of 1e-100 rad gave a "completed" plan with zero weights,
``--tip-speed 1e308`` put NaN in the JSON, and unknown solver settings were
ignored or turned into ``solver_failed``.
"""

from __future__ import annotations

import numpy as np
import pytest

import boomplan
from boomplan.cli.common import write_json
from boomplan.errors import InvalidInputError
from boomplan.methods.registry import make_policy
from boomplan.validation import MAX_TIP_SPEED, MIN_THRESHOLD, MIN_TIP_SPEED


@pytest.fixture(scope="module")
def short(boom, q_paper):
    return q_paper, boomplan.line(boom.tip_position(q_paper), [0.3, 0.0, 0.0])


@pytest.mark.parametrize("flag", ["lock_directions", "adaptive", "unit_weights"])
@pytest.mark.parametrize("value", ["False", "True", "", 0, 1, None, 1.0])
def test_boolean_options_must_be_bools(boom, short, flag, value):
    q0, path = short
    with pytest.raises(InvalidInputError, match=f"{flag} must be True or False"):
        boomplan.plan(boom, q0, path, method="awni", **{flag: value})
    settings = boomplan.MethodSettings("AWNI", **{flag: value})  # built directly
    with pytest.raises(InvalidInputError, match=f"{flag} must be True or False"):
        boomplan.plan(boom, q0, path, method=settings)


def test_boolean_options_take_numpy_bools(boom):
    policy = make_policy(boom, "awni", lock_directions=np.bool_(False))
    assert not policy.settings.lock_directions


@pytest.mark.parametrize("value", ["no", 0, "False"])
def test_baseline_boolean_options_must_be_bools(boom, value):
    with pytest.raises(InvalidInputError, match="proximal_weights must be True or False"):
        make_policy(boom, "wln", proximal_weights=value)


@pytest.mark.parametrize("value", [1e-100, 1e-12, 1e-9, MIN_THRESHOLD])
@pytest.mark.parametrize("method", ["awni", "wni"])
def test_thresholds_at_rounding_level_are_refused(boom, method, value):
    options = {"max_working": 4} if method == "wni" else {}
    with pytest.raises(InvalidInputError, match="threshold must be above 1e-06 rad"):
        make_policy(boom, method, threshold=value, **options)


def test_a_threshold_just_above_the_floor_and_below_half_a_range_is_taken(boom):
    narrowest = float(np.min(boom.upper[1:] - boom.lower[1:]))
    for value in (2 * MIN_THRESHOLD, 0.49 * narrowest):
        assert make_policy(boom, "awni", threshold=value).settings.threshold == value
    with pytest.raises(InvalidInputError, match="no working range"):
        make_policy(boom, "awni", threshold=0.5 * narrowest)


@pytest.mark.parametrize(
    ("solver", "known"),
    [
        ("daqp-native", "primal_tol"),
        ("proxqp-persistent", "eps_abs"),
        ("osqp-persistent", "eps_abs"),
        ("daqp", "primal_tol"),
        ("proxqp", "eps_abs"),
        ("osqp", "eps_abs"),
    ],
)
def test_unknown_solver_settings_are_refused_naming_the_known_ones(boom, short, solver, known):
    q0, path = short
    with pytest.raises(InvalidInputError, match=rf"unknown .* settings \['tolerance'\].*{known}"):
        boomplan.plan(boom, q0, path, solver=solver, solver_settings={"tolerance": 1e-9})
    result = boomplan.plan(boom, q0, path, solver=solver, solver_settings={known: 1e-10})
    assert result.ok


@pytest.mark.parametrize("speed", [1e308, np.inf, np.nan, 0.0, -1.0, 1e-9, 1e3])
def test_tip_speed_outside_its_range_is_refused(boom, short, speed):
    q0, path = short
    result = boomplan.plan(boom, q0, path, method="wni", formulation="closed-form")
    with pytest.raises(InvalidInputError, match="tip_speed"):
        boomplan.evaluate(result, tip_speed=speed)


def test_tip_speeds_at_the_ends_of_the_range_give_finite_figures(boom, short):
    q0, path = short
    result = boomplan.plan(boom, q0, path, method="wni", formulation="closed-form")
    for speed in (MIN_TIP_SPEED, MAX_TIP_SPEED):
        figures = boomplan.evaluate(result, tip_speed=speed).as_dict()
        assert np.isfinite(figures["E1"]) and np.isfinite(figures["E2"])


def test_json_is_strict(tmp_path):
    with pytest.raises(InvalidInputError, match="not finite"):
        write_json(tmp_path / "s.json", {"E2": float("nan")})
    assert not (tmp_path / "s.json").exists()
