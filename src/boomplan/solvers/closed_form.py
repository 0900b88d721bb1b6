"""The paper's closed-form step, and its weighted least-norm equivalent.

Liu et al. (2023) write the step of one Newton iteration as the minimum-norm
step plus a null-space term, eq. (8):

    Δθ = J⁺ΔP + N z,    J⁺ = Jᵀ(JJᵀ)⁻¹ (eq. (4)),   N = I − J⁺J,

and choose z to minimise Q = Σ W_i Δθ_i² (eqs. (10), (13)–(14)):

    A z = B,   A = NᵀWN,   B = −NᵀWJ⁺ΔP            (eq. (15): z = A⁻¹B).

A is singular by construction (N has rank n − 3), so "A⁻¹" is read as the
minimum-norm least-squares solution; every solution z gives the same Nz, hence
the same Δθ. That minimiser is also the weighted least-norm step

    Δθ = W⁻¹Jᵀ(JW⁻¹Jᵀ)⁻¹ΔP,

which needs one 3 × 3 solve instead of an n × n least-squares problem. Both are
offered: ``"paper"`` (literal) and ``"wln"`` (the default, several times faster).

Bounds (joint-limit room, direction, the working-joint mask) are handled as
the paper does for directions (§4.2): a joint whose step leaves its bounds is
set to that bound (0 for a direction bound) and the step is solved again for
the other joints, until every joint is inside its bounds or too few are left.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.linalg import lapack

from boomplan.errors import InvalidInputError
from boomplan.step.problem import (
    MAX_CONDITION,
    StepProblem,
    StepSolution,
    StepStatus,
    check_solution,
)
from boomplan.tolerances import CLOSED_FORM_BOUND_EDGE

__all__ = [
    "ClosedFormSolver",
    "paper_step",
    "pseudo_inverse",
    "weighted_least_norm_step",
]


def pseudo_inverse(J: np.ndarray) -> np.ndarray:
    """J⁺ = Jᵀ(JJᵀ)⁻¹ of eq. (4), for a full-row-rank J (m × n, m ≤ n)."""
    return np.linalg.solve(J @ J.T, J).T


def paper_step(J: np.ndarray, error: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Δθ by the paper's eqs. (8) and (13)–(15), literally.

    Args:
        J: Jacobian of the working joints, m/rad, (3, n).
        error: ΔP, m, (3,).
        weights: W as a diagonal (n,) or a full (n, n) matrix.

    Returns:
        Δθ = J⁺ΔP + N z with z the minimum-norm least-squares solution of A z = B.
    """
    W = np.diag(weights) if weights.ndim == 1 else weights
    J_plus = pseudo_inverse(J)
    minimum_norm = J_plus @ error
    if J.shape[1] <= J.shape[0]:
        # No redundancy: N = 0, but computed it is rounding noise, and the least-squares
        # solve of A z = B would scale that noise up into a step that misses the target.
        return minimum_norm
    N = np.eye(J.shape[1]) - J_plus @ J
    A = N.T @ W @ N
    B = -N.T @ W @ minimum_norm
    z = np.linalg.lstsq(A, B, rcond=None)[0]
    return minimum_norm + N @ z


