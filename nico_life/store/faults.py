"""What a failed write means: the cause, in words a user knows, and the fix.

SQLite reports a full disk, a file-size limit and a failing device alike as an I/O error; the
file system, the process's limits and the file's permissions tell them apart.
"""

from __future__ import annotations

import errno
import os
import resource
import sqlite3
from pathlib import Path

from nico_life.store.connection import read_only_part
from nico_life.store.errors import CheckpointError

__all__ = ["diagnose", "read_only", "SPARE_BYTES"]

SPARE_BYTES = 4 << 20  # less free space than this, and a failed write is a full disk


def _files(path: Path) -> list[Path]:
    return [p for p in (path, path.with_name(path.name + "-wal")) if p.exists()]


def diagnose(path: Path, exc: BaseException) -> CheckpointError:
    """The :class:`CheckpointError` that explains ``exc``, raised while writing ``path``."""
    resume = f"run `nico-life resume {path}`"
    code = getattr(exc, "errno", None)
    name = getattr(exc, "sqlite_errorname", "")
    limit = resource.getrlimit(resource.RLIMIT_FSIZE)[0]
    if code == errno.EFBIG or (limit != resource.RLIM_INFINITY and
                               any(p.stat().st_size + 65536 >= limit for p in _files(path))):
        return CheckpointError(path, f"the file-size limit ({limit} bytes, `ulimit -f`) is reached",
                               f"raise the limit and {resume}")
    try:
        fs = os.statvfs(path.parent)
        free = fs.f_bavail * fs.f_frsize
    except OSError:
        free = None
    if code == errno.ENOSPC or name == "SQLITE_FULL" or (free is not None and free < SPARE_BYTES):
        return CheckpointError(path, "no space left on the device", f"free some and {resume}")
    part = read_only_part(path)
    if part is not None:
        return read_only(path, part)
    if code in (errno.EROFS, errno.EACCES, errno.EPERM) or name.startswith("SQLITE_READONLY"):
        return read_only(path, path)
    what = str(exc) or exc.__class__.__name__
    if isinstance(exc, sqlite3.Error) and name:
        what = f"{what} ({name})"
    return CheckpointError(path, f"an I/O error: {what}", f"check the disk and {resume}")


def read_only(path: Path, part: Path) -> CheckpointError:
    """The error for a memory whose file or folder ``part`` is read-only."""
    what = "the file" if part == path else f"its folder {part}"
    return CheckpointError(path, f"{what} is read-only",
                           f"make it writable (chmod u+w {part}) and run `nico-life resume {path}`")
