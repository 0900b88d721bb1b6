"""The tip controller on a synthetic joystick session (benchmarks/teleop.py, shortened), checked
cycle by cycle against the limits with quantities recomputed outside the controller."""

from __future__ import annotations

import importlib
import itertools
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

import boomplan
from boomplan.cli import main as cli_main
from boomplan.control.budget import holding_torques
from boomplan.control.caps import condition_number
from boomplan.control.limits import viable_speed
from boomplan.control.trace import read_command_trace, replay

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
#: The session's first 40 s: the wall, out into the joint limits, up, and a direct reversal.
DURATION = 40.0


@pytest.fixture(scope="module")
def bench():
    sys.path.insert(0, str(BENCHMARKS))
    try:
        yield importlib.import_module("teleop")
    finally:
        sys.path.remove(str(BENCHMARKS))


@pytest.fixture(scope="module")
def own_boom():
    """A boom of this module's own: the shared session fixture's Pinocchio model is
    mutable, and another test module that changes its limits must not change these runs."""
    return boomplan.paper_boom()


@pytest.fixture(scope="module")
def run(bench, own_boom):
    controller = bench.controller(own_boom)
    _times, commands = bench.session(DURATION)
    q_start = controller.q
    steps = [controller.step(v) for v in commands]
    return controller, q_start, steps


def test_move_start_does_not_depend_on_the_last_bits_of_q(boom, q_paper):
    """Regression (issue 15, the order-dependent session): at a move start the working set
    is chosen from the shares of trial sets as small as the slew and one section, whose
    J W⁻¹ Jᵀ is singular. Solved directly, rounding decided whether a section joined (and
    its direction): 1e-10 rad of difference in q, e.g. from coal distances that differ in
    their last bits after other queries in the process, gave six different working sets.
    The choice must be the same for every such q."""
    from boomplan.control.working import MoveRules

    rng = np.random.default_rng(0)
    outcomes = set()
    for _ in range(40):
        q = q_paper + rng.normal(size=boom.nq) * 1e-10
        rules = MoveRules(boom, True, 4, math.radians(5.0), 0.3)
        rules.start_move(0.0, q, boom.position_jacobian(q), np.array([0.0, 0.0, 0.4]))
        outcomes.add((rules.working_names, tuple(rules.direction)))
    assert len(outcomes) == 1, outcomes


def test_shares_of_a_rank_deficient_set_are_its_weighted_least_squares(boom, q_paper):
    """The shares of too few columns: least squares (the residual orthogonal to the columns'
    range) and, among those, least T-weighted norm (orthogonal to their null space in W)."""
    from scipy.linalg import null_space

    from boomplan.control.working import MoveRules

    rules = MoveRules(boom, True, 4, math.radians(5.0), 0.3)
    J = boom.position_jacobian(q_paper)
    v = np.array([0.1, 0.3, -0.2])
    for cols in ([0, 6], [3, 4], [0, 5, 6], [1, 2, 3, 4, 5, 6]):
        working = np.zeros(boom.nq, dtype=bool)
        working[cols] = True
        x = rules._shares(J, v, working)
        assert np.all(x[~working] == 0.0)
        Jc = J[:, cols]
        assert np.allclose(Jc.T @ (Jc @ x[cols] - v), 0.0, atol=1e-9 * np.abs(Jc).max() ** 2)
        N = null_space(Jc)
        if N.size:
            assert np.allclose(N.T @ (rules.T[cols] * x[cols]), 0.0, atol=1e-9)


def _previous(run):
    _controller, q_start, steps = run
    q_prev = np.vstack([q_start, [s.q for s in steps[:-1]]])
    qd_prev = np.vstack([np.zeros(len(q_start)), [s.velocity for s in steps[:-1]]])
    return q_prev, qd_prev


def test_every_cycle_within_position_speed_and_acceleration_limits(run, own_boom):
    boom = own_boom
    controller, _, steps = run
    q = np.array([s.q for s in steps])
    qd = np.array([s.velocity for s in steps])
    _, qd_prev = _previous(run)
    assert np.all(q >= boom.lower - 1e-12) and np.all(q <= boom.upper + 1e-12)
    assert np.all(np.abs(qd) <= controller.v_max * (1 + 1e-9))
    relaxed = np.array([s.status is boomplan.ControlStatus.LIMIT_CONFLICT for s in steps])
    jump = np.abs(qd - qd_prev) - controller.a_max * controller.dt
    assert np.all(jump[~relaxed] <= 1e-9), np.flatnonzero((jump > 1e-9).any(axis=1))
    assert relaxed.sum() <= len(steps) // 1000  # flagged, and rare


