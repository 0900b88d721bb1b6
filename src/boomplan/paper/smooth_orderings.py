"""AWNI-smooth against WNI and NI: the orderings of issue 11, and a bound that explains one.

**Beyond Liu et al. (2023).** Issue 11 asks for AWNI-smooth < WNI < NI on E1 (eq. 16),
E2 (eq. 17) and the actuator work in cases 3–6, under both readings of the paper's
timing (equal tip speed, :mod:`boomplan.paper.experiments`; equal actuator limits,
:mod:`boomplan.paper.timed`): 4 cases × 3 figures × 2 inequalities = 24 per reading.
This module counts them from the reproduction's JSON and gives, at equal tip speed,
a lower bound on E2 for any planner whose first two sub-trajectories move only a given
set of joints (AWNI's initial working set: the slew and boom3–boom6):

    E2 = max_i (1/N) Σ_t |j_i,t| ≥ max_i (|j_i,1| + |j_i,2|) / N,
    j_1 = Δθ_1 / Δt_1³,  j_2 = Δθ_2 / Δt_2³ − Δθ_1 (1/(Δt_1 Δt_2) + 1/Δt_1²) / Δt_2

(from rest, Δt_k = ℓ_k / v; with equal chords j_2 = (Δθ_2 − 2Δθ_1) / Δt³), and the
least value of max_i (|j_i,1| + |j_i,2|) over steps with
J Δθ_1 = e_1 and J Δθ_2 = e_2 that move only those joints is a linear programme
(DAQP, :mod:`boomplan.solvers.lp`). To first order: J is taken at the start pose for
both sub-trajectories and e_k is the k-th chord of the path (the planner's Newton
steps solve the nonlinear problem, whose motions differ from these by O(‖e‖²)). When
the bound exceeds WNI's E2, no such planner can have E2 below WNI's, whatever its
weights or ramps.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from boomplan.metrics import DEFAULT_TIP_SPEED
from boomplan.model.boom import BoomModel
from boomplan.paths import TipPath
from boomplan.solvers.lp import linear_programme

if TYPE_CHECKING:
    from boomplan.paper.experiments import Reproduction

__all__ = [
    "ORDER_METRICS",
    "orderings",
    "smooth_document",
    "smooth_section",
    "start_jerk_bound",
]

#: The figures of the orderings: (JSON key, label).
ORDER_METRICS = (("E1", "E1"), ("E2", "E2"), ("actuator_work", "work"))

#: The extension row and the two rows it is ordered against.
SMOOTH, WNI, NI = "AWNI-smooth", "WNI", "NI"


def start_jerk_bound(
    boom: BoomModel,
    q0: np.ndarray,
    path: TipPath,
    joints: tuple[str, ...],
    tip_speed: float = DEFAULT_TIP_SPEED,
) -> float:
    """The least E2 (rad/s³) of a plan whose first two sub-trajectories move only ``joints``
    (module docstring; to first order), at the tip speed ``tip_speed`` (m/s)."""
    n = boom.nq
    moving = {boom.index(name) for name in joints}
    J = boom.position_jacobian(q0)
    e1 = path.points[1] - boom.tip_position(q0)
    e2 = path.points[2] - path.points[1]
    dt1, dt2 = (float(length) / tip_speed for length in path.step_lengths[:2])
    c1, c2 = 1.0 / dt1**3, 1.0 / dt2**3
    c3 = (1.0 / (dt1 * dt2) + 1.0 / dt1**2) / dt2
    # Variables: Δθ_1 (n), Δθ_2 (n), u ≥ |j_1| (n), v ≥ |j_2| (n), t ≥ u + v, all rad/s³
    # but the steps (rad).
    size = 4 * n + 1
    eye, zero = np.eye(n), np.zeros((n, n))
    column = np.zeros((n, 1))
    blocks = []
    for sign in (1.0, -1.0):
        blocks.append(np.hstack([sign * c1 * eye, zero, -eye, zero, column]))  # ±j_1 ≤ u
        blocks.append(np.hstack([-sign * c3 * eye, sign * c2 * eye, zero, -eye, column]))
    blocks.append(np.hstack([zero, zero, eye, eye, -np.ones((n, 1))]))  # u + v ≤ t
    equalities = np.zeros((6, size))
    equalities[:3, :n], equalities[3:, n : 2 * n] = J, J
    free = np.array([i in moving for i in range(n)])
    lower = np.concatenate([np.where(free, -np.inf, 0.0)] * 2 + [np.zeros(2 * n + 1)])
    upper = np.concatenate([np.where(free, np.inf, 0.0)] * 2 + [np.full(2 * n + 1, np.inf)])
    x = linear_programme(
        np.eye(size)[-1], np.vstack(blocks), np.zeros(5 * n), equalities,
        np.concatenate([e1, e2]), lower, upper,
    )  # fmt: skip
    if x is None:
        return float("nan")
    return float(x[-1]) / len(path.step_lengths)


def orderings(cases: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """AWNI-smooth < WNI < NI per case and figure, from ``{case: {method: figures}}``."""
    table: dict[str, dict[str, dict[str, bool]]] = {}
    for case, runs in cases.items():
        if not all(key in runs and "E1" in runs[key] for key in (SMOOTH, WNI, NI)):
            continue
        table[case] = {
            label: {
                "smooth_below_WNI": bool(runs[SMOOTH][key] < runs[WNI][key]),
                "WNI_below_NI": bool(runs[WNI][key] < runs[NI][key]),
            }
            for key, label in ORDER_METRICS
        }
    held = sum(v for figures in table.values() for pair in figures.values() for v in pair.values())
    return {"by_case": table, "held": int(held), "of": 2 * len(ORDER_METRICS) * len(table)}


def smooth_document(repro: Reproduction, data: dict[str, Any]) -> dict[str, Any]:
    """The JSON addition ``"awni_smooth"``: the orderings under both readings and, per case,
    the E2 bound for AWNI's initial working set beside WNI's and AWNI-smooth's E2."""
    from boomplan.paper.cases import CASES

    boom = repro.boom
    document: dict[str, Any] = {
        "beyond_paper": True,
        "orderings_equal_tip_speed": orderings(data.get("cases", {})),
        "orderings_equal_actuator_limits": orderings(data.get("timed", {})),
        "E2_start_bound": {},
    }
    joints = ("slew", "boom3", "boom4", "boom5", "boom6")
    if not all(name in boom.joint_names for name in joints):
        return document
    for case, runs in data.get("cases", {}).items():
        if SMOOTH not in runs or WNI not in runs or int(case) not in CASES:
            continue
        spec = CASES[int(case)]
        bound = start_jerk_bound(boom, spec.start(boom), spec.path(boom), joints)
        document["E2_start_bound"][case] = {
            "joints": list(joints),
            "bound": bound,
            "WNI": runs[WNI]["E2"],
            "AWNI-smooth": runs[SMOOTH]["E2"],
        }
    return document


