"""Obstacles: section capsules, coal distances, the clearance rows, and plans that keep clear.

Every clearance here is measured independently of the planner: sections are
sampled as points along their axes and the distance of each point to each
obstacle is computed in closed form (box, half-space, capsule), then the section
radius is subtracted. The scenarios are first checked to break the clearance
without obstacles, so that a pass means the rows did the work.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from invariants import assert_plan_invariants

import boomplan
from boomplan.model import bundled_booms
from boomplan.model.boom import load_boom
from boomplan.model.urdf_builder import Section, boom_urdf
from boomplan.obstacles import ClearanceField, load_obstacles, obstacle_from_dict
from boomplan.solvers.persistent import BACKENDS, make_backend
from boomplan.solvers.qp import QPStepSolver
from boomplan.step.problem import StepProblem, StepStatus, check_solution

ROOT = Path(__file__).resolve().parents[1]
QP_METHODS = ("ni", "wni", "awni", "wln", "minke")
CLEARANCE = 0.5

DECK = boomplan.Box([10, -10, 0], [45, 10, 1.5], name="deck")
BUILDING = boomplan.Box([40, -15, 0], [60, 15, 30], name="building")
LINE = boomplan.Capsule([21, -40, 20.5], [21, 40, 20.5], 0.05, name="power line")


# ------------------------------------------------------------ brute force
def point_distances(points: np.ndarray, obstacle) -> np.ndarray:
    """Signed distance of each point (k, 3) to the obstacle's surface, m (closed form)."""
    if isinstance(obstacle, boomplan.Box):
        below, above = obstacle.lower - points, points - obstacle.upper
        outside = np.linalg.norm(np.maximum(np.maximum(below, above), 0.0), axis=1)
        inside = np.maximum(below, above).max(axis=1)  # < 0 inside: minus the depth
        return np.where(outside > 0.0, outside, inside)
    if isinstance(obstacle, boomplan.HalfSpace):
        return points @ obstacle.normal - obstacle.offset
    axis = obstacle.b - obstacle.a
    t = np.clip((points - obstacle.a) @ axis / (axis @ axis), 0.0, 1.0)
    nearest = obstacle.a + t[:, None] * axis
    return np.linalg.norm(points - nearest, axis=1) - obstacle.radius


def sampled_clearance(boom, q, obstacles, samples: int = 401) -> np.ndarray:
    """Least distance of each section's surface to any obstacle at q, by sampling, m."""
    segments = independent_segments(boom, q)
    t = np.linspace(0.0, 1.0, samples)[:, None]
    out = []
    for (a, b), radius in zip(segments, boom.section_radii, strict=True):
        points = a + t * (b - a)
        out.append(min(point_distances(points, o).min() for o in obstacles) - radius)
    return np.array(out)


def independent_segments(boom, q) -> np.ndarray:
    """Section end points from the joint placements (Pinocchio FK, not section_segments)."""
    import pinocchio as pin

    model = boom.pinocchio_model
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    joints = [data.oMi[i + 1].translation.copy() for i in boom.boom_indices]
    ends = [*joints[1:], boom.tip_position(q)]
    return np.array(list(zip(joints, ends, strict=True)))


def worst_clearance(result, obstacles) -> float:
    """Least sampled clearance over every planned pose and every midpoint between two."""
    q = result.q
    poses = list(q) + [0.5 * (q[k] + q[k + 1]) for k in range(len(q) - 1)]
    return min(sampled_clearance(result.boom, p, obstacles).min() for p in poses)


# -------------------------------------------------------------- geometry
def test_sections_are_capsules_joint_to_joint_with_urdf_radii(boom, q_paper):
    segments = boom.section_segments(q_paper)
    assert segments.shape == (6, 2, 3)
    np.testing.assert_allclose(segments, independent_segments(boom, q_paper), atol=1e-12)
    lengths = [s.length for s in bundled_booms.BUNDLED["pump_boom_6"]["sections"]]
    np.testing.assert_allclose(np.linalg.norm(segments[:, 1] - segments[:, 0], axis=1), lengths)
    np.testing.assert_allclose(segments[-1, 1], boom.tip_position(q_paper), atol=1e-12)
    np.testing.assert_array_equal(boom.section_radii, 0.3)


