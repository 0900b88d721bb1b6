"""What the sub-commands share: the parser class, exit codes, number lists, boom loading."""

from __future__ import annotations

import argparse
import io
import json
import os
import re
import sys
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from boomplan.cli import EXIT_BAD_INPUT, EXIT_INCOMPLETE, EXIT_OK
from boomplan.errors import InvalidInputError
from boomplan.io import atomic_write_text

__all__ = [
    "EXIT_BAD_INPUT",
    "EXIT_INCOMPLETE",
    "EXIT_OK",
    "Console",
    "Parser",
    "add_boom_arguments",
    "console",
    "float_list",
    "int_list",
    "load_boom_from_args",
    "number",
    "whole_number",
    "write_json",
]


#: One decimal number, ASCII digits only (Python's float() also takes "1_0",
#: "nan", "inf" and Arabic-Indic digits: a number list must not).
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?", re.ASCII)
_INTEGER = re.compile(r"[-+]?\d+", re.ASCII)
_DECIMALS = ("a decimal number (ASCII digits)", "decimal numbers")
_INTEGERS = ("an integer (ASCII digits)", "integers")

#: What argparse must read as a value, not an option: a number or number list
#: starting with "-" (``--move -1,0,0``). Its own matcher takes only "-1" or "-.5".
_NEGATIVE_VALUE = re.compile(r"^-\.?\d[\d.,eE+\-]*$", re.ASCII)


class Parser(argparse.ArgumentParser):
    """argparse with the project's error line and exit code 2; ``--move -1,0,0`` works.

    argparse's own errors (an unknown flag, a missing value, a bad choice) read like
    every other error of the command: one line ``boomplan: error: ...`` on stderr, no
    usage, exit 2; a sub-command's parser (prog ``boomplan plan``) says ``boomplan``
    too, its message naming the argument at fault.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_VALUE

    def error(self, message: str) -> NoReturn:
        program = self.prog.split(" ", 1)[0]  # "boomplan plan" -> "boomplan"
        self.exit(EXIT_BAD_INPUT, f"{program}: error: {' '.join(message.split())}\n")


def _fields(text: str, what: str, pattern: re.Pattern[str], kind: tuple[str, str]) -> list[str]:
    """The comma-separated fields of ``text``, each a whole ``pattern`` match (blanks around)."""
    if not isinstance(text, str) or not text.strip():
        raise InvalidInputError(f"{what}: expected comma-separated {kind[1]}, got {text!r}")
    fields = [field.strip(" ") for field in text.split(",")]
    for position, field in enumerate(fields, start=1):
        if field == "":
            raise InvalidInputError(f"{what}: empty field {position} in {text!r}")
        if pattern.fullmatch(field) is None:
            raise InvalidInputError(f"{what}: {field!r} (field {position}) is not {kind[0]}")
    return fields


def float_list(text: str, what: str, count: int | None = None) -> list[float]:
    """Comma-separated decimal numbers: ``"1.5,-2,3e-1"`` (finite, ASCII, no empty field)."""
    values = [float(v) for v in _fields(text, what, _NUMBER, _DECIMALS)]
    if count is not None and len(values) != count:
        raise InvalidInputError(f"{what}: expected {count} numbers, got {len(values)} in {text!r}")
    if not all(np.isfinite(values)):
        raise InvalidInputError(f"{what}: numbers must be finite, got {text!r}")
    return values


def int_list(text: str, what: str = "list") -> list[int]:
    """Comma-separated integers: ``"3,4,5"`` (ASCII digits, no empty field)."""
    return [int(v) for v in _fields(text, what, _INTEGER, _INTEGERS)]


def number(text: str) -> float:
    """argparse ``type`` of a single decimal number flag (strict, finite)."""
    if _NUMBER.fullmatch(text.strip(" ")) is None or not np.isfinite(float(text)):
        raise argparse.ArgumentTypeError(f"expected a finite decimal number, got {text!r}")
    return float(text)


def whole_number(text: str) -> int:
    """argparse ``type`` of a single integer flag (strict, ASCII digits)."""
    if _INTEGER.fullmatch(text.strip(" ")) is None:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}")
    return int(text)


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
    """Write ``payload`` as strict JSON (no NaN or Infinity), atomically."""
    try:
        text = json.dumps(payload, indent=2, allow_nan=False) + "\n"
    except ValueError:
        raise InvalidInputError(
            f"cannot write {path}: the summary holds a value that is not finite"
        ) from None
    atomic_write_text(path, text)


class Console:
    """Standard output that a closed pipe or a full disk never turns into a failure.

    The command's files are its result; the printed summary is a courtesy. So a
    print that fails (``| head -1``, ``> /dev/full``) stops the printing, points
    file descriptor 1 at the null device (so that the interpreter's final flush
    cannot fail either) and lets the work go on; ``error`` keeps what happened.
    """

    def __init__(self) -> None:
        self.error: OSError | None = None

    def say(self, text: str) -> None:
        """Print ``text`` and a newline, flushed."""
        if self.error is not None:
            return
        try:
            sys.stdout.write(text + "\n")
            sys.stdout.flush()
        except OSError as error:
            self.error = error
            self._silence()

    @staticmethod
    def _silence() -> None:
        try:
            null = os.open(os.devnull, os.O_WRONLY)
            os.dup2(null, sys.stdout.fileno())
            os.close(null)
        except (OSError, ValueError, io.UnsupportedOperation):
            pass  # not a real file (tests capture stdout): nothing will flush to a bad fd


#: The command's standard output (replaced by :func:`boomplan.cli.commands.main` per run).
console = Console()
