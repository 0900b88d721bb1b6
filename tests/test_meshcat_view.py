"""The Meshcat view: geometry, the static HTML export, and the page in a real browser.

The browser test opens the exported page in headless Chromium (playwright
driving the system's ``chromium``, no downloaded browser) and checks the
rendered pixels against an independent pinhole projection of the boom's
sections (forward kinematics and the camera of the page), at the first and the
last frame of the motion, and that the animation advances while it plays.
It skips, saying why, where meshcat, playwright or chromium are missing.
"""

from __future__ import annotations

import os
import re
import shutil

import numpy as np
import pinocchio as pin
import pytest
from bad_urdfs import BASE_TEXT

import boomplan

meshcat = pytest.importorskip("meshcat", reason="the Meshcat view needs meshcat (boomplan[viz])")
views = pytest.importorskip("boomplan.views.meshcat")

#: Meshcat's default camera: vertical field of view (three.js PerspectiveCamera(75, ...)).
FOV_DEG = 75.0
WIDTH, HEIGHT = 640, 480


@pytest.fixture(scope="module")
def case3_plan() -> boomplan.PlanResult:
    boom = boomplan.paper_boom()
    q0 = boom.q_from_degrees(slew=0, boom=[75, 140, 150, 150, 130, 90])
    path = boomplan.line(boom.tip_position(q0), delta=[10.0, 0, 0], step=0.1)
    plan = boomplan.plan(boom, q0, path, method="awni")
    assert plan.status == boomplan.PlanStatus.COMPLETED
    return plan


def test_sections_are_cylinders_from_joint_to_joint(case3_plan):
    boom = case3_plan.boom
    geometry = views.section_geometry(boom)
    assert geometry.ngeoms == len(boom.boom_indices)  # the slew and boom1 share an origin
    q = case3_plan.q[0]
    model, data = boom.pinocchio_model, boom.pinocchio_model.createData()
    gdata = pin.GeometryData(geometry)
    pin.framesForwardKinematics(model, data, q)
    pin.updateGeometryPlacements(model, data, geometry, gdata)
    joints = [np.array(data.oMi[model.getJointId(n)].translation) for n in boom.boom_joint_names]
    ends = [*joints[1:], boom.tip_position(q)]
    for start, end, obj, placement in zip(
        joints, ends, geometry.geometryObjects, gdata.oMg, strict=True
    ):
        length = obj.geometry.halfLength * 2
        axis = placement.rotation[:, 2]
        np.testing.assert_allclose(placement.translation - axis * length / 2, start, atol=1e-9)
        np.testing.assert_allclose(placement.translation + axis * length / 2, end, atol=1e-9)


def test_urdf_visuals_are_used_when_present():
    visual = (
        '<link name="link3">\n    <visual><origin xyz="5 0 0"/><geometry>'
        '<cylinder radius="0.4" length="10"/></geometry></visual>'
    )
    bare = re.sub(r"<visual>.*?</visual>", "", BASE_TEXT, flags=re.S)  # the bundled ones have some
    assert "<visual" not in bare
    boom = boomplan.load_boom_xml(bare.replace('<link name="link3">', visual, 1))
    geometry = views.visual_geometry(boom)
    assert geometry.ngeoms == 1
    assert geometry.geometryObjects[0].parentJoint == boom.pinocchio_model.getJointId("boom3")
    # Without any visual the sections are drawn.
    assert views.visual_geometry(boomplan.load_boom_xml(bare)).ngeoms == len(boom.boom_indices)
    # From a pin.Model there is no URDF: the sections are drawn.
    plain = boomplan.BoomModel.from_pinocchio(boom.pinocchio_model)
    assert views.visual_geometry(plain).ngeoms == len(plain.boom_indices)


def test_export_html_writes_one_self_contained_page(case3_plan, tmp_path):
    target = views.export_html(case3_plan, tmp_path / "move.html")
    text = target.read_text()
    assert target == tmp_path / "move.html" and os.listdir(tmp_path) == ["move.html"]
    assert "MeshCat.Viewer" in text and "handle_command_bytearray" in text
    assert "http://" not in text.split("<script>")[-1]  # nothing fetched from a server
    viz = views.view(case3_plan, viewer=meshcat.Visualizer(window=views._RecordingWindow()))
    assert viz.model.nq == case3_plan.boom.nq
    with pytest.raises(boomplan.InvalidInputError, match="PlanResult"):
        views.export_html("plan", tmp_path / "x.html")  # type: ignore[arg-type]


