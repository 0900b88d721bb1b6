"""A reduced reproduction (two cases, two sweep points): JSON structure, invariants, files."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from invariants import assert_plan_invariants

import boomplan
from boomplan.cli import main
from boomplan.paper.claims import CLAIM_IDS, spearman, verdict
from boomplan.paper.experiments import TABLE_METHODS, MethodSpec, run_reproduction, write_outputs
from boomplan.result import PlanResult, PlanStatus

CASES = (3, 4)
SWEEP_CASES = (1, 2)
THRESHOLDS_DEG = (2.0, 8.0)
PAPER_KEYS = {"NI", "WNI", "AWNI", "WNI-QP", "AWNI-QP", "AWNI-switch"}
BASELINE_KEYS = {"WLN", "SNS", "MinKE"}
EXTENSION_KEYS = {"AWNI-smooth"}  # boomplan's own, beyond the paper (issue 11)
METHOD_KEYS = PAPER_KEYS | BASELINE_KEYS | EXTENSION_KEYS
BOOM = ("boom1", "boom2", "boom3", "boom4", "boom5", "boom6")
STATUSES = {str(s) for s in PlanStatus}


@pytest.fixture(scope="module")
def reduced(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    lines: list[str] = []
    repro = run_reproduction(
        CASES, TABLE_METHODS, SWEEP_CASES, THRESHOLDS_DEG, progress=lines.append
    )
    import matplotlib
    import matplotlib.pyplot as plt

    before = (matplotlib.get_backend(), plt.get_fignums())
    data = write_outputs(repro, out, out / "report.json")
    # The figures are drawn without pyplot: the backend and pyplot's figures are as they were.
    assert (matplotlib.get_backend(), plt.get_fignums()) == before
    return repro, data, out, lines


def _finite(x) -> bool:
    return isinstance(x, int | float) and math.isfinite(x)


def test_json_structure(reduced):
    _, data, out, _ = reduced
    assert json.loads((out / "report.json").read_text()) == json.loads(json.dumps(data))
    assert set(data["cases"]) == {str(c) for c in CASES}
    for runs in data["cases"].values():
        assert set(runs) == METHOD_KEYS
        for key, run in runs.items():
            assert run["baseline"] is (key in BASELINE_KEYS)
            assert run["beyond_paper"] is (key in EXTENSION_KEYS)
        for run in runs.values():
            for key in ("E1", "E2", "actuator_work", "E1_composite", "peak_joint_speed_deg_s"):
                assert _finite(run[key]) and run[key] >= 0, key
            assert len(run["variation_deg"]) == 6 and all(_finite(v) for v in run["variation_deg"])
            assert run["status"] in STATUSES
            assert isinstance(run["switches"], int) and run["switches"] >= 0
    assert set(data["threshold_sweep"]) == {str(c) for c in SWEEP_CASES}
    for points in data["threshold_sweep"].values():
        assert [p["threshold_deg"] for p in points] == list(THRESHOLDS_DEG)
        for p in points:
            assert _finite(p["E1"]) and _finite(p["E2"]) and p["status"] in STATUSES
    assert [c["id"] for c in data["claims"]] == list(CLAIM_IDS)
    allowed = {"reproduced", "not reproduced", "partly", "not run"}
    assert all(c["verdict"] in allowed and c["reason"] for c in data["claims"])


def test_every_plan_keeps_the_rules(reduced):
    repro, _, _, _ = reduced
    plans = [(key, run.result) for runs in repro.table.values() for key, run in runs.items()]
    plans += [("AWNI", p.run.result) for points in repro.sweep.values() for p in points]
    for key, result in plans:
        awni = key.startswith("AWNI")
        assert_plan_invariants(result, max_boom_moving=4 if awni else None, no_reversal=awni)


def test_figures_match_the_trajectories(reduced):
    repro, data, _, _ = reduced
    for c, runs in repro.table.items():
        for key, run in runs.items():
            entry = data["cases"][str(c)][key]
            q = run.result.q
            idx = list(run.result.boom.boom_indices)
            travel = np.degrees(np.abs(np.diff(q, axis=0)).sum(axis=0))[idx]
            np.testing.assert_allclose(entry["variation_deg"], travel, rtol=1e-12, atol=1e-12)
            # The breakdown partitions E1 and E2 exactly, and E1 per joint adds up to E1.
            parts = entry["breakdown"]
            e1 = parts["E1"]
            assert e1["start_up"] + e1["switching"] + e1["along_path"] == pytest.approx(
                entry["E1"], rel=1e-12
            )
            assert sum(e1["per_joint"].values()) == pytest.approx(entry["E1"], rel=1e-12)
            e2 = parts["E2"]
            assert e2["start_up"] + e2["switching"] + e2["along_path"] == pytest.approx(
                entry["E2"], rel=1e-12
            )
            _check_replacements(run.result, entry["replacements"])
    for points in repro.sweep.values():
        for p in points:
            _check_replacements(p.run.result, p.as_dict()["replacements"])


def _check_replacements(result, swaps) -> None:
    """A switch at sub-trajectory k: the joint off worked around k, the joint on works after."""

    def working(j: int) -> tuple[str, ...]:  # joints of sub-trajectory j (1-based)
        return result.steps[j - 1].working if 1 <= j <= len(result.steps) else ()

    for swap in swaps:
        k = swap["step"]
        assert 1 <= k <= result.completed_steps
        if swap["off"] is not None:
            assert swap["off"] in BOOM and swap["off"] in working(k - 1) + working(k)
        if swap["on"] is not None and k < result.completed_steps:
            assert swap["on"] in BOOM and swap["on"] in working(k) + working(k + 1)


def test_sweep_common_prefix(reduced):
    repro, data, _, _ = reduced
    for c, points in repro.sweep.items():
        common = min(p.run.result.completed_steps for p in points)
        for p, entry in zip(points, data["threshold_sweep"][str(c)], strict=True):
            assert entry["common_steps"] == common > 0
            r = p.run.result
            # Rebuilt by hand from the first `common` sub-trajectories.
            prefix = PlanResult(
                boom=r.boom,
                path=r.path.truncated(common),
                method=r.method,
                formulation=r.formulation,
                solver=r.solver,
                q=r.q[: common + 1],
                tip=r.tip[: common + 1],
                steps=r.steps[:common],
                events=[],
                status=PlanStatus.COMPLETED,
                message="",
            )
            ev = boomplan.evaluate(prefix)
            assert entry["E1_common"] == pytest.approx(ev.E1, rel=1e-12)
            assert entry["E2_common"] == pytest.approx(ev.E2, rel=1e-12)


def test_report_and_figures_are_written(reduced):
    _, data, out, lines = reduced
    report = (out / "REPORT.md").read_text()
    for heading in ("## Verdicts", "## Table 2", "## Table 3", "## Threshold sweep"):
        assert heading in report
    for claim in data["claims"]:
        assert claim["claim"] in report
    names = [
        line.split("(")[-1].rstrip(")") for line in report.splitlines() if line.startswith("![")
    ]
    assert {f"postures_case{c}.png" for c in CASES} <= set(names)
    assert {"fig4_sweep_E1.png", "fig5_sweep_E2.png", "fig7_E1.png", "fig8_E2.png"} <= set(names)
    assert {f"ramps_case{c}.png" for c in CASES} <= set(names)  # AWNI-smooth's switch windows
    # AWNI-smooth's orderings (issue 11): counted from the rows, both readings, in the report.
    smooth = data["awni_smooth"]
    for reading, source in (("equal_tip_speed", "cases"), ("equal_actuator_limits", "timed")):
        part = smooth[f"orderings_{reading}"]
        assert part["of"] == 6 * len(CASES)
        held = sum(
            (runs["AWNI-smooth"][k] < runs["WNI"][k]) + (runs["WNI"][k] < runs["NI"][k])
            for runs in data[source].values()
            for k in ("E1", "E2", "actuator_work")
        )
        assert part["held"] == held
    assert "## AWNI-smooth ‡ against WNI and NI" in report
    assert set(smooth["E2_start_bound"]) == {str(c) for c in CASES}
    for name in names:
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    n_plans = len(CASES) * len(TABLE_METHODS) + len(SWEEP_CASES) * (len(THRESHOLDS_DEG) + 2)
    assert sum(line.startswith("[") for line in lines) == n_plans


def test_verdict_and_spearman():
    assert verdict([True, True]) == "reproduced"
    assert verdict([True, False]) == "partly"
    assert verdict([False, False]) == "not reproduced"
    assert verdict([]) == "not run"
    assert spearman([1, 2, 3, 4], [10, 20, 30, 40]) == pytest.approx(1.0)
    assert spearman([1, 2, 3, 4], [4, 3, 2, 1]) == pytest.approx(-1.0)
    # Against the textbook formula 1 − 6Σd²/(n(n²−1)) (no ties): ranks d = (0, 0, 1, −1).
    assert spearman([1, 2, 3, 4], [1, 2, 4, 3]) == pytest.approx(1 - 6 * 2 / (4 * 15))


def test_cli_reproduce_json_only(tmp_path, capsys):
    path = tmp_path / "r.json"
    code = main(
        [
            "reproduce",
            "--cases",
            "5",
            "--sweep-cases",
            "1",
            "--thresholds-deg",
            "5",
            "--json",
            str(path),
        ]
    )
    assert code == 0
    out = capsys.readouterr().out
    assert "case 5 AWNI" in out and "done in" in out
    data = json.loads(path.read_text())
    assert set(data["cases"]) == {"5"} and set(data["cases"]["5"]) == METHOD_KEYS


@pytest.mark.parametrize(
    "argv",
    [
        ["reproduce", "--json", "x.json", "--cases", "7"],
        ["reproduce", "--json", "x.json", "--thresholds-deg", "0"],
        ["reproduce", "--json", "x.json", "--cases", "three"],
        ["reproduce"],
    ],
)
def test_cli_reproduce_bad_input(argv, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("boomplan: error:") and "\n" not in err
    assert not (tmp_path / "x.json").exists()


def test_a_method_is_one_line_in_the_table(tmp_path):
    calls = []

    def recording_plan(*args, **kwargs):
        calls.append(kwargs["method"])
        return boomplan.plan(*args, **kwargs)

    methods = (
        *TABLE_METHODS[:2],
        MethodSpec("WNI-flat", "wni", "closed-form", {"weights": [1.0] * 6}, recording_plan),
    )
    repro = run_reproduction((3,), methods, sweep_cases=(), thresholds_deg=())
    data = write_outputs(repro, tmp_path, figures=False)
    assert list(data["cases"]["3"]) == ["NI", "WNI", "WNI-flat"] and calls == ["wni"]
    # Unit weights on the boom joints and boom1's weight on the slew: NI's step.
    np.testing.assert_allclose(
        data["cases"]["3"]["WNI-flat"]["variation_deg"],
        data["cases"]["3"]["NI"]["variation_deg"],
        atol=1e-9,
    )
    assert "WNI-flat" in (tmp_path / "REPORT.md").read_text()
