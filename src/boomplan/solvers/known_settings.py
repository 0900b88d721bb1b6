"""The settings each QP backend knows, so that a misspelt one is refused by name.

A backend given a key it does not know either ignores it silently (DAQP's
settings dictionary) or fails at the first solve (OSQP, ProxQP), which the
planner reports as ``solver_failed`` far from the cause. The keys are read from
the backends themselves, not listed by hand, so that a new version's settings
are accepted as soon as it is installed.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from boomplan.errors import InvalidInputError

__all__ = ["check_solver_settings", "known_settings"]


def _daqp() -> set[str]:
    import daqp

    return set(daqp.Model().settings)


def _proxqp() -> set[str]:
    from proxsuite import proxqp

    return {k for k in dir(proxqp.Settings) if not k.startswith("_")}


def _osqp() -> set[str]:
    import osqp

    settings = osqp.OSQP().ext.OSQPSettings()
    # The Python layer also takes these, and renames the two old spellings.
    extra = {"solver_type", "cg_preconditioner", "polish", "warm_start", "raise_error"}
    return {k for k in dir(settings) if not k.startswith("_")} | extra


def _through_qpsolvers(source: Callable[[], set[str]], *extra: str) -> Callable[[], set[str]]:
    """A backend's settings as qpsolvers.solve_problem takes them (plus its own keywords)."""
    return lambda: source() | {"initvals", "verbose", *extra}


#: Where each backend's settings come from, by boomplan's and qpsolvers' names.
_SOURCES: dict[str, Callable[[], set[str]]] = {
    "daqp-native": _daqp,
    "daqp": _through_qpsolvers(_daqp),
    "proxqp-persistent": _proxqp,
    "proxqp": _through_qpsolvers(_proxqp, "backend"),
    "osqp-persistent": _osqp,
    "osqp": _through_qpsolvers(_osqp),
}


#: The solvers' own names, for messages.
_LABELS = {"daqp": "DAQP", "proxqp": "ProxQP", "osqp": "OSQP"}


def known_settings(backend: str) -> set[str] | None:
    """The setting names ``backend`` takes, or None when boomplan cannot tell."""
    source = _SOURCES.get(backend)
    if source is None:
        return None
    try:
        return source()
    except ImportError:
        return None  # the backend itself will say it is missing


def check_solver_settings(backend: str, settings: Mapping[str, Any] | None) -> None:
    """Refuse settings that are not a mapping of names, or names ``backend`` does not know.

    Raises:
        InvalidInputError: naming the unknown keys and the backend's known ones.
    """
    if settings is None:
        return
    if not isinstance(settings, Mapping) or not all(isinstance(k, str) for k in settings):
        raise InvalidInputError(
            f"solver settings of {backend} must be a mapping of setting names to values, "
            f"got {settings!r:.80}"
        )
    known = known_settings(backend)
    if known is None:
        return
    unknown = sorted(set(settings) - known)
    if unknown:
        label = _LABELS.get(backend.split("-")[0], backend)
        raise InvalidInputError(
            f"unknown {label} settings {unknown} for {backend}; it knows {', '.join(sorted(known))}"
        )
