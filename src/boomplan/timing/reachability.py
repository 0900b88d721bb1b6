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


def _rows(
    d1: np.ndarray, d2: np.ndarray, ds: np.ndarray, a: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Acceleration rows α x + β y ≤ γ of every interval, shapes (G, 4n)."""
    p, pp = d1[:-1], d2[:-1]  # q', q'' at s_i
    n1, nn = d1[1:], d2[1:]  # at s_{i+1}
    k = 1.0 / (2.0 * ds)[:, None]
    alpha_start, beta_start = pp - p * k, p * k
    alpha_end, beta_end = -n1 * k, n1 * k + nn
    alpha = np.hstack([alpha_start, -alpha_start, alpha_end, -alpha_end])
    beta = np.hstack([beta_start, -beta_start, beta_end, -beta_end])
    gamma = np.broadcast_to(np.tile(a, 4), alpha.shape)
    return alpha, beta, gamma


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
    alpha, beta, gamma = _rows(d1, d2, ds, a)
    upper = beta > _TINY  # y ≤ (γ − α x) / β
    lower = beta < -_TINY  # y ≥ (γ − α x) / β
    flat = ~(upper | lower)
    safe_beta = np.where(upper | lower, np.abs(beta), 1.0)
    # Normalised: upper rows  y + a_p x ≤ c_p;  lower rows  −y + a_n x ≤ c_n.
    a_p, c_p = np.where(upper, alpha / safe_beta, 0.0), np.where(upper, gamma / safe_beta, np.inf)
    a_n, c_n = np.where(lower, alpha / safe_beta, 0.0), np.where(lower, gamma / safe_beta, np.inf)
    inf = np.inf
    # The pairs (upper row, lower row) bound x: max_n (a_n x − c_n) ≤ min_p (c_p − a_p x),
    # a concave condition in x, solved for every interval at once by bisection.
    fixed = _largest_feasible(a_p, c_p, a_n, c_n, np.minimum(speed_cap[:-1], 1e12))
    # y ≥ 0 with each upper row: a_p x ≤ c_p; rows without y: α x ≤ γ.
    ok_p = upper & (a_p > _TINY)
    with_zero = np.where(ok_p, c_p / np.where(ok_p, a_p, 1.0), inf).min(axis=1)
    ok_f = flat & (alpha > _TINY)
    flat_bound = np.where(ok_f, gamma / np.where(ok_f, alpha, 1.0), inf).min(axis=1)
    bound = np.minimum.reduce([fixed, with_zero, flat_bound])
    # y ≤ K_{i+1} with each lower row a_n > 0: x ≤ (K_{i+1} + c_n) / a_n. Plain floats:
    # the loop is sequential, and numpy's per-call cost would dominate it.
    ok_k = lower & (a_n > _TINY)
    k_c = np.where(ok_k, c_n, inf).tolist()
    k_inv = np.where(ok_k, 1.0 / np.where(ok_k, a_n, 1.0), 1.0).tolist()
    bounds = bound.tolist()
    # Where even K_{i+1} = 0 leaves the rows slack, K_i is its fixed bound: no loop work.
    k_c_arr = np.where(ok_k, c_n, inf)
    k_inv_arr = np.where(ok_k, 1.0 / np.where(ok_k, a_n, 1.0), 1.0)
    free = (bound <= np.min(k_c_arr * k_inv_arr, axis=1)).tolist()
    K = [0.0] * len(grid)
    for i in range(len(ds) - 1, -1, -1):
        value = bounds[i]
        if not free[i]:
            nxt = K[i + 1]
            for c, inv in zip(k_c[i], k_inv[i], strict=True):
                value = min(value, (nxt + c) * inv)
        K[i] = max(value, 0.0)
    # Forward: the largest reachable x_{i+1} within K_{i+1} (upper rows: y ≤ c_p − a_p x).
    # Where the rows allow K_{i+1} from any x_i in [0, K_i], that is x_{i+1}.
    K_arr = np.array(K)
    worst = np.minimum(c_p, c_p - a_p * K_arr[:-1, None]).min(axis=1)
    easy = (worst >= K_arr[1:]).tolist()
    up_c, up_a = c_p.tolist(), a_p.tolist()  # rows that are not upper: c = ∞, a = 0
    xs = [0.0] * len(grid)
    for i in range(len(ds)):
        reach = K[i + 1]
        if not easy[i]:
            here = xs[i]
            for c, slope in zip(up_c[i], up_a[i], strict=True):
                reach = min(reach, c - slope * here)
        xs[i + 1] = max(reach, 0.0)
    x = np.array(xs)
    x[0] = x[-1] = 0.0
    return np.sqrt(x)


def _largest_feasible(
    a_p: np.ndarray, c_p: np.ndarray, a_n: np.ndarray, c_n: np.ndarray, top: np.ndarray
) -> np.ndarray:
    """Largest x in [0, top] with max_n (a_n x − c_n) ≤ min_p (c_p − a_p x), per row.

    x = 0 is always feasible (the boom may stand still); the gap U − L is concave,
    so its feasible set is an interval from 0 and bisection finds its end.
    """

    def feasible(x: np.ndarray) -> np.ndarray:
        xs = x[:, None]
        return np.min(c_p - a_p * xs, axis=1) >= np.max(a_n * xs - c_n, axis=1)

    lo = np.zeros_like(top)
    hi = top.copy()
    done = feasible(hi)
    lo[done] = hi[done]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        ok = feasible(mid)
        lo = np.where(ok, mid, lo)
        hi = np.where(ok, hi, mid)
        if np.all(hi - lo <= 1e-12 * np.maximum(hi, 1.0)):
            break
    return lo
