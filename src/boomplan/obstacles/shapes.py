"""Obstacles around the boom: ground, boxes (buildings, decks), capsules (power lines), half-spaces.

All in the world frame (z up), metres. Each obstacle makes its own coal shape
and placement on demand (:meth:`Obstacle.coal_shape`), so a plan owns the coal
objects it queries and obstacles can be shared between threads.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import coal
import numpy as np
import pinocchio as pin

from boomplan.errors import InvalidInputError
from boomplan.validation import finite_array

_Z = np.array([0.0, 0.0, 1.0])

__all__ = ["Box", "Capsule", "Ground", "HalfSpace", "Obstacle", "rotation_to_z"]


def _number(what: str, value: Any, unit: str = "m") -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = math.nan
    if isinstance(value, bool) or not math.isfinite(number):
        raise InvalidInputError(f"{what} must be a finite number in {unit}, got {value!r}")
    return number


def _vector(what: str, value: Any) -> np.ndarray:
    vector = finite_array(what, value, (3,))
    vector.flags.writeable = False
    return vector


def rotation_to_z(direction: np.ndarray) -> np.ndarray:
    """A rotation matrix whose third column is the unit vector along ``direction`` (≠ 0)."""
    z = np.asarray(direction, dtype=float)
    # Eigen's two-vector quaternion (C++): called per section at every Newton iteration.
    return pin.Quaternion.FromTwoVectors(_Z, z).matrix()


def _placement(rotation: np.ndarray, translation: np.ndarray) -> coal.Transform3s:
    return coal.Transform3s(np.asarray(rotation, dtype=float), np.asarray(translation, dtype=float))


@dataclass(frozen=True)
class Obstacle:
    """Base of the obstacle shapes. ``name`` labels it in messages (optional)."""

    def coal_shape(self) -> tuple[coal.CollisionGeometry, coal.Transform3s]:
        """A new coal shape and its world placement."""
        raise NotImplementedError

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned bounding box (lower, upper), m; ±inf where unbounded."""
        raise NotImplementedError

    def describe(self) -> str:
        """The obstacle in words, with its dimensions."""
        raise NotImplementedError

    def as_dict(self) -> dict[str, Any]:
        """The obstacle as JSON-ready data (read back by ``obstacle_from_dict``)."""
        raise NotImplementedError

    @property
    def label(self) -> str:
        """``name`` if given, else the description."""
        name = getattr(self, "name", None)
        return f"{name!r} ({self.describe()})" if name else self.describe()


@dataclass(frozen=True)
class HalfSpace(Obstacle):
    """The solid half-space {x : normal·x ≤ offset} (coal's convention), normal made unit.

    Args:
        normal: Outward normal (pointing away from the solid), any length > 0.
        offset: m, along the unit normal.
    """

    normal: Any
    offset: float
    name: str | None = field(default=None, kw_only=True)

    def __post_init__(self) -> None:
        normal = finite_array("HalfSpace normal", self.normal, (3,))
        length = float(np.linalg.norm(normal))
        if length == 0.0:
            raise InvalidInputError("HalfSpace normal must not be zero, got [0, 0, 0]")
        object.__setattr__(self, "normal", _vector("HalfSpace normal", normal / length))
        object.__setattr__(self, "offset", _number("HalfSpace offset", self.offset))

    def coal_shape(self) -> tuple[coal.CollisionGeometry, coal.Transform3s]:
        return coal.Halfspace(np.array(self.normal), self.offset), coal.Transform3s()

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return np.full(3, -np.inf), np.full(3, np.inf)

    def describe(self) -> str:
        n = ", ".join(f"{v:.4g}" for v in self.normal)
        return f"half-space n·x ≤ {self.offset:.4g} m, n = [{n}]"

    def as_dict(self) -> dict[str, Any]:
        data = {"type": "halfspace", "normal": self.normal.tolist(), "offset": self.offset}
        return {**data, "name": self.name} if self.name else data


@dataclass(frozen=True)
class Ground(HalfSpace):
    """The ground (or a deck covering the whole site): everything below ``height`` m."""

    normal: Any = field(default=(0.0, 0.0, 1.0), init=False)
    offset: float = field(default=0.0, init=False)
    height: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "height", _number("Ground height", self.height))
        object.__setattr__(self, "normal", (0.0, 0.0, 1.0))
        object.__setattr__(self, "offset", self.height)
        super().__post_init__()

    def describe(self) -> str:
        return f"ground at z = {self.height:.4g} m"

    def as_dict(self) -> dict[str, Any]:
        data = {"type": "ground", "height": self.height}
        return {**data, "name": self.name} if self.name else data


@dataclass(frozen=True)
class Box(Obstacle):
    """An axis-aligned box (a building, a deck), corners ``lower`` < ``upper``, m."""

    lower: Any
    upper: Any
    name: str | None = field(default=None, kw_only=True)

    def __post_init__(self) -> None:
        lower, upper = _vector("Box lower", self.lower), _vector("Box upper", self.upper)
        for axis, lo, hi in zip("xyz", lower, upper, strict=True):
            if not lo < hi:
                raise InvalidInputError(
                    f"Box lower {axis} = {lo:g} m is not below upper {axis} = {hi:g} m"
                )
        object.__setattr__(self, "lower", lower)
        object.__setattr__(self, "upper", upper)

    def coal_shape(self) -> tuple[coal.CollisionGeometry, coal.Transform3s]:
        size = np.array(self.upper - self.lower)
        return coal.Box(size), _placement(np.eye(3), (self.lower + self.upper) / 2)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return np.array(self.lower), np.array(self.upper)

    def describe(self) -> str:
        lo = ", ".join(f"{v:.4g}" for v in self.lower)
        hi = ", ".join(f"{v:.4g}" for v in self.upper)
        return f"box [{lo}]–[{hi}] m"

    def as_dict(self) -> dict[str, Any]:
        data = {"type": "box", "lower": self.lower.tolist(), "upper": self.upper.tolist()}
        return {**data, "name": self.name} if self.name else data


@dataclass(frozen=True)
class Capsule(Obstacle):
    """Points within ``radius`` m of the segment ``a``–``b`` (a power line, a pole), m."""

    a: Any
    b: Any
    radius: float
    name: str | None = field(default=None, kw_only=True)

    def __post_init__(self) -> None:
        object.__setattr__(self, "a", _vector("Capsule a", self.a))
        object.__setattr__(self, "b", _vector("Capsule b", self.b))
        radius = _number("Capsule radius", self.radius)
        if radius < 0.0:
            raise InvalidInputError(f"Capsule radius must be ≥ 0 m, got {radius:g}")
        object.__setattr__(self, "radius", radius)

    def coal_shape(self) -> tuple[coal.CollisionGeometry, coal.Transform3s]:
        axis = np.array(self.b - self.a)
        length = float(np.linalg.norm(axis))
        rotation = rotation_to_z(axis) if length > 0.0 else np.eye(3)
        centre = (self.a + self.b) / 2
        return coal.Capsule(self.radius, length), _placement(rotation, centre)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return np.minimum(self.a, self.b) - self.radius, np.maximum(self.a, self.b) + self.radius

    def describe(self) -> str:
        a = ", ".join(f"{v:.4g}" for v in self.a)
        b = ", ".join(f"{v:.4g}" for v in self.b)
        return f"capsule [{a}]–[{b}] m, radius {self.radius:.4g} m"

    def as_dict(self) -> dict[str, Any]:
        data = {
            "type": "capsule",
            "a": self.a.tolist(),
            "b": self.b.tolist(),
            "radius": self.radius,
        }
        return {**data, "name": self.name} if self.name else data
