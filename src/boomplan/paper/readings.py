"""AWNI's direction and boundary readings side by side: distance from Table 2, invariants, cost.

The paper fixes each joint's direction of motion (Algorithm 1) without saying from
what, and names θ_boundary in eq. (18) without saying which limit it is. boomplan
offers two readings of each (:class:`boomplan.methods.paper.MethodSettings`):

* ``direction_rule``: ``"first-step"`` (default: the sign of the first weighted step
  towards the first target) or ``"pre-plan"`` (the sign of each joint's net motion in
  an unlocked run of the whole path, :mod:`boomplan.methods.directions`);
* ``boundary_rule``: ``"direction"`` (default: the limit the locked direction moves
  the joint towards) or ``"nearest"`` (the nearer limit).

For AWNI (closed form) and AWNI-smooth (QP) under each of the 2 × 2 readings, this
module plans cases 3–6 and records the distance of the total joint variations from
the paper's Table 2 (AWNI row, :data:`boomplan.paper.published.PAPER_VARIATION_DEG`),
the invariants (boom joints moving at once, reversals, joints outside their limits,
tip error), E1/E2 (eqs. 16, 17) at equal tip speed and the cost of planning (wall
time and Newton iterations, the pre-plan's included). The default reading's plans
are the table's own rows (not re-run). The JSON gains ``"awni_readings"``.

Issue 11 asks for each row's default to be the reading :func:`recommended` picks
for it: the closest to Table 2 of those that keep every invariant and the row's own
targets, and keep issue 14's aim, pink / AWNI-QP ≥ :data:`SPEED_TARGET` (5×; 3× is its
requirement). The cost criterion changed on 2026-12-16. It was "no more Newton
iterations than first-step + direction" (:data:`PREVIOUS_DEFAULT`), set when issue
14's figure stood at 3.08×, with no room for a second plan of the path. With the
compiled policy runs merged, one interleaved run of benchmarks/speed.py measured 12.4×
for first-step + direction and 9.5× for pre-plan + direction
(:data:`MEASURED_SPEED_RATIO`), so a second plan now fits issue 14's own target, and
the criterion became that target. Readings not measured there (and the AWNI-smooth row,
which is not in issue 14's ratio) are scaled from the measured 12.4× by their Newton
iterations (:func:`speed_ratio`; the pre-plan's included). That estimate is
conservative for pre-plan + direction: it gives 6.4×, the run measured 9.5×.

The targets: for AWNI, completing each of :data:`LIMIT_STARTS` seeded unseen moves that
start with joints on their limits (:func:`limit_start_moves`) that the other boundary
rule completes with the same direction rule; for AWNI-smooth issue 11's jerk target (the
peak jerk after the start transient not above it, at equal tip speed) on cases 3–6 and
:data:`SMOOTH_MOVES`. Measured (REPORT.md): the rule now picks pre-plan + direction
for both rows (AWNI 5.02° mean distance, 6.22° under first-step + direction; AWNI-smooth
6.87° against 7.28°). The nearest-limit readings are closer (AWNI 4.56° with pre-plan)
but miss limit-start moves that direction completes: under them a joint resting on the
limit behind it has an infinite eq. (18) weight and is held for good.
The package defaults (:data:`DEFAULT_READINGS`) are still first-step + direction: the
switch, tried on branch ``preplan`` on 2026-12-16, re-pinned 491 AWNI values, lost the
paper's claim 4 (case 3's boom6 → boom2 switch at 9.8 m: no switch under the pre-plan)
and failed a move first-step completes (the 5-section boom with boom4 4e-12 rad above
its lower limit, tests/test_backends.py: a singular Jacobian at the first target, as
the pre-plan's unlocked run, whose free joints read θ_boundary as the nearer limit,
holds boom4 there and yields no directions). Decided on 2026-12-16: the
defaults stay first-step + direction, since 1.2° less mean distance from Table 2 does
not outweigh a published switch lost and a move failed that the default completes.
:func:`closest` names the closest reading whatever its cost; the report states both.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from boomplan.methods.directions import preplan_move_directions, resolve_direction_rule
from boomplan.methods.paper import DEFAULT_CORNER_ANGLE
from boomplan.metrics import evaluate, motion_profile
from boomplan.paper.cases import CASES
from boomplan.paper.published import PAPER_VARIATION_DEG
from boomplan.paths import line
from boomplan.planning.newton import DEFAULT_TOLERANCE
from boomplan.planning.planner import plan
from boomplan.result import PlanResult

if TYPE_CHECKING:
    from boomplan.paper.experiments import Reproduction

__all__ = [
    "COST_REFERENCE",
    "DEFAULT_READING",
    "DEFAULT_READINGS",
    "LIMIT_STARTS",
    "MEASURED_SPEED_RATIO",
    "PREVIOUS_DEFAULT",
    "READINGS",
    "READING_METHODS",
    "SMOOTH_MOVES",
    "closest",
    "limit_start_moves",
    "readings_document",
    "recommended",
    "speed_ratio",
    "table2_distance",
]

#: (direction_rule, boundary_rule) of every reading.
READINGS: tuple[tuple[str, str], ...] = (
    ("first-step", "direction"),
    ("first-step", "nearest"),
    ("pre-plan", "direction"),
    ("pre-plan", "nearest"),
)
#: The package default of each row (:class:`boomplan.methods.paper.MethodSettings`,
#: :class:`boomplan.methods.smooth.SmoothSettings`); :func:`recommended` now differs (module
#: docstring: kept as the default on 2026-12-16).
DEFAULT_READINGS: dict[str, tuple[str, str]] = {
    "AWNI": ("first-step", "direction"),
    "AWNI-smooth": ("first-step", "direction"),
}
#: AWNI's default reading.
DEFAULT_READING = DEFAULT_READINGS["AWNI"]
#: The default when the cost criterion was first set (still the package default).
PREVIOUS_DEFAULT = ("first-step", "direction")
#: The reading whose measured speed ratio the estimates of the others scale from.
COST_REFERENCE = PREVIOUS_DEFAULT

#: Issue 14's aim for pink / AWNI-QP (its requirement is 3×): a default must keep it.
SPEED_TARGET = 5.0
#: pink / AWNI-QP (median plan times, benchmarks/speed.py, one interleaved run on
#: 2026-12-16 after the compiled policy runs were merged) per AWNI reading measured.
MEASURED_SPEED_RATIO: dict[tuple[str, str], float] = {
    ("first-step", "direction"): 12.4,
    ("pre-plan", "direction"): 9.5,
}

#: The rows compared: table key → (method, formulation). Both are judged against
#: Table 2's AWNI row (AWNI-smooth is AWNI with ramped switches, beyond the paper).
READING_METHODS: dict[str, tuple[str, str]] = {
    "AWNI": ("awni", "closed-form"),
    "AWNI-smooth": ("awni-smooth", "qp"),
}

#: Issue 11's unseen moves (benchmarks/awni_smooth.py): name → (case whose start pose
#: is used, tip displacement m). AWNI-smooth's jerk target is checked on them too.
SMOOTH_MOVES: dict[str, tuple[int, tuple[float, float, float]]] = {
    "up-back": (3, (-6.0, 0.0, 3.0)),
    "forward-down": (5, (4.0, 0.0, -4.0)),
}

#: Unseen moves that start with joints on their limits (a boom at rest on its stops):
#: count, the share of joints put on a limit, the move's length (m) and the seed.
LIMIT_STARTS = 40
_ON_LIMIT_SHARE = 0.3
_LIMIT_MOVE_M = 2.0
_LIMIT_SEED = 0
#: The rows checked on them: AWNI's (awni-smooth shares its eq. (18) weights and their
#: hold on a boundary, and its QP plans of these moves would take most of the time).
_LIMIT_ROWS = ("AWNI",)

#: Sub-trajectories of the start transient (ω, α and j leave rest), for the jerk target.
_TRANSIENT = 3

#: A tip error within the Newton tolerance counts as on target, mm.
_TOLERANCE_MM = 1000.0 * DEFAULT_TOLERANCE


def table2_distance(result: PlanResult, case: int) -> tuple[float, float]:
    """Mean and max over boom1…boom6 of |total variation − Table 2 (AWNI)|, deg."""
    idx = list(result.boom.boom_indices)
    variation = np.degrees(np.abs(np.diff(result.q, axis=0)).sum(axis=0))[idx]
    gap = np.abs(variation - np.asarray(PAPER_VARIATION_DEG[case]["AWNI"]))
    return float(gap.mean()), float(gap.max())


def _plan_reading(
    repro: Reproduction, case: int, key: str, reading: tuple[str, str]
) -> tuple[PlanResult, float, int]:
    """One plan under ``reading``: the result, its wall time (s) and Newton iterations,
    the pre-plan's included (run here so that its cost is counted, not hidden)."""
    if (
        reading == DEFAULT_READINGS[key]
        and reading[0] != "pre-plan"  # the planner's own pre-plan is not in its iterations
        and key in repro.table.get(case, {})
    ):
        result = repro.table[case][key].result
        return result, result.planning_time, int(result.iterations.sum())
    method, formulation = READING_METHODS[key]
    boom, spec = repro.boom, CASES[case]
    q0, path = spec.start(boom), spec.path(boom)
    options: dict[str, Any] = {
        "direction_rule": reading[0], "boundary_rule": reading[1], "formulation": formulation,
    }  # fmt: skip
    pre_seconds, pre_iterations = 0.0, 0
    if reading[0] == "pre-plan":
        directions, pre_seconds, pre_iterations = _preplan(repro, case, key)
        options["move_directions"] = directions
    started = time.perf_counter()
    result = plan(boom, q0, path, method=method, **options)
    elapsed = time.perf_counter() - started + pre_seconds
    return result, elapsed, int(result.iterations.sum()) + pre_iterations


