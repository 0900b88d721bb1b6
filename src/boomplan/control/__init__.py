"""One-lever tip control: the planner's step streamed at controller rate (issue 15).

* :mod:`boomplan.control.controller`: :class:`TipController`, :class:`ControlStep`.
* :mod:`boomplan.control.qp`: the per-cycle QPs (DAQP, persistent, warm-started).
* :mod:`boomplan.control.working`: AWNI's rules per move (eq. (18), switching, directions).
* :mod:`boomplan.control.limits`: joint speed/acceleration limits, the viable speed bound.
* :mod:`boomplan.control.budget`: the hydraulic budget and the default cylinder sizing.
* :mod:`boomplan.control.caps`: tip-speed cap (ASME B30.27 figures), singularity slow-down.
* :mod:`boomplan.control.trace`: command traces in, trajectories out.
* :mod:`boomplan.control.kernel`: the cycle in the compiled step (C++), Python for the rare.
"""

from boomplan.control.caps import ASME_B30_27, SingularitySlowdown, TipSpeedCap
from boomplan.control.controller import ControlStatus, ControlStep, TipController

__all__ = [
    "ASME_B30_27",
    "ControlStatus",
    "ControlStep",
    "SingularitySlowdown",
    "TipController",
    "TipSpeedCap",
]
