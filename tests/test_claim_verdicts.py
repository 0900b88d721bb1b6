"""The claim verdicts, from hand-built results: each claim true, false and partly true.

``boomplan.paper.claims.check_claims`` reads the JSON document of a reproduction;
here the documents are written by hand, with figures chosen so that the expected
verdict follows from the claim's own wording (Liu et al. 2023, §5), not from the
code. Boundary values (equal figures, exactly four links) are included because a
comparison turned the wrong way or made non-strict must change a verdict.
"""

from __future__ import annotations

import pytest

from boomplan.paper.claims import check_claims, verdict

SIX = ["boom1", "boom2", "boom3", "boom4", "boom5", "boom6"]


def run(E1=1.0, E2=1.0, used=SIX, variation=(1, 1, 1, 1, 1, 1), moving=4, replacements=()):
    return {
        "E1": E1,
        "E2": E2,
        "joints_used": list(used),
        "variation_deg": list(variation),
        "max_moving_boom_joints": moving,
        "replacements": list(replacements),
    }


def claims_of(data: dict) -> dict[str, dict]:
    return {c["id"]: c for c in check_claims(data)}


def ordered(ni, wni, awni, metric="E1"):
    """One case's NI/WNI/AWNI runs with the given figures for ``metric``."""
    return {
        "NI": run(**{metric: ni}),
        "WNI": run(**{metric: wni}),
        "AWNI": run(**{metric: awni}),
    }


# ----------------------------------------------------------------------------- E1 / E2 order
@pytest.mark.parametrize("metric", ["E1", "E2"])
def test_order_claim_reproduced_when_awni_below_wni_below_ni_everywhere(metric):
    data = {"cases": {"3": ordered(3.0, 2.0, 1.0, metric), "4": ordered(9.0, 5.0, 4.9, metric)}}
    claim = claims_of(data)[f"{metric}_order"]
    assert claim["verdict"] == "reproduced"
    assert [ch["holds"] for ch in claim["checks"]] == [True, True]


@pytest.mark.parametrize("metric", ["E1", "E2"])
def test_order_claim_not_reproduced_when_awni_is_above_wni(metric):
    # WNI < NI holds in both cases; AWNI above WNI in one, equal to it in the other.
    data = {"cases": {"3": ordered(3.0, 2.0, 2.5, metric), "4": ordered(3.0, 2.0, 2.0, metric)}}
    claim = claims_of(data)[f"{metric}_order"]
    assert claim["verdict"] == "not reproduced"
    assert [ch["AWNI_below_WNI"] for ch in claim["checks"]] == [False, False]
    assert [ch["WNI_below_NI"] for ch in claim["checks"]] == [True, True]


@pytest.mark.parametrize("metric", ["E1", "E2"])
def test_order_claim_not_reproduced_when_wni_is_not_below_ni(metric):
    data = {"cases": {"3": ordered(2.0, 3.0, 1.0, metric), "5": ordered(2.0, 2.0, 1.0, metric)}}
    claim = claims_of(data)[f"{metric}_order"]
    assert claim["verdict"] == "not reproduced"
    assert [ch["WNI_below_NI"] for ch in claim["checks"]] == [False, False]
    assert [ch["AWNI_below_WNI"] for ch in claim["checks"]] == [True, True]


@pytest.mark.parametrize("metric", ["E1", "E2"])
def test_order_claim_partly_when_it_fails_in_one_case(metric):
    data = {"cases": {"3": ordered(3.0, 2.0, 1.0, metric), "6": ordered(3.0, 2.0, 2.1, metric)}}
    assert claims_of(data)[f"{metric}_order"]["verdict"] == "partly"


def test_order_claims_read_their_own_metric():
    # E1 ordered as claimed, E2 reversed: the two verdicts must differ.
    case = {
        "NI": run(E1=3.0, E2=1.0),
        "WNI": run(E1=2.0, E2=2.0),
        "AWNI": run(E1=1.0, E2=3.0),
    }
    claims = claims_of({"cases": {"3": case}})
    assert claims["E1_order"]["verdict"] == "reproduced"
    assert claims["E2_order"]["verdict"] == "not reproduced"


# ----------------------------------------------------------------------------- sweep trend
def sweep(e1, e2):
    points = []
    for d, (a, b) in enumerate(zip(e1, e2, strict=True), start=1):
        points.append(
            {
                "threshold_deg": float(d),
                "status": "completed",
                "E1": a,
                "E2": b,
                "E1_common": a,
                "E2_common": b,
            }
        )
    return points


RISING = [1.0, 2.0, 3.0, 4.0, 5.0]
FALLING = RISING[::-1]
FLAT = [1.0, 3.0, 2.0, 3.0, 1.0]  # ρ = 0: no trend


def test_sweep_reproduced_when_e1_rises_and_e2_falls():
    data = {"threshold_sweep": {"1": sweep(RISING, FALLING), "2": sweep(RISING, FALLING)}}
    assert claims_of(data)["sweep_trend"]["verdict"] == "reproduced"


def test_sweep_not_reproduced_when_both_trends_are_reversed():
    data = {"threshold_sweep": {"1": sweep(FALLING, RISING)}}
    claim = claims_of(data)["sweep_trend"]
    assert claim["verdict"] == "not reproduced"
    assert {ch["observed"] for ch in claim["checks"]} == {"rises", "falls"}


def test_sweep_partly_when_one_trend_holds():
    data = {"threshold_sweep": {"1": sweep(RISING, RISING)}}
    assert claims_of(data)["sweep_trend"]["verdict"] == "partly"


def test_sweep_without_a_clear_trend_does_not_hold():
    data = {"threshold_sweep": {"1": sweep(FLAT, FALLING)}}
    claim = claims_of(data)["sweep_trend"]
    assert claim["verdict"] == "partly"
    e1 = next(ch for ch in claim["checks"] if ch["metric"] == "E1")
    assert e1["observed"] == "no clear trend" and not e1["holds"]


