"""The geometric path a timing follows: the plan's waypoints joined by straight lines
in joint space, with smooth blends at the waypoints.

Why this interpolant (and not toppra's cubic spline, nor PCHIP):

* **On the tip path.** Every joint is interpolated by the same *linear* rule in the
  path parameter s (the planned tip's arc length, m), so the tip's deviation from
  the planned polyline is second order: between two waypoints the tip moves along
  J·m = ΔP/Δs, the planned tip step, to first order, and a blend mixes two
  neighbouring steps m_{k-1}, m_k whose tip images are both the path direction.
  A per-joint nonlinear rule (PCHIP's slope limiter) breaks that and lets the tip
  stray (3.6 mm measured); a cubic spline keeps it but overshoots.
* **Monotone.** Inside the blend around waypoint k the joint rate dq/ds moves from
  m_{k-1} to m_k along a smoothstep H(τ) = 3τ² − 2τ³ ∈ [0, 1], a convex combination:
  a joint whose planned steps never change sign never reverses (a cubic spline
  through the same points does: 3–12 sign changes on the paper's cases).
* **C² in s.** d²q/ds² = Δm_k H'(τ) / (2 b_k) is continuous (zero at the blend's
  ends), and d³q/ds³ is bounded, so joint acceleration q̈ = q' s̈ + q'' ṡ² is
  continuous and a jerk limit can be met. PCHIP's jumps in q'' broke the
  acceleration limit between knots (2.3× measured).

The price: the path passes the waypoint at 0.1875 b_k |Δm_k| from q_k in joint
space (b_k the blend half-width, by default half the shorter neighbouring step),
whose tip image is again second order: a few µm on the bundled booms, more where
a joint switches off and another on. :func:`fit_blends` narrows the blends at
the waypoints where forward kinematics puts the tip more than
:data:`WAYPOINT_TOLERANCE` from the planned point.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

__all__ = ["BLEND_FRACTION", "WAYPOINT_TOLERANCE", "BlendedPath", "fit_blends"]

#: Largest tip distance from a planned tip point at its waypoint, m (the plan's ξ is 0.1 mm).
WAYPOINT_TOLERANCE = 5e-5

#: Blend half-width as a fraction of the shorter of the two steps beside a waypoint.
BLEND_FRACTION = 0.5


def fit_blends(
    s: np.ndarray, q: np.ndarray, tips: np.ndarray, tip_position, rounds: int = 12
) -> BlendedPath:
    """A blended path whose tip passes each planned tip point within WAYPOINT_TOLERANCE.

    Args:
        s, q: Waypoints (see :class:`BlendedPath`). tips: Planned tip points, m, (K+1, 3).
        tip_position: Forward kinematics, q ↦ tip position (m).
        rounds: Halvings of a blend at most (2⁻¹² of its width), then it stays.
    """
    shrink = np.ones(max(len(s) - 2, 0))
    path = BlendedPath(s, q, shrink)
    # The plan itself reached each point within its tolerance: only the blend's share
    # counts. Its distance ("planned", ≥ 0) matters only where the error exceeds the
    # tolerance alone, so it is computed there, once (NaN: not yet).
    planned = np.full(len(shrink), np.nan)
    check = np.arange(len(shrink))
    for _ in range(rounds):
        at_knots = path(path.s[1:-1][check], 0)
        error = np.array(
            [_distance(tip_position(x), tips[1 + k]) for x, k in zip(at_knots, check, strict=True)]
        )
        over = error > WAYPOINT_TOLERANCE
        for k in check[over & np.isnan(planned[check])]:
            planned[k] = _distance(tip_position(q[1 + k]), tips[1 + k])
        over[over] = error[over] > WAYPOINT_TOLERANCE + planned[check[over]]
        check = check[over]
        if len(check) == 0:
            break
        shrink[check] *= 0.5
        path = BlendedPath(s, q, shrink)
    return path


def _distance(a: np.ndarray, b: np.ndarray) -> float:
    """|a − b|, m: what np.linalg.norm computes for a vector (√(d·d)), without its overhead."""
    d = a - b
    return math.sqrt(d.dot(d))


class _Blend(NamedTuple):
    """Located positions' nearest blend: its index j (interior waypoint j + 1), blend
    coordinate τ, half-width b (m), offset ss − s_{j+1} (m), whether τ ∈ (0, 1), Δm_j
    (joint-major, (n, len(ss)))."""

    j: np.ndarray
    tau: np.ndarray
    b: np.ndarray
    offset: np.ndarray
    inside: np.ndarray
    jumps: np.ndarray


class _Where(NamedTuple):
    """Positions located on a path: clipped ss (m), segment k, and their blends or None."""

    ss: np.ndarray
    k: np.ndarray
    blend: _Blend | None


# toppra takes any object with its geometric-path interface (``__call__(s, order)``,
# ``dof``, ``path_interval``); not subclassing its AbstractGeometricPath keeps
# ``import boomplan`` from importing toppra, which imports matplotlib.
class BlendedPath:
    """Joint waypoints q_k at path positions s_k, joined linearly and blended (C²).

    Args:
        s: Path positions of the waypoints, strictly increasing, m, shape (K+1,).
        q: Joint waypoints, rad, shape (K+1, n).

    Calling ``path(ss, order)`` gives q (order 0), dq/ds (1), d²q/ds² (2) or
    d³q/ds³ (3) at the positions ``ss``: shape (len(ss), n), or (n,) for a scalar.
    """

    def __init__(self, s: np.ndarray, q: np.ndarray, shrink: np.ndarray | None = None) -> None:
        self.s = np.asarray(s, dtype=float)
        self.q = np.asarray(q, dtype=float)
        h = np.diff(self.s)
        self.slopes = np.diff(self.q, axis=0) / h[:, None]  # m_k, rad/m, (K, n)
        # Interior waypoints 1…K−1 are blended; half-width b_k (``shrink`` scales it).
        self.half_width = BLEND_FRACTION * np.minimum(h[:-1], h[1:])
        if shrink is not None:
            self.half_width = self.half_width * np.asarray(shrink, dtype=float)
        self.jumps = np.diff(self.slopes, axis=0)  # Δm_k, (K−1, n)
        # Joint-major copies (n, ·): evaluation runs along the positions, contiguous.
        self._by_joint = (
            np.ascontiguousarray(self.q.T),
            np.ascontiguousarray(self.slopes.T),
            np.ascontiguousarray(self.jumps.T),
        )

    # ------------------------------------------------------------- toppra API
    @property
    def dof(self) -> int:
        return int(self.q.shape[1])

    @property
    def path_interval(self) -> np.ndarray:
        return np.array([self.s[0], self.s[-1]])

    @property
    def waypoints(self) -> tuple[np.ndarray, np.ndarray]:
        return self.s, self.q

    def __call__(self, path_positions: float | np.ndarray, order: int = 0) -> np.ndarray:
        ss = np.asarray(path_positions, dtype=float)
        out = self._evaluate(np.atleast_1d(ss), order)
        return out[0] if ss.ndim == 0 else out

    # ------------------------------------------------------------- evaluation
    def derivatives(self, path_positions: np.ndarray, orders: Sequence[int]) -> list[np.ndarray]:
        """``[path(ss, order) for order in orders]``, locating the positions once.

        The same values as calling the path once per order (each (len(ss), n)),
        at the cost of one search for the segments and blends.
        """
        where = self._locate(np.atleast_1d(np.asarray(path_positions, dtype=float)))
        return [self._at(where, order) for order in orders]

    def _evaluate(self, ss: np.ndarray, order: int) -> np.ndarray:
        return self._at(self._locate(ss), order)

    def _locate(self, ss: np.ndarray) -> _Where:
        """Each position's straight segment k and, where it is inside a blend, the blend."""
        s = self.s
        ss = np.minimum(np.maximum(ss, s[0]), s[-1])
        k = np.clip(np.searchsorted(s, ss, side="right") - 1, 0, len(self.slopes) - 1)
        if len(self.jumps) == 0:
            return _Where(ss, k, None)
        # The interior waypoint j nearest to each position, and where in its blend it is.
        inner = s[1:-1]
        j = np.clip(np.searchsorted(inner, ss), 0, len(self.jumps) - 1)
        left = inner.take(np.maximum(j - 1, 0))
        take_left = (j > 0) & (np.abs(ss - left) < np.abs(ss - inner.take(j)))
        j = np.where(take_left, j - 1, j)
        b = self.half_width.take(j)
        offset = ss - inner.take(j)
        tau = (offset + b) / (2.0 * b)
        inside = (tau > 0.0) & (tau < 1.0)
        if not inside.any():
            return _Where(ss, k, None)
        return _Where(ss, k, _Blend(j, tau, b, offset, inside, self._by_joint[2].take(j, axis=1)))

    def _at(self, where: _Where, order: int) -> np.ndarray:
        """q (order 0) or its order-th derivative in s at located positions, (len(ss), n).

        Computed joint-major (n, len(ss)) and returned transposed (Fortran order).
        Outside the blends their weight is 0 (so is their d²q/ds², d³q/ds³): whole
        arrays instead of indexing the entries inside, the same values.
        """
        ss, k, blend = where
        q, m, _ = self._by_joint
        if order == 0:
            out = q.take(k, axis=1) + m.take(k, axis=1) * (ss - self.s.take(k))
        elif order == 1:
            out = m.take(k, axis=1)
        else:
            out = np.zeros((q.shape[0], len(ss)))
        if blend is None:
            return out.T
        j, tau, b, offset, inside, dm = blend
        w = np.where(inside, _blend_weight(tau, b, offset, order), 0.0)
        if order == 0:
            out = out + dm * w
        elif order == 1:
            # Inside a blend the rate is m_{k−1} + Δm_k H(τ), whichever side of the knot.
            out = np.where(inside, m.take(j, axis=1) + dm * w, out)
        else:
            out = dm * w
        return out.T

    def bounds(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Largest |dq/ds|, |d²q/ds²| and |d³q/ds³| of each joint over the path (exact)."""
        first = np.abs(self.slopes).max(axis=0)
        if len(self.jumps) == 0:
            zeros = np.zeros(self.dof)
            return first, zeros, zeros
        b = self.half_width[:, None]
        # H'(½) = 3/2 is the peak of H', |H''| ≤ 6.
        second = (np.abs(self.jumps) * 0.75 / b).max(axis=0)
        third = (np.abs(self.jumps) * 1.5 / b**2).max(axis=0)
        return first, second, third

    def tip_arc(self) -> float:
        """Length of the path parameter interval, m."""
        return float(self.s[-1] - self.s[0])


def _blend_weight(tau: np.ndarray, b: np.ndarray, offset: np.ndarray, order: int) -> np.ndarray:
    """The blend's share of Δm_k at blend coordinate τ ∈ (0, 1) (half-width b, s − s_k = offset).

    order 0: 2b Ĝ(τ) − max(0, offset), Ĝ(τ) = τ³ − τ⁴/2 (the correction to the
    piecewise-linear value); 1: H(τ); 2: H'(τ) / (2b); 3: H''(τ) / (2b)².
    """
    if order == 0:
        return 2.0 * b * (tau**3 - 0.5 * tau**4) - np.maximum(offset, 0.0)
    if order == 1:
        return 3.0 * tau**2 - 2.0 * tau**3
    if order == 2:
        return (6.0 * tau - 6.0 * tau**2) / (2.0 * b)
    return (6.0 - 12.0 * tau) / (2.0 * b) ** 2
