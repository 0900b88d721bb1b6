"""The hydraulic budget: Σ c_i |q̇_i| ≤ Q_pump.

A hydraulic actuator draws oil in proportion to its speed: a luffing cylinder of
bore area A_i pinned at a moment arm r_i about joint i takes Q_i = A_i r_i |θ̇_i|
(m³/s), so c_i = A_i r_i, in m³ per rad, is its *displacement per radian*. The
boom's pump shares one flow Q_pump between all of them, which bounds how fast
the sections can move together.

**Default cylinders (an assumption, not a manufacturer's data).** Each luffing
cylinder is sized so that the working pressure :data:`WORKING_PRESSURE` (28 MPa,
280 bar, a usual figure for boom hydraulics) with the design factor
:data:`DESIGN_FACTOR` (1.25) holds the largest gravity torque its joint can see,
τ_hold,i = g Σ_b m_b R_ib, with R_ib the distance from joint i to the centre of
mass of body b when every section between them is stretched in line (an upper
bound at any pose, by the triangle inequality). Then A_i r_i p = 1.25 τ_hold,i,
so c_i = 1.25 τ_hold,i / p: the moment arm cancels, and c_i needs no cylinder
pin positions. The slew's hydraulic motor is sized the same way for the torque
that turns the stretched boom at its acceleration limit, τ = I_zz a_max with
I_zz = Σ_b m_b R_b² about the slew axis (the bodies' own inertia neglected).

On the bundled 6-section boom this gives c ≈ 0.12, 0.065, 0.032, 0.013, 0.0042,
0.00057 m³/rad for boom1…boom6 and ≈ 0.039 m³/rad for the slew (turning boom1
through 90° takes 0.19 m³ of oil); :data:`DEFAULT_PUMP_FLOW` (200 L/min)
then lets boom1 alone turn at about 0.027 rad/s (1.6 °/s) and boom6 at its full
speed limit. Both figures are our assumption for a 40–60 m class boom: give
``pump_flow=`` and ``cylinder_flows=`` for a real machine.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from boomplan.errors import InvalidInputError
from boomplan.model.boom import BoomModel

__all__ = [
    "DEFAULT_PUMP_FLOW",
    "DESIGN_FACTOR",
    "GRAVITY",
    "WORKING_PRESSURE",
    "default_cylinder_flows",
    "holding_torques",
    "litres_per_minute",
]

#: Working pressure of the boom hydraulics, Pa (280 bar).
WORKING_PRESSURE = 28e6

#: Cylinder force over the largest holding torque's (dynamics and a margin).
DESIGN_FACTOR = 1.25

#: Default pump flow available to the boom's actuators, m³/s (200 L/min).
DEFAULT_PUMP_FLOW = 200e-3 / 60.0

#: Gravity, m/s².
GRAVITY = 9.81


def litres_per_minute(flow: float) -> float:
    """A flow in m³/s in L/min (for reports)."""
    return float(flow) * 60e3


def _stretched_reach(model: pin.Model) -> tuple[np.ndarray, np.ndarray]:
    """For each joint i and body b: the largest distance from joint i's axis origin to b's
    centre of mass (joint offsets between them added end to end), m, (nq, nq); and masses."""
    nq = model.njoints - 1
    offsets = np.array(
        [np.linalg.norm(model.jointPlacements[j].translation) for j in range(1, nq + 1)]
    )
    levers = np.array([np.linalg.norm(model.inertias[j].lever) for j in range(1, nq + 1)])
    masses = np.array([model.inertias[j].mass for j in range(1, nq + 1)])
    reach = np.zeros((nq, nq))
    for i in range(nq):
        for b in range(i, nq):
            # Joint i's origin to joint b's origin, then b's centre of mass.
            reach[i, b] = offsets[i + 1 : b + 1].sum() + levers[b]
    return reach, masses


def holding_torques(boom: BoomModel) -> np.ndarray:
    """Upper bound of the gravity torque about each joint at any pose, N·m (see the module doc).

    The slew's entry is 0 (its axis is vertical: gravity does not load it).
    """
    reach, masses = _stretched_reach(boom.pinocchio_model)
    torques = GRAVITY * (reach * masses[None, :]).sum(axis=1)
    if boom.slew_index is not None:
        torques[boom.slew_index] = 0.0
    return torques


def default_cylinder_flows(boom: BoomModel, a_max: np.ndarray) -> np.ndarray:
    """c_i, m³ of oil per rad of joint i, from the stated cylinder sizing (module doc).

    Args:
        boom: The boom.
        a_max: Acceleration limits, rad/s² (the slew motor is sized for its own).
    """
    torques = holding_torques(boom)
    if boom.slew_index is not None:
        reach, masses = _stretched_reach(boom.pinocchio_model)
        s = boom.slew_index
        inertia = float((masses[s:] * reach[s, s:] ** 2).sum())
        torques[s] = inertia * float(a_max[s])
    flows = DESIGN_FACTOR * torques / WORKING_PRESSURE
    if not np.all(flows > 0):
        zero = [n for n, c in zip(boom.joint_names, flows, strict=True) if not c > 0]
        raise InvalidInputError(
            f"cannot size a cylinder for joint(s) {', '.join(zero)} (no load); give cylinder_flows="
        )
    return flows