def _preplan(
    repro: Reproduction, case: int, key: str
) -> tuple[tuple[tuple[int, ...], ...], float, int]:
    """The pre-plan's directions, wall time (s) and Newton iterations, once per case and
    row: the unlocked run has no locked direction, so eq. (18)'s boundary is the nearer
    limit under either boundary rule and both pre-plan readings share it (its cost is
    still counted in each)."""
    cache: dict[tuple[int, str], tuple[tuple[tuple[int, ...], ...], float, int]]
    cache = repro.__dict__.setdefault("_preplans", {})
    if (case, key) not in cache:
        method, formulation = READING_METHODS[key]
        spec, runs = CASES[case], []

        def recording_plan(*args: Any, **kwargs: Any) -> PlanResult:
            runs.append(plan(*args, **kwargs))
            return runs[-1]

        started = time.perf_counter()
        path = spec.path(repro.boom)
        directions = preplan_move_directions(
            recording_plan, repro.boom, spec.start(repro.boom), path, method,
            path.turning_corners(DEFAULT_CORNER_ANGLE), formulation=formulation,
        )  # fmt: skip
        seconds = time.perf_counter() - started
        cache[(case, key)] = (directions, seconds, int(sum(r.iterations.sum() for r in runs)))
    return cache[(case, key)]


