"""Command line: ``boomplan plan``, ``info``, ``reproduce``, ``sweep`` (``python -m boomplan``).

Angles and lengths on the command line are in degrees and millimetres where the
flag says so (``--start-deg``, ``--step-mm``); moves are in metres.

Exit codes: 0 the plan completed; 1 the plan could not be completed (the
summary says where and why, and the files hold what was planned); 2 bad input
or usage. Errors are one line on stderr, never a traceback.
"""

from __future__ import annotations

import argparse
import errno
import sys
from collections.abc import Callable, Sequence

from boomplan.cli import EXIT_INTERRUPTED, info, plan, reproduce, sweep, teleop
from boomplan.cli.common import EXIT_BAD_INPUT, EXIT_INCOMPLETE, EXIT_OK, Parser, console
from boomplan.errors import BoomplanError

__all__ = ["EXIT_BAD_INPUT", "EXIT_INCOMPLETE", "EXIT_OK", "main"]


#: Sub-commands: each module registers its parser (and the function that runs it).
COMMANDS: list[Callable[[argparse._SubParsersAction], None]] = [
    plan.register,
    info.register,
    reproduce.register,
    sweep.register,
    teleop.register,
]


def build_parser() -> argparse.ArgumentParser:
    """The ``boomplan`` argument parser."""
    from boomplan import __version__

    parser = Parser(prog="boomplan", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"boomplan {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for register in COMMANDS:
        register(commands)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``boomplan`` command; returns the exit code."""
    try:  # building the parser imports the subcommands' modules: a Ctrl-C can land there
        args = build_parser().parse_args(argv)
    except KeyboardInterrupt:
        return _interrupted()
    console.error = None
    try:
        code = args.run(args)
    except BoomplanError as error:
        print(f"boomplan: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        return _interrupted()
    # A reader that closed the pipe (| head) wanted no more; a full or broken stdout
    # is said once. The files were written before anything was printed.
    if console.error is not None and console.error.errno != errno.EPIPE:
        reason = console.error.strerror or console.error
        print(f"boomplan: warning: could not print the summary: {reason}", file=sys.stderr)
    return code


def _interrupted() -> int:
    print("boomplan: interrupted", file=sys.stderr)
    return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
