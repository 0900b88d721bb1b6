"""The controller's per-cycle QPs, DAQP called directly with persistent, warm-started workspaces.

**Task QP** (variables x = (q̇, s), n + 1):

    minimise    ½ Σ W_i q̇_i² + ½ ε s² − ρ σ s            (σ = +1 moving, −1 braking)
    subject to  J q̇ − s u = 0                            (the tip moves along u only)
                lo ≤ q̇ ≤ hi,  0 ≤ s ≤ s_hi               (position, speed, acceleration,
                                                          direction locks, caps)
                Σ c_i d_i q̇_i ≤ Q_pump − Q_held          (hydraulic budget, directions d locked)
                G q̇ ≤ ξ (d − d_safe) / dt                 (obstacle velocity dampers)

ρ ≫ the weights, so s is the largest (moving) or smallest (braking) scale the
constraints allow and, among those, q̇ the W-weighted least-norm one: the
achieved tip velocity s·u is exactly parallel to u. ε > 0 only keeps DAQP's
Hessian positive definite.

**Fallback QP** (variables q̇, n) when the acceleration limits allow no tip
velocity parallel to u (e.g. the boom's own curvature during a hard stop):

    minimise    ½ ρ_f (w⊥ ‖P⊥ J q̇‖² + (û·J q̇ − s_prev ‖u‖)²) + ½ Σ W_i q̇_i²

subject to the same bounds and rows (P⊥ = I − ûûᵀ: across the line; w⊥ = 100):
the tip stays as near the line as the limits allow, at about its last speed.

Both are set up once, with a fixed number of obstacle rows (unused rows have
an upper bound of DAQP's infinity), and afterwards only updated, so DAQP keeps
its working set between cycles (the warm start). After a failed solve the
workspace is set up afresh (cold), and every answer is checked against its bounds.
"""

from __future__ import annotations

from ctypes import c_int

import daqp
import numpy as np

__all__ = ["DAQP_INFINITY", "CycleQP"]

#: DAQP's infinity: a bound at ± this is absent.
DAQP_INFINITY = 1e30

#: DAQP's sense of an equality row.
_EQUALITY = 5

#: ρ: the price of one unit of s against the weighted speed cost.
SCALE_PRICE = 1e3

#: ε: the quadratic term on s.
SCALE_CURVATURE = 1e-2

#: ρ_f: the fallback's weight on the task error.
FALLBACK_TASK_WEIGHT = 1e4

#: The fallback's weight on the tip velocity across the line, over that along it.
ACROSS_WEIGHT = 100.0

#: How far (rad/s) an answer may lie outside its bounds (DAQP's tolerance is 1e-10).
BOUND_SLACK = 1e-9

#: DAQP settings: a primal tolerance well below the bounds' scale (rad/s).
SETTINGS = {"primal_tol": 1e-10}


class _Workspace:
    """One DAQP model and the buffers it is updated from."""

    def __init__(self, nvar: int, nrows: int, n_equal: int) -> None:
        self.H = np.zeros((nvar, nvar))
        self.f = np.zeros(nvar)
        self.A = np.zeros((nrows, nvar))
        self.upper = np.full(nvar + nrows, DAQP_INFINITY)
        self.lower = np.full(nvar + nrows, -DAQP_INFINITY)
        self.sense = np.zeros(nvar + nrows, dtype=c_int)
        self.sense[nvar : nvar + n_equal] = _EQUALITY
        self.model: daqp.Model | None = None

    def solve(self) -> tuple[bool, np.ndarray]:
        """Solve from the buffers, warm-started from the last solve.

        An answer outside its bounds or rows is never returned: a warm-started DAQP
        that follows an infeasible problem can report "optimal" for a point outside
        them, so every answer is checked and, if needed, the problem solved again cold.
        """
        for _ in range(2):
            found, x = self._solve_once()
            if not found:
                return False, x
            if self._within(x):
                # Within DAQP's tolerance is not within the bound: a joint locked to q̇ ≥ 0
                # would show −1e-12 rad/s, a reversal. The box bounds are exact after this.
                n = len(self.f)
                np.clip(x, self.lower[:n], self.upper[:n], out=x)
                return True, x
            self.model = None  # a bad answer: drop the working set and solve again cold
        return False, x

    def _within(self, x: np.ndarray) -> bool:
        """x within its bounds and its rows within theirs (BOUND_SLACK)."""
        n = len(self.f)
        lower, upper = self.lower, self.upper
        if not (np.all(x >= lower[:n] - BOUND_SLACK) and np.all(x <= upper[:n] + BOUND_SLACK)):
            return False
        rows = self.A @ x
        return bool(
            np.all(rows >= lower[n:] - BOUND_SLACK) and np.all(rows <= upper[n:] + BOUND_SLACK)
        )

    def _solve_once(self) -> tuple[bool, np.ndarray]:
        if self.model is None:
            self.model = daqp.Model()
            flag = self.model.setup(self.H, self.f, self.A, self.upper, self.lower, self.sense)[0]
            self.model.settings = SETTINGS
        else:
            flag = self.model.update(
                H=self.H, f=self.f, A=self.A, bupper=self.upper, blower=self.lower
            )
        if flag < 0:
            return False, self.f
        x, _, exitflag, _ = self.model.solve()
        # 1: optimal. DAQP's 2 ("soft optimal") relaxes constraints: not an answer here.
        return exitflag == 1, x


