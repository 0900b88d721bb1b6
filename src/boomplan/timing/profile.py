"""The path parameter over time: s(t) piecewise cubic (constant jerk on each piece).

TOPP-RA's output is the special case of zero jerk (constant s̈ between grid points,
toppra's ``ParametrizeConstAccel``); ruckig's seven-phase profile is the general one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["PathProfile"]


@dataclass(frozen=True)
class PathProfile:
    """s(t) on pieces [t_i, t_{i+1}]: s_i + ṡ_i τ + s̈_i τ²/2 + j_i τ³/6.

    Attributes:
        t: Piece boundaries from 0, s, shape (P+1,).
        s: Path position at each boundary, m. sd: ṡ there, m/s.
        sdd: s̈ at the start of each piece, m/s², shape (P,). jerk: s⃛ on each piece, m/s³.
    """

    t: np.ndarray
    s: np.ndarray
    sd: np.ndarray
    sdd: np.ndarray
    jerk: np.ndarray

    @property
    def duration(self) -> float:
        return float(self.t[-1])

    @classmethod
    def from_topp(cls, grid: np.ndarray, sd: np.ndarray) -> PathProfile:
        """Constant s̈ between grid points from ṡ at the grid (toppra's ParametrizeConstAccel)."""
        ds = np.diff(grid)
        sd = np.maximum(sd, 0.0)
        dt = 2.0 * ds / (sd[:-1] + sd[1:])
        sdd = (sd[1:] ** 2 - sd[:-1] ** 2) / (2.0 * ds)
        t = np.concatenate([[0.0], np.cumsum(dt)])
        return cls(t, grid.copy(), sd.copy(), sdd, np.zeros_like(sdd))

    def scaled(self, factor: float) -> PathProfile:
        """The same path, every instant ``factor`` times later (speeds ÷ factor, …)."""
        c = float(factor)
        return PathProfile(self.t * c, self.s, self.sd / c, self.sdd / c**2, self.jerk / c**3)

    def evaluate(self, times: np.ndarray) -> tuple[np.ndarray, ...]:
        """(s, ṡ, s̈, s⃛) at ``times`` (clipped to [0, duration])."""
        tt = np.clip(np.asarray(times, dtype=float), 0.0, self.duration)
        i, tau = self._piece(tt)
        a0, j = self.sdd.take(i), self.jerk.take(i)
        s = self.s.take(i) + self.sd.take(i) * tau + 0.5 * a0 * tau**2 + j * tau**3 / 6.0
        sd = self.sd.take(i) + a0 * tau + 0.5 * j * tau**2
        sdd = a0 + j * tau
        # Rounding must never move the tip backwards or past the end.
        return np.minimum(np.maximum(s, self.s[0]), self.s[-1]), np.maximum(sd, 0.0), sdd, j

    def _piece(self, tt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The piece each instant of ``tt`` (in [0, duration]) falls in, and τ = t − t_i."""
        i = np.searchsorted(self.t, tt, side="right") - 1
        i = np.minimum(np.maximum(i, 0), len(self.sdd) - 1)
        return i, tt - self.t.take(i)
