"""A plan in 3-D: Pinocchio's Meshcat viewer, live or as a static HTML page.

Needs the ``viz`` extra (``pip install 'boomplan[viz]'``: meshcat).

* :func:`view` shows a plan in a live Meshcat viewer (Pinocchio's
  ``MeshcatVisualizer``), playing the motion as a Meshcat animation; with
  ``html=...`` it also writes the static page.
* :func:`export_html` writes one self-contained HTML file (three.js and the
  scene inlined, the animation playing in a loop) without starting a server
  or a subprocess: the Meshcat commands are recorded and packed into the page
  exactly as Meshcat's own server does for its static export.

The geometry is the URDF's ``<visual>`` elements when the boom has any (and
they load); otherwise :func:`section_geometry` draws a cylinder along every
section, from each joint to the next (the last to the tip frame), so any boom
can be viewed. The scene is scaled to fit Meshcat's default camera (a boom of
60 m would otherwise surround it) and the camera looks at the boom's side.
"""

from __future__ import annotations

import base64
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from boomplan.errors import InvalidInputError
from boomplan.model.boom import BoomModel
from boomplan.result import PlanResult
from boomplan.validation import boolean, file_path

__all__ = ["export_html", "fit_transform", "section_geometry", "view", "visual_geometry"]

#: Default playback rate of the animation, sub-trajectories per second.
DEFAULT_FPS = 25.0

#: The fitted scene spans this many viewer units (m) across its largest extent.
FIT_SIZE = 2.0

#: Camera position in the world after fitting, m: on −y, looking at the boom's side.
CAMERA_POSITION = (0.0, -2.6, 0.4)

#: Section colour, RGBA in 0…1 (a pump boom's orange).
SECTION_COLOR = (0.93, 0.45, 0.10, 1.0)


def _meshcat() -> Any:
    try:
        import meshcat
        import meshcat.animation
    except ImportError:
        raise InvalidInputError(
            "the Meshcat view needs meshcat: pip install 'boomplan[viz]'"
        ) from None
    return meshcat


def section_geometry(boom: BoomModel, radius: float | None = None) -> pin.GeometryModel:
    """Cylinders along the boom's sections, from its joint placements.

    Section i runs from joint i to the next joint it carries (the last one to
    the tip frame). Radii taper from ``radius`` (default 1.5 % of the chain's
    length, m) at the base to half of it at the tip.
    """
    import coal

    model = boom.pinocchio_model
    tip = model.frames[model.getFrameId(boom.tip_frame)]
    ends: dict[int, np.ndarray] = {}
    for joint_id in range(1, model.njoints):
        children = [j for j in range(1, model.njoints) if model.parents[j] == joint_id]
        if children:
            ends[joint_id] = np.array(model.jointPlacements[children[0]].translation)
        elif tip.parentJoint == joint_id:
            ends[joint_id] = np.array(tip.placement.translation)
    lengths = {j: float(np.linalg.norm(v)) for j, v in ends.items()}
    total = sum(lengths.values()) or 1.0
    base_radius = 0.015 * total if radius is None else float(radius)
    geometry = pin.GeometryModel()
    count = max(len(ends), 1)
    for n, (joint_id, vector) in enumerate(ends.items()):
        length = lengths[joint_id]
        if length < 1e-9:  # two joints at one point (a turret without offset)
            continue
        r = base_radius * (1.0 - 0.5 * n / count)
        rotation = pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), vector / length)
        placement = pin.SE3(rotation.matrix(), vector / 2.0)
        obj = pin.GeometryObject(
            f"section_{model.names[joint_id]}", joint_id, placement, coal.Cylinder(r, length)
        )
        obj.meshColor = np.array(SECTION_COLOR)
        geometry.addGeometryObject(obj)
    return geometry


def visual_geometry(boom: BoomModel) -> pin.GeometryModel:
    """The URDF's ``<visual>`` geometry if it has any that loads, else :func:`section_geometry`."""
    text = boom.urdf_text
    if text and "<visual" in text:
        dirs = [str(p) for p in Path(boom.source).resolve().parents] if boom.source else []
        try:
            geometry = pin.buildGeomFromUrdfString(
                boom.pinocchio_model, text, pin.GeometryType.VISUAL, package_dirs=dirs
            )
        except Exception:  # a mesh that cannot be found or read: draw the sections instead
            geometry = None
        if geometry is not None and geometry.ngeoms > 0:
            if "<material" not in text:  # uncoloured visuals would be drawn white
                for obj in geometry.geometryObjects:
                    obj.meshColor = np.array(SECTION_COLOR)
            return geometry
    return section_geometry(boom)


def fit_transform(plan: PlanResult) -> np.ndarray:
    """4 × 4 transform that centres the plan's motion at the origin and scales it to FIT_SIZE."""
    points = _chain_points(plan.boom, plan.q)
    low, high = points.min(axis=0), points.max(axis=0)
    scale = FIT_SIZE / max(float(np.max(high - low)), 1e-9)
    transform = np.eye(4)
    transform[:3, :3] *= scale
    transform[:3, 3] = -scale * (low + high) / 2.0
    return transform


def _chain_points(boom: BoomModel, trajectory: np.ndarray) -> np.ndarray:
    """World positions of every joint and of the tip along ``trajectory``, m, (K, 3)."""
    model = boom.pinocchio_model
    data = model.createData()
    tip_id = model.getFrameId(boom.tip_frame)
    points: list[np.ndarray] = []
    for q in trajectory:
        pin.framesForwardKinematics(model, data, q)
        points.extend(np.array(m.translation) for m in data.oMi[1:])
        points.append(np.array(data.oMf[tip_id].translation))
    return np.array(points)