def _figures(
    result: PlanResult, case: int, seconds: float, iterations: int, tip_speed: float
) -> dict[str, Any]:
    """The JSON figures of one plan under one reading."""
    boom = result.boom
    ev = evaluate(result, tip_speed)
    mean, worst = table2_distance(result, case)
    idx = list(boom.boom_indices)
    q = result.q[:, idx]
    margin = np.radians(1e-6)  # rounding, not a crossing
    outside = (q < boom.lower[idx] - margin) | (q > boom.upper[idx] + margin)
    return {
        "mean_distance_deg": mean,
        "max_distance_deg": worst,
        "status": str(result.status),
        "completed_steps": result.completed_steps,
        "n_targets": result.n_targets,
        "max_moving_boom_joints": ev.max_moving_boom_joints,
        "reversals": int(ev.reversals.sum()),
        "limits_crossed": int(outside.any(axis=0).sum()),
        "max_residual_mm": 1000.0 * float(result.residuals.max(initial=0.0)),
        "E1": ev.E1,
        "E2": ev.E2,
        "plan_time_ms": 1000.0 * seconds,
        "newton_iterations": iterations,
        **_jerks(result, tip_speed),
    }


def _jerks(result: PlanResult, tip_speed: float) -> dict[str, float]:
    """Peak |jerk| over the joints in the start transient and after it, rad/s³, at equal
    tip speed from rest (:func:`boomplan.metrics.motion_profile`)."""
    n = len(result.q) - 1
    if n < 1:
        return {"jerk_start": 0.0, "jerk_after": 0.0}
    _, _, _, jerk = motion_profile(result.q, result.path.step_lengths[:n], tip_speed)
    peak = np.abs(jerk).max(axis=1)
    return {
        "jerk_start": float(peak[:_TRANSIENT].max()),
        "jerk_after": float(peak[_TRANSIENT:].max(initial=0.0)),
    }