def test_radius_from_collision_cylinder_else_default(tmp_path):
    sections = [Section(10.0, 1000, 0, 90, radius=0.45), Section(8.0, 500, 0, 180)]
    path = tmp_path / "two.urdf"
    path.write_text(boom_urdf("two", sections))
    np.testing.assert_allclose(load_boom(path).section_radii, [0.45, 0.3])
    # URDF text has no file to read them from again: they came out as the default.
    text = boom_urdf("two", sections)
    np.testing.assert_allclose(boomplan.load_boom_xml(text).section_radii, [0.45, 0.3])
    assert not boomplan.load_boom_xml(text).section_radii.flags.writeable


def test_a_collision_radius_that_is_no_number_is_named(tmp_path):
    """A cylinder radius float() cannot read escaped as a bare ValueError (load_boom, and
    load_boom_xml since it reads radii from its text): a BoomFileError names link and value."""
    sections = [Section(10.0, 1000, 0, 90, radius=0.45), Section(8.0, 500, 0, 180)]
    text = boom_urdf("two", sections).replace('radius="0.45"', 'radius="0,45"')
    path = tmp_path / "two.urdf"
    path.write_text(text)
    for load, source, where in ((load_boom, path, path), (boomplan.load_boom_xml, text, None)):
        with pytest.raises(boomplan.BoomFileError, match=r"link1.*radius.*'0,45'") as caught:
            load(source)
        assert caught.value.path == where


def test_bundled_urdfs_are_what_the_builder_writes():
    for name in bundled_booms.BUNDLED:
        text = (ROOT / "urdf" / f"{name}.urdf").read_text()
        header = text.split("<!--\n", 1)[1].split("\n-->", 1)[0]
        assert bundled_booms.bundled_text(name, header) == text
        assert text.count("<collision>") == text.count("<visual>") == text.count('<link name="link')


# ------------------------------------------------------------- obstacles
def test_box_with_lower_not_below_upper_is_refused():
    with pytest.raises(boomplan.InvalidInputError, match="lower z = 2 m is not below upper z"):
        boomplan.Box([0, 0, 2], [1, 1, 2])
    with pytest.raises(boomplan.InvalidInputError, match="radius"):
        boomplan.Capsule([0, 0, 0], [1, 0, 0], -1.0)
    with pytest.raises(boomplan.InvalidInputError, match="normal must not be zero"):
        boomplan.HalfSpace([0, 0, 0], 1.0)
    with pytest.raises(boomplan.InvalidInputError, match="Ground height"):
        boomplan.Ground(float("nan"))


def test_obstacle_files_round_trip_and_name_the_fault(tmp_path):
    obstacles = [boomplan.Ground(0.0), DECK, LINE, boomplan.HalfSpace([1, 0, 0], 40.0)]
    path = tmp_path / "site.json"
    path.write_text(json.dumps([o.as_dict() for o in obstacles]))
    assert [o.as_dict() for o in load_obstacles(path)] == [o.as_dict() for o in obstacles]
    path.write_text(json.dumps([{"type": "box", "lower": [0, 0, 0]}]))
    with pytest.raises(boomplan.InvalidInputError, match=r"site.json: obstacle 1 \(box\): missing"):
        load_obstacles(path)
    with pytest.raises(boomplan.InvalidInputError, match="unknown obstacle type 'cone'"):
        obstacle_from_dict({"type": "cone"})


def test_coal_distances_match_brute_force_sampling(boom):
    rng = np.random.default_rng(3)
    obstacles = [DECK, BUILDING, LINE, boomplan.Ground(-2.0), boomplan.HalfSpace([1, 1, 0], 45)]
    field = ClearanceField(boom, obstacles, CLEARANCE)
    for _ in range(6):
        q = rng.uniform(boom.lower, boom.upper)
        q[boom.slew_index] = rng.uniform(-0.5, 0.5)
        measured = {(p.section, p.obstacle): p for p in field.proximities(q, np.inf)}
        segments = independent_segments(boom, q)
        t = np.linspace(0.0, 1.0, 4001)[:, None]
        for (i, j), pair in measured.items():
            a, b = segments[i]
            brute = point_distances(a + t * (b - a), obstacles[j]).min() - boom.section_radii[i]
            if brute > 0.0:  # coal's penetration depth is not a sampled distance
                assert pair.distance == pytest.approx(brute, abs=2e-3)
                # the witness point lies on the section's surface, |n| = 1
                assert np.linalg.norm(pair.normal) == pytest.approx(1.0)
        assert len(measured) == 6 * len(obstacles)  # broad phase drops nothing at inf


