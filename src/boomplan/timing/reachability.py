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

import itertools

import numpy as np

__all__ = ["controllable_profile"]

_TINY = 1e-12


def _normalised(
    d1: np.ndarray, d2: np.ndarray, ds: np.ndarray, a: np.ndarray
) -> tuple[np.ndarray, ...]:
    """Each joint's two acceleration rows of every interval, normalised, shapes (2n, G).

    Interval i's rows are ±(α x + β y) ≤ a_j at its start and at its end
    (α = q'' − q' k, β = q' k at s_i; α = −q' k, β = q' k + q'' at s_{i+1};
    k = 1 / (2 Δ_i)). With |β| > 0 one of each pair bounds y from above,
    y ≤ c_p − a_p x, the other from below, −y + a_n x ≤ c_n, where
    a_p = α / β, a_n = −α / β and c_p = c_n = a_j / |β|. Entries that bound
    nothing (|β| ≈ 0) are 0 and ∞; their rows α x ≤ a_j give ``flat``, the
    bound a_j / |α| on x (∞ where none). Joint-major: column i is interval i.
    """
    p, pp = d1[:-1].T, d2[:-1].T  # q', q'' at s_i, (n, G)
    n1, nn = d1[1:].T, d2[1:].T  # at s_{i+1}
    k = 1.0 / (2.0 * ds)
    alpha = np.vstack([pp - p * k, -n1 * k])
    beta = np.vstack([p * k, n1 * k + nn])
    gamma = np.concatenate([a, a])[:, None]
    bounded = np.abs(beta) > _TINY
    safe = np.where(bounded, beta, 1.0)
    ratio = alpha / safe
    c = np.where(bounded, gamma / np.abs(safe), np.inf)
    a_p = np.where(bounded, ratio, 0.0)
    a_n = np.where(bounded, -ratio, 0.0)
    steep = ~bounded & (np.abs(alpha) > _TINY)
    flat = np.where(steep, gamma / np.where(steep, np.abs(alpha), 1.0), np.inf).min(axis=0)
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
    # A row that bounds nothing anywhere (a joint that never moves: q' = 0) changes no
    # minimum or maximum below; it is left out (one is kept so that the arrays have rows).
    keep = ~np.isinf(c_p).all(axis=1)
    keep[np.argmin(np.isinf(c_p).all(axis=1))] = True
    a_p, c_p, a_n, c_n = a_p[keep], c_p[keep], a_n[keep], c_n[keep]
    # The pairs (upper row, lower row) bound x: max_n (a_n x − c_n) ≤ min_p (c_p − a_p x),
    # a concave condition in x, solved for every interval at once by bisection.
    fixed = _largest_feasible(a_p, c_p, np.minimum(speed_cap[:-1], 1e12))
    # y ≥ 0 with each upper row: a_p x ≤ c_p; rows without y: α x ≤ γ (``flat_bound``).
    ok_p = a_p > _TINY
    with_zero = np.where(ok_p, c_p / np.where(ok_p, a_p, 1.0), np.inf).min(axis=0)
    bound = np.minimum.reduce([fixed, with_zero, flat_bound])
    K = _backward(bound, a_n, c_n)
    xs = _forward(K, a_p, c_p)
    x = np.array(xs)
    x[0] = x[-1] = 0.0
    return np.sqrt(x)


#: Relative margin of :func:`_undominated`, far above the rounding of a row's value (~1e-16).
_MARGIN = 1e-12


def _undominated(at_start: np.ndarray, at_end: np.ndarray, margin: np.ndarray) -> np.ndarray:
    """Rows (2n, G) that neither the smallest row at the range's start nor the one at
    its end undercuts everywhere on the range.

    Each row is linear in the pass's variable on the interval's range, with its
    rounded values ``at_start`` and ``at_end`` of the range's ends (∞ for rows out
    of the running) within ``margin``/4 of the exact ones over the whole range.
    Row r' undercuts row r where r' + margin' + margin < r at both ends: then, the
    rows being linear, r' is below r all along, rounding included, so r is never
    the smallest and the minimum is the same without it.
    """
    low_start, low_end, high_start, high_end = (
        at_start + margin,
        at_end + margin,
        at_start - margin,
        at_end - margin,
    )
    kept = np.ones(at_start.shape, dtype=bool)
    for values in (at_start, at_end):
        best = np.argmin(values, axis=0)[None, :]  # r', per interval
        kept &= ~(
            (np.take_along_axis(low_start, best, axis=0) < high_start)
            & (np.take_along_axis(low_end, best, axis=0) < high_end)
        )
    return kept


