"""The step problem as a quadratic program, solved through qpsolvers.

    minimise ½ Δθᵀ W Δθ (+ cᵀΔθ)   subject to   J Δθ = e,   lb ≤ Δθ ≤ ub   (,  G Δθ ≤ h)

The box bounds carry the joint-limit room, the fixed direction of each working
joint and the mask of non-working joints (lb = ub = 0). Any backend qpsolvers
knows can be named; those below get settings that make the step exact enough
for the closed-form cross-check (equality residual ≤ 1e-9 m where the solver can
reach it). Every answer is checked (:func:`boomplan.step.problem.check_solution`) before
it is used: a solver that says "found" but returns a wrong step is a failure.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from types import ModuleType
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from boomplan.errors import SolverUnavailableError
from boomplan.step.problem import (
    MAX_CONDITION,
    StepProblem,
    StepSolution,
    StepStatus,
    check_solution,
)
from boomplan.tolerances import BOUNDED_FIT_SOLVER_TOLERANCE, INFEASIBLE_FIT_RESIDUAL

if TYPE_CHECKING:
    import qpsolvers

__all__ = [
    "DEFAULT_QPSOLVERS_BACKEND",
    "QPStepSolver",
    "RawSolve",
    "bounded_fit_residual",
    "checked_qp_solve",
    "install_hint",
    "out_of_reach",
]

#: The default backend of the one-shot qpsolvers path (:class:`QPStepSolver` with no
#: name): exact active-set solver, handles lb = ub natively. The planner's default QP
#: backend is another: DAQP called directly
#: (:data:`boomplan.solvers.registry.DEFAULT_QP_BACKEND`).
DEFAULT_QPSOLVERS_BACKEND = "daqp"

#: Backends that want sparse matrices (converting here avoids a warning per call).
_SPARSE_BACKENDS = {"osqp", "clarabel", "scs", "highs", "piqp", "gurobi", "mosek"}

#: pip commands for backends qpsolvers can drive but that are not installed.
_PIP_NAMES = {
    "daqp": "daqp",
    "proxqp": "proxsuite",
    "osqp": "osqp",
    "quadprog": "quadprog",
    "clarabel": "clarabel",
    "piqp": "piqp",
    "highs": "highspy",
    "scs": "scs",
    "cvxopt": "cvxopt",
    "ecos": "ecos",
    "qpalm": "qpalm",
    "qpswift": "qpSWIFT",
    "hpipm": "hpipm_python",
    "kvxopt": "kvxopt",
    "gurobi": "gurobipy",
    "mosek": "mosek",
    "sip": "sip-python",
    "jaxopt_osqp": "jaxopt",
}


def install_hint(solver: str) -> str:
    """The pip command that installs ``solver``'s backend, if known."""
    package = _PIP_NAMES.get(solver)
    return f"pip install {package}" if package else "see the qpsolvers documentation"


def _qpsolvers() -> ModuleType:
    """qpsolvers, imported on first use of a backend through it, not with boomplan.

    Importing qpsolvers imports every backend it finds; ProxSuite's then sets
    ``KMP_DUPLICATE_LIB_OK`` in ``os.environ`` and SciPy's sparse module adds a
    warnings filter: process-wide state that ``import boomplan`` must leave alone.
    """
    import qpsolvers

    return qpsolvers


def _check_available(solver: str) -> None:
    qpsolvers = _qpsolvers()
    if solver in qpsolvers.available_solvers:
        return
    known = sorted(set(qpsolvers.available_solvers) | set(_PIP_NAMES))
    if solver in _PIP_NAMES:
        raise SolverUnavailableError(
            f"QP solver {solver!r} is not installed; install it with `{install_hint(solver)}` "
            f"(installed: {', '.join(qpsolvers.available_solvers)})"
        )
    raise SolverUnavailableError(
        f"unknown QP solver {solver!r}; known solvers are {', '.join(known)} "
        f"(installed: {', '.join(qpsolvers.available_solvers)})"
    )


