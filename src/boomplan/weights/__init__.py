"""Joint weights of the loss Q = Σ W_i Δθ_i² (eq. (10)): constant (WNI) and adaptive (eq. (18))."""

from boomplan.weights.adaptive import (
    PAPER_CONSTANT_WEIGHTS,
    adaptive_weights,
    boundary_towards,
    threshold_towards,
)

__all__ = ["PAPER_CONSTANT_WEIGHTS", "adaptive_weights", "boundary_towards", "threshold_towards"]