def _smooth_moves(repro: Reproduction, reading: tuple[str, str]) -> dict[str, dict[str, Any]]:
    """AWNI-smooth's jerk figures on :data:`SMOOTH_MOVES` under ``reading`` (the planner's
    own pre-plan for ``"pre-plan"``)."""
    out = {}
    for name, (case, move) in SMOOTH_MOVES.items():
        q0 = CASES[case].start(repro.boom)
        path = line(repro.boom.tip_position(q0), move)
        result = _plan_move(repro, "AWNI-smooth", reading, name, q0, path)
        out[name] = {"status": str(result.status), **_jerks(result, repro.tip_speed)}
    return out


def _plan_move(
    repro: Reproduction,
    key: str,
    reading: tuple[str, str],
    move: object,
    q0: np.ndarray,
    path: Any,
) -> PlanResult:
    """Row ``key``'s plan of one unseen ``move`` (a name or an index) under ``reading``.

    Under ``"pre-plan"`` the directions come from the planner's own rule
    (:func:`~boomplan.methods.directions.resolve_direction_rule`, what :func:`plan` runs),
    once per move and row: both pre-plan readings share the unlocked run, whose eq. (18)
    boundary is the nearer limit under either boundary rule (:func:`_preplan`).
    """
    method, formulation = READING_METHODS[key]
    options: dict[str, Any] = {"direction_rule": reading[0], "boundary_rule": reading[1]}
    if reading[0] == "pre-plan":
        cache: dict[tuple[str, object], Any] = repro.__dict__.setdefault("_move_preplans", {})
        if (key, move) not in cache:
            resolved = resolve_direction_rule(
                plan, repro.boom, q0, path, method, options, formulation=formulation
            )
            cache[(key, move)] = resolved.get("move_directions")
        if cache[(key, move)] is not None:
            options["move_directions"] = cache[(key, move)]
    return plan(repro.boom, q0, path, method=method, formulation=formulation, **options)


def limit_start_moves(boom: Any) -> list[tuple[np.ndarray, Any]]:
    """(q0, path) of :data:`LIMIT_STARTS` seeded moves: a start pose uniform within the
    limits with about ``_ON_LIMIT_SHARE`` of the joints set on one of their limits, and
    a straight 2 m line in a random direction (some are out of reach for every reading)."""
    rng = np.random.default_rng(_LIMIT_SEED)
    moves = []
    for _ in range(LIMIT_STARTS):
        q0 = rng.uniform(boom.lower, boom.upper)
        on = rng.random(boom.nq) < _ON_LIMIT_SHARE
        q0[on] = np.where(rng.random(int(on.sum())) < 0.5, boom.lower[on], boom.upper[on])
        direction = rng.normal(size=3)
        delta = _LIMIT_MOVE_M * direction / np.linalg.norm(direction)
        moves.append((q0, line(boom.tip_position(q0), delta)))
    return moves


def _limit_starts(repro: Reproduction, key: str, reading: tuple[str, str]) -> list[int]:
    """Indices of the :func:`limit_start_moves` that ``key`` completes under ``reading``."""
    cache: dict[int, Any] = repro.__dict__.setdefault("_limit_moves", {})
    moves = cache.setdefault(0, limit_start_moves(repro.boom))
    return [
        i for i, (q0, path) in enumerate(moves) if _plan_move(repro, key, reading, i, q0, path).ok
    ]


