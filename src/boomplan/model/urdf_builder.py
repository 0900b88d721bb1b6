"""Write URDF text for a folding boom on a slewing turret.

The bundled booms in ``urdf/`` were written with this module, and the scaling
benchmark uses it to make booms of 4 to 24 sections. Every boom it writes follows
the frame convention of ``urdf/pump_boom_6.urdf``:

* z up (REP 103); at slew 0 the boom folds in the world XZ plane;
* ``slew`` turns the turret about +z;
* each boom joint turns about −y of its parent's frame, so a positive angle
  raises the link; joints 2…n carry an ``rpy = (0, π, 0)`` origin so that the
  joint value equals the angle θ_i between link i and link i−1 of Liu et al.
  (2023), eq. (1): θ_i = π continues link i−1 in a straight line;
* each link is a uniform slender rod along its local +x.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from math import pi, radians

__all__ = ["Section", "boom_urdf", "uniform_boom_sections"]


@dataclass(frozen=True)
class Section:
    """One boom section (link) and the joint that drives it.

    Attributes:
        length: Distance from this joint to the next one along the link, in m.
        mass: Link mass in kg.
        lower_deg: Lower joint limit in degrees (edge unit; stored in rad).
        upper_deg: Upper joint limit in degrees.
        effort: Joint effort limit in N·m (informative only).
        velocity: Joint velocity limit in rad/s (informative only).
        radius: Radius of the section's ``<visual>`` and ``<collision>``
            cylinder, m (joint to joint along the link); None writes no geometry.
    """

    length: float
    mass: float
    lower_deg: float
    upper_deg: float
    effort: float = 5.0e6
    velocity: float = 0.2
    radius: float | None = None


def _rod_inertial(length: float, mass: float) -> str:
    """Inertial block of a uniform slender rod along +x from the joint."""
    transverse = mass * length**2 / 12.0
    axial = 1e-3 * mass
    return (
        "    <inertial>\n"
        f'      <origin xyz="{length / 2:.12g} 0 0" rpy="0 0 0"/>\n'
        f'      <mass value="{mass:.12g}"/>\n'
        f'      <inertia ixx="{axial:.12g}" ixy="0" ixz="0" iyy="{transverse:.12g}" '
        f'iyz="0" izz="{transverse:.12g}"/>\n'
        "    </inertial>\n"
    )


def _rod_geometry(length: float, radius: float) -> str:
    """Visual and collision cylinder of a section: joint to joint along +x, ``radius`` m."""
    # A URDF cylinder lies along its own z: turn it onto the link's +x.
    body = (
        f'      <origin xyz="{length / 2:.12g} 0 0" rpy="0 {pi / 2:.17g} 0"/>\n'
        "      <geometry>\n"
        f'        <cylinder radius="{radius:.12g}" length="{length:.12g}"/>\n'
        "      </geometry>\n"
    )
    return f"    <visual>\n{body}    </visual>\n    <collision>\n{body}    </collision>\n"


def boom_urdf(
    name: str,
    sections: Sequence[Section],
    *,
    turret_mass: float = 3000.0,
    turret_izz: float = 5000.0,
    turret_offset: tuple[float, float, float] = (0.0, 0.0, 0.0),
    slew_limits_deg: tuple[float, float] | None = (-270.0, 270.0),
    header_comment: str = "",
) -> str:
    """Return the URDF text of a boom with a slewing turret and ``sections``.

    Args:
        name: Robot name.
        sections: Boom sections from the base (boom1) to the tip.
        turret_mass: Turret mass in kg.
        turret_izz: Turret moment of inertia about the slew axis, kg·m².
        turret_offset: Position of joint boom1 in the turret frame, in m
            (a real turret mounts it above and ahead of the slew axis).
        slew_limits_deg: Slew limits in degrees, or None for a boom without a
            slew joint (boom1 is then fixed to the base).
        header_comment: Text placed in an XML comment at the top of the file.

    Returns:
        The URDF document as a string. Joints are named ``slew``, ``boom1`` …
        ``boomN`` and the tip frame is the link ``tip``.
    """
    if not sections:
        raise ValueError("a boom needs at least one section")
    lines = ['<?xml version="1.0"?>']
    if header_comment:
        lines.append("<!--")
        lines.extend(header_comment.rstrip("\n").splitlines())
        lines.append("-->")
    lines.append(f'<robot name="{name}">')
    lines.append('  <link name="base_link"/>')
    ox, oy, oz = turret_offset
    if slew_limits_deg is not None:
        lo, hi = (radians(v) for v in slew_limits_deg)
        lines.append(
            '  <link name="turret">\n'
            "    <inertial>\n"
            '      <origin xyz="0 0 0" rpy="0 0 0"/>\n'
            f'      <mass value="{turret_mass:.12g}"/>\n'
            f'      <inertia ixx="{turret_izz / 2:.12g}" ixy="0" ixz="0" '
            f'iyy="{turret_izz / 2:.12g}" iyz="0" izz="{turret_izz:.12g}"/>\n'
            "    </inertial>\n"
            "  </link>"
        )
        lines.append(
            '  <joint name="slew" type="revolute">\n'
            '    <parent link="base_link"/>\n'
            '    <child link="turret"/>\n'
            '    <origin xyz="0 0 0" rpy="0 0 0"/>\n'
            '    <axis xyz="0 0 1"/>\n'
            f'    <limit lower="{lo:.17g}" upper="{hi:.17g}" effort="1e6" velocity="0.2"/>\n'
            "  </joint>"
        )
        parent = "turret"
    else:
        parent = "base_link"
    previous_length = None
    for index, section in enumerate(sections, start=1):
        link = f"link{index}"
        geometry = "" if section.radius is None else _rod_geometry(section.length, section.radius)
        lines.append(
            f'  <link name="{link}">\n{_rod_inertial(section.length, section.mass)}'
            f"{geometry}  </link>"
        )
        if previous_length is None:
            origin = f'<origin xyz="{ox:.12g} {oy:.12g} {oz:.12g}" rpy="0 0 0"/>'
        else:
            # rpy (0, π, 0): the joint value is the paper's θ_i, π meaning straight on.
            origin = f'<origin xyz="{previous_length:.12g} 0 0" rpy="0 {pi:.17g} 0"/>'
        lo, hi = radians(section.lower_deg), radians(section.upper_deg)
        lines.append(
            f'  <joint name="boom{index}" type="revolute">\n'
            f'    <parent link="{parent}"/>\n'
            f'    <child link="{link}"/>\n'
            f"    {origin}\n"
            '    <axis xyz="0 -1 0"/>\n'
            f'    <limit lower="{lo:.17g}" upper="{hi:.17g}" effort="{section.effort:.12g}" '
            f'velocity="{section.velocity:.12g}"/>\n'
            "  </joint>"
        )
        parent = link
        previous_length = section.length
    lines.append('  <link name="tip"/>')
    lines.append(
        '  <joint name="tip_joint" type="fixed">\n'
        f'    <parent link="{parent}"/>\n'
        '    <child link="tip"/>\n'
        f'    <origin xyz="{previous_length:.12g} 0 0" rpy="0 0 0"/>\n'
        "  </joint>"
    )
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def uniform_boom_sections(count: int, total_length: float = 60.0) -> list[Section]:
    """Sections of a generic ``count``-section boom of ``total_length`` metres.

    Lengths and masses taper towards the tip (mass ∝ length², as a box section
    whose wall shrinks with the length); the first joint spans 0…90°, the
    others 0…240°, so every section can fold back. Used by the scaling benchmark.
    """
    if count < 1:
        raise ValueError("count must be at least 1")
    taper = [1.0 - 0.4 * i / max(count - 1, 1) for i in range(count)]
    scale = total_length / sum(taper)
    sections = []
    for i, t in enumerate(taper):
        length = scale * t
        mass = 33.0 * length**2  # ≈ 4.8 t for a 12 m first section
        upper = 90.0 if i == 0 else 240.0
        sections.append(Section(length=length, mass=mass, lower_deg=0.0, upper_deg=upper))
    return sections
