"""The test set of real step problems: the QPs that WNI-QP and AWNI-QP pose along cases 1–6.

Each problem is stored as the data of a ``qpsolvers.Problem`` (P, q, A, b, lb, ub;
no G, h), stacked over problems in one ``.npz``, with what the benchmark needs
beside it: the plan (sequence) it came from, in order, so that a warm-started
solver can be run along it; the sub-trajectory k and the working-set attempt
it belongs to; the status boomplan gave it; and an independent reference
solution (see :func:`reference_solution`). ``record_problems.py`` writes it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import qpsolvers

from boomplan.solvers.qp import bounded_fit_residual
from boomplan.step.problem import StepProblem

#: The committed test set.
DEFAULT_PATH = Path(__file__).resolve().parent / "data" / "step_problems.npz"

#: Bounded least-squares misfit (m) above which a step problem is infeasible (as boomplan's).
INFEASIBLE_MISFIT = 1e-9

#: Distance (rad) within which a joint counts as on a bound when checking a reference.
ON_BOUND = 1e-10


@dataclass(frozen=True)
class RecordedProblem:
    """One step problem of the test set.

    Attributes:
        index: Position in the test set.
        sequence: The plan it was posed in (index into the file's ``plans``).
        plan: That plan's label, e.g. ``"case 3 AWNI-QP"``.
        k: Sub-trajectory index in that plan (1…N).
        attempt: 0 for the working set the plan started k with, ≥ 1 for the
            alternatives AWNI tries when no step reaches the target.
        status: Boomplan's status for it when recorded ("solved", "infeasible", …).
        step: The step problem.
        reference: The reference solution, rad, or None when infeasible.
        active_bounds: Free joints (lb < ub) on a bound at the reference.
    """

    index: int
    sequence: int
    plan: str
    k: int
    attempt: int
    status: str
    step: StepProblem
    reference: np.ndarray | None
    active_bounds: int

    @property
    def feasible(self) -> bool:
        return self.reference is not None

    @property
    def problem(self) -> qpsolvers.Problem:
        """The ``qpsolvers.Problem``: min ½xᵀPx s.t. Ax = b, lb ≤ x ≤ ub (P = W)."""
        return _as_problem(self.step)


def _as_problem(s: StepProblem) -> qpsolvers.Problem:
    return qpsolvers.Problem(
        s.weight_matrix, np.zeros(s.n), None, None, s.jacobian, s.error, s.lower, s.upper
    )


def save(path: Path, records: list[dict], plans: list[str], notes: str) -> None:
    """Write the test set (``records`` as made by ``record_problems.py``)."""
    steps = [r["step"] for r in records]
    n = max(s.n for s in steps)
    if any(s.n != n for s in steps):
        raise ValueError("all problems of a test set must have the same size")
    nan = np.full(n, np.nan)
    np.savez_compressed(
        path,
        P=np.array([s.weight_matrix for s in steps]),
        q=np.zeros((len(steps), n)),
        A=np.array([s.jacobian for s in steps]),
        b=np.array([s.error for s in steps]),
        lb=np.array([s.lower for s in steps]),
        ub=np.array([s.upper for s in steps]),
        x_ref=np.array([nan if r["reference"] is None else r["reference"] for r in records]),
        active_bounds=np.array([r["active_bounds"] for r in records]),
        sequence=np.array([r["sequence"] for r in records]),
        k=np.array([r["k"] for r in records]),
        attempt=np.array([r["attempt"] for r in records]),
        status=np.array([r["status"] for r in records]),
        plans=np.array(plans),
        notes=np.array(notes),
    )


def load(path: Path = DEFAULT_PATH) -> list[RecordedProblem]:
    """Read a test set written by :func:`save`."""
    with np.load(path) as archive:
        data = {key: archive[key] for key in archive.files}  # each access decompresses
        plans = [str(p) for p in data["plans"]]
        records = []
        for i in range(len(data["b"])):
            P = data["P"][i]
            diagonal = not np.any(P - np.diag(np.diag(P)))
            step = StepProblem(
                data["A"][i],
                data["b"][i],
                np.diag(P).copy() if diagonal else P,
                data["lb"][i],
                data["ub"][i],
            )
            x_ref = data["x_ref"][i]
            records.append(
                RecordedProblem(
                    index=i,
                    sequence=int(data["sequence"][i]),
                    plan=plans[int(data["sequence"][i])],
                    k=int(data["k"][i]),
                    attempt=int(data["attempt"][i]),
                    status=str(data["status"][i]),
                    step=step,
                    reference=None if np.isnan(x_ref).any() else x_ref,
                    active_bounds=int(data["active_bounds"][i]),
                )
            )
    return records


def reference_solution(step: StepProblem) -> np.ndarray | None:
    """The optimum of a step problem, verified by its optimality conditions (None: infeasible).

    Infeasibility is decided as boomplan decides it: the bound-respecting
    least-squares fit of JΔθ = e misses e by more than 1e-9 m. Otherwise the
    active set of a cold DAQP solve at tolerances of 1e-12 is taken, the
    equality-constrained problem on the remaining joints is solved from its
    KKT system, and the result is
    accepted only if it satisfies every optimality condition: the bounds,
    J x = e, and bound multipliers of the right sign.

    Raises:
        ValueError: the problem is feasible but DAQP's active set does not
            give a verified optimum.
    """
    if bounded_fit_residual(step) > INFEASIBLE_MISFIT:
        return None
    # DAQP's default primal_tol (1e-6) accepts bound violations the planner refuses.
    solution = qpsolvers.solve_problem(
        _as_problem(step), solver="daqp", primal_tol=1e-12, dual_tol=1e-12
    )
    if not solution.found:
        raise ValueError("DAQP finds no solution to a feasible problem")
    candidate = solution.x
    W, J, e, lower, upper = step.weight_matrix, step.jacobian, step.error, step.lower, step.upper
    at_lower = step.fixed | (np.abs(candidate - lower) <= ON_BOUND)
    at_upper = ~at_lower & (np.abs(candidate - upper) <= ON_BOUND)
    held = at_lower | at_upper
    x = np.where(at_lower, lower, np.where(at_upper, upper, 0.0))
    free = ~held
    nf = int(free.sum())
    kkt = np.block([[W[np.ix_(free, free)], J[:, free].T], [J[:, free], np.zeros((3, 3))]])
    rhs = np.concatenate([-W[np.ix_(free, held)] @ x[held], e - J[:, held] @ x[held]])
    solution = np.linalg.solve(kkt, rhs)
    x[free] = solution[:nf]
    multipliers = solution[nf:]
    # Stationarity: W x + Jᵀy must push against every held bound (≥ 0 at lower, ≤ 0 at upper).
    gradient = W @ x + J.T @ multipliers
    scale = 1e-9 * max(float(np.abs(W @ x).max()), 1e-300)
    movable = ~step.fixed
    problems = []
    if np.any(x < lower - 1e-12) or np.any(x > upper + 1e-12):
        problems.append("leaves its bounds")
    if np.linalg.norm(J @ x - e) > 1e-12:
        problems.append("misses J x = e")
    if np.any(gradient[at_lower & movable] < -scale) or np.any(gradient[at_upper] > scale):
        problems.append("has a bound multiplier of the wrong sign")
    if np.any(np.abs(gradient[free]) > scale):
        problems.append("is not stationary")
    if problems:
        raise ValueError("the candidate's active set gives no optimum: it " + ", ".join(problems))
    return x


def count_active_bounds(step: StepProblem, x: np.ndarray | None) -> int:
    """Free joints (lb < ub) sitting on a bound in ``x`` (0 when infeasible)."""
    if x is None:
        return 0
    on = (np.abs(x - step.lower) <= ON_BOUND) | (np.abs(x - step.upper) <= ON_BOUND)
    return int(np.count_nonzero(on & ~step.fixed))
