"""The controller's per-cycle QP, DAQP called directly with persistent, warm-started workspaces.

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

**Slack form** (x = (q̇, s, e), n + 4), solved only when the task QP is
infeasible, i.e. when no velocity within the limits moves the tip along u
(the acceleration bounds against the boom's own curvature, say): the task
row becomes J q̇ − s u − e = 0 and ½ μ ‖e‖² (:data:`SLACK_WEIGHT`, μ ≫ ρ) is
added to the cost, so the tip velocity is the nearest to the line the limits
allow and, along it, as fast as they allow. A slack for every cycle (an exact
ℓ1 penalty on e = e⁺ − e⁻) was tried: its degenerate active sets make DAQP cycle.

Both are set up once, with a fixed number of obstacle rows (unused rows have
an upper bound of DAQP's infinity), and afterwards only updated, so DAQP keeps
its working set between cycles (the warm start). After a failed solve a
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

#: μ: the weight of the slack's square, (m/s)⁻²: far above ρ, so the slack form
#: first keeps the tip as near the line as the limits allow, then maximises s
#: (1e8 made DAQP report some feasible slack problems infeasible).
SLACK_WEIGHT = 1e6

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
        self.nvar = nvar
        self._lower_x = self.lower[:nvar]  # views of the variables' bounds
        self._upper_x = self.upper[:nvar]
        self.model: daqp.Model | None = None
        #: The last solve failed: check the next answers (see :meth:`solve`).
        self.failed = True
        #: f was changed since the last solve.
        self.f_changed = True

    def solve(self) -> tuple[bool, np.ndarray]:
        """Solve from the buffers, warm-started from the last solve.

        An answer outside its bounds or rows is never returned: a warm-started DAQP
        that follows an infeasible problem can report "optimal" for a point outside
        them, so after a failed solve the next answers are checked and, if needed,
        the problem solved again cold. A warm solve that fails is repeated cold once.
        """
        for _ in range(2):
            found, x = self._solve_once()
            if not found:
                if not self.failed:
                    # A warm start can cycle on a problem that solves cold: once more, cold.
                    self.failed = True
                    self.model = None
                    continue
                return False, x
            if not self.failed or self._within(x):
                self.failed = False
                # Within DAQP's tolerance is not within the bound: a joint locked to q̇ ≥ 0
                # would show −1e-12 rad/s, a reversal. The box bounds are exact after this.
                np.minimum(x, self._upper_x, out=x)
                np.maximum(x, self._lower_x, out=x)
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
            model = daqp.Model()
            flag = model.setup(self.H, self.f, self.A, self.upper, self.lower, self.sense)[0]
            if flag < 0:  # not set up (e.g. bounds crossing): the next solve sets up again
                self.f_changed = False
                return False, self.f
            model.settings = SETTINGS
            self.model = model
        else:
            f = self.f if self.f_changed else None  # only what changed is passed
            flag = self.model.update(H=self.H, f=f, A=self.A, bupper=self.upper, blower=self.lower)
        self.f_changed = False
        if flag < 0:
            return False, self.f
        x, _, exitflag, _ = self.model.solve()
        # 1: optimal. DAQP's 2 ("soft optimal") relaxes constraints: not an answer here.
        return exitflag == 1, x


class CycleQP:
    """The task QP and its slack form for ``n`` joints and ``m_obstacle`` damper rows."""

    def __init__(self, n: int, m_obstacle: int) -> None:
        self.n = n
        self.m = m_obstacle
        # Task: x = (q̇, s); rows 0-2 J q̇ − s u = 0, row 3 budget, then obstacle rows.
        self.task = _Workspace(n + 1, 4 + m_obstacle, 3)
        # Slack: x = (q̇, s, e); rows 0-2 J q̇ − s u − e = 0, row 3 budget, obstacle rows.
        self.slack = _Workspace(n + 4, 4 + m_obstacle, 3)
        for w in (self.task, self.slack):
            w.H[n, n] = SCALE_CURVATURE
            w.lower[n] = 0.0  # s ≥ 0
            w.lower[w.nvar : w.nvar + 3] = 0.0  # the task rows are equalities
            w.upper[w.nvar : w.nvar + 3] = 0.0
        k = np.arange(n + 1, n + 4)
        self.slack.H[k, k] = SLACK_WEIGHT
        self.slack.A[0:3, n + 1 : n + 4] = -np.eye(3)
        # Flat indices of each H's q̇ diagonal (task, slack).
        self._diagonal = {
            False: np.arange(n) * (n + 2),
            True: np.arange(n) * (n + 5),
        }
        #: Q_pump − Q_held of the last load_rows, m³/s (the budget row's bound).
        self.budget = DAQP_INFINITY
        self._rows: tuple = (np.zeros(n), DAQP_INFINITY, np.zeros((0, n)), np.zeros(0))
        self._slack_stale = True

    def load_rows(
        self, budget_row: np.ndarray, budget: float, G: np.ndarray, h: np.ndarray
    ) -> None:
        """Budget row (n,) ≤ budget, and up to m obstacle rows G q̇ ≤ h (the rest left open).

        Loaded into the task QP now, into the slack form when it is next solved.
        """
        self.budget = budget
        self._rows = (budget_row, budget, G, h)
        self._load(self.task)
        self._slack_stale = True

    def _load(self, w: _Workspace) -> None:
        budget_row, budget, G, h = self._rows
        n, m, k, nv = self.n, self.m, len(h), w.nvar
        w.A[3, :n] = budget_row
        w.upper[nv + 3] = budget
        w.A[4 : 4 + k, :n] = G
        w.upper[nv + 4 : nv + 4 + k] = h
        if k < m:
            w.A[4 + k :, :n] = 0.0
            w.upper[nv + 4 + k :] = DAQP_INFINITY

    def solve_task(
        self,
        J: np.ndarray,
        u: np.ndarray,
        weights: np.ndarray,
        lo: np.ndarray,
        hi: np.ndarray,
        s_hi: float,
        maximise: bool,
        slack: bool = False,
    ) -> tuple[bool, np.ndarray]:
        """Solve the task QP, x = (q̇, s), or with ``slack`` its slack form, x = (q̇, s, e)."""
        n = self.n
        w = self.slack if slack else self.task
        if slack and self._slack_stale:
            self._load(w)
            self._slack_stale = False
        w.H.flat[self._diagonal[slack]] = weights
        price = -SCALE_PRICE if maximise else SCALE_PRICE
        if w.f[n] != price:
            w.f[n] = price
            w.f_changed = True
        w.A[:3, :n] = J
        np.negative(u, out=w.A[:3, n])
        w.lower[:n] = lo
        w.upper[:n] = hi
        w.upper[n] = s_hi
        return w.solve()