def test_rows_are_the_first_order_change_of_the_distance(boom, q_paper):
    field = ClearanceField(boom, [BUILDING, LINE], CLEARANCE, band=50.0)
    G, h, pairs = field.rows(q_paper)
    assert len(pairs) == G.shape[0] > 0
    rng = np.random.default_rng(0)
    dq = rng.normal(size=boom.nq) * 1e-5
    after = {(p.section, p.obstacle): p.distance for p in field.proximities(q_paper + dq, 1e9)}
    for row, pair in enumerate(pairs):
        change = after[(pair.section, pair.obstacle)] - pair.distance
        assert change == pytest.approx(-G[row] @ dq, rel=1e-2, abs=1e-9)
        assert h[row] == pytest.approx(pair.distance - field.safe_distance)


# ------------------------------------------------------- step with rows
def row_problem(rng, n=7):
    J = rng.normal(size=(3, n)) * 20.0
    G = rng.normal(size=(3, n)) * 20.0
    e = rng.normal(size=3) * 0.05
    # h below the free optimum's G Δθ, so that some rows must bind
    free = np.linalg.lstsq(J, e, rcond=None)[0]
    h = G @ free - 0.01
    return StepProblem(J, e, rng.uniform(0.5, 6.0, n), -np.ones(n), np.ones(n), G, h)


def test_every_qp_path_keeps_the_rows_and_agrees_with_scipy():
    from scipy.optimize import minimize

    rng = np.random.default_rng(7)
    solvers = [make_backend(name) for name in BACKENDS] + [QPStepSolver("daqp")]
    for _ in range(5):
        problem = row_problem(rng)
        W, J, e = problem.weights, problem.jacobian, problem.error
        G, h = problem.inequality_matrix, problem.inequality_bound
        reference = minimize(
            lambda x, W=W: 0.5 * x @ (W * x),
            np.zeros(problem.n),
            jac=lambda x, W=W: W * x,
            bounds=list(zip(problem.lower, problem.upper, strict=True)),
            constraints=[
                {"type": "eq", "fun": lambda x, J=J, e=e: J @ x - e},
                {"type": "ineq", "fun": lambda x, G=G, h=h: h - G @ x},
            ],
            method="SLSQP",
            options={"ftol": 1e-14, "maxiter": 500},
        ).x
        assert (problem.inequality_matrix @ reference - problem.inequality_bound).max() > -1e-6
        for solver in solvers:
            solution = solver.solve(problem)
            assert solution.ok, (solver.name, solution.message)
            assert problem.inequality_violation(solution.dtheta) <= 1e-8
            np.testing.assert_allclose(solution.dtheta, reference, atol=1e-6, err_msg=solver.name)


def test_check_solution_refuses_a_step_that_breaks_a_row():
    problem = row_problem(np.random.default_rng(1))
    free = np.linalg.lstsq(problem.jacobian, problem.error, rcond=None)[0]
    checked = check_solution(problem, free, "test", 0.0, optimality_tolerance=None)
    assert checked.status is StepStatus.SOLVER_FAILED and "inequality row" in checked.message


# ---------------------------------------------------------------- plans
def run_scenario(boom, q0, delta, obstacles, methods):
    path = boomplan.line(boom.tip_position(q0), delta=delta, step=0.1)
    results = {}
    for method in methods:
        result = boomplan.plan(
            boom, q0, path, method=method, obstacles=obstacles, clearance=CLEARANCE
        )
        assert result.status in (boomplan.PlanStatus.COMPLETED, boomplan.PlanStatus.BLOCKED)
        if result.status is boomplan.PlanStatus.BLOCKED:
            assert any(o.name in result.message for o in obstacles), result.message
            assert "section" in result.message
            assert len(result.q) == result.completed_steps + 1
        assert worst_clearance(result, obstacles) >= CLEARANCE - 1e-6, method
        assert_plan_invariants(
            result, max_boom_moving=4 if method == "awni" else None, no_reversal=method == "awni"
        )
        results[method] = result
    return path, results


