"""The ``boomplan`` command (``plan``, ``info``, ``reproduce``, ``sweep``, ``teleop``).

:func:`main` is the console script's entry point (``import boomplan``, which comes
first, ends a Ctrl-C during its ~1 s of imports in the command's process with the
command's one-line message; the sub-commands' own imports are caught here).
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

#: Exit codes (see :mod:`boomplan.cli.commands`): the plan completed; it could not be
#: completed; bad input or usage; a Ctrl-C (128 + SIGINT, as a shell reports it).
EXIT_OK = 0
EXIT_INCOMPLETE = 1
EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``boomplan`` command; returns the exit code (see
    :mod:`boomplan.cli.commands`)."""
    try:
        from boomplan.cli.commands import main as run
    except KeyboardInterrupt:
        print("boomplan: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    return run(argv)


__all__ = ["EXIT_BAD_INPUT", "EXIT_INCOMPLETE", "EXIT_INTERRUPTED", "EXIT_OK", "main"]