def _mark_limit_starts(readings: list[dict[str, Any]], key: str) -> None:
    """A reading that fails a limit-start move which the other boundary reading with
    the same direction rule completes misses the target: the failure is its boundary
    rule's, not the move's (moves out of reach fail under both)."""
    for reading in readings:
        m = reading["methods"].get(key)
        if m is None:
            continue
        other = next(
            r["methods"][key]
            for r in readings
            if r["direction_rule"] == reading["direction_rule"]
            and r["boundary_rule"] != reading["boundary_rule"]
            and key in r["methods"]
        )
        missed = sorted(
            set(other["limit_starts"]["completed"]) - set(m["limit_starts"]["completed"])
        )
        m["limit_starts"]["missed_where_the_other_boundary_completes"] = missed
        m["targets_hold"] = m["targets_hold"] and not missed


def _jerk_holds(figures: Mapping[str, Any]) -> bool:
    """Issue 11's jerk target: the peak after the start transient not above it."""
    return figures["jerk_after"] <= figures["jerk_start"]


def _holds(case_figures: Mapping[str, Any]) -> bool:
    """Every invariant of issue 11 in one plan."""
    return (
        case_figures["completed_steps"] == case_figures["n_targets"]
        and case_figures["max_moving_boom_joints"] <= 4
        and case_figures["reversals"] == 0
        and case_figures["limits_crossed"] == 0
        and case_figures["max_residual_mm"] <= _TOLERANCE_MM
    )


def _summary(
    per_case: dict[str, dict[str, Any]], moves: dict[str, dict[str, Any]] | None = None
) -> dict[str, Any]:
    """A row's figures over cases 3–6; ``moves``: AWNI-smooth's jerk figures on the
    unseen moves, whose target then counts with the invariants (``targets_hold``)."""
    rows = list(per_case.values())
    out = {
        "mean_distance_deg": float(np.mean([r["mean_distance_deg"] for r in rows])),
        "max_distance_deg": float(max(r["max_distance_deg"] for r in rows)),
        "max_moving_boom_joints": max(r["max_moving_boom_joints"] for r in rows),
        "reversals": sum(r["reversals"] for r in rows),
        "limits_crossed": sum(r["limits_crossed"] for r in rows),
        "max_residual_mm": max(r["max_residual_mm"] for r in rows),
        "invariants_hold": all(_holds(r) for r in rows),
        "targets_hold": True,
        "plan_time_ms": float(sum(r["plan_time_ms"] for r in rows)),
        "newton_iterations": sum(r["newton_iterations"] for r in rows),
        "cases": per_case,
    }
    if moves is not None:
        out["unseen_moves"] = moves
        out["targets_hold"] = all(_jerk_holds(r) for r in [*rows, *moves.values()])
    return out


def _key(reading: Mapping[str, Any]) -> tuple[str, str]:
    return (reading["direction_rule"], reading["boundary_rule"])


def _as_key(reading: tuple[str, str]) -> dict[str, str]:
    return {"direction_rule": reading[0], "boundary_rule": reading[1]}


def _fair(readings: list[dict[str, Any]], key: str) -> list[dict[str, Any]]:
    """The readings whose ``key`` row keeps every invariant and its own targets."""
    return [
        r
        for r in readings
        if key in r["methods"]
        and r["methods"][key]["invariants_hold"]
        and r["methods"][key]["targets_hold"]
    ]


def _nearest(readings: list[dict[str, Any]], key: str) -> dict[str, str] | None:
    """The reading of ``readings`` with the least mean Table 2 distance in row ``key``."""
    if not readings:
        return None
    best = min(readings, key=lambda r: r["methods"][key]["mean_distance_deg"])
    return {"direction_rule": best["direction_rule"], "boundary_rule": best["boundary_rule"]}


def closest(readings: list[dict[str, Any]], key: str) -> dict[str, str] | None:
    """The reading whose ``key`` row keeps every invariant (and its targets) with the least
    mean Table 2 distance, whatever it costs; None if none keeps them."""
    return _nearest(_fair(readings, key), key)


