"""The boom's posture as points: every joint origin and the tip, in the world frame.

Used by the reproduction (the reconstructed Table 1's lengths), its figures and
the views (:mod:`boomplan.views`). Metres, z up.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from boomplan.model.boom import BoomModel

__all__ = ["joint_points"]


def joint_points(boom: BoomModel, q: np.ndarray) -> np.ndarray:
    """World positions of every joint origin and the tip, m, shape (nq + 1, 3)."""
    model = boom.pinocchio_model
    data = model.createData()  # one per call: a BoomModel is shared between threads
    pin.forwardKinematics(model, data, np.asarray(q, dtype=float))
    points = [np.array(data.oMi[j].translation) for j in range(1, model.njoints)]
    points.append(boom.tip_position(q))
    return np.array(points)
