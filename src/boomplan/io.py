"""Output files written atomically: a reader sees the old file or the new one, never half.

Every file boomplan writes (the CLI's CSV and JSON, the reproduction's JSON,
REPORT.md and figures) goes through :func:`atomic_write_bytes`: the data is
written to a temporary file in the destination's own folder (so that the rename
stays on one file system), flushed to disk with ``fsync``, and renamed over the
destination with :func:`os.replace`, which is atomic on POSIX and Windows. A
full disk, a signal or a crash mid-write leaves the previous file intact and
removes the temporary one (a crash may leave a ``.NAME.*.tmp`` behind, never a
truncated NAME).

:func:`check_output_path` refuses, before any work is done, a destination that
is not a regular file (a FIFO would block the writer, a device would swallow
the data) and a folder that does not exist.
"""

from __future__ import annotations

import contextlib
import errno
import os
import secrets
import stat
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path

from boomplan.errors import InvalidInputError

__all__ = [
    "atomic_path",
    "atomic_write_bytes",
    "atomic_write_text",
    "check_distinct",
    "check_output_path",
]


def check_output_path(path: str | os.PathLike[str], what: str = "output") -> Path:
    """``path`` as a Path, if it can be replaced by a regular file.

    Raises:
        InvalidInputError: the path exists and is not a regular file (a folder,
            FIFO, socket or device), or its folder does not exist.
    """
    if not isinstance(path, str | os.PathLike) or isinstance(path, bytes):
        raise InvalidInputError(f"{what} must be a file path, got {path!r:.80}")
    target = Path(path)
    try:
        mode = target.stat().st_mode
    except FileNotFoundError:
        mode = None
    except OSError as error:
        raise InvalidInputError(f"cannot write {target}: {error.strerror}") from None
    if mode is not None and not stat.S_ISREG(mode):
        kind = "a folder" if stat.S_ISDIR(mode) else "not a regular file (FIFO, socket or device)"
        raise InvalidInputError(f"{what} {target} is {kind}; give a file path")
    folder = target.parent
    if not folder.is_dir():
        raise InvalidInputError(f"cannot write {target}: folder {folder} does not exist")
    return target


def check_distinct(paths: Mapping[str, str | os.PathLike[str] | None]) -> None:
    """Refuse two outputs (by flag or role) that name the same file.

    Raises:
        InvalidInputError: naming both flags and the file.
    """
    seen: dict[str, str] = {}
    for what, path in paths.items():
        if path is None:
            continue
        key = os.path.realpath(os.fspath(path))
        if key in seen:
            raise InvalidInputError(
                f"{seen[key]} and {what} name the same file {os.fspath(path)}; "
                "give each output its own path"
            )
        seen[key] = what


def atomic_write_text(path: str | os.PathLike[str], text: str, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically (see :func:`atomic_write_bytes`)."""
    return atomic_write_bytes(path, text.encode(encoding))


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically: temporary file in the same folder, fsync, rename.

    The new file gets the permissions of the one it replaces, or the process's
    usual ones (0666 less the umask) if there was none.

    Returns:
        The path written.

    Raises:
        InvalidInputError: the path is not a regular file, or writing failed
            (full disk, no permission); the previous file is then unchanged.
    """
    target = check_output_path(path)
    temporary, fd = _create_temporary(target)
    try:
        try:
            view = memoryview(data)
            while view:
                view = view[os.write(fd, view) :]
            os.fsync(fd)
            with contextlib.suppress(FileNotFoundError):
                os.chmod(temporary, stat.S_IMODE(target.stat().st_mode))
        finally:
            os.close(fd)
        os.replace(temporary, target)
    except BaseException as error:  # KeyboardInterrupt too: never leave the temporary
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        if isinstance(error, OSError):
            raise InvalidInputError(f"cannot write {target}: {error.strerror or error}") from None
        raise
    _sync_folder(target.parent)
    return target


@contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on a clean exit it replaces ``path``.

    For writers that want a file name rather than bytes (matplotlib's animation
    writers). The temporary name keeps ``path``'s suffix, since some writers pick
    the format from it; on any exception the temporary file is removed and
    ``path`` is left as it was.
    """
    target = check_output_path(path)
    temporary, fd = _create_temporary(target, suffix=target.suffix)
    os.close(fd)
    try:
        yield temporary
        with contextlib.suppress(FileNotFoundError):
            os.chmod(temporary, stat.S_IMODE(target.stat().st_mode))
        os.replace(temporary, target)
    except OSError as error:
        raise InvalidInputError(f"cannot write {target}: {error.strerror or error}") from None
    finally:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
    _sync_folder(target.parent)


def _create_temporary(target: Path, suffix: str = ".tmp") -> tuple[Path, int]:
    """A new, empty temporary file beside ``target`` (mode 0666 less the umask)."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0)
    for _ in range(100):
        temporary = target.with_name(f".{target.name}.{secrets.token_hex(6)}{suffix}")
        try:
            return temporary, os.open(temporary, flags, 0o666)
        except FileExistsError:
            continue
        except OSError as error:
            raise InvalidInputError(f"cannot write {target}: {error.strerror}") from None
    raise InvalidInputError(f"cannot write {target}: no free temporary name in its folder")


def _sync_folder(folder: Path) -> None:
    """fsync the folder, so that the rename itself survives a power cut (where supported)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError as error:
        if error.errno not in (errno.EINVAL, errno.EBADF, errno.EACCES):
            raise InvalidInputError(f"cannot sync folder {folder}: {error.strerror}") from None
    finally:
        os.close(fd)
