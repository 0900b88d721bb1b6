"""Caps on the tip speed: an optional cap (ASME B30.27 figures) and the singularity slow-down.

**Tip-speed cap.** ASME B30.27 (Material Placement Systems) sets tip speeds for
concrete placing booms in remote-controlled operation: at most 0.91 m/s (3 ft/s)
with one section moving, 3.05 m/s (10 ft/s) with sections moving together, and
a slew of at most 1.52 m/s (5 ft/s) at the tip. :class:`TipSpeedCap` takes those
figures as its defaults. They are defaults of an option, checked in the
controller's velocity model only: using them is not a claim of compliance with
the standard.

**Singularity slow-down** (as MoveIt Servo does): with κ the condition number
of the tip Jacobian over the joints free to move, the command is scaled by 1
below ``lower`` and linearly down to 0 at ``upper``, but only while κ grows
(moving away from the singularity is never slowed). The bundled booms' working
poses have κ ≈ 2–5; the defaults (20, 60) act only near a stretched boom.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from boomplan.errors import InvalidInputError

__all__ = ["ASME_B30_27", "SingularitySlowdown", "TipSpeedCap", "condition_number"]


def _positive(what: str, value: float) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
        raise InvalidInputError(f"{what} must be a positive number, got {value!r}")
    if value == float("inf"):
        return float(value)
    return float(value)


@dataclass(frozen=True)
class TipSpeedCap:
    """Largest tip speeds, m/s (defaults: the ASME B30.27 figures of the module doc).

    Attributes:
        single: With at most one joint free to move.
        combined: With several moving together.
        slew: The slew's share of the tip speed (|q̇_slew| × the tip's distance from
            the slew axis).
    """

    single: float = 0.91
    combined: float = 3.05
    slew: float = 1.52

    def __post_init__(self) -> None:
        for what in ("single", "combined", "slew"):
            _positive(f"tip_speed_cap.{what} (m/s)", getattr(self, what))


#: The ASME B30.27 figures (m/s): one section 0.91, combined 3.05, slew at the tip 1.52.
ASME_B30_27 = TipSpeedCap()


@dataclass(frozen=True)
class SingularitySlowdown:
    """Condition numbers of the tip Jacobian between which the command is scaled 1 → 0."""

    lower: float = 20.0
    upper: float = 60.0

    def __post_init__(self) -> None:
        _positive("singularity lower bound", self.lower)
        if not self.upper > self.lower:
            raise InvalidInputError(
                f"singularity upper bound must exceed the lower ({self.lower}), got {self.upper!r}"
            )

    def scale(self, kappa: float, growing: bool) -> float:
        """The factor on the commanded speed at condition number ``kappa``."""
        if not growing or kappa <= self.lower:
            return 1.0
        if kappa >= self.upper:
            return 0.0
        return (self.upper - kappa) / (self.upper - self.lower)


def condition_number(M: np.ndarray) -> float:
    """κ(J) = sqrt(λ_max / λ_min) of M = J Jᵀ (3 × 3, symmetric), by the closed-form
    eigenvalues of a symmetric 3 × 3 matrix (trigonometric solution of its cubic)."""
    a, b, c = float(M[0, 0]), float(M[1, 1]), float(M[2, 2])
    d, e, f = float(M[0, 1]), float(M[1, 2]), float(M[0, 2])
    p1 = d * d + e * e + f * f
    q = (a + b + c) / 3.0
    p2 = (a - q) ** 2 + (b - q) ** 2 + (c - q) ** 2 + 2.0 * p1
    if p2 <= 1e-300:
        return 1.0
    p = math.sqrt(p2 / 6.0)
    # det((M − qI)/p) / 2, the cosine of three times the angle of the eigenvalues
    a_, b_, c_ = (a - q) / p, (b - q) / p, (c - q) / p
    d_, e_, f_ = d / p, e / p, f / p
    r = 0.5 * (a_ * (b_ * c_ - e_ * e_) - d_ * (d_ * c_ - e_ * f_) + f_ * (d_ * e_ - b_ * f_))
    phi = math.acos(max(-1.0, min(1.0, r))) / 3.0
    largest = q + 2.0 * p * math.cos(phi)
    smallest = q + 2.0 * p * math.cos(phi + 2.0 * math.pi / 3.0)
    if smallest <= largest * 1e-300 or smallest <= 0.0:
        return math.inf
    return math.sqrt(largest / smallest)