def test_deck_below_the_minus_x_move(boom, q_paper):
    path = boomplan.line(boom.tip_position(q_paper), delta=[-10, 0, 0], step=0.1)
    for method in ("ni", "wni", "awni"):
        free = boomplan.plan(boom, q_paper, path, method=method)
        assert worst_clearance(free, [DECK]) < 0.0  # the tip link goes into the deck
    _, results = run_scenario(boom, q_paper, [-10, 0, 0], [DECK], QP_METHODS)
    assert results["wni"].ok  # all joints may lift the tip link over the deck


def test_building_face_in_front_of_section_5_on_the_wni_move(boom, q_paper):
    path = boomplan.line(boom.tip_position(q_paper), delta=[10, 0, 0], step=0.1)
    free = boomplan.plan(boom, q_paper, path, method="wni")
    assert sampled_clearance(boom, free.q[-1], [BUILDING])[4] < CLEARANCE
    run_scenario(boom, q_paper, [10, 0, 0], [BUILDING, boomplan.Ground(-1.0)], ("wni", "awni"))


def test_power_line_above_the_rising_boom(boom, q_paper):
    path = boomplan.line(boom.tip_position(q_paper), delta=[0, 0, 4], step=0.1)
    assert worst_clearance(boomplan.plan(boom, q_paper, path, method="wni"), [LINE]) < 0.0
    run_scenario(boom, q_paper, [0, 0, 4], [LINE], ("wni", "awni"))


def test_start_inside_the_clearance_is_an_input_error(boom, q_paper):
    path = boomplan.line(boom.tip_position(q_paper), delta=[1, 0, 0], step=0.1)
    tip = boom.tip_position(q_paper)
    pole = boomplan.Capsule(
        tip + np.array([0, 0.6, -5]), tip + np.array([0, 0.6, 5]), 0.1, name="pole"
    )
    with pytest.raises(boomplan.InvalidInputError, match=r"section 6 \(driven by boom6\).*'pole'"):
        boomplan.plan(boom, q_paper, path, obstacles=[pole])


def test_closed_form_and_sns_refuse_obstacles(boom, q_paper):
    path = boomplan.line(boom.tip_position(q_paper), delta=[1, 0, 0], step=0.1)
    for method, formulation in (("wni", "closed-form"), ("sns", None)):
        with pytest.raises(boomplan.InvalidInputError, match="obstacles need the QP formulation"):
            boomplan.plan(
                boom, q_paper, path, method=method, formulation=formulation, obstacles=[DECK]
            )


def test_cli_plans_with_an_obstacle_file(tmp_path, capsys):
    from boomplan.cli import main

    site = tmp_path / "site.json"
    site.write_text(json.dumps([BUILDING.as_dict(), LINE.as_dict()]))
    out = tmp_path / "plan.json"
    argv = [
        "plan",
        "--case",
        "3",
        "--method",
        "wni",
        "--obstacles",
        str(site),
        "--clearance",
        "0.5",
    ]
    assert main([*argv, "--json", str(out)]) == 0
    assert json.loads(out.read_text())["settings"]["clearance_m"] == 0.5
    site.write_text(json.dumps([{"type": "box", "lower": [1, 0, 0], "upper": [0, 1, 1]}]))
    assert main(argv) == 2
    assert capsys.readouterr().err.strip().startswith(f"boomplan: error: {site}: obstacle 1")


def test_postures_figure_is_written(boom, q_paper, tmp_path):
    pytest.importorskip("matplotlib")
    from boomplan.obstacles.figure import write_postures_figure

    path = boomplan.line(boom.tip_position(q_paper), delta=[1, 0, 0], step=0.1)
    result = boomplan.plan(boom, q_paper, path, method="wni", obstacles=[BUILDING, LINE])
    out = write_postures_figure(tmp_path / "f.png", [("wni", result)], [BUILDING, LINE, DECK])
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and list(tmp_path.iterdir()) == [out]
