"""Timed motion out of boomplan: JointTrajectory dict/JSON, ROS 2 message, rosbag2, CSV, CLI,
and evaluate(timed)."""

from __future__ import annotations

import csv
import functools
import json

import numpy as np
import pytest

import boomplan
from boomplan.cli import main
from boomplan.paper.cases import CASES
from boomplan.timing import time_parameterize
from boomplan.timing.evaluate import _paper_figures


@functools.cache
def timed_case(case: int = 3, method: str = "wni"):
    boom = boomplan.paper_boom()
    c = CASES[case]
    plan = boomplan.plan(
        boom, c.start(boom), c.path(boom), method=method, formulation="closed-form"
    )
    return plan, time_parameterize(plan)


def _seconds(stamp: dict) -> float:
    return stamp["sec"] + 1e-9 * stamp["nanosec"]


def test_joint_trajectory_dict_has_the_message_fields():
    _plan, timed = timed_case()
    msg = timed.to_joint_trajectory()
    assert msg["joint_names"] == list(timed.joint_names)
    times = [_seconds(p["time_from_start"]) for p in msg["points"]]
    assert times[0] == 0.0 and times[-1] == pytest.approx(timed.duration, abs=1e-9)
    assert np.all(np.diff(times) > 0)
    for p in msg["points"]:
        assert set(p) == {"positions", "velocities", "accelerations", "effort", "time_from_start"}
        assert len(p["positions"]) == len(p["velocities"]) == len(p["accelerations"]) == 7
        assert isinstance(p["time_from_start"]["sec"], int)
        assert 0 <= p["time_from_start"]["nanosec"] < 1_000_000_000
    np.testing.assert_allclose(msg["points"][0]["positions"], timed.waypoints[0])
    np.testing.assert_allclose(msg["points"][-1]["velocities"], 0.0, atol=1e-12)
    assert len(timed.to_joint_trajectory(rate_hz=10.0)["points"]) == int(timed.duration * 10) + 2


def test_csv_has_time_and_radians(tmp_path):
    _plan, timed = timed_case()
    path = timed.to_csv(tmp_path / "q.csv")
    with path.open() as handle:
        rows = list(csv.reader(handle))
    assert rows[0][:8] == ["t", *timed.joint_names]
    values = np.array(rows[1:], dtype=float)
    np.testing.assert_allclose(values[:, 0], timed.t, atol=1e-9)
    np.testing.assert_allclose(values[:, 1:8], timed.q, atol=1e-9)
    assert not list(tmp_path.glob(".q.csv*"))  # no temporary file left behind


def test_json_converts_into_a_real_joint_trajectory_and_serialises(tmp_path):
    rosbags = pytest.importorskip("rosbags")
    del rosbags
    from rosbags.typesys import Stores, get_typestore

    from boomplan.timing.export import joint_trajectory_message

    out = tmp_path / "traj.json"
    code = main(["plan", "--case", "5", "--timed", "--trajectory-json", str(out)])
    assert code == 0
    data = json.loads(out.read_text())
    store = get_typestore(Stores.ROS2_HUMBLE)
    message = joint_trajectory_message(data, store)
    name = "trajectory_msgs/msg/JointTrajectory"
    assert message.__msgtype__ == name
    raw = store.serialize_cdr(message, name)
    back = store.deserialize_cdr(raw, name)
    assert back.joint_names == data["joint_names"]
    assert len(back.points) == len(data["points"])
    np.testing.assert_array_equal(back.points[-1].positions, data["points"][-1]["positions"])
    assert back.points[-1].time_from_start.sec == data["points"][-1]["time_from_start"]["sec"]


def test_rosbag_round_trip(tmp_path):
    pytest.importorskip("rosbags")
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    _plan, timed = timed_case()
    bag = timed.write_rosbag(tmp_path / "bag", topic="/boom/trajectory")
    store = get_typestore(Stores.ROS2_HUMBLE)
    with Reader(bag) as reader:
        messages = list(reader.messages())
        assert [c.topic for c in reader.connections] == ["/boom/trajectory"]
    assert len(messages) == 1
    connection, _stamp, raw = messages[0]
    msg = store.deserialize_cdr(raw, connection.msgtype)
    np.testing.assert_allclose(msg.points[-1].positions, timed.q[-1])
    with pytest.raises(boomplan.InvalidInputError, match="exists already"):
        timed.write_rosbag(tmp_path / "bag")