def _solve(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """A⁻¹b by LU with partial pivoting (LAPACK gesv, as np.linalg.solve, at a fifth of its
    call overhead: this runs at every Newton iteration).

    Raises:
        np.linalg.LinAlgError: A is exactly singular.
    """
    _, _, x, info = lapack.dgesv(A, b)
    if info != 0:
        raise np.linalg.LinAlgError("Singular matrix")
    return x


def weighted_least_norm_step(
    J: np.ndarray,
    error: np.ndarray,
    weights: np.ndarray,
    linear: np.ndarray | None = None,
) -> np.ndarray:
    """Minimiser of ½ΔθᵀWΔθ + gᵀΔθ subject to JΔθ = e.

    With g = 0 this is W⁻¹Jᵀ(JW⁻¹Jᵀ)⁻¹e, the same step as :func:`paper_step`.
    The linear term g arises when some joints are held at a non-zero bound and
    W is not diagonal.

    Args:
        J: Jacobian, (3, n). error: e, (3,). weights: diagonal (n,) or (n, n).
        linear: g, (n,), or None.
    """
    if weights.ndim == 1:
        W_inv_Jt = J.T / weights[:, None]
        W_inv_g = None if linear is None else linear / weights
    else:
        solved = _solve(weights, np.column_stack([J.T] + ([] if linear is None else [linear])))
        W_inv_Jt = solved[:, : J.shape[0]]
        W_inv_g = None if linear is None else solved[:, -1]
    rhs = error if W_inv_g is None else error + J @ W_inv_g
    multipliers = _solve(J @ W_inv_Jt, rhs)
    step = W_inv_Jt @ multipliers
    return step if W_inv_g is None else step - W_inv_g


class ClosedFormSolver:
    """The closed-form formulation, with the paper's reset-and-repeat bound rule.

    Args:
        variant: ``"wln"`` (weighted least norm, default) or ``"paper"``
            (eqs. (8)–(15) literally; diagonal weights only).
        max_condition: Condition number of the free joints' Jacobian above
            which the step is refused as singular.
    """

    formulation = "closed-form"
    #: :meth:`solve` ends in check_solution: the Newton loop need not check again.
    checks_own_answers = True

    def __init__(self, variant: str = "wln", max_condition: float = MAX_CONDITION) -> None:
        if variant not in ("wln", "paper"):
            raise InvalidInputError(
                f"unknown closed-form variant {variant!r}; choose 'wln' or 'paper'"
            )
        self.name = variant
        self.max_condition = max_condition

    def solve(self, problem: StepProblem) -> StepSolution:
        """Solve ``problem`` in closed form; bounds by saturation (see module docstring)."""
        start = time.perf_counter()
        W, lower, upper = problem.weights, problem.lower, problem.upper
        if problem.linear is not None:
            # The saturation rule of §4.2 is a rule for ½ΔθᵀWΔθ alone; with c it would
            # not give the minimiser, and nothing here checks that it does.
            raise InvalidInputError(
                f"the closed form ({self.name}) cannot solve a step problem with a linear "
                "cost term (awni-smooth's smoothness term); use formulation='qp'"
            )
        if self.name == "paper" and W.ndim != 1:
            raise InvalidInputError("the paper's closed form takes diagonal weights only")
        n = problem.n
        free = ~problem.fixed
        # Counted once per pass (this runs at every Newton iteration), not per use.
        all_free = np.count_nonzero(free) == n
        values = np.where(free, 0.0, lower)  # fixed joints sit on their bound
        nonzero_held = not all_free and np.count_nonzero(values) > 0
        saturated: list[int] = []
        low_edge, high_edge = lower - CLOSED_FORM_BOUND_EDGE, upper + CLOSED_FORM_BOUND_EDGE
        for _ in range(n + 1):
            condition = problem.condition_above(self.max_condition, free)
            if condition is not None:
                return self._no_step(condition, saturated, time.perf_counter() - start)
            try:
                step_free = self._free_step(
                    problem, free, values, bool(saturated or nonzero_held), all_free
                )
            except np.linalg.LinAlgError:  # J W⁻¹ Jᵀ singular to working precision
                return StepSolution.failed(
                    StepStatus.SINGULAR,
                    self.name,
                    time.perf_counter() - start,
                    "the working joints' weighted Jacobian J W⁻¹ Jᵀ is singular to working "
                    "precision",
                )
            if all_free:
                values = step_free
            else:
                values[free] = step_free
            outside = free & ((values < low_edge) | (values > high_edge))
            if not np.count_nonzero(outside):
                break
            # §4.2: a joint that would leave its bounds is held at the bound, the rest re-solved.
            too_low = outside & (values < low_edge)
            too_high = outside & ~too_low
            values = np.where(too_low, lower, np.where(too_high, upper, values))
            newly = np.flatnonzero(outside)
            saturated.extend(int(i) for i in newly)
            free = free & ~outside
            all_free = False
        # The step is the minimiser by construction (free joints: eqs. (8)-(15) with the
        # saturated ones held), so the stationarity check is skipped; the rest is checked.
        return check_solution(
            problem,
            values,
            self.name,
            time.perf_counter() - start,
            tuple(saturated),
            optimality_tolerance=None,
        )

    def _no_step(self, condition: float, saturated: list[int], elapsed: float) -> StepSolution:
        """Out of joints (some saturated) or singular: the free joints' J is ill-conditioned."""
        if saturated:
            return StepSolution.failed(
                StepStatus.INFEASIBLE,
                self.name,
                elapsed,
                f"out of joints: after holding joints {saturated} at their bounds "
                f"the rest cannot follow the path (condition number {condition:.3g})",
                saturated=tuple(saturated),
            )
        return StepSolution.failed(
            StepStatus.SINGULAR,
            self.name,
            elapsed,
            f"the working joints' Jacobian is singular (condition number {condition:.3g})",
        )

    def _free_step(
        self,
        problem: StepProblem,
        free: np.ndarray,
        values: np.ndarray,
        subtract_held: bool,
        all_free: bool | None = None,
    ) -> np.ndarray:
        """The step of the free joints with the held ones at ``values``, rad.

        ``all_free``: whether every joint is free, when the caller has counted it.

        Raises:
            np.linalg.LinAlgError: J W⁻¹ Jᵀ singular to working precision.
        """
        # Index only what is held (this runs at every Newton iteration).
        J, W = problem.jacobian, problem.weights
        if all_free is None:
            all_free = np.count_nonzero(free) == problem.n
        held = ~free
        remaining_error = problem.error
        if subtract_held:  # else every held joint sits at 0: nothing to subtract
            remaining_error = remaining_error - J[:, held] @ values[held]
        J_free = J if all_free else J[:, free]
        if W.ndim == 1:
            W_free = W if all_free else W[free]
        else:
            W_free = W if all_free else W[np.ix_(free, free)]
        if self.name == "paper":
            return paper_step(J_free, remaining_error, W_free)
        linear = None
        if W.ndim == 2 and np.any(values[held] != 0.0):
            linear = W[np.ix_(free, held)] @ values[held]
        return weighted_least_norm_step(J_free, remaining_error, W_free, linear)
