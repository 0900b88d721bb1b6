"""Persistent QP backends: one solver kept alive over the Newton steps, warm-started.

Every step problem of a plan has the same shape, n variables (the joints),
3 equalities (J Δθ = e) and n box bounds, and consecutive problems differ only
a little. Obstacle rows G Δθ ≤ h (:mod:`boomplan.obstacles.clearance`) add m
general constraint rows; m changes when a section–obstacle pair enters or
leaves the activation band, and a change of m sets the backend up again (cold):
it happens a few times per path, not per step. So does a linear cost term c
(:attr:`boomplan.step.problem.StepProblem.linear`) appearing or going away.

The one-shot path (:class:`boomplan.solvers.qp.QPStepSolver`) builds a
``qpsolvers.Problem`` and sets a solver up from scratch at every Newton
iteration; the backends here set the solver up once and afterwards only update
its data, starting each solve from the previous answer:

* ``"daqp-native"``: DAQP's ``daqp.Model`` called directly (dual active set;
  the working set of the previous solve is the warm start).
* ``"proxqp-persistent"``: ProxQP's dense solver with native box constraints,
  warm-started with the previous primal and dual result.
* ``"osqp-persistent"``: OSQP with a sparsity pattern fixed at set-up (see
  :class:`OSQPBackend`), warm-started by OSQP itself.

They are step solvers like any other (``formulation = "qp"``, ``name``,
``solve(problem)``), selectable by name through
:func:`boomplan.solvers.registry.make_step_solver`, and every answer goes through
:func:`boomplan.solvers.qp.checked_qp_solve`: the singular-Jacobian test before the solve,
boomplan's own infeasibility test when the backend finds nothing, and the
residual checks of :func:`boomplan.step.problem.check_solution` when it finds a step.
After a failed solve the workspace is dropped, so that a bad answer never
warm-starts the next problem.
"""

from __future__ import annotations

import threading
from collections.abc import Mapping
from ctypes import c_int
from dataclasses import replace
from typing import Any, ClassVar

import numpy as np

from boomplan.errors import InvalidInputError, SolverInUseError, SolverUnavailableError
from boomplan.solvers.known_settings import check_solver_settings
from boomplan.solvers.qp import checked_qp_solve
from boomplan.step.problem import (
    BOUND_TOLERANCE,
    MAX_CONDITION,
    StepProblem,
    StepSolution,
    StepStatus,
)
from boomplan.tolerances import PROXQP_MULTIPLIER_SCALE
from boomplan.validation import boolean

__all__ = [
    "BACKENDS",
    "DAQPBackend",
    "OSQPBackend",
    "PersistentBackend",
    "ProxQPDenseBackend",
    "make_backend",
]

#: DAQP's constraint type of an equality row (``sense`` array); 0 is a two-sided bound.
_DAQP_EQUALITY = 5

#: DAQP's infinity (DAQP_INF): a bound at ±this is absent.
_DAQP_INFINITY = 1e30

#: ProxQP's lower bound of a one-sided inequality row (its docs: below −1e20 is −∞).
_PROXQP_INFINITY = 1e20


class _ProblemRefusedError(Exception):
    """A backend's set-up or update refused the problem data (no solve was run)."""


