"""Obstacles around the boom and the clearance rows that keep its sections away from them.

* :mod:`boomplan.obstacles.shapes`: :class:`Ground`, :class:`Box`, :class:`Capsule`,
  :class:`HalfSpace` (world frame, m).
* :mod:`boomplan.obstacles.clearance`: distances (coal) and the velocity-damper
  rows G Δθ ≤ h of the step QP.
* :mod:`boomplan.obstacles.files`: obstacles from JSON (or YAML) files.
"""

from boomplan.obstacles.clearance import DEFAULT_CLEARANCE, ClearanceField, Proximity
from boomplan.obstacles.files import load_obstacles, obstacle_from_dict
from boomplan.obstacles.shapes import Box, Capsule, Ground, HalfSpace, Obstacle

__all__ = [
    "DEFAULT_CLEARANCE",
    "Box",
    "Capsule",
    "ClearanceField",
    "Ground",
    "HalfSpace",
    "Obstacle",
    "Proximity",
    "load_obstacles",
    "obstacle_from_dict",
]