def speed_ratio(readings: list[dict[str, Any]], key: str, reading: tuple[str, str]) -> float:
    """pink / AWNI-QP under ``reading`` for row ``key``: measured
    (:data:`MEASURED_SPEED_RATIO`, AWNI row), or the measured ratio of
    :data:`COST_REFERENCE` scaled by the row's Newton iterations (the pre-plan's
    included) of that reading against the reference's."""
    if key == "AWNI" and reading in MEASURED_SPEED_RATIO:
        return MEASURED_SPEED_RATIO[reading]
    by_key = {
        _key(r): r["methods"][key]["newton_iterations"] for r in readings if key in r["methods"]
    }
    return MEASURED_SPEED_RATIO[COST_REFERENCE] * by_key[COST_REFERENCE] / by_key[reading]


def _speed_figures(readings: list[dict[str, Any]], key: str) -> dict[str, dict[str, Any]]:
    """Each reading's pink / AWNI-QP ratio for row ``key`` and whether it was measured."""
    return {
        f"{r['direction_rule']} + {r['boundary_rule']}": {
            "ratio": speed_ratio(readings, key, _key(r)),
            "measured": key == "AWNI" and _key(r) in MEASURED_SPEED_RATIO,
        }
        for r in readings
        if key in r["methods"]
    }


def recommended(readings: list[dict[str, Any]], key: str) -> dict[str, str] | None:
    """Issue 11's rule for row ``key``: of the readings keeping every invariant and the
    row's own targets, and keeping pink / AWNI-QP ≥ :data:`SPEED_TARGET` (issue 14's
    aim, :func:`speed_ratio`), the one with the least mean Table 2 distance; None if
    none qualifies."""
    affordable = [
        r for r in _fair(readings, key) if speed_ratio(readings, key, _key(r)) >= SPEED_TARGET
    ]
    return _nearest(affordable, key)


def readings_document(repro: Reproduction) -> dict[str, Any]:
    """The JSON addition ``"awni_readings"`` (computed once per reproduction; empty
    without the table cases of Table 2)."""
    cached = getattr(repro, "_readings_document", None)
    if cached is not None:
        return cached
    cases = [c for c in repro.table if c in PAPER_VARIATION_DEG]
    keys = [k for k in READING_METHODS if cases and all(k in repro.table[c] for c in cases)]
    document: dict[str, Any] = {}
    if keys:
        started = time.perf_counter()
        readings = []
        for reading in READINGS:
            methods = {
                key: _summary(
                    {str(c): _case_figures(repro, c, key, reading) for c in cases},
                    _smooth_moves(repro, reading) if key == "AWNI-smooth" else None,
                )
                for key in keys
            }
            for key in keys:
                if key in _LIMIT_ROWS:
                    methods[key]["limit_starts"] = {
                        "moves": LIMIT_STARTS,
                        "completed": _limit_starts(repro, key, reading),
                    }
            readings.append(
                {
                    "direction_rule": reading[0],
                    "boundary_rule": reading[1],
                    "default_for": [k for k in keys if DEFAULT_READINGS[k] == reading],
                    "methods": methods,
                }
            )
        for key in keys:
            if key in _LIMIT_ROWS:
                _mark_limit_starts(readings, key)
        document = {
            "reference": "Table 2, AWNI row (PAPER_VARIATION_DEG)",
            "default": {k: _as_key(DEFAULT_READINGS[k]) for k in keys},
            "recommended": {k: recommended(readings, k) for k in keys},
            "closest": {k: closest(readings, k) for k in keys},
            "cost_reference": _as_key(COST_REFERENCE),
            "previous_default": _as_key(PREVIOUS_DEFAULT),
            "speed_target": SPEED_TARGET,
            "speed_ratio": {k: _speed_figures(readings, k) for k in keys},
            "default_changed": {k: DEFAULT_READINGS[k] != PREVIOUS_DEFAULT for k in keys},
            "readings": readings,
            "runtime_s": time.perf_counter() - started,
        }
    object.__setattr__(repro, "_readings_document", document)
    return document


def _case_figures(
    repro: Reproduction, case: int, key: str, reading: tuple[str, str]
) -> dict[str, Any]:
    result, seconds, iterations = _plan_reading(repro, case, key, reading)
    return _figures(result, case, seconds, iterations, repro.tip_speed)