class PersistentBackend:
    """A QP solver that keeps its workspace between step problems (base class).

    Args:
        settings: Backend settings overriding boomplan's (see each backend).
        warm_start: Start each solve from the previous one (default). With
            False the workspace is still reused, but no working set, iterate
            or multiplier is carried from one solve to the next.
        max_condition: Condition number of the free joints' Jacobian above
            which the step is refused as singular before the solver is called.
    """

    formulation = "qp"
    #: Backend name, as given to :func:`boomplan.solvers.registry.make_step_solver`.
    name = ""
    #: The Python package the backend needs (for the install hint).
    package = ""
    #: boomplan's settings for the backend, overridden by the ``settings`` argument.
    default_settings: ClassVar[dict[str, Any]] = {}
    #: :meth:`solve` ends in :func:`checked_qp_solve`: the Newton loop need not check again.
    checks_own_answers = True

    def __init__(
        self,
        settings: Mapping[str, Any] | None = None,
        warm_start: bool = True,
        max_condition: float = MAX_CONDITION,
    ) -> None:
        check_solver_settings(self.name, settings)  # a misspelt key, by name
        self.settings = {**self.default_settings, **(settings or {})}
        self.warm_start = boolean("warm_start", warm_start)
        self.max_condition = max_condition
        self._shape: tuple[int, ...] | None = None
        self._warm = False
        #: Warm-started solves that failed and were repeated cold.
        self.cold_retries = 0
        # Held by the solve (or the plan start) in progress: the native workspace
        # must never have two users at once (OSQP segfaulted, DAQP aborted in glibc).
        self._in_use = threading.RLock()

    def _claim(self) -> None:
        """Take the workspace, or raise at once if another thread holds it (never wait)."""
        if not self._in_use.acquire(blocking=False):
            raise SolverInUseError(
                f"solver {self.name} is in use by another plan; "
                "give each thread its own step solver"
            )

    def solve(self, problem: StepProblem) -> StepSolution:
        """Solve ``problem`` and check the answer (:func:`boomplan.solvers.qp.checked_qp_solve`).

        A warm-started solve that fails (no answer, or one that fails the
        checks) is repeated once from a fresh workspace, so that a warm start
        never makes the backend less reliable than a cold one; ``cold_retries``
        counts those repeats.

        Raises:
            SolverInUseError: another thread is inside this solver (a solver is
                not shared between concurrent plans; plan() by name makes its own).
        """
        self._claim()
        try:
            return self._solve(problem)
        finally:
            self._in_use.release()

    def begin_plan(self) -> None:
        """Start a new plan cold: nothing of the previous plan warm-starts this one.

        :func:`boomplan.plan` calls it, so that a solver reused from plan to plan
        gives each plan what a fresh solver gives (a warm ProxQP workspace carried
        over from the previous plan changed its steps).

        Raises:
            SolverInUseError: another thread is inside this solver.
        """
        self._claim()
        try:
            self.reset()
        finally:
            self._in_use.release()

    def _solve(self, problem: StepProblem) -> StepSolution:
        solution = checked_qp_solve(
            problem,
            self.name,
            self._trusted_solve,
            self.max_condition,
            multipliers=self.multipliers,
        )
        if solution.ok:
            return solution
        warm = self._warm
        self.reset()
        if warm and solution.status is StepStatus.SOLVER_FAILED:
            self.cold_retries += 1
            retry = checked_qp_solve(
                problem, self.name, self._trusted_solve, self.max_condition,
                multipliers=self.multipliers,
            )  # fmt: skip
            if not retry.ok:
                self.reset()
            return replace(retry, solve_time=retry.solve_time + solution.solve_time)
        return solution

    def raw_solve(self, problem: StepProblem) -> tuple[bool, np.ndarray | None]:
        """The bare solve, unchecked: (the solver says found, its x). For benchmarks."""
        shape: tuple[int, ...] = (problem.n, problem.weights.ndim == 2, problem.n_inequalities)
        if problem.linear is not None:  # a linear term (awni-smooth) is set up with its data
            shape = (*shape, 1)
        try:
            if shape != self._shape:
                self._setup(problem)
                self._shape = shape
                self._warm = False
            else:
                self._update(problem)
                self._warm = self.warm_start
        except _ProblemRefusedError:
            # The solver refuses the data (e.g. DAQP: bounds and equalities linearly
            # dependent): no answer; the caller decides between infeasible and failed.
            self.reset()
            return False, None
        return self._run()

    def reset(self) -> None:
        """Drop the workspace: the next solve sets the solver up again, cold."""
        self._shape = None
        self._warm = False

    def _trusted_solve(self, problem: StepProblem) -> tuple[bool, np.ndarray | None]:
        found, x = self.raw_solve(problem)
        return found and (x is None or self._consistent(x)), x

    def _consistent(self, x: np.ndarray) -> bool:
        """Whatever the backend can tell beyond the residual checks (default: nothing)."""
        return True

    def multipliers(self) -> np.ndarray | None:
        """λ of J Δθ = e from the last solve, with W Δθ + Jᵀλ = 0 on the free joints
        (None: the backend does not give them). Only a hint: the check tries them
        first and, when they do not show the step stationary, decides without them."""
        return None

    # Subclasses: set up for the problem's shape, update the data, run the solver.
    def _setup(self, problem: StepProblem) -> None:
        raise NotImplementedError

    def _update(self, problem: StepProblem) -> None:
        raise NotImplementedError

    def _run(self) -> tuple[bool, np.ndarray | None]:
        raise NotImplementedError

    def __repr__(self) -> str:
        mode = "warm" if self.warm_start else "cold"
        return f"{type(self).__name__}({self.name!r}, {mode}, settings={self.settings})"