def test_cli_timed_csv_and_bad_limits(tmp_path, capsys):
    out = tmp_path / "q.csv"
    assert main(["plan", "--case", "4", "--method", "wni", "--timed", "--csv", str(out)]) == 0
    assert "timed " in capsys.readouterr().out
    header = out.read_text().splitlines()[0].split(",")
    assert header[0] == "t" and "boom1" in header
    code = main(["plan", "--case", "3", "--timed", "--a-max-deg", "5,-1,5,5,5,5,5"])
    err = capsys.readouterr().err
    assert code == 2 and "joint boom1" in err and err.count("\n") == 1
    code = main(["plan", "--case", "3", "--trajectory-json", str(tmp_path / "x.json")])
    assert code == 2 and "--timed" in capsys.readouterr().err
    # A limit is echoed in the unit it was given in; timing flags need --timed.
    assert main(["plan", "--case", "3", "--timed", "--v-max-deg", "-5"]) == 2
    assert "got -5" in capsys.readouterr().err
    for flag in (["--rate-hz", "50"], ["--v-max-deg", "5"], ["--tip-speed-max", "1"]):
        assert main(["plan", "--case", "3", *flag]) == 2
        assert f"{flag[0]} needs --timed" in capsys.readouterr().err


def test_info_lists_the_limits(capsys):
    assert main(["info"]) == 0
    out = capsys.readouterr().out
    assert "v deg/s" in out and "a deg/s^2" in out and "11.5" in out  # 0.2 rad/s


def test_evaluate_dispatches_on_the_type():
    plan, timed = timed_case()
    assert isinstance(boomplan.evaluate(plan), boomplan.Evaluation)
    ev = boomplan.evaluate(timed)
    assert isinstance(ev, boomplan.TimedEvaluation)
    assert ev.duration == timed.duration and ev.complete
    assert 0.9 < ev.acceleration_use.max() <= 1.01  # time-optimal: some joint at its limit
    assert np.all(ev.speed_use <= 1.01)


def test_paper_figures_at_constant_tip_speed_match_metrics():
    """With the step times of a constant tip speed, the timed E1/E2 are the plan's (eqs. 16, 17)."""
    plan, _timed = timed_case(6, "awni")
    reference = boomplan.evaluate(plan, tip_speed=2.0)
    dt = plan.path.step_lengths / 2.0
    E1, mean_jerk = _paper_figures(plan.q, dt, plan.boom.axis_inertias, plan.path.length)
    assert E1 == pytest.approx(reference.E1, rel=1e-12)
    assert mean_jerk.max() == pytest.approx(reference.E2, rel=1e-12)


def test_actuator_work_by_an_independent_integration():
    """∫Σ|τ q̇| dt from 1 kHz finite differences and RNEA agrees with evaluate's figure."""
    plan, timed = timed_case()
    boom = plan.boom
    s = timed.sample(1000.0)
    h = np.diff(s.t)
    v = np.diff(s.q, axis=0) / h[:, None]
    a = np.diff(v, axis=0) / h[1:, None]
    mid = 0.5 * (s.q[1:-1] + s.q[2:])
    power = [
        np.abs(boom.joint_torques(x, w, acc) * w).sum()
        for x, w, acc in zip(mid, v[1:], a, strict=True)
    ]
    work = float(np.sum(np.array(power) * h[1:])) / plan.path.length
    assert boomplan.evaluate(timed).actuator_work == pytest.approx(work, rel=0.02)


def test_reproduction_gains_the_second_reading(tmp_path):
    from boomplan.paper.experiments import TABLE_METHODS, reproduce

    data = reproduce(
        tmp_path,
        cases=[4],
        methods=TABLE_METHODS[:3],
        sweep_cases=[],
        figures=False,
    )
    runs = data["timed"]["4"]
    assert set(runs) == {"NI", "WNI", "AWNI"}
    for run in runs.values():
        assert {"E1", "E2", "actuator_work", "duration_s"} <= set(run)
        assert run["acceleration_limit_use"] <= 1.01 and run["speed_limit_use"] <= 1.01
    claims = {c["id"]: c for c in data["timed_claims"]}
    assert set(claims) == {"E1_order", "E2_order"}
    for claim_id, claim in claims.items():
        ni, wni, awni = (runs[k]["E1" if claim_id == "E1_order" else "E2"] for k in runs)
        holds = wni < ni and awni < wni
        assert claim["verdict"] == ("reproduced" if holds else "not reproduced")
    report = (tmp_path / "REPORT.md").read_text()
    assert "## Second reading: equal actuator limits" in report
    assert "equal tip speed | equal actuator limits" in report
