"""The ``boomplan`` command (``plan``, ``info``, ``reproduce``)."""

from boomplan.cli.main import EXIT_BAD_INPUT, EXIT_INCOMPLETE, EXIT_OK, main

__all__ = ["EXIT_BAD_INPUT", "EXIT_INCOMPLETE", "EXIT_OK", "main"]
