"""The vectorised TOPP-RA passes (boomplan.timing.reachability) against a reference
written from the problem's definition, on random paths.

The reference finds each controllable x_i = ṡ_i² by enumerating the vertices of
the interval's feasible polygon in (x_i, x_{i+1}) (every pair of constraint lines,
the feasible intersections, the largest x_i), and the forward pass from the
constraints on x_{i+1} alone: no bisection, no normalised rows, no pruning. It
follows the definition in the module docstring (toppra's interpolation scheme).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from boomplan.timing.reachability import controllable_profile


def _rows(d1, d2, grid, a, i):
    """Constraint rows α x + β y ≤ γ of interval i, x = x_i, y = x_{i+1}, u = (y − x) / 2Δ."""
    h = 2.0 * (grid[i + 1] - grid[i])
    rows = []
    for j in range(d1.shape[1]):
        p, pp, n1, nn = d1[i, j], d2[i, j], d1[i + 1, j], d2[i + 1, j]
        start = (pp - p / h, p / h)  # q' u + q'' x at s_i
        end = (-n1 / h, n1 / h + nn)  # q' u + q'' y at s_{i+1}
        for alpha, beta in (start, end):
            rows += [(alpha, beta, a[j]), (-alpha, -beta, a[j])]
    return rows


def _speed_caps(d1, v, tip_cap):
    caps = []
    for row in d1:
        cap = min(
            ((vj / abs(dj)) ** 2 for vj, dj in zip(v, row, strict=True) if dj), default=np.inf
        )
        caps.append(cap if tip_cap is None else min(cap, tip_cap**2))
    caps[-1] = 0.0
    return caps


def _largest_x(rows, x_cap, y_cap):
    """max x over {α x + β y ≤ γ} ∩ [0, x_cap] × [0, y_cap}, by vertex enumeration."""
    lines = [*rows, (1.0, 0.0, x_cap), (-1.0, 0.0, 0.0), (0.0, 1.0, y_cap), (0.0, -1.0, 0.0)]
    lines = [line for line in lines if np.isfinite(line[2])]
    best = 0.0  # (0, 0) is always feasible: the boom may stand still
    scale = max(abs(c) for c in itertools.chain.from_iterable(lines))
    for (a1, b1, c1), (a2, b2, c2) in itertools.combinations(lines, 2):
        det = a1 * b2 - a2 * b1
        if abs(det) < 1e-14 * scale**2:
            continue
        x = (c1 * b2 - c2 * b1) / det
        y = (a1 * c2 - a2 * c1) / det
        slack = 1e-10 * (1.0 + abs(x) + abs(y))
        if all(al * x + be * y <= ga + slack * max(1.0, abs(al) + abs(be)) for al, be, ga in lines):
            best = max(best, x)
    return min(best, x_cap)


def _reference(d1, d2, grid, v, a, tip_cap=None):
    G = len(grid) - 1
    caps = _speed_caps(d1, v, tip_cap)
    K = [0.0] * (G + 1)
    for i in range(G - 1, -1, -1):
        K[i] = _largest_x(_rows(d1, d2, grid, a, i), min(caps[i], 1e12), K[i + 1])
    x = [0.0] * (G + 1)
    for i in range(G):
        reach = K[i + 1]
        for alpha, beta, gamma in _rows(d1, d2, grid, a, i):
            if beta > 1e-12:
                reach = min(reach, (gamma - alpha * x[i]) / beta)
        x[i + 1] = max(reach, 0.0)
    x[0] = x[-1] = 0.0
    return np.sqrt(np.array(x))


def _random_path(rng, n, G, still=()):
    grid = np.concatenate([[0.0], np.cumsum(rng.uniform(0.02, 0.3, G))])
    d1 = rng.normal(0.0, 0.05, (G + 1, n))
    d2 = rng.normal(0.0, 0.5, (G + 1, n))
    for j in still:  # a joint that never moves on the path (q' = q'' = 0)
        d1[:, j] = d2[:, j] = 0.0
    return d1, d2, grid, rng.uniform(0.1, 0.3, n), rng.uniform(0.05, 0.2, n)


@pytest.mark.parametrize(
    ("seed", "n", "G", "still", "tip_cap"),
    [(0, 3, 25, (), None), (1, 7, 30, (0, 4), None), (2, 2, 12, (), 0.5), (3, 5, 40, (1,), None)],
)
def test_passes_match_vertex_enumeration(seed, n, G, still, tip_cap):
    rng = np.random.default_rng(seed)
    d1, d2, grid, v, a = _random_path(rng, n, G, still)
    ours = controllable_profile(d1, d2, grid, v, a, tip_cap)
    reference = _reference(d1, d2, grid, v, a, tip_cap)
    assert ours.shape == (G + 1,)
    assert ours[0] == ours[-1] == 0.0
    assert np.any(reference > 0.0)  # the limits bind somewhere: not a trivial path
    # Compared as x = ṡ²: the bisection stops within 1e-12 (absolute below 1) of each x.
    np.testing.assert_allclose(ours**2, reference**2, rtol=1e-7, atol=1e-11)


def test_a_path_that_does_not_move_any_joint_stands_still():
    grid = np.linspace(0.0, 1.0, 6)
    zero = np.zeros((6, 3))
    sd = controllable_profile(zero, zero, grid, np.full(3, 0.2), np.full(3, 0.1), tip_cap=0.4)
    reference = _reference(zero, zero, grid, np.full(3, 0.2), np.full(3, 0.1), tip_cap=0.4)
    np.testing.assert_allclose(sd, reference, rtol=1e-9)
