"""Exceptions raised by boomplan.

Every error the library raises on purpose derives from :class:`BoomplanError`,
so a host application can catch one class. Errors name what is at fault (the
file and line, the joint, the value and the limit) in their message.

A plan that cannot be completed is *not* an exception: :func:`boomplan.plan`
returns a :class:`boomplan.PlanResult` whose status says where and why it
stopped, with everything planned up to there.
"""

from __future__ import annotations

from pathlib import Path

__all__ = [
    "BoomFileError",
    "BoomModelError",
    "BoomplanError",
    "InvalidInputError",
    "SolverInUseError",
    "SolverUnavailableError",
    "UnknownFrameError",
    "UnknownJointError",
]


class BoomplanError(Exception):
    """Base class of every error boomplan raises."""


class BoomFileError(BoomplanError):
    """A boom description file is missing, unreadable or not a valid URDF.

    Attributes:
        path: The file at fault (None for a URDF given as text; the message
            then starts ``<URDF text>:LINE:``).
        line: Line number in the file where the fault was found, if known.
    """

    def __init__(self, message: str, path: str | Path | None = None, line: int | None = None):
        self.path = None if path is None else Path(path)
        self.line = line
        where = ""
        if self.path is not None or line is not None:
            # URDF given as text (load_boom_xml): the line still locates the fault.
            where = "<URDF text>" if self.path is None else f"{self.path}"
            if line is not None:
                where += f":{line}"
            where += ": "
        super().__init__(where + message)


class BoomModelError(BoomplanError):
    """The boom loaded, but cannot be planned with (joint type, limits, masses…)."""


class UnknownFrameError(BoomModelError):
    """The requested tip frame does not exist in the boom model."""


class UnknownJointError(BoomModelError):
    """A joint name given by the user is not an actuated joint of the boom."""


class InvalidInputError(BoomplanError, ValueError):
    """An argument of a library call is malformed (shape, NaN, range, name)."""


class SolverUnavailableError(BoomplanError):
    """The requested QP solver is unknown or not installed."""


class SolverInUseError(BoomplanError):
    """A persistent step solver was called by a second plan while one was using it.

    A persistent backend keeps one native workspace; two threads in it at once
    corrupt it. Give each thread (each concurrent plan) its own step solver.
    """
