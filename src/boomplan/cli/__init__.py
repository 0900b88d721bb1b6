"""The ``boomplan`` command (``plan``, ``info``, ``reproduce``, ``sweep``, ``teleop``).

:func:`main` is the console script's entry point: it imports the commands (Pinocchio,
the compiled kernels, scipy: ~1 s) only once it can catch a Ctrl-C, so that one
during that time ends with the command's one-line message, not a traceback.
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
