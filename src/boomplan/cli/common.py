"""What the sub-commands share: the parser class, exit codes, number lists, boom loading."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import NoReturn

import numpy as np

from boomplan.errors import InvalidInputError

__all__ = [
    "EXIT_BAD_INPUT",
    "EXIT_INCOMPLETE",
    "EXIT_OK",
    "Parser",
    "add_boom_arguments",
    "float_list",
    "int_list",
    "load_boom_from_args",
    "write_json",
]

EXIT_OK = 0
EXIT_INCOMPLETE = 1
EXIT_BAD_INPUT = 2


class Parser(argparse.ArgumentParser):
    """argparse with a one-line error message and exit code 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def float_list(text: str, what: str, count: int | None = None) -> list[float]:
    try:
        values = [float(v) for v in text.replace(" ", "").split(",") if v != ""]
    except ValueError:
        raise InvalidInputError(f"{what}: expected comma-separated numbers, got {text!r}") from None
    if count is not None and len(values) != count:
        raise InvalidInputError(f"{what}: expected {count} numbers, got {len(values)} in {text!r}")
    if not all(np.isfinite(values)):
        raise InvalidInputError(f"{what}: numbers must be finite, got {text!r}")
    return values


def add_boom_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--urdf", type=Path, help="boom URDF file (default: the bundled pump_boom_6)"
    )
    parser.add_argument("--tip", default="tip", help="tip frame name (default: tip)")
    parser.add_argument(
        "--slew",
        default="slew",
        help="slew joint name, or 'none' for a boom without one (default: slew)",
    )


def load_boom_from_args(args: argparse.Namespace):
    from boomplan.model.boom import bundled_urdf, load_boom

    slew = None if str(args.slew).lower() == "none" else args.slew
    # --tip and --slew apply to the bundled boom too, rather than being ignored.
    urdf = bundled_urdf("pump_boom_6") if args.urdf is None else args.urdf
    return load_boom(urdf, tip=args.tip, slew=slew)


def write_json(path: Path, payload: dict) -> None:
    try:
        path.write_text(json.dumps(payload, indent=2) + "\n")
    except OSError as error:
        raise InvalidInputError(f"cannot write {path}: {error.strerror}") from None


def int_list(text: str) -> list[int]:
    try:
        return [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise InvalidInputError(f"expected comma-separated integers, got {text!r}") from None
