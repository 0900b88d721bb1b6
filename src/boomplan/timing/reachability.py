"""TOPP-RA for box limits on joint speed and acceleration, vectorised over the grid.

The same problem and discretisation as toppra's ``TOPPRA`` with the
interpolation scheme (Pham & Pham, "A new approach to time-optimal path
parameterization based on reachability analysis", IEEE T-RO 34(3), 2018): on a
grid s_0 … s_G, x_i = ṡ_i² and a constant u_i = s̈ on [s_i, s_{i+1}], so that
x_{i+1} = x_i + 2 Δ_i u_i, with

    |q'_j(s_i) u_i + q''_j(s_i) x_i| ≤ a_j           (at the start of the interval)
    |q'_j(s_{i+1}) u_i + q''_j(s_{i+1}) x_{i+1}| ≤ a_j (at its end, same u_i)
    q'_j(s_i)² x_i ≤ v_j²,  x_i ≤ v_tip²,  x_0 = x_G = 0.

A backward pass gives the largest controllable x_i, a greedy forward pass the
time-optimal profile. toppra solves one small LP per grid point in a Python
loop (about 0.25 ms each); here, with y = x_{i+1}, every constraint is a row
α x + β y ≤ γ, and eliminating y (Fourier–Motzkin: a pair of an upper and a
lower bound on y gives a bound on x) leaves closed forms of which only the
rows holding x_{i+1}'s own bound K_{i+1} depend on the pass. The tests compare
durations with toppra on the same path and grid.
"""

from __future__ import annotations

import numpy as np

__all__ = ["controllable_profile"]

_TINY = 1e-12


def _normalised(
    d1: np.ndarray, d2: np.ndarray, ds: np.ndarray, a: np.ndarray
) -> tuple[np.ndarray, ...]:
    """Each joint's two acceleration rows of every interval, normalised, shapes (G, 2n).

    Interval i's rows are ±(α x + β y) ≤ a_j at its start and at its end
    (α = q'' − q' k, β = q' k at s_i; α = −q' k, β = q' k + q'' at s_{i+1};
    k = 1 / (2 Δ_i)). With |β| > 0 one of each pair bounds y from above,
    y ≤ c_p − a_p x, the other from below, −y + a_n x ≤ c_n, where
    a_p = α / β, a_n = −α / β and c_p = c_n = a_j / |β|. Entries that bound
    nothing (|β| ≈ 0) are 0 and ∞; their rows α x ≤ a_j give ``flat``, the
    bound a_j / |α| on x (∞ where none).
    """
    p, pp = d1[:-1], d2[:-1]  # q', q'' at s_i
    n1, nn = d1[1:], d2[1:]  # at s_{i+1}
    k = 1.0 / (2.0 * ds)[:, None]
    alpha = np.hstack([pp - p * k, -n1 * k])
    beta = np.hstack([p * k, n1 * k + nn])
    gamma = np.broadcast_to(np.tile(a, 2), alpha.shape)
    bounded = np.abs(beta) > _TINY
    safe = np.where(bounded, beta, 1.0)
    ratio = alpha / safe
    c = np.where(bounded, gamma / np.abs(safe), np.inf)
    a_p = np.where(bounded, ratio, 0.0)
    a_n = np.where(bounded, -ratio, 0.0)
    steep = ~bounded & (np.abs(alpha) > _TINY)
    flat = np.where(steep, gamma / np.where(steep, np.abs(alpha), 1.0), np.inf).min(axis=1)
    return a_p, c, a_n, c, flat


def controllable_profile(
    d1: np.ndarray,
    d2: np.ndarray,
    grid: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    tip_cap: float | None = None,
) -> np.ndarray:
    """Time-optimal ṡ at the grid points, from rest to rest.

    Args:
        d1, d2: q'(s) and q''(s) at the grid, (G+1, n).
        grid: s_0 … s_G, increasing, m. v, a: joint speed and acceleration limits (n,).
        tip_cap: Largest ṡ, m/s (None: none).

    Returns:
        ṡ_i ≥ 0, (G+1,), zero at both ends.
    """
    ds = np.diff(grid)
    with np.errstate(divide="ignore"):
        speed_cap = np.min(np.where(np.abs(d1) > _TINY, (v / np.abs(d1)) ** 2, np.inf), axis=1)
    if tip_cap is not None:
        speed_cap = np.minimum(speed_cap, tip_cap**2)
    speed_cap[-1] = 0.0
    a_p, c_p, a_n, c_n, flat_bound = _normalised(d1, d2, ds, a)
    # The pairs (upper row, lower row) bound x: max_n (a_n x − c_n) ≤ min_p (c_p − a_p x),
    # a concave condition in x, solved for every interval at once by bisection.
    fixed = _largest_feasible(a_p, c_p, a_n, c_n, np.minimum(speed_cap[:-1], 1e12))
    # y ≥ 0 with each upper row: a_p x ≤ c_p; rows without y: α x ≤ γ (``flat_bound``).
    ok_p = a_p > _TINY
    with_zero = np.where(ok_p, c_p / np.where(ok_p, a_p, 1.0), np.inf).min(axis=1)
    bound = np.minimum.reduce([fixed, with_zero, flat_bound])
    K = _backward(bound, a_n, c_n)
    xs = _forward(K, a_p, c_p)
    x = np.array(xs)
    x[0] = x[-1] = 0.0
    return np.sqrt(x)