def test_pump_budget_and_at_most_four_sections(run, own_boom):
    boom = own_boom
    controller, _, steps = run
    qd = np.array([s.velocity for s in steps])
    flow = np.abs(qd) @ controller.cylinder_flows
    assert np.all(flow <= controller.pump_flow * (1 + 1e-7))
    assert flow.max() > 0.3 * controller.pump_flow  # the session does load the pump
    moving = (np.abs(qd[:, list(boom.boom_indices)]) > 1e-12).sum(axis=1)
    assert moving.max() <= 4


def test_awni_switching_into_a_joint_limit(boom, q_paper):
    """+X without obstacles stretches the boom into boom6's limit: it decelerates past its
    threshold, stops, is switched off and the most distal idle joint takes over, without
    leaving any limit or reversing a joint."""
    controller = boomplan.TipController(boom, q_paper)
    steps = [controller.step([0.6, 0.0, 0.0]) for _ in range(1800)]
    events = [e for s in steps for e in s.events]
    assert "boom6 past its threshold: decelerating" in events
    assert "boom6 stopped near its limit: switched off" in events
    assert "boom2 switched on, replaces boom6" in events
    qd = np.array([s.velocity for s in steps])
    signs = np.sign(np.where(np.abs(qd) > 1e-12, qd, 0.0))
    assert not np.any((signs.max(axis=0) > 0) & (signs.min(axis=0) < 0))
    q = np.array([s.q for s in steps])
    assert np.all(q <= boom.upper + 1e-12) and np.all(q >= boom.lower - 1e-12)
    assert (np.abs(qd[:, list(boom.boom_indices)]) > 1e-12).sum(axis=1).max() <= 4
    assert steps[-1].status is boomplan.ControlStatus.TRACKING  # boom2 carries the command on


def test_no_reversal_within_a_move(run):
    _, _, steps = run
    moves = np.array([s.move for s in steps])
    qd = np.array([s.velocity for s in steps])
    # One move per segment of the session's first 40 s: the tremor starts none.
    assert moves.max() == 6
    for m in np.unique(moves[moves > 0]):
        signs = np.sign(np.where(np.abs(qd[moves == m]) > 1e-12, qd[moves == m], 0.0))
        assert not np.any((signs.max(axis=0) > 0) & (signs.min(axis=0) < 0)), f"move {m}"


