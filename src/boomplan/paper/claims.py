"""The claims of Liu et al. (2023), §5, checked against a reproduction's figures.

Each check reads the JSON document of :meth:`boomplan.paper.experiments.Reproduction.as_dict`
(so a saved ``report.json`` can be re-checked) and returns a verdict computed
from the numbers:

* **reproduced**: the claim holds in every case it is made for;
* **not reproduced**: it holds in none;
* **partly**: it holds in some;
* **not run**: the reproduction did not run what the claim needs.

A joint is "still" when it never moved by more than
:data:`boomplan.metrics.MOTION_EPSILON` in a sub-trajectory (it is not among
``joints_used``). A sweep trend "holds" when the Spearman rank correlation of
the figure with Δθ_threshold has the claimed sign and |ρ| ≥ 0.5, computed on
the common prefix of the sweep (the same path for every threshold).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from boomplan.paper.published import (
    PAPER_E1_J_PER_M,
    PAPER_E2_RAD_S3,
    PAPER_SWEEP_TREND,
    PAPER_VARIATION_DEG,
)

__all__ = ["CLAIM_IDS", "TREND_MIN_CORRELATION", "check_claims", "spearman", "verdict"]

#: |ρ| a sweep trend needs to count as one.
TREND_MIN_CORRELATION = 0.5

#: Identifiers of the claims, in report order.
CLAIM_IDS = (
    "E1_order",
    "E2_order",
    "sweep_trend",
    "proximal_still",
    "case3_replacement",
    "four_links",
    "all_joints_ni_wni",
)

#: Boom joints in the JSON's per-joint arrays.
_BOOM = ("boom1", "boom2", "boom3", "boom4", "boom5", "boom6")


def verdict(holds: Sequence[bool]) -> str:
    """reproduced / partly / not reproduced from per-case outcomes."""
    if not holds:
        return "not run"
    if all(holds):
        return "reproduced"
    return "not reproduced" if not any(holds) else "partly"


def spearman(x: Sequence[float], y: Sequence[float]) -> float:
    """Spearman rank correlation (average ranks for ties); 0 for fewer than 2 points."""
    if len(x) < 2:
        return 0.0

    def ranks(values: Sequence[float]) -> np.ndarray:
        v = np.asarray(values, dtype=float)
        order = np.argsort(v, kind="stable")
        r = np.empty(len(v))
        r[order] = np.arange(len(v), dtype=float)
        for value in np.unique(v):  # ties share their mean rank
            tied = v == value
            r[tied] = r[tied].mean()
        return r

    rx, ry = ranks(x), ranks(y)
    if np.std(rx) == 0 or np.std(ry) == 0:
        return 0.0
    return float(np.corrcoef(rx, ry)[0, 1])


def _fmt(value: float) -> str:
    return f"{value:.3g}"


def _order_claim(data: dict, metric: str, paper: dict) -> dict[str, Any]:
    cases = data.get("cases", {})
    holds: list[bool] = []
    checks = []
    qp_same: list[bool] = []
    for c, runs in cases.items():
        if not all(k in runs for k in ("NI", "WNI", "AWNI")):
            continue
        ni, wni, awni = (runs[k][metric] for k in ("NI", "WNI", "AWNI"))
        wni_lt_ni, awni_lt_wni = wni < ni, awni < wni
        holds.append(wni_lt_ni and awni_lt_wni)
        checks.append(
            {
                "case": int(c),
                "holds": wni_lt_ni and awni_lt_wni,
                "WNI_below_NI": wni_lt_ni,
                "AWNI_below_WNI": awni_lt_wni,
                "NI_over_AWNI": ni / awni if awni else None,
                "WNI_over_AWNI": wni / awni if awni else None,
            }
        )
        if all(k in runs for k in ("WNI-QP", "AWNI-QP")):
            q_wni, q_awni = runs["WNI-QP"][metric], runs["AWNI-QP"][metric]
            qp_same.append((q_wni < ni and q_awni < q_wni) == (wni_lt_ni and awni_lt_wni))
    n = len(checks)
    reason = ""
    if n:
        n_wni = sum(ch["WNI_below_NI"] for ch in checks)
        n_awni = sum(ch["AWNI_below_WNI"] for ch in checks)
        ratios = ", ".join(f"{_fmt(ch['WNI_over_AWNI'] or np.nan)}" for ch in checks)
        paper_ratios = ", ".join(
            _fmt(paper[ch["case"]]["WNI"] / paper[ch["case"]]["AWNI"])
            for ch in checks
            if ch["case"] in paper
        )
        reason = (
            f"WNI < NI in {n_wni}/{n} cases, AWNI < WNI in {n_awni}/{n}; "
            f"WNI/AWNI = {ratios} (paper: {paper_ratios})"
        )
        if qp_same:
            reason += (
                "; the QP formulation gives the same outcome in every case"
                if all(qp_same)
                else f"; the QP formulation differs in {qp_same.count(False)} case(s)"
            )
    return {"verdict": verdict(holds), "reason": reason, "checks": checks}


def _sweep_claim(data: dict) -> dict[str, Any]:
    sweep = data.get("threshold_sweep", {})
    holds: list[bool] = []
    checks = []
    parts = []
    for c, points in sweep.items():
        if len(points) < 2:
            continue
        thresholds = [p["threshold_deg"] for p in points]
        for metric, claimed in PAPER_SWEEP_TREND.items():
            common = [p[f"{metric}_common"] for p in points]
            whole = [p[metric] for p in points]
            values = common if all(v is not None for v in common) else whole
            rho = spearman(thresholds, values)
            rho_whole = spearman(thresholds, whole)
            sign = 1.0 if claimed == "rises" else -1.0
            ok = sign * rho >= TREND_MIN_CORRELATION
            observed = (
                "rises"
                if rho >= TREND_MIN_CORRELATION
                else "falls"
                if rho <= -TREND_MIN_CORRELATION
                else "no clear trend"
            )
            holds.append(ok)
            checks.append(
                {
                    "case": int(c),
                    "metric": metric,
                    "claimed": claimed,
                    "observed": observed,
                    "spearman_common": rho,
                    "spearman_whole_plan": rho_whole,
                    "holds": ok,
                }
            )
            parts.append(
                f"case {c} {metric} {observed} (ρ = {rho:+.2f} on the common prefix, "
                f"{rho_whole:+.2f} over each whole plan)"
            )
    completed = [p["status"] == "completed" for pts in sweep.values() for p in pts]
    reason = "; ".join(parts)
    if completed and not any(completed):
        reason += "; no sweep plan completed its path (see the sweep section)"
    return {"verdict": verdict(holds), "reason": reason, "checks": checks}


def _still_claim(data: dict) -> dict[str, Any]:
    holds, checks, parts = [], [], []
    for c, runs in data.get("cases", {}).items():
        if "AWNI" not in runs:
            continue
        used = set(runs["AWNI"]["joints_used"])
        joints = ["boom1"] + (["boom2"] if int(c) >= 4 else [])
        for j in joints:
            ok = j not in used
            holds.append(ok)
            checks.append({"case": int(c), "joint": j, "holds": ok})
            if not ok:
                travel = runs["AWNI"]["variation_deg"][_BOOM.index(j)]
                parts.append(f"case {c}: {j} moves {travel:.1f} deg")
    n_ok = sum(holds)
    reason = f"{n_ok}/{len(holds)} (case, joint) pairs still"
    if parts:
        reason += "; " + "; ".join(parts)
    return {"verdict": verdict(holds), "reason": reason, "checks": checks}


def _replacement_claim(data: dict) -> dict[str, Any]:
    runs = data.get("cases", {}).get("3", {})
    if "AWNI" not in runs:
        return {"verdict": "not run", "reason": "case 3 AWNI was not run", "checks": []}
    swaps = runs["AWNI"]["replacements"]
    to_boom2 = [s for s in swaps if s["on"] == "boom2"]
    exact = [s for s in to_boom2 if s["off"] == "boom6"]
    distal = [s for s in to_boom2 if s["off"] in ("boom3", "boom4", "boom5", "boom6")]
    if exact:
        v, s = "reproduced", exact[0]
    elif distal:
        v, s = "partly", distal[0]
    else:
        v, s = "not reproduced", None
    if s is not None:
        reason = (
            f"{s['off']} switched off past its threshold and replaced by boom2 at "
            f"sub-trajectory {s['step']} ({s['distance_m']:.1f} m)"
        )
    else:
        listed = ", ".join(f"{x['off']}→{x['on']} at {x['step']}" for x in swaps) or "none"
        reason = f"no joint is replaced by boom2 (switches: {listed})"
    return {"verdict": v, "reason": reason, "checks": [{"case": 3, "holds": bool(exact)}]}


def _four_links_claim(data: dict) -> dict[str, Any]:
    holds, counts = [], []
    for c, runs in data.get("cases", {}).items():
        for key in ("AWNI", "AWNI-QP"):
            if key in runs:
                n = runs[key]["max_moving_boom_joints"]
                holds.append(n <= 4)
                counts.append(f"{c}/{key}: {n}")
    reason = "most boom joints moving in one sub-trajectory: " + ", ".join(counts)
    return {"verdict": verdict(holds), "reason": reason, "checks": []}


def _distal_share(variation: Sequence[float]) -> float:
    total = float(sum(variation))
    return float(sum(variation[2:])) / total if total else 0.0


def _all_joints_claim(data: dict) -> dict[str, Any]:
    holds, parts = [], []
    for c, runs in data.get("cases", {}).items():
        if not all(k in runs for k in ("NI", "WNI")):
            continue
        six = all(len(set(runs[k]["joints_used"]) & set(_BOOM)) == 6 for k in ("NI", "WNI"))
        share_ni = _distal_share(runs["NI"]["variation_deg"])
        share_wni = _distal_share(runs["WNI"]["variation_deg"])
        holds.append(six and share_wni > share_ni)
        paper = PAPER_VARIATION_DEG.get(int(c))
        paper_text = (
            f" (paper {_distal_share(paper['NI']):.0%} → {_distal_share(paper['WNI']):.0%})"
            if paper
            else ""
        )
        parts.append(
            f"case {c}: {'all six move' if six else 'not all six move'}, joints 3–6 carry "
            f"{share_ni:.0%} of the travel with NI, {share_wni:.0%} with WNI{paper_text}"
        )
    return {"verdict": verdict(holds), "reason": "; ".join(parts), "checks": []}


_CLAIMS = {
    "E1_order": (
        "AWNI < WNI < NI on E1 in every case",
        "Table 3, Fig. 7",
        lambda d: _order_claim(d, "E1", PAPER_E1_J_PER_M),
    ),
    "E2_order": (
        "AWNI < WNI < NI on E2 in every case",
        "Table 3, Fig. 8",
        lambda d: _order_claim(d, "E2", PAPER_E2_RAD_S3),
    ),
    "sweep_trend": (
        "E1 rises and E2 falls as Δθ_threshold grows (cases 1 and 2)",
        "§5.2, Figs. 4, 5",
        _sweep_claim,
    ),
    "proximal_still": (
        "AWNI leaves joint 1 still in cases 3–6 and joint 2 in cases 4–6",
        "Table 2",
        _still_claim,
    ),
    "case3_replacement": (
        "In case 3 (AWNI) joint 6 is replaced by joint 2",
        "§5.3, Fig. 6(c)",
        _replacement_claim,
    ),
    "four_links": (
        "AWNI moves at most four links at once",
        "§3.2, §5.3",
        _four_links_claim,
    ),
    "all_joints_ni_wni": (
        "NI and WNI move all six joints; WNI relies more on the distal joints",
        "§5.3, Table 2",
        _all_joints_claim,
    ),
}


def check_claims(data: dict) -> list[dict[str, Any]]:
    """Verdicts on the paper's claims for a reproduction's JSON document."""
    out = []
    for claim_id in CLAIM_IDS:
        text, source, check = _CLAIMS[claim_id]
        out.append({"id": claim_id, "claim": text, "source": source, **check(data)})
    return out