def _by_interval(mask: np.ndarray, *values: np.ndarray) -> list[list[tuple]]:
    """The entries of (2n, G) arrays where ``mask`` holds, for each interval (column),
    as tuples of plain floats (an empty list where none)."""
    columns, _rows = np.nonzero(mask.T)
    starts = np.searchsorted(columns, np.arange(mask.shape[1] + 1)).tolist()
    entries = list(zip(*(v.T[mask.T].tolist() for v in values), strict=True))
    return [entries[lo:hi] for lo, hi in itertools.pairwise(starts)]


def _backward(bound: np.ndarray, a_n: np.ndarray, c_n: np.ndarray) -> list[float]:
    """The largest controllable x_i, i = G … 0, from x_G = 0 (the backward pass).

    K_i = max(0, min(bound_i, min_n (K_{i+1} + c_n) / a_n)) over the lower rows
    with a_n > 0 (y ≤ K_{i+1}). Sequential, so a loop of plain floats, over only
    the rows that can bind: one whose value at K_{i+1} = 0 is already ≥ bound_i
    never does (rounding is monotone, and K_{i+1} ≥ 0).
    """
    ok = a_n > _TINY
    inv = 1.0 / np.where(ok, a_n, 1.0)
    at_zero = np.where(ok, c_n, np.inf) * inv  # (0 + c) w, as the loop computes it
    binding = ok & (at_zero < bound)
    # K_{i+1} ∈ [0, max(bound_{i+1}, 0)]; the values there, of every row that can bind.
    top = np.append(np.maximum(bound[1:], 0.0), 0.0)
    at_top = np.where(binding, (top + np.where(ok, c_n, 0.0)) * inv, np.inf)
    at_zero = np.where(binding, at_zero, np.inf)
    binding &= _undominated(at_zero, at_top, _MARGIN * np.where(binding, at_top, 0.0))
    groups = _by_interval(binding, c_n, inv)
    K = [0.0] * (len(bound) + 1)
    nxt = 0.0  # K_G
    for i, value, group in zip(
        range(len(bound) - 1, -1, -1), reversed(bound.tolist()), reversed(groups), strict=True
    ):
        for c, w in group:  # value = min(value, (K_{i+1} + c) w), as min() would pick
            candidate = (nxt + c) * w
            if candidate < value:
                value = candidate
        nxt = K[i] = max(value, 0.0)
    return K


def _forward(K: list[float], a_p: np.ndarray, c_p: np.ndarray) -> list[float]:
    """The greedy forward pass: the largest x_{i+1} ≤ K_{i+1} reachable from x_i.

    Upper rows: x_{i+1} ≤ c_p − a_p x_i. A row that allows K_{i+1} at both ends of
    x_i ∈ [0, K_i] allows it all along (its rounded value is monotone in x_i) and
    is left out of the loop; an interval left with none reaches K_{i+1}.
    """
    K_arr = np.array(K)
    upper = np.isfinite(c_p)  # entries that are not upper rows: c = ∞, a = 0
    at_top = c_p - a_p * K_arr[:-1]  # c − m K_i, as the loop computes it
    binding = upper & (np.minimum(c_p, at_top) < K_arr[1:])
    scale = np.where(binding, np.abs(c_p) + np.abs(a_p) * K_arr[:-1], 0.0)
    binding &= _undominated(
        np.where(binding, c_p, np.inf), np.where(binding, at_top, np.inf), _MARGIN * scale
    )
    groups = _by_interval(binding, c_p, a_p)
    xs = [0.0] * len(K)
    here = 0.0  # x_0
    for i, (reach, group) in enumerate(zip(K[1:], groups, strict=True)):
        for c, m in group:  # reach = min(reach, c − m x_i)
            candidate = c - m * here
            if candidate < reach:
                reach = candidate
        here = xs[i + 1] = max(reach, 0.0)
    return xs