class CycleQP:
    """The task QP and its fallback for a boom of ``n`` joints and ``m_obstacle`` damper rows."""

    def __init__(self, n: int, m_obstacle: int) -> None:
        self.n = n
        self.m = m_obstacle
        # Task: rows 0-2 J q̇ − s u = 0, row 3 budget, then obstacle rows.
        self.task = _Workspace(n + 1, 4 + m_obstacle, 3)
        self.task.H[n, n] = SCALE_CURVATURE
        self._diagonal = np.arange(n) * (n + 2)  # flat indices of H's q̇ diagonal
        # Fallback: row 0 budget, then obstacle rows.
        self.fallback = _Workspace(n, 1 + m_obstacle, 0)
        self._P = np.zeros((3, 3))

    def load_rows(
        self, budget_row: np.ndarray, budget: float, G: np.ndarray, h: np.ndarray
    ) -> None:
        """Budget row (n,) ≤ budget, and up to m obstacle rows G q̇ ≤ h (the rest left open)."""
        n, m, k = self.n, self.m, len(h)
        t, f = self.task, self.fallback
        t.A[3, :n] = budget_row
        f.A[0] = budget_row
        t.upper[n + 1 + 3] = budget
        f.upper[n] = budget
        t.A[4 : 4 + k, :n] = G
        f.A[1 : 1 + k] = G
        t.upper[n + 1 + 4 : n + 1 + 4 + k] = h
        f.upper[n + 1 : n + 1 + k] = h
        if k < m:
            t.A[4 + k :, :n] = 0.0
            f.A[1 + k :] = 0.0
            t.upper[n + 1 + 4 + k :] = DAQP_INFINITY
            f.upper[n + 1 + k :] = DAQP_INFINITY

    def solve_task(
        self,
        J: np.ndarray,
        u: np.ndarray,
        weights: np.ndarray,
        lo: np.ndarray,
        hi: np.ndarray,
        s_hi: float,
        maximise: bool,
    ) -> tuple[bool, np.ndarray]:
        """Solve the task QP; x = (q̇, s)."""
        n, t = self.n, self.task
        t.H.flat[self._diagonal] = weights
        t.f[n] = -SCALE_PRICE if maximise else SCALE_PRICE
        t.A[:3, :n] = J
        t.A[:3, n] = -u
        t.lower[:n] = lo
        t.upper[:n] = hi
        t.lower[n] = 0.0
        t.upper[n] = s_hi
        t.lower[n + 1 : n + 4] = 0.0
        t.upper[n + 1 : n + 4] = 0.0
        return t.solve()

    def solve_fallback(
        self,
        J: np.ndarray,
        u: np.ndarray,
        speed: float,
        weights: np.ndarray,
        lo: np.ndarray,
        hi: np.ndarray,
    ) -> tuple[bool, np.ndarray]:
        """Solve the fallback QP; x = q̇.

        The tip velocity J q̇ is kept as close to the line of ``u`` as the bounds
        allow (its part across the line weighs :data:`ACROSS_WEIGHT` times more)
        and, along it, close to ``speed`` (m/s).
        """
        f = self.fallback
        norm = float(np.sqrt(u @ u))
        along = u / norm if norm > 0 else u
        np.multiply(along[:, None], along[None, :], out=self._P)
        self._P *= 1.0 - ACROSS_WEIGHT
        self._P.flat[::4] += ACROSS_WEIGHT  # w⊥ (I − ûûᵀ) + ûûᵀ
        np.matmul(J.T, self._P @ J, out=f.H)
        f.H *= FALLBACK_TASK_WEIGHT
        f.H.flat[:: self.n + 1] += weights
        np.matmul(J.T, along, out=f.f)
        f.f *= -FALLBACK_TASK_WEIGHT * speed
        f.lower[: self.n] = lo
        f.upper[: self.n] = hi
        return f.solve()
