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
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO

__all__ = ["atomic_write", "atomic_write_text", "atomic_write_bytes"]


def _umask() -> int:
    mask = os.umask(0o022)  # reading the umask means setting it: put it straight back
    os.umask(mask)
    return mask


#: The permissions a plain ``open(path, "w")`` would give a new file (mkstemp's are 0600, which
#: would hide results from the other users of a shared machine).
_FILE_MODE = 0o666 & ~_umask()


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
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        text = {"encoding": encoding, "newline": newline} if mode == "w" else {}
        with os.fdopen(fd, mode, **text) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, _FILE_MODE)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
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