def test_sweep_uses_the_common_prefix_when_there_is_one():
    points = sweep(RISING, FALLING)
    for p, whole in zip(points, FALLING, strict=True):
        p["E1"] = whole  # the whole plans say "falls"; the common prefix says "rises"
    claim = claims_of({"threshold_sweep": {"1": points}})["sweep_trend"]
    assert claim["verdict"] == "reproduced"


# ----------------------------------------------------------------------------- proximal joints
def awni_cases(used_by_case):
    return {c: {"AWNI": run(used=used)} for c, used in used_by_case.items()}


def test_proximal_still_reproduced():
    data = {"cases": awni_cases({"3": SIX[1:], "4": SIX[2:]})}
    assert claims_of(data)["proximal_still"]["verdict"] == "reproduced"


def test_proximal_still_not_reproduced_when_they_move():
    data = {"cases": awni_cases({"3": SIX, "4": SIX})}
    assert claims_of(data)["proximal_still"]["verdict"] == "not reproduced"


def test_proximal_still_partly_when_boom2_moves_in_case_4():
    # boom2 may move in case 3 (the claim is about joint 1 there), not in case 4.
    data = {"cases": awni_cases({"3": SIX[1:], "4": SIX[1:]})}
    claim = claims_of(data)["proximal_still"]
    assert claim["verdict"] == "partly"
    assert [(ch["case"], ch["joint"], ch["holds"]) for ch in claim["checks"]] == [
        (3, "boom1", True),
        (4, "boom1", True),
        (4, "boom2", False),
    ]


# ----------------------------------------------------------------------------- case 3 swap
def case3(replacements):
    return {"cases": {"3": {"AWNI": run(replacements=replacements)}}}


def swap(off, on, step=40):
    return {"off": off, "on": on, "step": step, "distance_m": step * 0.1}


def test_replacement_reproduced_when_boom6_gives_way_to_boom2():
    claim = claims_of(case3([swap("boom5", "boom1", 10), swap("boom6", "boom2")]))
    assert claim["case3_replacement"]["verdict"] == "reproduced"


def test_replacement_partly_when_another_distal_joint_gives_way_to_boom2():
    claim = claims_of(case3([swap("boom4", "boom2")]))
    assert claim["case3_replacement"]["verdict"] == "partly"


def test_replacement_not_reproduced_without_boom2():
    claims = claims_of(case3([swap("boom6", "boom1")]))
    assert claims["case3_replacement"]["verdict"] == "not reproduced"
    assert claims_of(case3([swap("boom1", "boom2")]))["case3_replacement"]["verdict"] == (
        "not reproduced"  # boom1 is not a distal joint
    )


def test_replacement_not_run_without_case_3():
    assert claims_of({"cases": {}})["case3_replacement"]["verdict"] == "not run"


# ----------------------------------------------------------------------------- four links
def test_four_links_reproduced_at_exactly_four():
    data = {"cases": {"3": {"AWNI": run(moving=4), "AWNI-QP": run(moving=3)}}}
    assert claims_of(data)["four_links"]["verdict"] == "reproduced"


def test_four_links_not_reproduced_at_five():
    data = {"cases": {"3": {"AWNI": run(moving=5), "AWNI-QP": run(moving=6)}}}
    assert claims_of(data)["four_links"]["verdict"] == "not reproduced"


def test_four_links_partly():
    data = {"cases": {"3": {"AWNI": run(moving=4), "AWNI-QP": run(moving=5)}}}
    assert claims_of(data)["four_links"]["verdict"] == "partly"


# ----------------------------------------------------------------------------- NI / WNI joints
def ni_wni(ni_variation, wni_variation, used=SIX):
    return {"NI": run(variation=ni_variation, used=used), "WNI": run(variation=wni_variation)}


PROXIMAL_HEAVY = (4, 4, 1, 1, 1, 1)  # joints 3–6 carry 4/12
DISTAL_HEAVY = (1, 1, 3, 3, 2, 2)  # 10/12


def test_all_joints_reproduced_when_all_move_and_wni_is_more_distal():
    data = {"cases": {"3": ni_wni(PROXIMAL_HEAVY, DISTAL_HEAVY)}}
    assert claims_of(data)["all_joints_ni_wni"]["verdict"] == "reproduced"


def test_all_joints_not_reproduced_when_wni_is_not_more_distal():
    data = {"cases": {"3": ni_wni(DISTAL_HEAVY, PROXIMAL_HEAVY), "4": ni_wni((1,) * 6, (1,) * 6)}}
    assert claims_of(data)["all_joints_ni_wni"]["verdict"] == "not reproduced"


def test_all_joints_partly_when_a_joint_stays_still_in_one_case():
    data = {
        "cases": {
            "3": ni_wni(PROXIMAL_HEAVY, DISTAL_HEAVY),
            "4": ni_wni(PROXIMAL_HEAVY, DISTAL_HEAVY, used=SIX[1:]),
        }
    }
    assert claims_of(data)["all_joints_ni_wni"]["verdict"] == "partly"


# ----------------------------------------------------------------------------- verdict words
@pytest.mark.parametrize(
    ("holds", "expected"),
    [
        ([], "not run"),
        ([True], "reproduced"),
        ([True, True], "reproduced"),
        ([False, False], "not reproduced"),
        ([True, False], "partly"),
        ([False, True], "partly"),
    ],
)
def test_verdict_words(holds, expected):
    assert verdict(holds) == expected


def test_nothing_run_gives_not_run_everywhere():
    assert {c["verdict"] for c in check_claims({})} == {"not run"}