def _backward(bound: np.ndarray, a_n: np.ndarray, c_n: np.ndarray) -> list[float]:
    """The largest controllable x_i, i = G … 0, from x_G = 0 (the backward pass).

    K_i = max(0, min(bound_i, min_n (K_{i+1} + c_n) / a_n)) over the lower rows
    with a_n > 0 (y ≤ K_{i+1}). Sequential, so a loop of plain floats over only
    those rows (numpy's per-call cost would dominate it).
    """
    ok = a_n > _TINY
    inv = 1.0 / np.where(ok, a_n, 1.0)
    # Where even K_{i+1} = 0 leaves the rows slack, K_i is its fixed bound: no loop work.
    free = (bound <= np.min(np.where(ok, c_n, np.inf) * inv, axis=1)).tolist()
    rows, _cols = np.nonzero(ok)
    starts = np.searchsorted(rows, np.arange(len(bound) + 1)).tolist()
    pairs = list(zip(c_n[ok].tolist(), inv[ok].tolist(), strict=True))
    bounds = bound.tolist()
    K = [0.0] * (len(bounds) + 1)
    for i in range(len(bounds) - 1, -1, -1):
        value = bounds[i]
        if not free[i]:
            nxt, lo, hi = K[i + 1], starts[i], starts[i + 1]
            value = min(value, min([(nxt + c) * w for c, w in pairs[lo:hi]]))
        K[i] = max(value, 0.0)
    return K


def _forward(K: list[float], a_p: np.ndarray, c_p: np.ndarray) -> list[float]:
    """The greedy forward pass: the largest x_{i+1} ≤ K_{i+1} reachable from x_i.

    Upper rows: x_{i+1} ≤ c_p − a_p x_i. Where they allow K_{i+1} from any x_i
    in [0, K_i], that is x_{i+1} and the loop skips its rows.
    """
    K_arr = np.array(K)
    worst = np.minimum(c_p, c_p - a_p * K_arr[:-1, None]).min(axis=1)
    easy = (worst >= K_arr[1:]).tolist()
    upper = np.isfinite(c_p)  # entries that are not upper rows: c = ∞, a = 0
    rows, _cols = np.nonzero(upper)
    starts = np.searchsorted(rows, np.arange(len(K))).tolist()
    rows_p = list(zip(c_p[upper].tolist(), a_p[upper].tolist(), strict=True))
    xs = [0.0] * len(K)
    for i in range(len(K) - 1):
        reach = K[i + 1]
        if not easy[i]:
            here, lo, hi = xs[i], starts[i], starts[i + 1]
            reach = min(reach, min([c - m * here for c, m in rows_p[lo:hi]]))
        xs[i + 1] = max(reach, 0.0)
    return xs


def _largest_feasible(
    a_p: np.ndarray, c_p: np.ndarray, a_n: np.ndarray, c_n: np.ndarray, top: np.ndarray
) -> np.ndarray:
    """Largest x in [0, top] with max_n (a_n x − c_n) ≤ min_p (c_p − a_p x), per row.

    x = 0 is always feasible (the boom may stand still); the gap U − L is concave,
    so its feasible set is an interval from 0 and bisection finds its end. Rows
    feasible at ``top`` stay there; only the others are bisected (each row's
    steps depend on itself alone, the stop on all of them).
    """

    out = top.copy()
    todo = np.flatnonzero(~_feasible(top, a_p, c_p, a_n, c_n))
    if len(todo) == 0:
        return out
    a_p, c_p, a_n, c_n = a_p[todo], c_p[todo], a_n[todo], c_n[todo]
    lo = np.zeros(len(todo))
    hi = top[todo]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        ok = _feasible(mid, a_p, c_p, a_n, c_n)
        lo = np.where(ok, mid, lo)
        hi = np.where(ok, hi, mid)
        if np.all(hi - lo <= 1e-12 * np.maximum(hi, 1.0)):
            break
    out[todo] = lo
    return out


def _feasible(
    x: np.ndarray, a_p: np.ndarray, c_p: np.ndarray, a_n: np.ndarray, c_n: np.ndarray
) -> np.ndarray:
    """Whether x_i meets every pair of row i: min_p (c_p − a_p x) ≥ max_n (a_n x − c_n)."""
    xs = x[:, None]
    return np.min(c_p - a_p * xs, axis=1) >= np.max(a_n * xs - c_n, axis=1)