class DAQPBackend(PersistentBackend):
    """DAQP through its own ``daqp.Model`` (setup once, update, solve).

    The constraints are DAQP's: the first n rows of ``blower ≤ (x; A x) ≤ bupper``
    are the box bounds on Δθ (``lb = ub`` holds a joint), the next 3 the
    equalities J Δθ = e, then any inequality rows G Δθ ≤ h (lower bound −∞).
    Settings are DAQP's (``primal_tol``, ``iter_limit``...); boomplan's defaults
    tighten ``primal_tol`` to 1e-10 rad, below the planner's bound tolerance
    (DAQP's 1e-6 let a bound be violated by 4.4e-7 rad, see
    :class:`boomplan.solvers.qp.QPStepSolver`).
    """

    name = "daqp-native"
    package = "daqp"
    default_settings: ClassVar[dict[str, Any]] = {"primal_tol": 1e-10}

    def __init__(self, *args: Any, kernel: bool = True, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        import daqp

        self._daqp = daqp
        self._model: Any = None
        self._lam: Any = None
        #: Run whole Newton loops in the compiled kernel where it applies
        #: (:mod:`boomplan.planning.kernel`); False: always the Python path.
        self.kernel = boolean("kernel", kernel)
        self._kernel: tuple[Any, Any] | None = None  # (boom, its kernel workspace)

    def newton_kernel(self, boom: Any) -> Any:
        """This solver's kernel workspace for ``boom``, or None where the kernel does not apply.

        It applies to this class itself (not a subclass) with boomplan's settings and
        warm start (the kernel's DAQP is set up as this backend's), when the kernel is
        built and not turned off.
        """
        if self._kernel is not None and self._kernel[0] is boom:
            return self._kernel[1]  # made for this plan (begin_plan drops it)
        from boomplan.planning.kernel import kernel_available, new_kernel

        # A subclass may solve otherwise (e.g. a test's injected fault): the kernel is
        # this class's solve only.
        if type(self) is not DAQPBackend or not (self.kernel and self.warm_start):
            return None
        if not kernel_available():
            return None
        if self.settings != self.default_settings:
            return None
        self._kernel = (boom, new_kernel(boom))
        return self._kernel[1]

    def begin_plan(self) -> None:
        """Start a new plan cold, the kernel's DAQP workspace too."""
        super().begin_plan()
        self._kernel = None

    def _data(self, problem: StepProblem) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """H, bupper, blower, written into buffers kept from set-up (fewer allocations)."""
        n = problem.n
        H, upper, lower = self._H, self._upper, self._lower
        if problem.weights.ndim == 1:
            H.flat[:: n + 1] = problem.weights  # off-diagonal entries stay 0
        else:
            H = problem.weights
        upper[:n] = problem.upper
        upper[n : n + 3] = problem.error
        lower[:n] = problem.lower
        lower[n : n + 3] = problem.error
        if problem.n_inequalities:
            upper[n + 3 :] = problem.inequality_bound
            lower[n + 3 :] = -_DAQP_INFINITY
        return H, upper, lower

    @staticmethod
    def _rows(problem: StepProblem) -> np.ndarray:
        """The general constraint rows: J, then G."""
        if not problem.n_inequalities:
            return problem.jacobian
        assert problem.inequality_matrix is not None
        return np.vstack((problem.jacobian, problem.inequality_matrix))

    def _setup(self, problem: StepProblem) -> None:
        n, size = problem.n, problem.n + 3 + problem.n_inequalities
        self._H, self._upper, self._lower = np.zeros((n, n)), np.empty(size), np.empty(size)
        H, upper, lower = self._data(problem)
        self._sense = np.zeros(size, dtype=c_int)
        self._sense[n : n + 3] = _DAQP_EQUALITY
        self._model = self._daqp.Model()
        rows = self._rows(problem)
        f = np.zeros(n) if problem.linear is None else problem.linear
        flag = self._model.setup(H, f, rows, upper, lower, self._sense)[0]
        if flag < 0:
            raise _ProblemRefusedError(f"daqp setup failed (exit flag {flag})")
        if self.settings:
            self._model.settings = self.settings

    def _update(self, problem: StepProblem) -> None:
        H, upper, lower = self._data(problem)
        # Without ``sense`` DAQP keeps the previous working set: that is the warm start.
        sense = None if self.warm_start else self._sense
        rows = self._rows(problem)
        flag = self._model.update(
            H=H, f=problem.linear, A=rows, bupper=upper, blower=lower, sense=sense
        )
        if flag < 0:
            raise _ProblemRefusedError(f"daqp update failed (exit flag {flag})")

    def _run(self) -> tuple[bool, np.ndarray | None]:
        x, _, flag, info = self._model.solve()
        self._lam = info.get("lam")
        return flag > 0, np.array(x)  # a copy: the model reuses its buffers

    def multipliers(self) -> np.ndarray | None:
        """DAQP's multipliers of the 3 equality rows (H x + f + Aᵀλ = 0 in its convention)."""
        lam, shape = self._lam, self._shape
        if lam is None or shape is None or len(lam) != shape[0] + 3 + shape[2]:
            return None
        n = shape[0]
        return np.array(lam[n : n + 3])

    def reset(self) -> None:
        super().reset()
        self._model = None
        self._lam = None


class ProxQPDenseBackend(PersistentBackend):
    """ProxQP's dense solver, box constraints native: ``QP(n, 3, 0, box_constraints=True)``.

    Settings are attributes of ``proxqp.Settings``; boomplan's defaults tighten
    ``eps_abs`` to 1e-10 because ProxQP's 1e-5 leaves micrometre residuals. The
    warm-start mode is set before ``init()``: setting it between ``init()`` and
    the first ``solve()`` crashed proxsuite 0.8.0.
    """

    name = "proxqp-persistent"
    package = "proxsuite"
    default_settings: ClassVar[dict[str, Any]] = {"eps_abs": 1e-10, "eps_rel": 0.0}

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        from proxsuite import proxqp

        self._proxqp = proxqp
        self._qp: Any = None
        known = {k for k in dir(proxqp.Settings) if not k.startswith("_")}
        unknown = sorted(set(self.settings) - known)
        if unknown:
            raise InvalidInputError(f"unknown ProxQP settings {unknown}")

    def _setup(self, problem: StepProblem) -> None:
        proxqp = self._proxqp
        m = problem.n_inequalities
        qp = proxqp.dense.QP(problem.n, 3, m, True)
        qp.settings.verbose = False
        for key, value in self.settings.items():
            setattr(qp.settings, key, value)
        qp.settings.initial_guess = (
            proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
            if self.warm_start
            else proxqp.InitialGuess.EQUALITY_CONSTRAINED_INITIAL_GUESS
        )
        C, low, up = self._rows(problem)
        qp.init(
            problem.weight_matrix,
            np.zeros(problem.n) if problem.linear is None else problem.linear,
            problem.jacobian,
            problem.error,
            C,
            low,
            up,
            problem.lower,
            problem.upper,
        )
        self._qp = qp
        self._bounds = (problem.lower, problem.upper)

    def _update(self, problem: StepProblem) -> None:
        C, low, up = self._rows(problem)
        self._qp.update(
            H=problem.weight_matrix,
            g=problem.linear,
            A=problem.jacobian,
            b=problem.error,
            C=C,
            l=low,
            u=up,
            l_box=problem.lower,
            u_box=problem.upper,
        )
        self._bounds = (problem.lower, problem.upper)

    @staticmethod
    def _rows(problem: StepProblem) -> tuple[Any, Any, Any]:
        """C, l, u of ProxQP's l ≤ C Δθ ≤ u: the rows G Δθ ≤ h, or None without rows."""
        if not problem.n_inequalities:
            return None, None, None
        h = problem.inequality_bound
        assert h is not None
        return problem.inequality_matrix, np.full(h.size, -_PROXQP_INFINITY), h

    def _run(self) -> tuple[bool, np.ndarray | None]:
        self._qp.solve()
        results = self._qp.results
        found = results.info.status == self._proxqp.QPSolverOutput.PROXQP_SOLVED
        return found, np.array(results.x)  # a copy: results.x is a view into the workspace

    def _consistent(self, x: np.ndarray) -> bool:
        """The box multipliers agree with the bounds the step sits on.

        Warm-started, ProxQP was seen to report "solved" with a multiplier of
        the wrong sign: z_i > 0 (upper bound active) on a joint that sits on
        its lower bound. Its residuals then pass, but the step is not the
        optimum (3.7 % above the optimal cost on a step of case 3). Such an
        answer is refused, and :meth:`solve` repeats the problem cold.
        """
        z = self._qp.results.z[-x.size :]  # the box multipliers follow those of the rows
        lower, upper = self._bounds
        scale = PROXQP_MULTIPLIER_SCALE * max(float(np.abs(z).max()), 1e-300)
        wrong = ((z > scale) & (x < upper - BOUND_TOLERANCE)) | (
            (z < -scale) & (x > lower + BOUND_TOLERANCE)
        )
        return not wrong.any()

    def reset(self) -> None:
        super().reset()
        self._qp = None


class OSQPBackend(PersistentBackend):
    """OSQP set up once, with a sparsity pattern that never changes.

    OSQP's ``update(Px=..., Ax=...)`` replaces the values of the nonzeros fixed
    at ``setup``; a pattern built by ``scipy.sparse.csc_matrix(dense)`` would drop
    entries that happen to be zero at set-up (a Jacobian entry of the slew in a
    straight pose, a zero weight coupling) and later updates would then be
    silently wrong, and OSQP only prints an error for a wrong-length update and
    keeps the old matrix. So the pattern is dense by construction: the full
    upper triangle of P = W, and for A = [J; G; I] every entry of J and of the
    obstacle rows G plus the identity, with zeros stored explicitly; every update
    is checked for length. A change in the number of rows of G sets OSQP up again.

    Settings are OSQP's; boomplan's defaults tighten eps_abs and eps_rel to 1e-10
    with polishing, because OSQP's 1e-3 is a millimetre here (``verbose`` is
    always off).
    """

    name = "osqp-persistent"
    package = "osqp"
    default_settings: ClassVar[dict[str, Any]] = {
        "eps_abs": 1e-10,
        "eps_rel": 1e-10,
        "polishing": True,
        "max_iter": 20000,
    }

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        import osqp

        self._osqp = osqp
        self._solver: Any = None
        self.settings = {**self.settings, "verbose": False}

    def _pattern(self, n: int, m: int = 0) -> None:
        rows, cols = np.triu_indices(n)
        order = np.lexsort((rows, cols))  # CSC: column by column, rows ascending
        self._P_rows, self._P_cols = rows[order], cols[order]
        self._P_diagonal = np.flatnonzero(self._P_rows == self._P_cols)
        # Column j of A = [J; G; I]: rows 0, 1, 2 (J), 3 … 2 + m (G), 3 + m + j (Δθ_j's bound).
        dense_rows = np.tile(np.arange(3 + m), (n, 1))
        self._A_indices = np.column_stack([dense_rows, 3 + m + np.arange(n)]).ravel()
        self._A_indptr = (4 + m) * np.arange(n + 1)
        self._P_indptr = np.concatenate([[0], np.cumsum(np.arange(1, n + 1))])

    def _values(self, problem: StepProblem) -> tuple[np.ndarray, np.ndarray]:
        if problem.weights.ndim == 1:
            P_values = np.zeros(self._P_rows.size)
            P_values[self._P_diagonal] = problem.weights
        else:
            P_values = problem.weights[self._P_rows, self._P_cols]
        blocks = [problem.jacobian, np.ones((1, problem.n))]
        if problem.inequality_matrix is not None and problem.n_inequalities:
            blocks.insert(1, problem.inequality_matrix)
        A_values = np.vstack(blocks).T.ravel()
        return P_values, A_values

    def _bounds(self, problem: StepProblem) -> tuple[np.ndarray, np.ndarray]:
        m = problem.n_inequalities
        h: np.ndarray = (
            problem.inequality_bound if problem.inequality_bound is not None else np.empty(0)
        )
        lower = np.concatenate((problem.error, np.full(m, -np.inf), problem.lower))
        upper = np.concatenate((problem.error, h, problem.upper))
        return lower, upper

    def _setup(self, problem: StepProblem) -> None:
        import scipy.sparse as sparse  # with OSQP, not with boomplan (a warnings filter)

        n, m = problem.n, problem.n_inequalities
        self._pattern(n, m)
        P_values, A_values = self._values(problem)
        P = sparse.csc_matrix((P_values, self._P_rows, self._P_indptr), shape=(n, n))
        A = sparse.csc_matrix((A_values, self._A_indices, self._A_indptr), shape=(n + 3 + m, n))
        lower, upper = self._bounds(problem)
        solver = self._osqp.OSQP()
        settings = dict(self.settings)
        settings["warm_starting"] = self.warm_start
        q = np.zeros(n) if problem.linear is None else problem.linear
        solver.setup(P, q, A, lower, upper, **settings)
        self._solver = solver
        self._n = n
        self._sizes = (P_values.size, A_values.size)

    def _update(self, problem: StepProblem) -> None:
        if problem.n != self._n:
            raise RuntimeError(f"OSQP pattern of {self._n} variables, problem of {problem.n}")
        P_values, A_values = self._values(problem)
        if (P_values.size, A_values.size) != self._sizes:  # OSQP would keep the old data
            raise RuntimeError(
                f"OSQP update of {P_values.size}/{A_values.size} values for a pattern of "
                f"{self._sizes[0]}/{self._sizes[1]}"
            )
        lower, upper = self._bounds(problem)
        if problem.linear is None:
            self._solver.update(Px=P_values, Ax=A_values, l=lower, u=upper)
        else:
            self._solver.update(q=problem.linear, Px=P_values, Ax=A_values, l=lower, u=upper)

    def _run(self) -> tuple[bool, np.ndarray | None]:
        result = self._solver.solve(raise_error=False)
        found = result.info.status_val == self._osqp.SolverStatus.OSQP_SOLVED
        return found, np.array(result.x)

    def reset(self) -> None:
        super().reset()
        self._solver = None


#: The persistent backends by name.
BACKENDS: dict[str, type[PersistentBackend]] = {
    backend.name: backend for backend in (DAQPBackend, ProxQPDenseBackend, OSQPBackend)
}


def make_backend(
    name: str,
    settings: Mapping[str, Any] | None = None,
    warm_start: bool = True,
    max_condition: float = MAX_CONDITION,
) -> PersistentBackend:
    """The persistent backend called ``name`` (a key of :data:`BACKENDS`).

    Raises:
        SolverUnavailableError: unknown name, or the backend's package is not
            installed (the message gives the pip command).
    """
    backend = BACKENDS.get(name)
    if backend is None:
        raise SolverUnavailableError(
            f"unknown persistent QP backend {name!r}; choose one of {', '.join(BACKENDS)}"
        )
    try:
        return backend(settings, warm_start=warm_start, max_condition=max_condition)
    except ImportError as error:
        raise SolverUnavailableError(
            f"QP backend {name!r} needs the {backend.package} package: "
            f"pip install {backend.package} ({error})"
        ) from None
