"""Atomic file writes: a temp file in the target's folder, then :func:`os.replace`.

A reader never sees half a file, and a failed write leaves the old file (or none)
in place. Errors are :class:`boomplan.InvalidInputError` naming the path.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from boomplan.errors import InvalidInputError

__all__ = ["atomic_path", "atomic_write_bytes", "atomic_write_text"]


@contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temp path beside ``path``; on a clean exit it replaces ``path``.

    For writers that want a file name (matplotlib's animation writers). The temp
    file keeps ``path``'s suffix, since some writers pick the format from it.
    """
    target = Path(path)
    try:
        fd, name = tempfile.mkstemp(
            prefix=f".{target.name}.", suffix=target.suffix, dir=target.parent
        )
    except OSError as error:
        raise InvalidInputError(f"cannot write {target}: {error.strerror}") from None
    os.close(fd)
    temp = Path(name)
    try:
        yield temp
        # mkstemp makes the file private (0600); give it the mode an ordinary write would
        # (the old file's, else rw-r--r--) without touching the process-wide umask.
        mode = target.stat().st_mode & 0o777 if target.exists() else 0o644
        os.chmod(temp, mode)
        os.replace(temp, target)
    except OSError as error:
        raise InvalidInputError(f"cannot write {target}: {error.strerror}") from None
    finally:
        temp.unlink(missing_ok=True)


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; returns the path."""
    with atomic_path(path) as temp:
        temp.write_bytes(data)
    return Path(path)


def atomic_write_text(path: str | Path, text: str, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically; returns the path."""
    return atomic_write_bytes(path, text.encode(encoding))
