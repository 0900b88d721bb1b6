"""Obstacles from a file: a JSON list (YAML too, when PyYAML is installed).

Each entry is an object with a ``type`` and its dimensions in metres, and
optionally a ``name`` used in messages::

    [
      {"type": "ground", "height": 0.0},
      {"type": "box", "lower": [30, -10, 0], "upper": [45, 10, 20], "name": "building"},
      {"type": "capsule", "a": [0, -50, 25], "b": [0, 50, 25], "radius": 0.05,
       "name": "power line"},
      {"type": "halfspace", "normal": [1, 0, 0], "offset": 40.0}
    ]
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from boomplan.errors import BoomplanError, InvalidInputError
from boomplan.obstacles.shapes import Box, Capsule, Ground, HalfSpace, Obstacle

__all__ = ["load_obstacles", "obstacle_from_dict"]

_FIELDS: dict[str, tuple[type[Obstacle], tuple[str, ...]]] = {
    "ground": (Ground, ("height",)),
    "box": (Box, ("lower", "upper")),
    "capsule": (Capsule, ("a", "b", "radius")),
    "halfspace": (HalfSpace, ("normal", "offset")),
}


def obstacle_from_dict(entry: Any, where: str = "obstacle") -> Obstacle:
    """One obstacle from its JSON form (see the module docstring).

    Raises:
        InvalidInputError: naming ``where``, the type or the field at fault.
    """
    if not isinstance(entry, dict):
        raise InvalidInputError(f"{where} must be an object with a 'type', got {entry!r:.80}")
    kind = str(entry.get("type", "")).lower().replace("-", "").replace("_", "")
    if kind not in _FIELDS:
        raise InvalidInputError(
            f"{where}: unknown obstacle type {entry.get('type')!r}; "
            f"choose one of {', '.join(_FIELDS)}"
        )
    cls, fields = _FIELDS[kind]
    allowed = {"type", "name", *fields}
    missing = [f for f in fields if f not in entry]
    unknown = sorted(set(entry) - allowed)
    if missing or unknown:
        problem = f"missing {', '.join(missing)}" if missing else f"unknown {', '.join(unknown)}"
        raise InvalidInputError(f"{where} ({kind}): {problem} (fields: {', '.join(fields)})")
    name = entry.get("name")
    if name is not None and not isinstance(name, str):
        raise InvalidInputError(f"{where}: name must be text, got {name!r}")
    try:
        return cls(*(entry[f] for f in fields), name=name)  # type: ignore[call-arg]
    except InvalidInputError as error:
        raise InvalidInputError(f"{where}: {error}") from None


def load_obstacles(path: str | Path) -> list[Obstacle]:
    """The obstacles listed in a JSON (``.json``) or YAML (``.yaml``/``.yml``) file.

    Raises:
        InvalidInputError: unreadable file, bad syntax or a bad entry, naming the file.
    """
    if not isinstance(path, str | os.PathLike) or isinstance(path, bytes):
        raise InvalidInputError(f"the obstacle file must be a path, got {path!r:.80}")
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise InvalidInputError(f"{path}: cannot read the obstacle file: {error}") from None
    if path.suffix.lower() in (".yaml", ".yml"):
        try:
            import yaml  # type: ignore[import-untyped]
        except ImportError:
            raise InvalidInputError(
                f"{path}: reading YAML needs PyYAML (pip install pyyaml); or give JSON"
            ) from None
        try:
            data = yaml.safe_load(text)
        except yaml.YAMLError as error:
            raise InvalidInputError(f"{path}: not valid YAML: {error}") from None
    else:
        try:
            data = json.loads(text)
        except json.JSONDecodeError as error:
            raise InvalidInputError(
                f"{path}: not valid JSON: {error.msg} at line {error.lineno}"
            ) from None
    if not isinstance(data, list):
        raise InvalidInputError(f"{path}: expected a list of obstacles, got {type(data).__name__}")
    try:
        return [obstacle_from_dict(entry, f"obstacle {i + 1}") for i, entry in enumerate(data)]
    except BoomplanError as error:
        raise InvalidInputError(f"{path}: {error}") from None
