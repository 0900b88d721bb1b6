"""Where along a path E1 and E2 accumulate: the start from rest, switching, the rest.

E1 (eq. (16)) is a sum over sub-trajectories t of Σ_i |ΔKE_i,t|, and E2
(eq. (17)) is the largest per-joint mean of |jerk_i,t|; both are sums over t,
so each splits exactly into the terms of chosen sub-trajectories:

* **start-up**: the motion starts from rest (ω_0 = α_0 = 0, see
  :mod:`boomplan.metrics`). For E1 that is t = 1 (the kinetic energy jumps from
  0 to ½ J_i ω_i,1²); for E2 it is t = 1 and t = 2, the two jerk terms that
  contain the jump (j_1 = ω_1/Δt², j_2 = (ω_2 − 2ω_1)/Δt² at constant Δt).
* **switching**: for each switch event at sub-trajectory k (a joint switched
  on or off), the terms t = k … k + ramp_steps + 1: the change of working
  set, and the S_i ramp of eq. (18) that follows a switch-on and its end.
* **along the path**: every other term — the change of the joint speeds as
  the weights and the pose change. Its E1 part splits further into the net
  change of the total kinetic energy, Σ_t |Σ_i ΔKE_i,t|, and the energy
  passed between joints (the rest: one joint slowing while another speeds up
  counts twice in Σ_i |ΔKE_i,t|).

The three parts add up to E1, and (for the joint that sets E2) to E2. E1 is
also split by joint, Σ_t |ΔKE_i,t| / Z.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from boomplan.metrics import DEFAULT_TIP_SPEED, motion_profile
from boomplan.result import EventKind, PlanResult

__all__ = ["Breakdown", "breakdown"]

#: E1 terms of the start from rest (1-based sub-trajectory index).
E1_START_UP = (1,)
#: E2 terms of the start from rest.
E2_START_UP = (1, 2)


@dataclass(frozen=True)
class Breakdown:
    """E1 and E2 split by where they accumulate (see the module docstring).

    Attributes:
        E1_start_up, E1_switching, E1_along_path: Parts of E1, J/m.
        E1_along_path_net: The net change of the total kinetic energy within
            ``E1_along_path``, J/m (the rest is energy passed between joints).
        E1_per_joint: E1 by joint, J/m, shape (nq,).
        joint_names: Order of ``E1_per_joint``.
        E2_joint: The joint whose mean |jerk| is E2.
        E2_start_up, E2_switching, E2_along_path: Parts of E2, rad/s³.
        kinetic_energy: Σ_i ½ J_i ω_i,t² per sub-trajectory, J, shape (M,).
        switch_window: True for the sub-trajectories counted as switching, (M,).
    """

    E1_start_up: float
    E1_switching: float
    E1_along_path: float
    E1_along_path_net: float
    E1_per_joint: np.ndarray
    joint_names: tuple[str, ...]
    E2_joint: str | None
    E2_start_up: float
    E2_switching: float
    E2_along_path: float
    kinetic_energy: np.ndarray
    switch_window: np.ndarray

    def as_dict(self) -> dict[str, Any]:
        ke = self.kinetic_energy
        return {
            "E1": {
                "start_up": self.E1_start_up,
                "switching": self.E1_switching,
                "along_path": self.E1_along_path,
                "along_path_net": self.E1_along_path_net,
                "along_path_exchange": self.E1_along_path - self.E1_along_path_net,
                "per_joint": dict(
                    zip(self.joint_names, (float(v) for v in self.E1_per_joint), strict=True)
                ),
            },
            "E2": {
                "joint": self.E2_joint,
                "start_up": self.E2_start_up,
                "switching": self.E2_switching,
                "along_path": self.E2_along_path,
            },
            "kinetic_energy_J": {
                "first_step": float(ke[0]) if len(ke) else 0.0,
                "last_step": float(ke[-1]) if len(ke) else 0.0,
                "max": float(ke.max(initial=0.0)),
            },
            "switching_steps": int(self.switch_window.sum()),
        }


def _switch_window(result: PlanResult, m: int) -> np.ndarray:
    ramp = int(result.settings.get("ramp_steps", 0))
    window = np.zeros(m, dtype=bool)
    for event in result.events:
        if event.kind in (EventKind.SWITCH_ON, EventKind.SWITCH_OFF) and 0 < event.step <= m:
            window[event.step - 1 : min(m, event.step + ramp + 1)] = True
    return window


def breakdown(result: PlanResult, tip_speed: float = DEFAULT_TIP_SPEED) -> Breakdown:
    """Split E1 and E2 of the planned part of ``result`` (same timing as :func:`evaluate`).

    Args:
        result: A plan.
        tip_speed: Constant tip speed v, m/s.
    """
    m = result.completed_steps
    names = result.boom.joint_names
    if m == 0:
        empty, none = np.zeros(0), np.zeros(len(names))
        return Breakdown(
            0.0, 0.0, 0.0, 0.0, none, names, None, 0.0, 0.0, 0.0, empty, np.zeros(0, dtype=bool)
        )
    lengths = result.path.step_lengths[:m]
    Z = float(lengths.sum())
    _, omega, _, jerk = motion_profile(result.q, lengths, tip_speed)
    kinetic = 0.5 * result.boom.axis_inertias * omega**2
    joint_terms = np.abs(np.diff(kinetic, axis=0, prepend=0.0)) / Z  # (M, nq)
    e1_terms = joint_terms.sum(axis=1)
    net_terms = np.abs(np.diff(kinetic.sum(axis=1), prepend=0.0)) / Z
    mean_jerk_terms = np.abs(jerk) / m  # (M, nq): column sums are p_i
    i_max = int(np.argmax(mean_jerk_terms.sum(axis=0)))
    e2_terms = mean_jerk_terms[:, i_max]

    t = np.arange(1, m + 1)
    switching = _switch_window(result, m)
    e1_start = np.isin(t, E1_START_UP)
    e2_start = np.isin(t, E2_START_UP)
    e1_switch = switching & ~e1_start
    e2_switch = switching & ~e2_start
    return Breakdown(
        E1_start_up=float(e1_terms[e1_start].sum()),
        E1_switching=float(e1_terms[e1_switch].sum()),
        E1_along_path=float(e1_terms[~e1_start & ~e1_switch].sum()),
        E1_along_path_net=float(net_terms[~e1_start & ~e1_switch].sum()),
        E1_per_joint=joint_terms.sum(axis=0),
        joint_names=names,
        E2_joint=names[i_max],
        E2_start_up=float(e2_terms[e2_start].sum()),
        E2_switching=float(e2_terms[e2_switch].sum()),
        E2_along_path=float(e2_terms[~e2_start & ~e2_switch].sum()),
        kinetic_energy=kinetic.sum(axis=1),
        switch_window=switching,
    )
