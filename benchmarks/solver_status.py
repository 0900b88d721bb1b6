"""Each solver's own status, read after a benchmark run and normalised (``judging.Status``).

qpsolvers reduces every solver's answer to ``Solution.found``; the verdict of
the solver benchmark needs more (a solver that stops at its iteration limit has
not detected an infeasible problem). Most solvers leave their status in
``Solution.extras``; for the others it is recorded at the source:

* qpsolvers' ``daqp`` keeps DAQP's exit flag to itself, and ``highs`` HiGHS'
  model status: their modules' ``daqp`` / ``highspy`` are replaced, for the
  benchmark's process only, by thin wrappers that note the status (one extra
  Python call inside the timing);
* quadprog reports an infeasible problem only by raising "constraints are
  inconsistent, no solution", which qpsolvers turns into found = False without
  a word: its ``solve_qp`` is wrapped the same way to note the message; other
  solvers' warnings (which often carry their status) are recorded;
* boomplan's persistent backends (``raw_solve``) return (found, x): their
  ``_run`` is wrapped on the benchmark's own instance to note the status.
"""

from __future__ import annotations

import contextlib
import importlib
import types
import warnings
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np
from judging import Status, status_from_text

#: DAQP's exit flags (daqp's include/constants.h).
DAQP_FLAGS = {
    1: "solved",
    2: "solved (soft optimal)",
    -1: "infeasible",
    -2: "cycling",
    -3: "unbounded",
    -4: "iteration limit",
    -5: "nonconvex",
    -6: "overdetermined initial active set",
}

#: The status noted by a wrapped solver during the current run.
_noted: dict[str, object] = {}


def _patch_qpsolvers_daqp() -> None:
    module = importlib.import_module("qpsolvers.solvers.daqp_")
    if isinstance(module.daqp, types.SimpleNamespace):
        return
    daqp = module.daqp

    def solve(*args: Any, **kwargs: Any) -> Any:
        answer = daqp.solve(*args, **kwargs)
        _noted["status"] = DAQP_FLAGS.get(answer[2], f"exit flag {answer[2]}")
        return answer

    module.daqp = types.SimpleNamespace(solve=solve)


def _patch_qpsolvers_highs() -> None:
    module = importlib.import_module("qpsolvers.solvers.highs_")
    if getattr(module.highspy, "_noting", False):
        return
    highspy = module.highspy

    class Highs(highspy.Highs):  # type: ignore[misc, name-defined]
        def getModelStatus(self) -> Any:  # noqa: N802 (HiGHS' name)
            status = super().getModelStatus()
            _noted["status"] = self.modelStatusToString(status)
            return status

    proxy = types.ModuleType("highspy_noting")
    proxy.__dict__.update({k: getattr(highspy, k) for k in dir(highspy) if not k.startswith("__")})
    proxy.Highs = Highs  # type: ignore[attr-defined]
    proxy._noting = True  # type: ignore[attr-defined]
    module.highspy = proxy


def _patch_qpsolvers_quadprog() -> None:
    module = importlib.import_module("qpsolvers.solvers.quadprog_")
    if getattr(module.solve_qp, "_noting", False):
        return
    solve_qp = module.solve_qp

    def noting(*args: Any, **kwargs: Any) -> Any:
        try:
            return solve_qp(*args, **kwargs)
        except ValueError as error:
            _noted["status"] = str(error)
            raise

    noting._noting = True  # type: ignore[attr-defined]
    module.solve_qp = noting


def _wrap_backend(name: str, backend: Any) -> None:
    """Note the status of ``backend``'s bare solve (mirrors each backend's ``_run``)."""
    if name == "daqp-native":

        def run() -> tuple[bool, np.ndarray | None]:
            x, _, flag, _ = backend._model.solve()
            _noted["status"] = DAQP_FLAGS.get(flag, f"exit flag {flag}")
            return flag > 0, np.array(x)

    elif name == "osqp-persistent":

        def run() -> tuple[bool, np.ndarray | None]:
            result = backend._solver.solve(raise_error=False)
            _noted["status"] = result.info.status
            found = result.info.status_val == backend._osqp.SolverStatus.OSQP_SOLVED
            return found, np.array(result.x)

    else:
        original = backend._run

        def run() -> tuple[bool, np.ndarray | None]:
            answer = original()
            with contextlib.suppress(AttributeError):  # proxqp-persistent
                _noted["status"] = backend._qp.results.info.status
            return answer

    backend._run = run


def _extras_status(solver: str, solution: Any) -> object:
    """The status a qpsolvers backend left in ``solution.extras`` (None if none)."""
    extras = getattr(solution, "extras", None) or {}
    if solver in ("osqp", "proxqp", "qpalm", "piqp") and "info" in extras:
        return getattr(extras["info"], "status", None)
    if solver == "ecos":
        return extras.get("infostring")
    return extras.get("status") if isinstance(extras, dict) else None


class StatusReader:
    """Reads one solver's status around each run (``with reader.reading() as read``)."""

    def __init__(self, solver: str, backend: Any = None) -> None:
        self.solver = solver
        if backend is not None:
            _wrap_backend(solver, backend)
        elif solver == "daqp":
            _patch_qpsolvers_daqp()
        elif solver == "highs":
            _patch_qpsolvers_highs()
        elif solver == "quadprog":
            _patch_qpsolvers_quadprog()

    @contextlib.contextmanager
    def reading(self) -> Iterator[Callable[[bool, object], Status]]:
        """Yields read(found, solution or exception) → the run's normalised status."""
        _noted.clear()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")

            def read(found: bool, solution: object) -> Status:
                if found:
                    return Status.SOLVED
                parts = [_noted.get("status"), *(str(w.message) for w in caught)]
                if isinstance(solution, Exception):
                    parts.append(f"{type(solution).__name__}: {solution}")
                elif solution is not None:
                    parts.append(_extras_status(self.solver, solution))
                return status_from_text(False, " | ".join(str(p) for p in parts if p is not None))

            yield read
