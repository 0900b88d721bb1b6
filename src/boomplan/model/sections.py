"""Boom sections as capsules: a segment joint to joint (the last to the tip frame), and a radius.

Section i is the link driven by boom joint i (the paper's link #i). Its axis is
the segment from joint i's origin to joint i+1's origin, the last section's to
the tip frame; its radius is that of the link's URDF ``<collision><cylinder>``
(the largest, if there are several), else :data:`DEFAULT_SECTION_RADIUS`.
Units: metres.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin

from boomplan.errors import BoomFileError

__all__ = [
    "DEFAULT_SECTION_RADIUS",
    "SectionFrames",
    "section_radii_from_text",
    "section_radii_from_urdf",
]

#: Radius of a section whose URDF link has no collision cylinder, m (that of the
#: bundled booms' cylinders: a 60 m class boom's box sections are ~0.5 m across).
DEFAULT_SECTION_RADIUS = 0.3


def section_radii_from_urdf(path: Path | None, joint_names: Sequence[str]) -> np.ndarray:
    """Radius of each section, m: the collision cylinder of the link each joint drives.

    Args:
        path: The URDF file (None, or unreadable: every section gets the default).
        joint_names: The boom joints, base to tip.

    Raises:
        BoomFileError: a collision cylinder's radius is not a number.
    """
    if path is None:
        return np.full(len(joint_names), DEFAULT_SECTION_RADIUS)
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError):  # the model was already loaded from it; be lenient
        return np.full(len(joint_names), DEFAULT_SECTION_RADIUS)
    return _radii(root, joint_names, path)


def section_radii_from_text(
    text: str, joint_names: Sequence[str], source: Path | None = None
) -> np.ndarray:
    """:func:`section_radii_from_urdf` of URDF text (the text a boom was built from;
    ``source``, its file if any, for the errors)."""
    try:
        root = ET.fromstring(text)
    except (ET.ParseError, ValueError):  # the model was already built from it; be lenient
        return np.full(len(joint_names), DEFAULT_SECTION_RADIUS)
    return _radii(root, joint_names, source)


def _radii(root: ET.Element, joint_names: Sequence[str], source: Path | None) -> np.ndarray:
    radii = np.full(len(joint_names), DEFAULT_SECTION_RADIUS)
    children = {
        joint.get("name"): child.get("link")
        for joint in root.iter("joint")
        if (child := joint.find("child")) is not None
    }
    links = {link.get("name"): link for link in root.iter("link")}
    for i, joint in enumerate(joint_names):
        link = links.get(children.get(joint))
        if link is None:
            continue
        found = [
            _radius(cylinder.get("radius", "nan"), link.get("name"), source)
            for collision in link.iter("collision")
            for cylinder in collision.iter("cylinder")
        ]
        found = [r for r in found if np.isfinite(r) and r > 0.0]
        if found:
            radii[i] = max(found)
    return radii


def _radius(text: str, link: str | None, source: Path | None) -> float:
    """A collision cylinder's ``radius``, m (the check of the URDF does not read them)."""
    try:
        return float(text)
    except ValueError:
        raise BoomFileError(
            f"link {link!r}: <collision><cylinder radius={text!r}>: not a number", source
        ) from None


class SectionFrames:
    """Which Pinocchio joints and frame bound each section (read-only, shareable).

    Args:
        model: The boom's Pinocchio model.
        boom_indices: Indices in ``q`` of the boom joints, base to tip.
        tip_frame: Name of the tip frame.
    """

    def __init__(self, model: pin.Model, boom_indices: Sequence[int], tip_frame: str) -> None:
        # A revolute joint has one coordinate: index i of q is Pinocchio joint i + 1.
        self.joint_ids = tuple(int(i) + 1 for i in boom_indices)
        self.tip_id = model.getFrameId(tip_frame)

    def segments(self, model: pin.Model, data: pin.Data) -> np.ndarray:
        """World end points of every section after forward kinematics on ``data``, m, (n, 2, 3)."""
        placements = data.oMi  # one proxy for all the look-ups
        starts = [placements[j].translation for j in self.joint_ids]
        tip = pin.updateFramePlacement(model, data, self.tip_id).translation
        ends = [*starts[1:], tip]
        return np.array([starts, ends]).transpose(1, 0, 2)
