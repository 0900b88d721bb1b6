"""What a plan returns: the joint trajectory, and why the boom moved as it did."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from boomplan.paths import TipPath
from boomplan.step.problem import StepStatus

if TYPE_CHECKING:
    from boomplan.model.boom import BoomModel

__all__ = ["Event", "EventKind", "PlanResult", "PlanStatus", "StepColumns", "SubTrajectory"]


class PlanStatus(StrEnum):
    """Overall outcome of a plan."""

    #: Every sub-trajectory target was reached within the tolerance.
    COMPLETED = "completed"
    #: No step within the bounds (limits, directions, working joints) reaches
    #: the next target, and no other choice of working joints does either.
    INFEASIBLE = "infeasible"
    #: The boom is at (or too near) a singular pose, e.g. fully stretched.
    SINGULAR = "singular"
    #: Newton iterations did not reach the tolerance within the iteration cap.
    NOT_CONVERGED = "not_converged"
    #: The step solver failed and no fallback was configured (or it failed too).
    SOLVER_FAILED = "solver_failed"
    #: The path cannot be followed without a boom section coming closer to an
    #: obstacle than the clearance (the message names the section and the obstacle).
    BLOCKED = "blocked"
    #: Stopped by the plan's callback (it returned False) or by a KeyboardInterrupt.
    CANCELLED = "cancelled"
    #: A partial result handed to the plan's callback: planning goes on.
    IN_PROGRESS = "in_progress"


class EventKind(StrEnum):
    """Things that happen during planning, recorded in :class:`Event`."""

    SWITCH_ON = "switch_on"
    SWITCH_OFF = "switch_off"
    #: A working joint passed its threshold and decelerates (AWNI, §4.1).
    THRESHOLD = "threshold"
    DIRECTION_LOCK = "direction_lock"
    SATURATION = "saturation"
    #: The step reached only a fraction s of the tip error (SNS task scaling).
    TASK_SCALING = "task_scaling"
    INFEASIBLE_STEP = "infeasible_step"
    WORKING_SET_CHANGE = "working_set_change"
    SOLVER_FAILURE = "solver_failure"
    FALLBACK = "fallback"
    STOP = "stop"


@dataclass(frozen=True)
class Event:
    """Something that happened at a sub-trajectory.

    Attributes:
        step: Sub-trajectory index k (1…N); 0 means before the first one.
        kind: What happened.
        joint: The joint concerned, if any.
        detail: A readable explanation.
    """

    step: int
    kind: EventKind
    joint: str | None = None
    detail: str = ""

    def as_dict(self) -> dict[str, Any]:
        return {
            "step": self.step,
            "kind": str(self.kind),
            "joint": self.joint,
            "detail": self.detail,
        }


@dataclass(frozen=True)
class SubTrajectory:
    """Record of one reached sub-trajectory target.

    Attributes:
        index: k, 1…N.
        target: Target tip position, m.
        iterations: Newton iterations used.
        working: Names of the joints allowed to move.
        weights: Weights W used for this sub-trajectory (all joints, q order).
        residual: Final ‖P_goal − P‖, m.
        solver_status: Status of the Newton iterations (``solved``).
        solve_time: Total step-solver time over the iterations, s.
        events: Events recorded at this sub-trajectory.
    """

    index: int
    target: np.ndarray
    iterations: int
    working: tuple[str, ...]
    weights: np.ndarray
    residual: float
    solver_status: StepStatus
    solve_time: float
    events: tuple[Event, ...] = ()


@dataclass
class PlanResult:
    """A planned joint trajectory and its record.

    Attributes:
        boom: The boom that was planned.
        path: The requested tip path (all N targets, reached or not).
        method: Planner method key ("NI", "WNI", "AWNI", …).
        formulation: "closed-form" or "qp".
        solver: Step-solver backend name.
        q: Joint trajectory, rad, shape (M+1, nq): the start and each reached
            target; M = N when the plan completed.
        tip: Tip positions along ``q``, m, shape (M+1, 3).
        steps: One record per reached target.
        events: Every event, in order (also those of the failed target).
        status: Overall outcome.
        message: Readable explanation of ``status``.
        settings: The options the plan ran with.
        planning_time: Wall time of the whole plan, s.
    """

    boom: BoomModel
    path: TipPath
    method: str
    formulation: str
    solver: str
    q: np.ndarray
    tip: np.ndarray
    steps: list[SubTrajectory]
    events: list[Event]
    status: PlanStatus
    message: str
    settings: dict[str, Any] = field(default_factory=dict)
    planning_time: float = 0.0

    def __getstate__(self) -> dict[str, Any]:
        """Pickled with the sub-trajectory records as columns (arrays, not ~100 small
        objects of small arrays): a plan travels back from a worker (plan_many) in a
        fraction of the time."""
        state = dict(self.__dict__)
        if "steps" in state:
            state.pop(_COLUMNS, None)
            state[_COLUMNS] = step_columns(state.pop("steps"))
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        # The records stay columns until first read (__getattr__): the parent of a
        # batch unpickles every plan while its workers plan the next ones, on the same
        # cores, and most batch users read q, status and the metrics, not the records.
        self.__dict__.update(state)

    def __getattr__(self, name: str) -> Any:
        """``steps`` of a plan holding its records as columns (unpickled, or planned by the
        kernel's runs): equal records built from the columns once."""
        if name != "steps":
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        attributes = self.__dict__
        columns = attributes.get(_COLUMNS)
        if columns is None:
            if "steps" in attributes:  # another thread built them meanwhile
                return attributes["steps"]
            raise AttributeError(f"{type(self).__name__!r} object has no attribute 'steps'")
        steps = attributes.setdefault("steps", steps_from_columns(columns))
        attributes.pop(_COLUMNS, None)  # after "steps" is set: see the check above
        return steps

    @property
    def ok(self) -> bool:
        """True when the whole path was planned."""
        return self.status is PlanStatus.COMPLETED

    @property
    def n_targets(self) -> int:
        """Number of sub-trajectories requested, N."""
        return self.path.n_steps

    @property
    def completed_steps(self) -> int:
        """Number of sub-trajectories planned, M."""
        return len(self.q) - 1

    @property
    def stopped_at(self) -> int | None:
        """Index of the sub-trajectory that could not be planned, or None."""
        return None if self.ok else self.completed_steps + 1

    @property
    def distance(self) -> float:
        """Path distance covered, m."""
        return float(self.path.distance[self.completed_steps])

    @property
    def joint_names(self) -> tuple[str, ...]:
        return self.boom.joint_names

    @property
    def q_degrees(self) -> np.ndarray:
        """Joint trajectory in degrees (for reports)."""
        return np.degrees(self.q)

    @property
    def iterations(self) -> np.ndarray:
        """Newton iterations per reached sub-trajectory, shape (M,)."""
        column = self._column("iterations")
        if column is not None:
            return column.astype(int)
        return np.array([s.iterations for s in self.steps], dtype=int)

    @property
    def residuals(self) -> np.ndarray:
        """Final tip error per reached sub-trajectory, m, shape (M,)."""
        column = self._column("residual")
        if column is not None:
            return column.astype(float)
        return np.array([s.residual for s in self.steps])

    def _column(self, name: str) -> np.ndarray | None:
        """A field of the records, while they are still columns (else None: read steps)."""
        attributes = self.__dict__
        if "steps" in attributes:  # read, or assigned: the list is the records now
            return None
        columns = attributes.get(_COLUMNS)
        if columns is None:
            return None
        if not columns:  # no record
            return np.zeros(0)
        return getattr(StepColumns(*columns), name)

    def events_of(self, kind: EventKind | str) -> list[Event]:
        """Events of one kind."""
        return [e for e in self.events if e.kind == kind]

    def summary(self) -> dict[str, Any]:
        """A JSON-ready summary (without the trajectory arrays)."""
        return {
            "boom": self.boom.name,
            "method": self.method,
            "formulation": self.formulation,
            "solver": self.solver,
            "status": str(self.status),
            "message": self.message,
            "completed_steps": self.completed_steps,
            "n_targets": self.n_targets,
            "distance_m": self.distance,
            "path_length_m": self.path.length,
            "max_residual_m": float(self.residuals.max(initial=0.0)),
            "newton_iterations": int(self.iterations.sum()),
            "planning_time_s": self.planning_time,
            "joint_names": list(self.joint_names),
            "start_deg": self.q_degrees[0].tolist(),
            "end_deg": self.q_degrees[-1].tolist(),
            "events": [e.as_dict() for e in self.events],
            "settings": self.settings,
        }


class StepColumns(NamedTuple):
    """The fields of a plan's sub-trajectory records as columns, one row per record
    (:class:`SubTrajectory`'s fields, in order): how a plan travels (pickled) and how the
    planner keeps what its kernel runs planned. ``k`` is the records' ``index`` (a
    tuple's ``index`` is its method)."""

    k: np.ndarray
    target: np.ndarray
    iterations: np.ndarray
    working: list[tuple[str, ...]]
    weights: np.ndarray
    residual: np.ndarray
    solver_status: list[StepStatus]
    solve_time: np.ndarray
    events: list[tuple[Event, ...]]

    @classmethod
    def concatenate(cls, blocks: list[StepColumns]) -> StepColumns:
        """The rows of ``blocks``, in order."""

        def rows(name: str) -> np.ndarray:
            return np.concatenate([getattr(block, name) for block in blocks])

        def items(name: str) -> list[Any]:
            return [item for block in blocks for item in getattr(block, name)]

        return cls(
            rows("k"), rows("target"), rows("iterations"), items("working"), rows("weights"),
            rows("residual"), items("solver_status"), rows("solve_time"), items("events"),
        )  # fmt: skip


def step_columns(steps: list[SubTrajectory]) -> StepColumns | tuple[()]:
    """The records' fields as arrays and lists (see PlanResult.__getstate__); () for none."""
    if not steps:
        return ()
    return StepColumns(
        np.array([st.index for st in steps]),
        np.array([st.target for st in steps]),
        np.array([st.iterations for st in steps]),
        [st.working for st in steps],
        np.array([st.weights for st in steps]),
        np.array([st.residual for st in steps]),
        [st.solver_status for st in steps],
        np.array([st.solve_time for st in steps]),
        [st.events for st in steps],
    )


def steps_from_columns(columns: StepColumns | tuple[()]) -> list[SubTrajectory]:
    """The records back from their columns (each record's arrays: rows of the columns).

    Built as unpickling builds any object (``object.__new__`` and the instance dict),
    not through the frozen dataclass's ``__init__``, whose per-field
    ``object.__setattr__`` made a 100-step plan take ~1.5 ms to unpickle: the
    parent of a batch unpickles every plan while its workers plan the next ones.
    """
    if not columns:
        return []
    index, target, iterations, working, weights, residual, status, time, events = columns
    rows = zip(
        index.tolist(),
        target,
        iterations.tolist(),
        working,
        weights,
        residual.tolist(),
        status,
        time.tolist(),
        events,
        strict=True,
    )
    new = object.__new__
    steps = []
    for row in rows:
        step = new(SubTrajectory)
        step.__dict__.update(zip(_STEP_FIELDS, row, strict=True))
        steps.append(step)
    return steps


def with_step_columns(result: PlanResult, columns: StepColumns | tuple[()]) -> PlanResult:
    """``result`` holding its records as ``columns`` until ``steps`` is first read
    (:meth:`PlanResult.__getattr__`), as an unpickled plan does."""
    attributes = result.__dict__
    attributes.pop("steps", None)
    attributes[_COLUMNS] = columns
    return result


#: Where an unpickled PlanResult keeps its records as columns until they are read.
_COLUMNS = "_step_columns"

#: SubTrajectory's fields, in the order of StepColumns.
_STEP_FIELDS = tuple(SubTrajectory.__dataclass_fields__)
