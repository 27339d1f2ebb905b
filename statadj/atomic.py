"""Atomic file writes: a reader sees the old file or the whole new one, never half of one.

Every file statadj, the benchmark and the paper's reproduction write goes through
:func:`atomic_write`: the data goes to a temporary file in the target's folder (``.NAME.*.tmp``,
so a folder's globs skip it), which is flushed and fsync'ed, then renamed over the target with
:func:`os.replace` (atomic on POSIX and Windows), and the folder is fsync'ed where the system allows
it, so the rename survives a crash. On any failure, Ctrl-C included, the temporary file is removed
and the old file is left as it was. It sits in the base, beside the exceptions, since every layer
writes files (:meth:`statadj.exceptions.SolverError.save` too).
"""

from __future__ import annotations

import contextlib
import os
import secrets
from collections.abc import Iterator
from pathlib import Path
from typing import IO

__all__ = ["atomic_write", "atomic_write_text", "atomic_write_bytes"]


def _create_temporary(path: Path) -> tuple[int, Path]:
    """A new, empty ``.NAME.<random>.tmp`` beside ``path``, open for writing.

    Created with mode 0666 less the umask, as :func:`open` would create ``path`` (mkstemp's 0600
    would hide results from the other users of a shared machine).
    """
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)  # O_BINARY: Windows
    while True:
        tmp = path.with_name(f".{path.name}.{secrets.token_hex(4)}.tmp")
        try:
            return os.open(tmp, flags, 0o666), tmp
        except FileExistsError:  # one name in 2**32 taken: draw another
            continue


@contextlib.contextmanager
def atomic_write(
    path: str | os.PathLike, mode: str = "w", *, encoding: str = "utf-8", newline: str | None = None
) -> Iterator[IO]:
    """Open a temporary file to write ``path`` through; it replaces ``path`` on success.

    Parameters
    ----------
    path : str or path-like
        The file to write; its folder must exist.
    mode : {"w", "wb"}
        Text (``encoding``, ``newline`` as for :func:`open`) or bytes.

    Yields
    ------
    file
        The open temporary file. When the ``with`` block ends normally it is flushed, fsync'ed
        and renamed to ``path``; when it raises (any exception, KeyboardInterrupt included) it is
        removed and ``path`` is untouched.
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"atomic_write writes with mode 'w' or 'wb', not {mode!r}")
    path = Path(path)
    fd, tmp = _create_temporary(path)
    try:
        text = {"encoding": encoding, "newline": newline} if mode == "w" else {}
        with os.fdopen(fd, mode, **text) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    _fsync_folder(path.parent)


def _fsync_folder(folder: Path) -> None:
    """Make a rename in ``folder`` durable; a no-op where folders cannot be opened (Windows)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:  # some file systems do not sync folders; the rename itself is still atomic
        pass
    finally:
        os.close(fd)


def atomic_write_text(path: str | os.PathLike, text: str, *, newline: str | None = None) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; return the path."""
    with atomic_write(path, "w", newline=newline) as f:
        f.write(text)
    return Path(path)


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; return the path."""
    with atomic_write(path, "wb") as f:
        f.write(data)
    return Path(path)