def _largest_feasible(ratio: np.ndarray, c: np.ndarray, top: np.ndarray) -> np.ndarray:
    """Largest x in [0, top] with max_n (a_n x − c_n) ≤ min_p (c_p − a_p x), per interval.

    Every bounded entry e is one upper row (a_p = r_e, c_p = c_e) and one lower row
    (a_n = −r_e, c_n = c_e), so the test is min_e (c_e − r_e x) ≥ −min_e (c_e + r_e x)
    (exact: rounding is symmetric). x = 0 is always feasible (the boom may stand
    still); the gap U − L is concave, so its feasible set is an interval from 0
    and bisection finds its end. Intervals feasible at ``top`` stay there; only
    the others are bisected (each one's steps depend on itself alone, the stop on
    all of them), on the rows that can be the smallest somewhere in [0, top].
    """
    out = top.copy()
    todo = np.flatnonzero(~_feasible(top, c, -ratio, c, ratio))
    if len(todo) == 0:
        return out
    ratio, c, hi = ratio[:, todo], c[:, todo], top[todo]
    (c_up, m_up), (c_low, m_low) = _compact(c, -ratio, hi), _compact(c, ratio, hi)
    k = len(c_up)
    both_c, both_m = np.vstack([c_up, c_low]), np.vstack([m_up, m_low])
    # No bracket can meet the stop before its width, top·2^−step (to 1 %), is within
    # 1e-12 max(top, 1): the test is skipped until two steps before the widest could.
    widest = float(hi.max())
    first_check = int(np.log2(max(widest / max(widest, 1.0), 1e-300) * 1e12)) - 2
    lo = np.zeros(len(todo))
    for step in range(60):
        mid = 0.5 * (lo + hi)
        values = both_c + both_m * mid  # c + m x of every packed row, upper then lower
        ok = values[:k].min(axis=0) >= -values[k:].min(axis=0)
        lo = np.where(ok, mid, lo)
        hi = np.where(ok, hi, mid)
        if step >= first_check and np.all(hi - lo <= 1e-12 * np.maximum(hi, 1.0)):
            break
    out[todo] = lo
    return out


def _compact(c: np.ndarray, m: np.ndarray, top: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The rows c + m x (2n, G) that another does not undercut on [0, top], packed.

    Each interval's such rows come first (``_undominated``: the minimum over them
    is the minimum over all, for every x in [0, top]); the rest of the packed
    (k, G) arrays is rows c = ∞, m = 0, which change no minimum.
    """
    finite = np.isfinite(c)
    at_top = np.where(finite, c + m * top, np.inf)
    margin = _MARGIN * np.where(finite, np.abs(c) + np.abs(m) * top, 0.0)
    keep = finite & _undominated(np.where(finite, c, np.inf), at_top, margin)
    k = max(int(keep.sum(axis=0).max()), 1)
    order = np.argsort(~keep, axis=0, kind="stable")[:k]
    packed_c = np.take_along_axis(np.where(keep, c, np.inf), order, axis=0)
    packed_m = np.take_along_axis(np.where(keep, m, 0.0), order, axis=0)
    return packed_c, packed_m


def _feasible(
    x: np.ndarray, c_up: np.ndarray, m_up: np.ndarray, c_low: np.ndarray, m_low: np.ndarray
) -> np.ndarray:
    """Whether x_i meets every pair of interval i: min (c + m x) ≥ −min (c' + m' x)
    over the upper rows (m = −r) and the lower ones (m' = r), see :func:`_largest_feasible`."""
    return (c_up + m_up * x).min(axis=0) >= -(c_low + m_low * x).min(axis=0)
