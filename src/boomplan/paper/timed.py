"""The reproduction's second reading: every method's plan timed within the same joint limits.

The paper times its sub-trajectories by "the time spent on the joint motion"
and does not say what sets that time. :mod:`boomplan.paper.experiments` reads
it as a constant tip speed (0.1 s per 0.1 m sub-trajectory, the same for
every method): **equal tip speed**. Here each plan is instead timed by
:func:`boomplan.time_parameterize` as fast as the same joint speed and
acceleration limits allow (the URDF's 0.2 rad/s, the default 0.1 rad/s²), from
rest to rest: **equal actuator limits**. E1 and E2 (eqs. 16, 17) keep their
definitions with the real time of each sub-trajectory; the actuator work is
∫ Σ |τ q̇| dt per metre with τ from RNEA (gravity, velocity and acceleration
terms). A plan that moves its joints further per metre of tip path takes
longer under equal limits, which lowers its speeds, and so E1 and E2.

The JSON gains ``"timed"`` (``{"3": {"NI": {"E1", "E2", "actuator_work",
"duration_s", …}, …}, …}``), ``"timed_claims"`` (claims 1–2 under this
reading) and ``"timed_settings"``; :func:`timed_section` is the report's section.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from boomplan.paper.claims import _order_claim
from boomplan.paper.published import PAPER_E1_J_PER_M, PAPER_E2_RAD_S3
from boomplan.timing.evaluate import evaluate_timed
from boomplan.timing.limits import DEFAULT_ACCELERATION_TIME
from boomplan.timing.parameterize import time_parameterize

if TYPE_CHECKING:
    from boomplan.paper.experiments import Reproduction

__all__ = ["timed_document", "timed_section"]

_ORDER_CLAIMS = (
    ("E1_order", "E1", "AWNI < WNI < NI on E1 in every case", PAPER_E1_J_PER_M),
    ("E2_order", "E2", "AWNI < WNI < NI on E2 in every case", PAPER_E2_RAD_S3),
)


def _timed_figures(run: Any) -> dict[str, Any]:
    result = run.result
    if result.completed_steps < 1:
        return {"complete": False, "message": f"nothing to time: {result.message}"}
    ev = evaluate_timed(time_parameterize(result))
    return {
        "E1": ev.E1,
        "E2": ev.E2,
        "actuator_work": ev.actuator_work,
        "duration_s": ev.duration,
        "peak_power_W": ev.peak_power,
        "speed_limit_use": float(ev.speed_use.max()),
        "acceleration_limit_use": float(ev.acceleration_use.max()),
        "complete": ev.complete,
        "message": ev.message,
    }


def timed_document(repro: Reproduction) -> dict[str, Any]:
    """The JSON additions of the second reading (computed once per reproduction)."""
    cached = getattr(repro, "_timed_document", None)
    if cached is not None:
        return cached
    timed = {
        str(c): {key: _timed_figures(run) for key, run in runs.items()}
        for c, runs in repro.table.items()
    }
    boom = repro.boom
    claims = []
    for claim_id, metric, text, paper in _ORDER_CLAIMS:
        check = _order_claim({"cases": timed}, metric, paper)
        claims.append({"id": claim_id, "claim": text, "reading": "equal actuator limits", **check})
    document = {
        "timed": timed,
        "timed_claims": claims,
        "timed_settings": {
            "reading": "equal actuator limits: each plan timed as fast as the same joint "
            "limits allow, from rest to rest (boomplan.time_parameterize)",
            "speed_limit_rad_s": boom.velocity_limits.tolist(),
            "acceleration_limit_rad_s2": boom.acceleration_limits.tolist(),
            "acceleration_time_s": DEFAULT_ACCELERATION_TIME,
            "jerk_limited": False,
        },
    }
    object.__setattr__(repro, "_timed_document", document)
    return document


def _g(value: float | None) -> str:
    return "–" if value is None else f"{value:.3g}"


def _span(values: list[float]) -> str:
    if not values:
        return "–"
    lo, hi = min(values), max(values)
    return f"{lo:.2g}" if np.isclose(lo, hi, rtol=0.05) else f"{lo:.2g}–{hi:.2g}"


def _duration_ratios(timed: dict, a: str, b: str) -> list[float]:
    return [
        runs[a]["duration_s"] / runs[b]["duration_s"]
        for runs in timed.values()
        if a in runs and b in runs and "duration_s" in runs[a] and "duration_s" in runs[b]
    ]


def _why(claim_id: str, tip: dict | None, limits: dict, timed: dict, cases: dict) -> str:
    """Why the two readings agree or differ, from the figures."""
    awni_ni = _span(_duration_ratios(timed, "AWNI", "NI"))
    awni_wni = _span(_duration_ratios(timed, "AWNI", "WNI"))
    base = (
        f"equal tip speed: every sub-trajectory takes 0.1 s for every method ({tip['reason']}). "
        if tip
        else ""
    )
    metric = "E1 (kinetic energy changes, ∝ ω²)" if claim_id == "E1_order" else "E2 (mean jerk)"
    peaks = _span(
        [
            runs["AWNI"]["peak_joint_speed_deg_s"] / runs["NI"]["peak_joint_speed_deg_s"]
            for runs in cases.values()
            if "AWNI" in runs and "NI" in runs and runs["NI"]["peak_joint_speed_deg_s"]
        ]
    )
    return (
        base + f"Equal actuator limits: AWNI's motion takes {awni_ni}× NI's time and "
        f"{awni_wni}× WNI's: at equal tip speed its fastest joint runs {peaks}× as fast as "
        f"NI's (it moves fewer joints, further per metre), so under the same speed and "
        f"acceleration limits its tip moves slower, and slower joints lower {metric} "
        f"({limits['reason']})."
    )


def timed_section(data: dict) -> list[str]:
    """The report's section on the second reading (empty if it was not run)."""
    timed = data.get("timed")
    if not timed:
        return []
    lines = [
        "## Second reading: equal actuator limits",
        "",
        "Every method's plan timed as fast as the same joint limits allow "
        "(`boomplan.time_parameterize`: speed 0.2 rad/s from the URDF, acceleration "
        f"{data['timed_settings']['acceleration_limit_rad_s2'][1]:.3g} rad/s², from rest to "
        "rest), instead of at a constant tip speed. E1 and E2 keep eqs. (16) and (17) with the "
        "real time of each sub-trajectory; actuator work is ∫ Σ|τ·q̇| dt per metre (RNEA with "
        "gravity, velocity and acceleration terms).",
        "",
        "| case | method | E1 J/m | E2 rad/s³ | actuator work J/m | duration s | "
        "peak power kW | E1 at equal tip speed | E2 at equal tip speed |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for c, runs in timed.items():
        for key, run in runs.items():
            tip = data.get("cases", {}).get(c, {}).get(key, {})
            power = run.get("peak_power_W")
            lines.append(
                f"| {c} | {key} | {_g(run.get('E1'))} | {_g(run.get('E2'))} | "
                f"{_g(run.get('actuator_work'))} | {_g(run.get('duration_s'))} | "
                f"{_g(None if power is None else power / 1000)} | {_g(tip.get('E1'))} | "
                f"{_g(tip.get('E2'))} |"
            )
    lines += [
        "",
        "### Claims 1–2 under both readings",
        "",
        "| claim | equal tip speed | equal actuator limits | why |",
        "|---|---|---|---|",
    ]
    tip_claims = {c["id"]: c for c in data.get("claims", [])}
    for claim in data.get("timed_claims", []):
        tip = tip_claims.get(claim["id"])
        why = _why(claim["id"], tip, claim, timed, data.get("cases", {}))
        lines.append(
            f"| {claim['claim']} | **{tip['verdict'] if tip else 'not run'}** | "
            f"**{claim['verdict']}** | {why} |"
        )
    return [*lines, ""]