def _box_distance(points: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    gap = np.maximum(np.maximum(lower - points, 0.0), points - upper)
    return np.linalg.norm(gap, axis=-1)


def test_clearance_kept_by_sampling_the_sections(run, own_boom, bench):
    boom = own_boom
    _, q_start, steps = run
    (wall,) = bench.wall()
    lower, upper = np.array(wall.lower), np.array(wall.upper)
    radii = boom.section_radii
    s = np.linspace(0.0, 1.0, 60)[:, None]
    least = math.inf
    qs = [q_start, *[st.q for st in steps]]
    for a, b in itertools.pairwise(qs):
        for q in (0.5 * (a + b), b):  # the interpolated motion and the pose
            for i, (p0, p1) in enumerate(boom.section_segments(q)):
                d = _box_distance(p0 + s * (p1 - p0), lower, upper).min() - radii[i]
                least = min(least, d)
    assert least >= 0.5 - 1e-6
    assert least < 0.6  # the +X command did drive the boom up to the wall


def test_tip_velocity_meets_the_command_or_stays_parallel(run, own_boom):
    """The tip velocity (recomputed) meets the move's target within 1 % where the limits
    allow (tracking), is parallel to it otherwise (limited), and the target is the command
    up to the tremor across the move's line, within the direction tolerance."""
    boom = own_boom
    controller, _, steps = run
    q_prev, _ = _previous(run)
    worst_angle, worst_error, worst_raw, turned = 0.0, 0.0, 0.0, 0.0
    tracked = moving = on_line = 0
    for q, st in zip(q_prev, steps, strict=True):
        tip = boom.position_jacobian(q) @ st.velocity  # recomputed
        u, v = st.target, st.command
        if st.status is boomplan.ControlStatus.TRACKING:
            worst_error = max(worst_error, np.linalg.norm(tip - u) / np.linalg.norm(u))
            # TRACKING promises the command itself, not only the move line's part of it.
            worst_raw = max(worst_raw, np.linalg.norm(tip - v) / np.linalg.norm(v))
            tracked += 1
        if st.status in (boomplan.ControlStatus.TRACKING, boomplan.ControlStatus.LIMITED):
            moving += 1
            cos = u @ v / (np.linalg.norm(u) * np.linalg.norm(v))
            turned = max(turned, math.acos(min(1.0, cos)))
            if np.linalg.norm(tip) > 1e-6:
                cos = tip @ u / (np.linalg.norm(tip) * np.linalg.norm(u))
                worst_angle = max(worst_angle, math.acos(min(1.0, cos)))
                assert cos > 0
            if st.status is boomplan.ControlStatus.LIMITED:
                deadband = st.reason.startswith("direction deadband")
                assert st.reason and (st.scale < 1.0 or deadband)
                # The line met in full; only the tremor across it is not followed.
                on_line += deadband and np.linalg.norm(tip - u) <= 0.01 * np.linalg.norm(u)
    statuses = [s.status for s in steps]
    # The tremor is followed along the line, not across it: no cycle needs the slack form.
    assert statuses.count(boomplan.ControlStatus.ACCEL_LIMITED) <= len(steps) // 200
    assert tracked + on_line > 0.6 * moving
    assert worst_error <= 0.01
    assert worst_raw <= 0.01
    assert worst_angle <= 1e-6
    assert turned <= controller.direction_tolerance


def test_braking_stays_on_the_last_line(run, own_boom):
    boom = own_boom
    _, _, steps = run
    q_prev, _ = _previous(run)
    line = None
    for k, (q, st) in enumerate(zip(q_prev, steps, strict=True)):
        if st.status is not boomplan.ControlStatus.BRAKING:
            continue
        if steps[k - 1].status is not boomplan.ControlStatus.BRAKING:
            line = steps[k - 1].tip_velocity
        tip = boom.position_jacobian(q) @ st.velocity
        assert line is not None
        across = tip - (tip @ line) / (line @ line) * line
        assert np.linalg.norm(across) <= 1e-6 * (1 + np.linalg.norm(line))
        assert tip @ line <= line @ line * (1 + 1e-9)


def test_viable_speed_against_a_braking_simulation():
    rng = np.random.default_rng(3)
    dt, a = 0.01, 0.1
    rooms = rng.uniform(0.0, 0.5, 200)
    v = viable_speed(rooms, np.full(200, a * dt), dt, np.empty(200))
    for room, speed in zip(rooms, v, strict=True):
        for trial, fits in ((speed, True), (speed * 1.01 + 1e-9, False)):
            travelled, w = 0.0, trial
            while w > 0:  # brake by a·dt per cycle, q += w dt
                travelled += w * dt
                w -= a * dt
            assert (travelled <= room + 1e-12) == fits


def test_holding_torque_bounds_gravity_and_condition_number(boom):
    rng = np.random.default_rng(5)
    bound = holding_torques(boom)
    for _ in range(50):
        q = rng.uniform(boom.lower, boom.upper)
        g = np.abs(boom.gravity_torques(q))
        idx = list(boom.boom_indices)
        assert np.all(g[idx] <= bound[idx] * (1 + 1e-9))
        J = boom.position_jacobian(q)
        assert condition_number(J @ J.T) == pytest.approx(np.linalg.cond(J), rel=1e-6)


def test_bad_arguments_are_input_errors(boom, q_paper):
    with pytest.raises(boomplan.InvalidInputError, match="method"):
        boomplan.TipController(boom, q_paper, method="fast")
    with pytest.raises(boomplan.InvalidInputError, match="rate_hz"):
        boomplan.TipController(boom, q_paper, rate_hz=0)
    with pytest.raises(boomplan.InvalidInputError, match="max_working"):
        boomplan.TipController(boom, q_paper, max_working=9)
    with pytest.raises(boomplan.InvalidInputError, match="acceleration limit of joint slew"):
        boomplan.TipController(boom, q_paper, a_max=[0.0] + [0.1] * 6)
    controller = boomplan.TipController(boom, q_paper)
    with pytest.raises(boomplan.InvalidInputError, match="tip_velocity"):
        controller.step([0.1, float("nan"), 0.0])


def test_tip_speed_cap_asme(boom, q_paper):
    controller = boomplan.TipController(boom, q_paper, tip_speed_cap="asme", pump_flow=math.inf)
    speeds = [np.linalg.norm(controller.step([0.0, 4.0, 0.0]).tip_velocity) for _ in range(400)]
    slew = boom.slew_index
    assert max(speeds) <= 3.05 + 1e-9
    reach = np.linalg.norm(boom.position_jacobian(controller.q)[:, slew])
    assert abs(controller.velocity[slew]) * reach <= 1.52 * (1 + 1e-3)


def test_cli_teleop_writes_csv_and_joint_trajectory(tmp_path, capsys):
    trace = tmp_path / "trace.csv"
    trace.write_text("t,vx,vy,vz\n0,0,0,0\n0.1,0.3,0,0\n1.0,0,0,0\n1.5,0,0,0\n")
    out_csv, out_json = tmp_path / "q.csv", tmp_path / "q.json"
    code = cli_main(
        ["teleop", "--trace", str(trace), "--csv", str(out_csv), "--json", str(out_json)]
    )
    assert code == 0
    assert "150 cycles" in capsys.readouterr().out
    message = json.loads(out_json.read_text())
    assert message["joint_names"][0] == "slew"
    point = message["points"][-1]
    assert set(point) >= {"positions", "velocities", "accelerations", "time_from_start"}
    assert point["time_from_start"] == {"sec": 1, "nanosec": 500_000_000}
    rows = out_csv.read_text().splitlines()
    assert rows[0].startswith("time_s,slew_rad") and len(rows) == 152


def test_cli_teleop_bad_trace_is_one_line(tmp_path, capsys):
    trace = tmp_path / "bad.csv"
    trace.write_text("t,vx,vy,vz\n0,0,0,0\n0,1,0,0\n")
    assert cli_main(["teleop", "--trace", str(trace)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "line 3" in err and "does not increase" in err
    trace.write_text("t,vx,vy,vz\n0,0,0,0\n1,0.1,0,0\n")
    # A flag that would do nothing is refused, not ignored.
    assert cli_main(["teleop", "--trace", str(trace), "--clearance", "1"]) == 2
    assert "--clearance needs --obstacles" in capsys.readouterr().err


def test_replay_holds_each_command(boom, q_paper, tmp_path):
    trace = tmp_path / "t.csv"
    trace.write_text("t,vx,vy,vz\n0,0,0,0.2\n0.5,0,0,0\n")
    times, commands = read_command_trace(trace)
    result = replay(boomplan.TipController(boom, q_paper), times, commands, duration=1.0)
    assert len(result.time) == 101
    assert np.allclose(result.command[1:51], [0, 0, 0.2]) and np.allclose(result.command[51:], 0)


def test_readme_control_loop_example_runs():
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    start = readme.index("## One-lever tip control")
    block = readme[start:].split("```python\n", 1)[1].split("```", 1)[0]
    namespace: dict = {}
    exec(compile(block, "README.md", "exec"), namespace)
    step = namespace["step"]
    assert step.status is boomplan.ControlStatus.LIMITED and "wall" in step.reason


def test_limited_scale_is_the_largest_the_constraints_allow(bench, boom):
    """White box: at LIMITED cycles, s equals the LP optimum (SciPy HiGHS) of max s under
    the cycle's own bounds, budget and obstacle rows: the penalty ρ makes the QP lexicographic."""
    from scipy.optimize import linprog

    controller = bench.controller(boom)
    _, commands = bench.session(10.0)
    checked = 0
    for k, v in enumerate(commands):
        q = controller.q
        st = controller.step(v)
        if st.status is not boomplan.ControlStatus.LIMITED or k % 3:
            continue
        J, n = boom.position_jacobian(q), boom.nq
        c = np.zeros(n + 1)
        c[n] = -1.0
        lo, hi, s_hi, budget_row, budget, G, h = controller.cycle_constraints()
        A_ub = [np.r_[budget_row, 0.0]]
        b_ub = [budget]
        for g, bound in zip(G, h, strict=True):
            A_ub.append(np.r_[g, 0.0])
            b_ub.append(bound)
        result = linprog(
            c,
            A_ub=np.array(A_ub),
            b_ub=np.array(b_ub),
            A_eq=np.hstack([J, -st.target[:, None]]),
            b_eq=np.zeros(3),
            bounds=[*zip(lo, hi, strict=True), (0.0, s_hi)],
            method="highs",
        )
        assert result.status == 0
        assert st.scale >= -result.fun - 1e-6, k
        checked += 1
    assert checked > 20


def test_a_straight_sideways_line_is_tracked_not_stalled(boom, q_paper):
    """A slew alone moves the tip on a circle: on a straight sideways line the sections
    (no share in the command at the start, dormant) are woken to keep it straight."""
    controller = boomplan.TipController(boom, q_paper, pump_flow=math.inf)
    v = np.array([0.0, 2.0, 0.0])
    q_prev, steps = controller.q, []
    for _ in range(600):
        steps.append((q_prev, controller.step(v)))
        q_prev = controller.q
    tracking = [st for _, st in steps if st.status is boomplan.ControlStatus.TRACKING]
    assert len(tracking) > 0.8 * len(steps)
    for q, st in steps:
        tip = boom.position_jacobian(q) @ st.velocity
        if st.status in (boomplan.ControlStatus.TRACKING, boomplan.ControlStatus.LIMITED):
            assert np.linalg.norm(np.cross(tip, v)) <= 1e-6 * np.linalg.norm(v)
    woken = {i for _, st in steps for i, w in enumerate(st.velocity) if w != 0.0}
    assert woken & set(boom.boom_indices)  # sections did move
    assert abs(steps[-1][1].q[boom.slew_index]) > 0.05  # and the slew turned


def test_slack_form_only_where_no_velocity_is_on_the_line(boom, q_paper):
    """A fast command into the joint limits: at the cycles reported accel_limited, an LP
    (SciPy HiGHS) finds no velocity on the line within that cycle's bounds (the slack
    form was needed), and the answer is still within every limit."""
    from scipy.optimize import linprog

    controller = boomplan.TipController(boom, q_paper, pump_flow=math.inf)
    v = np.array([2.0, 0.0, 0.0])
    n, checked = boom.nq, 0
    for _ in range(800):
        q, qd_prev = controller.q, controller.velocity
        st = controller.step(v)
        assert np.all(np.abs(st.velocity) <= controller.v_max * (1 + 1e-9))
        assert np.all(np.abs(st.velocity - qd_prev) <= controller.a_max * controller.dt + 1e-9)
        if st.status is not boomplan.ControlStatus.ACCEL_LIMITED:
            continue
        J = boom.position_jacobian(q)
        result = linprog(  # any s > 0 with J q̇ = s u within the bounds?
            np.r_[np.zeros(n), -1.0],
            A_eq=np.hstack([J, -st.target[:, None]]),
            b_eq=np.zeros(3),
            bounds=[*zip(controller._lo, controller._hi, strict=True), (1e-6, 1.0)],
            method="highs",
        )
        assert result.status == 2  # infeasible
        checked += 1
    assert checked > 10


def test_cycle_bounds_equal_the_viable_speed_rule(boom, q_paper):
    """White box: lo/hi of a cycle (with the shortcut far from the limits) equal the rule
    recomputed directly: min(v_max, viable(room), q̇ + a dt) and the direction locks."""
    rng = np.random.default_rng(11)
    controller = boomplan.TipController(boom, q_paper)
    controller.step([0.0, 0.0, 0.3])  # a move: directions locked
    dt, a_dt = controller.dt, controller.a_max * controller.dt
    for k in range(200):
        margin = 0.5 if k % 2 else 0.0  # half the poses far from every limit
        controller._q = rng.uniform(boom.lower + margin, boom.upper - margin)
        controller._qd = rng.uniform(-1, 1, boom.nq) * controller.v_max
        controller._bounds()
        qd = controller._qd
        up = viable_speed(boom.upper - controller._q, a_dt, dt, np.empty(boom.nq))
        down = viable_speed(controller._q - boom.lower, a_dt, dt, np.empty(boom.nq))
        hi = np.minimum.reduce([controller.v_max, up, qd + a_dt])
        lo = np.maximum.reduce([-controller.v_max, -down, qd - a_dt])
        free = ~controller._held
        d = controller.rules.direction
        locked = free & ~controller._pending
        hi = np.where(locked & (d < 0), np.minimum(hi, 0.0), hi)
        lo = np.where(locked & (d > 0), np.maximum(lo, 0.0), lo)
        lo = np.minimum(lo, hi)
        assert np.allclose(controller._hi[free], hi[free], rtol=0, atol=1e-15)
        assert np.allclose(controller._lo[free], lo[free], rtol=0, atol=1e-15)


def _paper_pose_controller(boom):
    return boomplan.TipController(
        boom, boom.q_from_degrees(slew=0, boom=[75, 140, 150, 150, 130, 90])
    )


def test_a_pending_joint_never_forces_a_stop_within_one_cycle(own_boom):
    """Regression (review): straight down from the paper's pose, boom2 joins a move as
    pending while boom6 stops; setting aside boom2's largest flow left the others less
    budget than their acceleration box allows, and the controller returned q̇ = 0 in one
    cycle (190× a_max). Every cycle must stay within a_max (recomputed) and the budget."""
    controller = _paper_pose_controller(own_boom)
    previous = np.zeros(own_boom.nq)
    held = 0
    for _ in range(2500):
        st = controller.step([0.0, 0.0, -0.8])
        accel = np.abs(st.velocity - previous) / controller.dt
        assert np.all(accel <= controller.a_max * (1 + 1e-9) + 1e-12)
        flow = np.abs(st.velocity) @ controller.cylinder_flows
        assert flow <= controller.pump_flow * (1 + 1e-7)
        held += st.status is boomplan.ControlStatus.HELD
        previous = st.velocity
    assert held == 0


def test_tracking_means_the_raw_command_when_it_turns_within_the_deadband(own_boom):
    """A command turned by 4.9° (inside the 5° deadband) keeps the move's line; the part
    of the command across the line (8.5 % here) is not followed, so those cycles must
    not be reported as TRACKING (review finding)."""
    boom = own_boom
    controller = _paper_pose_controller(boom)
    turn = math.radians(4.9)
    statuses, turned = [], 0.4 * np.array([math.cos(turn), 0, math.sin(turn)])
    for k in range(300):
        v = np.array([0.4, 0, 0]) if k < 150 else turned
        q = controller.q
        st = controller.step(v)
        tip = boom.position_jacobian(q) @ st.velocity
        if st.status is boomplan.ControlStatus.TRACKING:
            assert np.linalg.norm(tip - v) <= 0.01 * np.linalg.norm(v)
        if k >= 150:
            statuses.append(st.status)
    assert st.move == 1  # the turn stayed inside the deadband: one move
    assert statuses.count(boomplan.ControlStatus.LIMITED) > 100
    assert "direction deadband" in st.reason


@pytest.mark.parametrize("command", [[1e160, 0, 0], [0, 1e308, 0], [math.inf, 0, 0]])
def test_huge_commands_are_refused(own_boom, command):
    controller = _paper_pose_controller(own_boom)
    with pytest.raises(boomplan.InvalidInputError, match="tip_velocity"):
        controller.step(command)


def test_a_problem_daqp_refuses_to_set_up_leaves_the_workspace_usable():
    # Three independent equalities on two variables: DAQP's setup refuses them (flag < 0).
    # The solve fails, and the next one sets DAQP up again (it raised before: an update
    # of a model that was never set up).
    from boomplan.control.qp import _Workspace

    w = _Workspace(2, 3, 3)
    w.H[:] = np.eye(2)
    w.A[:] = [[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]]
    w.upper[2:] = w.lower[2:] = [1.0, 1.0, 0.0]
    assert not w.solve()[0]
    assert not w.solve()[0]
    w.upper[4] = w.lower[4] = 2.0  # now consistent: x = (1, 1)
    found, x = w.solve()
    assert found and np.allclose(x, [1.0, 1.0])


def test_a_wake_solve_daqp_refuses_does_not_stop_the_controller():
    # A move's first cycles on the 6-section boom where the wake solve's setup was
    # refused by DAQP: the second cycle raised RuntimeError from daqp.
    boom = boomplan.load_boom(Path(__file__).resolve().parents[1] / "urdf" / "pump_boom_6.urdf")
    q0 = np.array([-0.2193025592, 0.5407096890, 2.3403238116, 1.4969172948,
                   2.9042557444, 3.4881599608, 0.3024938680])  # fmt: skip
    controller = boomplan.TipController(
        boom, q0, max_working=2, threshold=0.17002286857884472, ramp_time=2.83, rate_hz=500.0
    )
    for v in ([-0.7947, 0.8244, -0.0435], [-0.7951, 0.8269, -0.0435], [-0.795, 0.827, -0.0435]):
        step = controller.step(v)
        assert np.all(step.q >= boom.lower) and np.all(step.q <= boom.upper)


def test_a_rounding_level_speed_does_not_lock_a_pending_joint(boom, q_paper):
    """Regression (review 3, F4): a pending joint was locked wherever q̇ != 0, so a q̇ of
    3.3e-24 rad/s (the QP's rounding of a joint at rest) locked boom4 against its share,
    and controllers 1e-12 rad apart ended a move with opposite locks. A speed at or below
    LOCK_SPEED leaves the joint pending and its provisional direction as it was; a real
    speed still locks it to the sign it moved with."""
    from boomplan.control.working import MoveRules
    from boomplan.tolerances import LOCK_SPEED

    rules = MoveRules(boom, True, 4, math.radians(5.0), 0.3)
    rules.start_move(0.0, q_paper, boom.position_jacobian(q_paper), np.array([0.3, 0.0, 0.2]))
    pending = np.flatnonzero(rules.pending)
    assert pending.size > 0
    i = int(pending[0])
    share_sign = rules.direction[i]
    assert share_sign != 0.0
    qd = np.zeros(boom.nq)
    for noise in (3.3e-24, 1e-12, LOCK_SPEED):
        qd[i] = -share_sign * noise  # against the share, at rounding level
        rules.lock_moved(qd)
        assert rules.pending[i], noise
        assert rules.direction[i] == share_sign, noise
    qd[i] = -share_sign * 1e-4  # a real start of motion against the share
    rules.lock_moved(qd)
    assert not rules.pending[i]
    assert rules.direction[i] == -share_sign


def test_the_default_max_working_fits_a_three_section_boom():
    """Regression (review 3, F7): the default cap of four was refused on a boom with three
    sections; it means at most four, or all the boom has. Asked for, four is refused."""
    from boomplan.model.urdf_builder import boom_urdf, uniform_boom_sections

    boom = boomplan.load_boom_xml(boom_urdf("short", uniform_boom_sections(3, total_length=30.0)))
    assert len(boom.boom_indices) == 3
    q0 = boom.q_from_degrees(slew=0, boom=[40, 100, 100])
    controller = boomplan.TipController(boom, q0)
    assert controller.rules.max_working == 3
    tip0 = boom.tip_position(q0)
    steps = [controller.step([0.0, 0.0, 0.2]) for _ in range(100)]
    assert steps[-1].status is boomplan.ControlStatus.TRACKING, steps[-1].reason
    # The tip rose (FK of the final q, not the controller's own tip velocity).
    assert boom.tip_position(controller.q)[2] - tip0[2] > 0.05
    assert boomplan.TipController(boom, q0, max_working=2).rules.max_working == 2
    with pytest.raises(boomplan.InvalidInputError, match=r"max_working must be an integer 1…3"):
        boomplan.TipController(boom, q0, max_working=4)


def test_cli_teleop_runs_a_three_section_boom_with_its_defaults(tmp_path, capsys):
    """The CLI's --max-working has the controller's default (it passed 4 and was refused)."""
    from boomplan.model.urdf_builder import boom_urdf, uniform_boom_sections

    urdf = tmp_path / "short.urdf"
    urdf.write_text(boom_urdf("short", uniform_boom_sections(3, total_length=30.0)))
    trace = tmp_path / "up.csv"
    trace.write_text("t,vx,vy,vz\n0,0,0,0.2\n0.5,0,0,0.2\n")
    args = ["teleop", "--urdf", str(urdf), "--start-deg", "0,40,100,100", "--trace", str(trace)]
    assert cli_main(args) == 0, capsys.readouterr().err
    assert cli_main([*args, "--max-working", "4"]) == 2
    assert "max_working must be an integer 1…3" in capsys.readouterr().err
