"""The step problem of one Newton iteration, and what a step solver returns.

For one Newton iteration at configuration Θ, with tip error e = P_goal − P
(the paper's ΔP, eq. (7)) and position Jacobian J (3 × n):

    minimise   ½ Δθᵀ W Δθ (+ cᵀ Δθ)   (Q of eq. (10) when W is diagonal and c absent)
    subject to J Δθ = e
               lb ≤ Δθ ≤ ub
               G Δθ ≤ h          (optional: obstacle clearance rows)

The bounds carry the policy: the room left to each joint limit, the fixed
direction of motion of a working joint (lb = 0 or ub = 0), and the mask of
non-working joints (lb = ub = 0). Two formulations solve it: the paper's closed
form (:mod:`boomplan.solvers.closed_form`) and a QP (:mod:`boomplan.solvers.qp`). Both return a
:class:`StepSolution` that has been checked here: a step is used only if its
equality residual and bound violation are within tolerance. The inequality rows
G Δθ ≤ h (:mod:`boomplan.obstacles.clearance`) are taken by the QP backends only;
the checks hold a step to them too. So is the optional linear term c (beyond the
paper: awni-smooth's inertia-weighted smoothness term, :mod:`boomplan.methods.smooth`);
the closed form refuses a problem that has one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Protocol

import numpy as np
from scipy.linalg import lapack

from boomplan.tolerances import (
    ACTIVE_BOUND_TOLERANCE,
    ACTIVE_ROW_TOLERANCE,
    BOUND_TOLERANCE,
    EQUALITY_TOLERANCE,
    INEQUALITY_TOLERANCE,
    MAX_CONDITION,
    NORMAL_EQUATIONS_STATIONARITY,
    OPTIMALITY_TOLERANCE,
)

__all__ = [
    "BOUND_TOLERANCE",
    "EQUALITY_TOLERANCE",
    "INEQUALITY_TOLERANCE",
    "MAX_CONDITION",
    "OPTIMALITY_TOLERANCE",
    "StepProblem",
    "StepSolution",
    "StepSolver",
    "StepStatus",
    "check_solution",
]

# The step checks' tolerances live in boomplan.tolerances (re-exported here).


class StepStatus(StrEnum):
    """Outcome of one step solve, or of the Newton iterations towards one target."""

    SOLVED = "solved"
    #: No step satisfies J Δθ = e within the bounds.
    INFEASIBLE = "infeasible"
    #: The working joints' Jacobian is (nearly) rank deficient.
    SINGULAR = "singular"
    #: The solver failed, raised, or returned a step that fails the checks.
    SOLVER_FAILED = "solver_failed"
    #: Newton iterations only: the iteration cap was reached with ‖e‖ > ξ.
    NOT_CONVERGED = "not_converged"
    #: Newton iterations only: ‖e‖ grew past ten times its first value.
    DIVERGED = "diverged"


@dataclass(frozen=True)
class StepProblem:
    """One Newton step problem (see the module docstring).

    Attributes:
        jacobian: J, m/rad, shape (3, n).
        error: e = P_goal − P, m, shape (3,).
        weights: W: diagonal (n,) of positive weights, or a full (n, n)
            symmetric positive-definite matrix (e.g. a mass matrix).
        lower: lb, rad, shape (n,).
        upper: ub, rad, shape (n,); ``lower == upper`` fixes a joint.
        inequality_matrix: G, shape (m, n), of the rows G Δθ ≤ h (None: no rows).
            Obstacle rows are in m/rad.
        inequality_bound: h, shape (m,) (m for obstacle rows); None with G None.
        linear: c, shape (n,), the linear cost term (in the units of W Δθ), or None
            (the default: no term, the paper's problem). QP backends only.
    """

    jacobian: np.ndarray
    error: np.ndarray
    weights: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    inequality_matrix: np.ndarray | None = None
    inequality_bound: np.ndarray | None = None
    linear: np.ndarray | None = None

    @property
    def n_inequalities(self) -> int:
        """Number of rows of G (0 without rows)."""
        G = self.inequality_matrix
        return 0 if G is None else G.shape[0]

    def inequality_violation(self, dtheta: np.ndarray) -> float:
        """Largest violation of G Δθ ≤ h by a candidate step (0 without rows; nan for NaN)."""
        if self.inequality_matrix is None or self.inequality_bound is None:
            return 0.0
        if self.inequality_bound.size == 0:
            return 0.0
        excess = self.inequality_matrix @ dtheta - self.inequality_bound
        return max(float(excess.max()), 0.0) if np.isfinite(excess).all() else math.nan

    @property
    def n(self) -> int:
        """Number of joints (variables)."""
        return self.jacobian.shape[1]

    def gradient(self, dtheta: np.ndarray) -> np.ndarray:
        """∇(½ΔθᵀWΔθ + cᵀΔθ) = WΔθ + c at a step."""
        gradient = self.weights * dtheta if self.weights.ndim == 1 else self.weights @ dtheta
        return gradient if self.linear is None else gradient + self.linear

    def gradient_scale(self, dtheta: np.ndarray, gradient: np.ndarray) -> float:
        """The norm stationarity is measured against: ‖WΔθ‖ without c, ‖WΔθ‖ + ‖c‖ with c.

        With c the two terms can cancel (the step the term pulls towards may meet the
        task), so the sum of their norms, not the norm of their sum, sets the scale.
        """
        if self.linear is None:
            return math.sqrt(gradient @ gradient)
        quadratic = gradient - self.linear
        return math.sqrt(quadratic @ quadratic) + math.sqrt(self.linear @ self.linear)

    @property
    def weight_matrix(self) -> np.ndarray:
        """W as an (n, n) matrix."""
        return np.diag(self.weights) if self.weights.ndim == 1 else self.weights

    @property
    def fixed(self) -> np.ndarray:
        """Mask of joints whose bounds pin them (lb = ub), shape (n,)."""
        return self.upper - self.lower <= 0.0

    def residuals(self, dtheta: np.ndarray) -> tuple[float, float]:
        """(‖JΔθ − e‖ in m, largest bound violation in rad) of a candidate step."""
        # Called at every Newton iteration: a few array operations, no np.linalg overhead.
        misfit = self.jacobian @ dtheta - self.error
        equality = math.sqrt(float(misfit.dot(misfit)))
        inside = (dtheta >= self.lower) & (dtheta <= self.upper)  # False for NaN
        if np.count_nonzero(inside) == inside.size:
            return equality, 0.0  # what the expression below gives when nothing is outside
        violation = max(float(np.maximum(self.lower - dtheta, dtheta - self.upper).max()), 0.0)
        return equality, violation

    def stationarity_residual(self, dtheta: np.ndarray) -> float:
        """How far a step is from optimal on its free joints, relative to ‖WΔθ‖.

        At the minimiser, on the joints strictly inside their bounds (set F),
        the gradient of ½ΔθᵀWΔθ (+ cᵀΔθ) is a combination of the rows of J:
        (WΔθ + c)_F + J_Fᵀλ = 0 for some multipliers λ (the KKT stationarity
        condition; with the bounds' multipliers zero on F). Returns min over λ of
        ‖(WΔθ + c)_F + J_Fᵀλ‖ / scale (:meth:`gradient_scale`), 0 for a zero
        gradient. The closed form's saturation rule satisfies it too: its free
        joints solve the problem with the saturated ones held.
        """
        gradient = self.gradient(dtheta)
        scale = self.gradient_scale(dtheta, gradient)
        inside = (dtheta > self.lower + ACTIVE_BOUND_TOLERANCE) & (
            dtheta < self.upper - ACTIVE_BOUND_TOLERANCE
        )
        if scale == 0.0 or not inside.any():
            return 0.0
        J_free, g_free = self.jacobian[:, inside], gradient[inside]
        if self.n_inequalities:
            # Active rows join the equalities: (WΔθ)_F + J_Fᵀλ + G_A,Fᵀμ = 0 (μ's sign unchecked).
            assert self.inequality_matrix is not None and self.inequality_bound is not None
            G = self.inequality_matrix
            active = G @ dtheta >= self.inequality_bound - ACTIVE_ROW_TOLERANCE
            if active.any():
                J_free = np.vstack((J_free, G[active][:, inside]))
        if J_free.shape[1] >= J_free.shape[0]:
            # Least squares by its normal equations, a 3 × 3 solve (3 + the active rows
            # with obstacles; this runs at every Newton iteration). They lose accuracy
            # where J_F is nearly rank deficient, so a step they do not show stationary
            # is judged again by lstsq.
            _, _, multipliers, info = lapack.dgesv(J_free @ J_free.T, -(J_free @ g_free))
            if info == 0:
                remainder = g_free + J_free.T @ multipliers
                residual = math.sqrt(remainder @ remainder) / scale
                if residual <= NORMAL_EQUATIONS_STATIONARITY:
                    return residual
        multipliers = np.linalg.lstsq(J_free.T, -g_free, rcond=None)[0]
        remainder = g_free + J_free.T @ multipliers
        return math.sqrt(remainder @ remainder) / scale

    def cost(self, dtheta: np.ndarray) -> float:
        """Q = Δθᵀ W Δθ (eq. (10)), + 2cᵀΔθ with a linear term (twice the minimised loss)."""
        quadratic = float(dtheta @ (self.weight_matrix @ dtheta))
        return quadratic if self.linear is None else quadratic + 2.0 * float(self.linear @ dtheta)

    def conditioning(self, free: np.ndarray | None = None) -> float:
        """Condition number of J restricted to the free joints (inf if rank deficient)."""
        columns = ~self.fixed if free is None else free
        if np.count_nonzero(columns) < self.jacobian.shape[0]:
            return np.inf
        singular_values = np.linalg.svd(self.jacobian[:, columns], compute_uv=False)
        if singular_values[-1] <= 0.0:
            return np.inf
        return float(singular_values[0] / singular_values[-1])

    def condition_above(self, limit: float, free: np.ndarray | None = None) -> float | None:
        """:meth:`conditioning` if it exceeds ``limit``, else None; cheap when it clearly does not.

        For the 3-row Jacobian, G = J_f J_fᵀ (3 × 3) bounds the condition number
        without an SVD: λ_max ≤ tr G and λ_min = det G / (λ_max λ_mid) ≥ det G / (tr G)²,
        so cond(J_f)² = λ_max / λ_min ≤ (tr G)³ / det G. When that bound is below
        (limit / 100)², J_f is certainly well conditioned (the factor 100 covers the
        rounding of G and its determinant); otherwise the SVD decides, so the answer
        is always that of :meth:`conditioning`.
        """
        columns = ~self.fixed if free is None else free
        count = np.count_nonzero(columns)
        J = self.jacobian if count == columns.size else self.jacobian[:, columns]
        if J.shape[0] == 3 and count >= 3:
            (a, b, c), (_, d, f), (_, _, g) = (J @ J.T).tolist()
            trace = a + d + g
            det = a * (d * g - f * f) - b * (b * g - f * c) + c * (b * f - d * c)
            if det > 0.0 and trace**3 < det * (limit / 100.0) ** 2:
                return None
        condition = self.conditioning(columns)
        return condition if condition > limit else None


@dataclass(frozen=True)
class StepSolution:
    """A checked answer to a :class:`StepProblem`.

    Attributes:
        status: What happened.
        dtheta: The step Δθ, rad, only when ``status`` is SOLVED (else None).
        equality_residual: ‖JΔθ − e‖ of the solver's answer, m (nan if none).
        bound_violation: Largest bound violation of the solver's answer, rad.
        solver: Name of the solver that produced it.
        solve_time: Wall time of the solve, s.
        message: Why, when not SOLVED.
        saturated: Joints the closed form fixed at a bound (indices).
        task_scale: s ∈ (0, 1]: the step reaches s·e instead of e (SNS task
            scaling, when no step within the bounds reaches e); 1 otherwise.
    """

    status: StepStatus
    dtheta: np.ndarray | None
    equality_residual: float
    bound_violation: float
    solver: str
    solve_time: float = 0.0
    message: str = ""
    saturated: tuple[int, ...] = field(default=())
    task_scale: float = 1.0

    @classmethod
    def failed(
        cls,
        status: StepStatus,
        solver: str,
        solve_time: float,
        message: str,
        equality: float = math.nan,
        violation: float = math.nan,
        saturated: tuple[int, ...] = (),
    ) -> StepSolution:
        """A solution without a step: ``status`` says why, ``message`` in words."""
        return cls(status, None, equality, violation, solver, solve_time, message, saturated)

    @property
    def ok(self) -> bool:
        """True when ``dtheta`` can be used."""
        return self.status is StepStatus.SOLVED


class StepSolver(Protocol):
    """Anything that solves step problems: a formulation plus a backend."""

    #: "closed-form" or "qp".
    formulation: str
    #: Backend name, e.g. "wln", "paper", "daqp", "proxqp".
    name: str

    def solve(self, problem: StepProblem) -> StepSolution:
        """Solve and check ``problem``; never raises for a numerical failure."""
        ...


def check_solution(
    problem: StepProblem,
    dtheta: np.ndarray | None,
    solver: str,
    solve_time: float,
    saturated: tuple[int, ...] = (),
    equality_tolerance: float = EQUALITY_TOLERANCE,
    bound_tolerance: float = BOUND_TOLERANCE,
    optimality_tolerance: float | None = OPTIMALITY_TOLERANCE,
    multipliers: np.ndarray | None = None,
) -> StepSolution:
    """Check a candidate step and wrap it in a :class:`StepSolution`.

    A step is accepted only if it is a finite vector of the right shape whose
    equality residual, bound violation and distance from stationarity are
    within tolerance (and that keeps the inequality rows G Δθ ≤ h within
    :data:`INEQUALITY_TOLERANCE`); it is then clipped onto the bounds, so that masked joints
    are exactly still and direction bounds exactly hold. ``optimality_tolerance
    = None`` skips the stationarity check (for steps optimal by construction).

    The stationarity check runs cheapest first: the solver's own multipliers λ of
    J Δθ = e (``multipliers``, if it gives them), then λ from the 3 × 3 normal
    equations, then least squares. Any λ bounds the distance from stationarity
    from above, so the first that shows the step stationary settles it; a step
    none of them shows stationary is refused by the last, which decides.
    """
    if dtheta is None:
        return _refused(solver, solve_time, "solver returned no solution")
    x = np.asarray(dtheta, dtype=float)
    if x.shape != (problem.n,):
        return _refused(
            solver,
            solve_time,
            f"solver returned shape {x.shape}, expected ({problem.n},)",
        )
    equality, violation = problem.residuals(x)
    # A non-finite step has a non-finite residual (NaN and ±inf propagate through both).
    if not (math.isfinite(equality) and math.isfinite(violation)) and not np.isfinite(x).all():
        return _refused(solver, solve_time, "solver returned a non-finite step")
    if equality > equality_tolerance or violation > bound_tolerance:
        return _refused(
            solver,
            solve_time,
            f"solver's step fails the checks: ‖JΔθ − e‖ = {equality:.3g} m "
            f"(tolerance {equality_tolerance:g}), bound violation {violation:.3g} rad "
            f"(tolerance {bound_tolerance:g})",
            equality=equality,
            violation=violation,
        )
    if problem.n_inequalities:
        row_violation = problem.inequality_violation(x)
        if not row_violation <= INEQUALITY_TOLERANCE:
            return _refused(
                solver,
                solve_time,
                f"solver's step violates an inequality row (G Δθ ≤ h) by {row_violation:.3g} "
                f"(tolerance {INEQUALITY_TOLERANCE:g})",
                equality=equality,
                violation=violation,
            )
    clipped = np.minimum(np.maximum(x, problem.lower), problem.upper)  # np.clip, cheaper
    # Stationarity: first an explicit multiplier from a 3 × 3 solve (O(n) work); a step it
    # does not show stationary gets the full check (least squares), which decides.
    if optimality_tolerance is not None and not (
        (
            multipliers is not None
            and _stationary_with(problem, clipped, multipliers, optimality_tolerance)
        )
        or _stationary_by_multiplier(problem, clipped, optimality_tolerance)
    ):
        stationarity = problem.stationarity_residual(clipped)
        if not stationarity <= optimality_tolerance:
            return _refused(
                solver,
                solve_time,
                f"solver's step is not the minimiser: distance from stationarity "
                f"{stationarity:.3g} (tolerance {optimality_tolerance:g})",
                equality=equality,
                violation=violation,
            )
    return StepSolution(
        StepStatus.SOLVED, clipped, equality, violation, solver, solve_time, saturated=saturated
    )


def _refused(
    solver: str,
    solve_time: float,
    message: str,
    equality: float = math.nan,
    violation: float = math.nan,
) -> StepSolution:
    """check_solution's verdict on a step it refuses: SOLVER_FAILED, with why in words."""
    return StepSolution.failed(
        StepStatus.SOLVER_FAILED, solver, solve_time, message, equality, violation
    )


def _stationary_with(
    problem: StepProblem, dtheta: np.ndarray, multipliers: np.ndarray, tolerance: float
) -> bool:
    """True when the given λ (a solver's) shows ``dtheta`` within ``tolerance`` of stationarity.

    ‖(WΔθ + Jᵀλ)_F‖ ≤ tolerance · ‖WΔθ‖ on the free joints F drawn as in
    :meth:`StepProblem.stationarity_residual` (which minimises the left side over λ,
    so this bounds it from above). Diagonal W and no inequality rows only (else
    False: "not shown"); a handful of 7-element operations, no Gram matrix.
    """
    if problem.weights.ndim != 1 or problem.n_inequalities or multipliers.shape != (3,):
        return False
    if problem.linear is not None:
        return False  # the full check decides (awni-smooth's problems only)
    gradient = problem.weights * dtheta
    remainder = gradient + problem.jacobian.T @ multipliers
    inside = (dtheta > problem.lower + ACTIVE_BOUND_TOLERANCE) & (
        dtheta < problem.upper - ACTIVE_BOUND_TOLERANCE
    )
    remainder = remainder[inside]
    # A NaN (a faulty λ) compares False: "not shown", never accepted.
    return bool(remainder @ remainder <= tolerance * tolerance * (gradient @ gradient))


def _stationary_by_multiplier(problem: StepProblem, dtheta: np.ndarray, tolerance: float) -> bool:
    """True when some multipliers λ show ``dtheta`` within ``tolerance`` of stationarity.

    The quantity is that of :meth:`StepProblem.stationarity_residual`: on the free
    joints F, ‖(WΔθ)_F + J_Fᵀλ‖ / ‖WΔθ‖ (the KKT condition of eq. (10)'s loss under
    J Δθ = e). That method takes the minimum over λ; any one λ gives an upper bound,
    so a λ from the normal equations J_F J_Fᵀ λ = −J_F (WΔθ)_F, solved here in closed
    form on the rows of J_F that are not zero (a planar move leaves the slew's row
    empty), certifies the step when its residual is within tolerance. False means
    "not shown", never "not stationary": the caller then runs the full check.
    Diagonal W only; O(n) work and a dozen small array operations.
    """
    if problem.weights.ndim != 1 or problem.linear is not None:
        return False
    gradient = problem.weights * dtheta
    # The free set exactly as stationarity_residual draws it.
    inside = (dtheta > problem.lower + ACTIVE_BOUND_TOLERANCE) & (
        dtheta < problem.upper - ACTIVE_BOUND_TOLERANCE
    )
    J = problem.jacobian[:, inside]
    g = gradient[inside]
    multipliers = _solve_gram(J @ J.T, J @ g)
    if multipliers is None:
        return False
    remainder = g - J.T @ multipliers  # λ = −multipliers solves the normal equations
    return bool(remainder @ remainder <= tolerance * tolerance * (gradient @ gradient))


def _solve_gram(gram: np.ndarray, rhs: np.ndarray) -> np.ndarray | None:
    """x with G x = r on the rows of the 3 × 3 Gram matrix G that are not negligible.

    By Cramer's rule on those rows (plain floats: cheaper than a LAPACK call at this
    size); zero on the others. None when the kept rows are (near) singular.
    """
    G, r = gram.tolist(), rhs.tolist()
    if len(G) != 3:
        return None
    trace = G[0][0] + G[1][1] + G[2][2]
    keep = [i for i in range(3) if G[i][i] > 1e-12 * trace]
    x = [0.0, 0.0, 0.0]
    if len(keep) == 3:
        (a, b, c), (_, d, f), (_, _, h) = G
        A, B, C = d * h - f * f, c * f - b * h, b * f - c * d
        det = a * A + b * B + c * C
        if not det > 1e-14 * trace**3:
            return None
        u, v, t = r
        x = [
            (A * u + B * v + C * t) / det,
            (B * u + (a * h - c * c) * v + (b * c - a * f) * t) / det,
            (C * u + (b * c - a * f) * v + (a * d - b * b) * t) / det,
        ]
    elif len(keep) == 2:
        i, j = keep
        a, b, d = G[i][i], G[i][j], G[j][j]
        det = a * d - b * b
        if not det > 1e-14 * trace**2:
            return None
        x[i], x[j] = (d * r[i] - b * r[j]) / det, (a * r[j] - b * r[i]) / det
    elif len(keep) == 1:
        x[keep[0]] = r[keep[0]] / G[keep[0]][keep[0]]
    return np.array(x)