class QPStepSolver:
    """The QP formulation through ``qpsolvers.solve_problem`` with a named backend.

    Settings: :attr:`default_settings` per qpsolvers backend, where boomplan tightens
    the backend's own defaults; the others run with theirs. ProxQP's default
    eps_abs = 1e-5 leaves ~1e-6 m residuals, and OSQP's default eps = 1e-3 is a
    millimetre here (and was seen to break a direction bound), so both are
    tightened; OSQP also polishes, which makes active bounds exact. DAQP's default
    primal_tol = 1e-6 rad lets a bound be violated by more than the planner accepts
    (1e-8): seen once on the step problems of the paper's cases (case 1,
    Δθ_threshold = 7°: 4.4e-7 rad past a direction bound) and when starting on a
    joint limit.

    Warnings: qpsolvers' wrappers of some backends (OSQP, Clarabel, ECOS, SCS, …)
    warn when a step is not solved. boomplan leaves them alone, because the
    warning filters are process-wide and ``warnings.catch_warnings`` is not
    thread-safe (plans run in many threads at once); the step's status says the
    same. An application that wants them silent filters them itself, e.g.
    ``warnings.filterwarnings("ignore", module="qpsolvers")``.

    Args:
        solver: qpsolvers backend name (default :data:`DEFAULT_QPSOLVERS_BACKEND`).
        settings: Backend settings overriding :attr:`default_settings`.
        max_condition: Condition number of the free joints' Jacobian above which
            the step is refused as singular before the solver is called.

    Raises:
        SolverUnavailableError: the backend is unknown or not installed (the
            message gives the pip command).
    """

    formulation = "qp"
    #: :meth:`solve` ends in :func:`checked_qp_solve`: the Newton loop need not check again.
    checks_own_answers = True

    #: boomplan's settings per qpsolvers backend (see the class docstring).
    default_settings: ClassVar[dict[str, dict[str, Any]]] = {
        "daqp": {"primal_tol": 1e-10},
        "quadprog": {},
        "proxqp": {"eps_abs": 1e-10, "eps_rel": 0.0},
        "osqp": {
            "eps_abs": 1e-10,
            "eps_rel": 1e-10,
            "polishing": True,
            "max_iter": 20000,
            "raise_error": False,
        },
        "clarabel": {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10},
        "piqp": {"eps_abs": 1e-10, "eps_rel": 0.0},
        "highs": {"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10},
    }

    def __init__(
        self,
        solver: str = DEFAULT_QPSOLVERS_BACKEND,
        settings: Mapping[str, Any] | None = None,
        max_condition: float = MAX_CONDITION,
    ) -> None:
        _check_available(solver)
        self.name = solver
        self.settings = {**self.default_settings.get(solver, {}), **(settings or {})}
        self.max_condition = max_condition

    def problem(self, step: StepProblem) -> qpsolvers.Problem:
        """The ``qpsolvers.Problem`` of a step problem (to inspect, save or benchmark)."""
        P = step.weight_matrix
        A = step.jacobian
        G = step.inequality_matrix if step.n_inequalities else None
        h = step.inequality_bound if G is not None else None
        if self.name in _SPARSE_BACKENDS:
            import scipy.sparse as sparse  # with the backend (a warnings filter at import)

            P, A = sparse.csc_matrix(P), sparse.csc_matrix(A)
            G = None if G is None else sparse.csc_matrix(G)
        q = np.zeros(step.n) if step.linear is None else step.linear
        return _qpsolvers().Problem(P, q, G, h, A, step.error, step.lower, step.upper)

    def solve(self, problem: StepProblem) -> StepSolution:
        """Solve ``problem`` with the backend and check the answer."""
        return checked_qp_solve(problem, self.name, self._solve, self.max_condition)

    def _solve(self, problem: StepProblem) -> tuple[bool, np.ndarray | None]:
        problem_ = self.problem(problem)
        solution = _qpsolvers().solve_problem(problem_, solver=self.name, **self.settings)
        return bool(solution.found), solution.x


#: A backend's bare solve: (found, x) for a step problem; it may raise.
RawSolve = Callable[[StepProblem], tuple[bool, np.ndarray | None]]


def checked_qp_solve(
    problem: StepProblem,
    solver: str,
    raw_solve: RawSolve,
    max_condition: float = MAX_CONDITION,
    multipliers: Callable[[], np.ndarray | None] | None = None,
) -> StepSolution:
    """Run a QP backend on ``problem`` and check its answer: the one path of every QP backend.

    The step is refused as singular before the backend is called when the free
    joints' Jacobian is too ill-conditioned; a backend that raises is a failure;
    one that reports no solution gets its infeasibility decided here
    (:func:`out_of_reach`), not taken from it; one that reports a
    solution has it checked by :func:`boomplan.step.problem.check_solution`.

    Args:
        problem: The step problem.
        solver: Backend name, for the solution and messages.
        raw_solve: The backend's bare solve, ``problem -> (found, x)``.
        max_condition: Condition number above which the step is singular.
        multipliers: The backend's λ of J Δθ = e after the solve (or None), tried
            first by the stationarity check (:func:`~boomplan.step.problem.check_solution`).
    """
    start = time.perf_counter()
    condition = problem.condition_above(max_condition)
    if condition is not None:
        return StepSolution.failed(
            StepStatus.SINGULAR,
            solver,
            time.perf_counter() - start,
            f"the working joints' Jacobian is singular (condition number {condition:.3g})",
        )
    try:
        found, x = raw_solve(problem)
    except Exception as error:  # a backend fault must not crash the host
        return StepSolution.failed(
            StepStatus.SOLVER_FAILED,
            solver,
            time.perf_counter() - start,
            f"{solver} raised {type(error).__name__}: {error}",
        )
    elapsed = time.perf_counter() - start
    if not found:
        return _infeasible_or_failed(problem, x, solver, elapsed)
    hint = None if multipliers is None else multipliers()
    return check_solution(problem, x, solver, elapsed, multipliers=hint)


def _infeasible_or_failed(
    problem: StepProblem, x: np.ndarray | None, solver: str, elapsed: float
) -> StepSolution:
    """Status of a solve the backend did not report as found.

    Infeasibility is decided here, not taken from the backend: a step is
    infeasible when even the bound-respecting least-squares fit of JΔθ = e
    misses e (a tiny bounded least-squares problem, solved exactly).
    """
    if out_of_reach(problem):
        return StepSolution.failed(
            StepStatus.INFEASIBLE,
            solver,
            elapsed,
            "no step within the bounds (joint limits, directions, working joints) reaches "
            "the target",
        )
    if problem.n_inequalities and not _rows_feasible(problem):
        return StepSolution.failed(
            StepStatus.INFEASIBLE,
            solver,
            elapsed,
            "no step within the bounds that reaches the target keeps the inequality rows "
            "(obstacle clearance)",
        )
    return StepSolution.failed(
        StepStatus.SOLVER_FAILED,
        solver,
        elapsed,
        f"{solver} found no solution although a feasible step exists",
    )


def _rows_feasible(problem: StepProblem) -> bool:
    """Whether some step meets J Δθ = e, the bounds and G Δθ ≤ h (an LP, HiGHS)."""
    from scipy.optimize import linprog

    fit = linprog(
        np.zeros(problem.n),
        A_ub=problem.inequality_matrix,
        b_ub=problem.inequality_bound,
        A_eq=problem.jacobian,
        b_eq=problem.error,
        bounds=list(zip(problem.lower, problem.upper, strict=True)),
        method="highs",
    )
    return bool(fit.status == 0)


def out_of_reach(problem: StepProblem, threshold: float = INFEASIBLE_FIT_RESIDUAL) -> bool:
    """Whether no step in the box reaches e: min ‖JΔθ − e‖ over lb ≤ Δθ ≤ ub > ``threshold``, m.

    :func:`bounded_fit_residual` decides it exactly, but its solver (scipy.optimize)
    costs ~0.6 s to import, once per process, at the first failed step. Most cases are
    decided first by two certificates from one DAQP solve of the bounded least squares
    (lightly regularised: ½‖JΔθ − e‖² + ½ε‖Δθ‖², ε = 1e-10 of JᵀJ's mean diagonal) at
    Δθ̂, clipped into the box:

    * the fit residual is at most ‖JΔθ̂ − e‖ (Δθ̂ is a point of the box): not out of
      reach when that is within ``threshold``;
    * it is at least yᵀe − max over the box of yᵀJΔθ for the unit y = (e − JΔθ̂)/‖·‖ (a
      plane separating e from the box's image; the bound is tight at the exact fit):
      out of reach when that is above ``threshold``.

    Where neither decides (an infinite bound, DAQP failing, the fit within rounding of
    ``threshold``), the exact fit does.
    """
    J, e, lower, upper = problem.jacobian, problem.error, problem.lower, problem.upper
    bounds = _fit_bounds(J, e, lower, upper)
    if bounds is not None:
        most, least = bounds
        if most <= threshold:
            return False
        if least > threshold:
            return True
    return bounded_fit_residual(problem) > threshold


#: Regularisation of :func:`out_of_reach`'s DAQP fit, relative to JᵀJ's mean diagonal.
_FIT_REGULARISATION = 1e-10


def _fit_bounds(
    J: np.ndarray, e: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> tuple[float, float] | None:
    """(upper, lower) bounds on min ‖JΔθ − e‖ over the box, m, from one DAQP fit; None
    where DAQP finds nothing or a bound of the box is infinite."""
    import daqp  # a core dependency (the default backend's solver)

    if not (np.all(np.isfinite(lower)) and np.all(np.isfinite(upper))) or np.any(lower > upper):
        return None
    n = J.shape[1]
    normal = J.T @ J
    normal[np.diag_indices(n)] += _FIT_REGULARISATION * float(np.trace(normal)) / n
    x, _, flag, _ = daqp.solve(
        normal, -(J.T @ e), np.zeros((0, n)), upper.copy(), lower.copy(),
        np.zeros(n, dtype=np.intc),
    )  # fmt: skip
    if flag != 1 or not np.all(np.isfinite(x)):
        return None
    x = np.clip(x, lower, upper)
    miss = e - J @ x
    most = float(np.linalg.norm(miss))
    if most == 0.0:
        return 0.0, 0.0
    c = J.T @ (miss / most)
    # max over the box of cᵀΔθ, joint by joint (a joint with c_i = 0 adds nothing)
    support = float(np.where(c > 0.0, c * upper, c * lower).sum())
    return most, float(miss @ e) / most - support


def bounded_fit_residual(problem: StepProblem) -> float:
    """min ‖JΔθ − e‖ over lb ≤ Δθ ≤ ub, m (0 when the step problem is feasible)."""
    from scipy.optimize import lsq_linear

    free = ~problem.fixed
    if not free.any():
        return float(np.linalg.norm(problem.error - problem.jacobian @ problem.lower))
    lower, upper = problem.lower[free], problem.upper[free]
    jacobian = problem.jacobian[:, free]
    # Solved in the box's own scale (Δθ = c + h u, |u| ≤ 1): BVLS on the raw variables
    # of a box with half-widths from 1e-6 to 1 rad stopped ~1e-9 m short of steps that
    # exist (out_of_reach then called ~1.5 % of such reachable boxes out of reach).
    scaled = bool(np.all(np.isfinite(lower)) and np.all(np.isfinite(upper)))
    centre = 0.5 * (lower + upper) if scaled else np.zeros(lower.size)
    half = 0.5 * (upper - lower) if scaled else np.ones(lower.size)
    fixed = problem.fixed
    rhs = problem.error - problem.jacobian[:, fixed] @ problem.lower[fixed] - jacobian @ centre
    fit = lsq_linear(
        jacobian * half,
        rhs,
        bounds=(-1.0, 1.0) if scaled else (lower, upper),
        method="bvls",
        tol=BOUNDED_FIT_SOLVER_TOLERANCE,
    )
    return float(np.linalg.norm(fit.fun))
