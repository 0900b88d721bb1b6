"""Joint weights of the loss Q = Σ W_i Δθ_i² (eq. (10)).

* :mod:`~boomplan.weights.constant`: NI's unit and WNI's constant weights, their validation.
* :mod:`~boomplan.weights.adaptive`: AWNI's adaptive weights, eq. (18).
* :mod:`~boomplan.weights.wln`: Chan & Dubey's joint-limit weights (WLN baseline).
* :mod:`~boomplan.weights.mass`: the mass matrix (MinKE baseline).
* :mod:`~boomplan.weights.hold`: the one rule that holds a joint at its boundary.
"""

from boomplan.weights.adaptive import adaptive_weights, boundary_towards, threshold_towards
from boomplan.weights.constant import (
    PAPER_CONSTANT_WEIGHTS,
    check_boom_weights,
    constant_weights,
    default_weights,
)
from boomplan.weights.hold import hold_near_boundary
from boomplan.weights.mass import scaled_mass_matrix
from boomplan.weights.wln import limit_criterion, limit_criterion_gradient, wln_weights

__all__ = [
    "PAPER_CONSTANT_WEIGHTS",
    "adaptive_weights",
    "boundary_towards",
    "check_boom_weights",
    "constant_weights",
    "default_weights",
    "hold_near_boundary",
    "limit_criterion",
    "limit_criterion_gradient",
    "scaled_mass_matrix",
    "threshold_towards",
    "wln_weights",
]