def _count(part: dict[str, Any]) -> str:
    failed = [
        f"case {case} {label} ({'AWNI-smooth < WNI' if key == 'smooth_below_WNI' else 'WNI < NI'})"
        for case, figures in part.get("by_case", {}).items()
        for label, pair in figures.items()
        for key, ok in pair.items()
        if not ok
    ]
    text = f"{part.get('held', 0)} of {part.get('of', 0)} hold"
    return text + (f"; not: {', '.join(failed)}" if failed else "")


def smooth_section(document: dict[str, Any]) -> list[str]:
    """The report's section on AWNI-smooth's orderings (empty without the extension row)."""
    if not document or not document.get("orderings_equal_tip_speed", {}).get("of"):
        return []
    lines = [
        "## AWNI-smooth ‡ against WNI and NI (beyond the paper, issue 11)",
        "",
        "AWNI-smooth < WNI < NI on E1, E2 and actuator work, cases 3–6 (24 orderings per reading):",
        "",
        f"* equal tip speed: {_count(document['orderings_equal_tip_speed'])};",
        f"* equal actuator limits: {_count(document.get('orderings_equal_actuator_limits', {}))}.",
        "",
    ]
    bounds = document.get("E2_start_bound", {})
    if bounds:
        lines += [
            "At equal tip speed a linear programme bounds E2 from below for any planner whose "
            "first two sub-trajectories move only AWNI's initial working set (the slew and "
            "boom3–boom6; to first order, `boomplan.paper.smooth_orderings`): the first two "
            "jerks from rest alone give at least this much.",
            "",
            "| case | E2 bound rad/s³ | AWNI-smooth E2 | WNI E2 | AWNI-smooth < WNI possible |",
            "|---|---|---|---|---|",
        ]
        for case, row in bounds.items():
            possible = "yes" if row["bound"] < row["WNI"] else "**no**"
            lines.append(
                f"| {case} | {row['bound']:.3g} | {row['AWNI-smooth']:.3g} | {row['WNI']:.3g} "
                f"| {possible} |"
            )
        lines.append("")
    return lines