# ---------------------------------------------------------------- browser
def _chromium() -> str | None:
    for name in (os.environ.get("BOOMPLAN_CHROMIUM"), "chromium", "chromium-browser"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


def _project(points: np.ndarray) -> np.ndarray:
    """Pixel (u, v) of world points in the page: the fitted scene seen by the page's camera."""
    eye = np.array(views.CAMERA_POSITION)
    forward = -eye / np.linalg.norm(eye)  # Meshcat's orbit controls look at the origin
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    d = points - eye
    focal = (HEIGHT / 2) / np.tan(np.radians(FOV_DEG) / 2)
    depth = d @ forward
    return np.stack(
        [WIDTH / 2 + focal * (d @ right) / depth, HEIGHT / 2 - focal * (d @ up) / depth], axis=1
    )


def _expected_axes(plan: boomplan.PlanResult, q: np.ndarray) -> list[np.ndarray]:
    """Projected section axes (sampled points, pixels) at ``q``."""
    boom = plan.boom
    model, data = boom.pinocchio_model, boom.pinocchio_model.createData()
    pin.framesForwardKinematics(model, data, q)
    joints = [np.array(data.oMi[model.getJointId(n)].translation) for n in boom.boom_joint_names]
    ends = [*joints[1:], boom.tip_position(q)]
    fit = views.fit_transform(plan)
    axes = []
    for a, b in zip(joints, ends, strict=True):
        world = np.linspace(a, b, 40)
        scene = world @ fit[:3, :3].T + fit[:3, 3]
        axes.append(_project(scene))
    return axes


def _drawn(image: np.ndarray) -> np.ndarray:
    """Pixels of the orange sections (the background is a blue gradient)."""
    rgb = image[..., :3].astype(float) / 255.0
    return (rgb[..., 0] - rgb[..., 2] > 0.25) & (rgb[..., 0] > 0.35)


def _check_rendering(image: np.ndarray, axes: list[np.ndarray], name: str) -> None:
    drawn = _drawn(image)
    assert drawn.sum() > 500, f"{name}: only {drawn.sum()} boom pixels: the boom did not render"
    rows, cols = np.nonzero(drawn)
    pixels = np.stack([cols, rows], axis=1).astype(float)
    samples = np.concatenate(axes)
    # Distance of every drawn pixel to the nearest projected axis point.
    nearest = np.min(np.linalg.norm(pixels[:, None, :] - samples[None, ::2, :], axis=2), axis=1)
    assert np.mean(nearest < 12.0) > 0.98, f"{name}: boom pixels away from where sections are"
    for i, axis in enumerate(axes):
        u, v = np.round(axis[5:-5]).astype(int).T
        inside = (u >= 0) & (u < WIDTH) & (v >= 0) & (v < HEIGHT)
        assert inside.all(), f"{name}: section {i + 1} projects outside the page"
        covered = [
            drawn[max(y - 3, 0) : y + 4, max(x - 3, 0) : x + 4].any()
            for x, y in zip(u, v, strict=True)
        ]
        assert np.mean(covered) > 0.9, f"{name}: section {i + 1} is not drawn along its axis"


def test_the_page_renders_the_boom_and_plays_in_a_real_browser(case3_plan, tmp_path):
    sync_api = pytest.importorskip(
        "playwright.sync_api", reason="the browser test needs playwright (pip install playwright)"
    )
    executable = _chromium()
    if executable is None:
        pytest.skip("the browser test needs chromium on PATH (Debian: apt-get install chromium)")
    from matplotlib.image import imread

    page_file = views.export_html(case3_plan, tmp_path / "move.html", fps=25.0)
    last = len(case3_plan.q) - 1
    shots = {}
    with sync_api.sync_playwright() as playwright:
        browser = playwright.chromium.launch(
            executable_path=executable, args=["--use-gl=swiftshader", "--enable-unsafe-swiftshader"]
        )
        try:
            page = browser.new_page(viewport={"width": WIDTH, "height": HEIGHT})
            page.goto(page_file.as_uri())
            page.wait_for_function(
                "window.viewer && viewer.animator.actions.length > 0", timeout=20000
            )
            page.wait_for_timeout(300)
            for name, frame in (("first", 0), ("last", last)):
                page.evaluate(f"viewer.animator.pause(); viewer.animator.seek({frame / 25.0})")
                page.wait_for_timeout(400)
                shots[name] = tmp_path / f"{name}.png"
                page.screenshot(path=str(shots[name]))
            page.evaluate("viewer.animator.seek(0); viewer.animator.play()")
            for name in ("playing_a", "playing_b"):
                page.wait_for_timeout(700)
                shots[name] = tmp_path / f"{name}.png"
                page.screenshot(path=str(shots[name]))
        finally:
            browser.close()
    images = {name: (imread(path)[..., :3] * 255).astype(np.uint8) for name, path in shots.items()}
    _check_rendering(images["first"], _expected_axes(case3_plan, case3_plan.q[0]), "first frame")
    _check_rendering(images["last"], _expected_axes(case3_plan, case3_plan.q[last]), "last frame")
    for a, b in (("first", "last"), ("playing_a", "playing_b")):
        changed = np.abs(images[a].astype(int) - images[b].astype(int)).sum(axis=2) > 30
        assert changed.sum() > 200, f"{a} and {b} look the same: the animation does not advance"