class _RecordingWindow:
    """Stands in for a Meshcat server connection: keeps every command, sends nothing."""

    def __init__(self) -> None:
        self.commands: list[bytes] = []

    def send(self, command: Any) -> None:
        import umsgpack

        self.commands.append(umsgpack.packb(command.lower()))


def _load_scene(meshcat: Any, viewer: Any, plan: PlanResult, fps: float) -> Any:
    """Load the boom into ``viewer`` with Pinocchio's MeshcatVisualizer and add the animation."""
    from pinocchio.visualize import MeshcatVisualizer

    boom = plan.boom
    geometry = visual_geometry(boom)
    viz = MeshcatVisualizer(boom.pinocchio_model, geometry, geometry)
    viz.initViewer(viewer=viewer)
    viz.loadViewerModel(rootNodeName="boomplan")
    viz.displayCollisions(False)
    viewer[viz.viewerRootNodeName].set_transform(fit_transform(plan))
    # The fitted scene's origin is the boom's centre, not the ground: no grid or axes there.
    viewer["/Grid"].set_property("visible", False)
    viewer["/Axes"].set_property("visible", False)
    x, y, z = CAMERA_POSITION  # the camera node is y-up: world (x, y, z) is (x, z, −y) there
    viewer["/Cameras/default/rotated/<object>"].set_property("position", [x, z, -y])
    animation = meshcat.animation.Animation(default_framerate=fps)
    model, data = viz.model, viz.visual_data
    for frame, q in enumerate(plan.q):
        pin.forwardKinematics(model, viz.data, q)
        pin.updateGeometryPlacements(model, viz.data, geometry, data)
        with animation.at_frame(viewer, frame) as shot:
            for obj, placement in zip(geometry.geometryObjects, data.oMg, strict=True):
                node = viz.getViewerNodeName(obj, pin.GeometryType.VISUAL)
                shot[node].set_transform(placement.homogeneous)
    viz.display(plan.q[0])
    viewer.set_animation(animation, play=True, repetitions=1_000_000)
    return viz


def _static_page(commands: list[bytes], meshcat: Any) -> str:
    """The HTML Meshcat's server writes for a static export, from recorded commands."""
    script = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"
    steps = "".join(
        'fetch("data:application/octet-binary;base64,'
        + base64.b64encode(data).decode()
        + '").then(r => r.arrayBuffer())'
        ".then(b => viewer.handle_command_bytearray(new Uint8Array(b)));\n"
        for data in commands
    )
    return (
        "<!DOCTYPE html>\n<html><head><meta charset=utf-8><title>boomplan</title></head>\n"
        '<body style="margin: 0"><div id="meshcat-pane" '
        'style="width: 100vw; height: 100vh; overflow: hidden"></div>\n'
        f"<script>{script.read_text(encoding='utf-8')}</script>\n<script>\n"
        'var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));\n'
        f"{steps}</script></body></html>\n"
    )


def _check_plan(plan: object, fps: float) -> float:
    if not isinstance(plan, PlanResult):
        raise InvalidInputError(f"plan must be a PlanResult, got {type(plan).__name__}")
    if not (isinstance(fps, int | float) and np.isfinite(fps) and fps > 0):
        raise InvalidInputError(f"fps must be a positive number of frames per second, got {fps}")
    return float(fps)


def export_html(plan: PlanResult, path: str | os.PathLike[str], fps: float = DEFAULT_FPS) -> Path:
    """Write ``plan`` as a self-contained Meshcat page at ``path`` (atomically) and return it.

    Args:
        plan: A plan (:func:`boomplan.plan`).
        path: The HTML file to write.
        fps: Sub-trajectories shown per second.
    """
    fps = _check_plan(plan, fps)
    meshcat = _meshcat()
    window = _RecordingWindow()
    _load_scene(meshcat, meshcat.Visualizer(window=window), plan, fps)
    target = file_path("path", path)
    handle, temporary = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.")
    try:
        os.chmod(temporary, 0o644)  # mkstemp makes it private; a page is for sharing
        with os.fdopen(handle, "w", encoding="utf-8") as out:
            out.write(_static_page(window.commands, meshcat))
        os.replace(temporary, target)
    except BaseException:
        os.unlink(temporary)
        raise
    return target


def view(
    plan: PlanResult,
    html: str | os.PathLike[str] | None = None,
    viewer: Any = None,
    fps: float = DEFAULT_FPS,
    open_browser: bool = False,
) -> Any:
    """Show ``plan`` in a live Meshcat viewer, its motion playing as an animation.

    Args:
        plan: A plan (:func:`boomplan.plan`).
        html: Also write the static page here (:func:`export_html`).
        viewer: A ``meshcat.Visualizer`` to draw into (None: start one; Meshcat
            starts its server and prints its URL).
        fps: Sub-trajectories shown per second.
        open_browser: Open the viewer's page in the web browser.

    Returns:
        Pinocchio's ``MeshcatVisualizer`` (``.viewer`` is the Meshcat visualizer).
    """
    fps = _check_plan(plan, fps)
    if html is not None:
        file_path("html", html)
    open_browser = boolean("open_browser", open_browser)
    meshcat = _meshcat()
    if viewer is not None and not isinstance(viewer, meshcat.Visualizer):
        raise InvalidInputError(
            f"viewer must be a meshcat.Visualizer or None, got {type(viewer).__name__}"
        )
    viz = _load_scene(meshcat, meshcat.Visualizer() if viewer is None else viewer, plan, fps)
    if open_browser:
        viz.viewer.open()
    if html is not None:
        export_html(plan, html, fps)
    return viz
