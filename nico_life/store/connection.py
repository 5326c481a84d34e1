"""Opening a memory file: what counts as one, the writer's lock, the pragmas, the WAL folder.

One process writes a memory (an exclusive ``flock`` on the file, which the kernel drops when the
process dies, so a killed writer leaves no stale lock); any number read it read-only, without
blocking the writer, each in its own snapshot.
"""

from __future__ import annotations

import fcntl
import os
import sqlite3
import threading
from pathlib import Path

from nico_life.store.errors import StoreError

__all__ = ["check_file", "memory_bytes", "check_writable", "connect_reader", "connect_writer", "read_only_part",
           "writer_pid", "WriterLock", "WalFolder"]

_SQLITE_MAGIC = b"SQLite format 3\x00"


def check_file(path: Path) -> None:
    """Refuse, with a one-line StoreError, anything that is not an SQLite file."""
    if not path.exists():
        raise StoreError(f"{path}: no such memory file (start a run with `nico-life run "
                         f"SCENARIO --db {path}`)")
    if not path.is_file():
        raise StoreError(f"{path}: not a file")
    with open(path, "rb") as fh:
        head = fh.read(100)
    if len(head) < 100 or not head.startswith(_SQLITE_MAGIC):
        from nico_life.store.snapshots import damaged  # a memory whose first page was lost

        raise damaged(path, "not a nico-life memory (not an SQLite database)")


def memory_bytes(path: Path) -> int:
    """The memory's size on disk: the file and its write-ahead log."""
    return sum(p.stat().st_size for p in (path, path.with_name(path.name + "-wal")) if p.exists())


def read_only_part(path: Path) -> Path | None:
    """The file or folder that makes the memory read-only, or None.

    Permission bits count even for root (whom the kernel lets write anyway): a memory whose
    owner made it read-only is not to be written.
    """
    for p in (path, path.parent):
        try:
            if not os.access(p, os.W_OK) or not p.stat().st_mode & 0o222:
                return p
        except OSError:
            return p
    return None


def check_writable(path: Path) -> None:
    """A writer needs the file and its folder (for the WAL) writable."""
    part = read_only_part(path)
    if part is not None:
        raise StoreError(f"{path}: {'the file' if part == path else 'its folder'} is read-only; "
                         f"make it writable (chmod u+w {part}) and run `nico-life resume {path}`")


def connect_reader(path: Path) -> sqlite3.Connection:
    # read-only: a reader never changes the file; WAL lets it read while the writer commits
    conn = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=10.0)
    conn.execute("PRAGMA query_only = ON")
    return conn


def connect_writer(path: Path) -> sqlite3.Connection:
    conn = sqlite3.connect(path, timeout=10.0, isolation_level=None)
    conn.execute("PRAGMA journal_mode = WAL")
    # NORMAL is durable against a killed process (WAL frames are written before commit
    # returns); only a power cut can lose the last checkpoints
    conn.execute("PRAGMA synchronous = NORMAL")
    conn.execute("PRAGMA cache_size = -65536")  # 64 MB: the whole memory stays hot
    # the WAL is folded into the file by the WalFolder thread, not at commits
    conn.execute("PRAGMA wal_autocheckpoint = 0")
    return conn


def writer_pid(path: Path) -> int | None:
    """The process that holds the memory's writer lock, or None; asks without taking the lock.

    Reads Linux's ``/proc/locks`` (taking even a shared lock could make a starting writer fail);
    elsewhere it says None.
    """
    try:
        inode = os.stat(path).st_ino
        with open("/proc/locks") as fh:
            table = fh.read().splitlines()
    except OSError:
        return None
    for line in table:
        parts = line.split()
        # "1: FLOCK  ADVISORY  WRITE 1234 08:01:56789 0 EOF" (blocked waiters have "->")
        if len(parts) >= 6 and parts[1] == "FLOCK" and parts[3] == "WRITE" and \
                parts[5].rsplit(":", 1)[-1] == str(inode):
            return int(parts[4])
    return None


class WriterLock:
    """The exclusive lock that makes one process the memory's only writer."""

    def __init__(self, path: Path):
        self._fd: int | None = os.open(path, os.O_RDONLY)
        try:
            fcntl.flock(self._fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self.release()
            raise StoreError(f"{path}: another nico-life process is writing this memory; stop "
                             "it first (readers such as `nico-life stats` need no lock)") from None

    def release(self) -> None:
        if self._fd is not None:
            os.close(self._fd)  # closing drops the flock
            self._fd = None


class WalFolder:
    """Folds the write-ahead log into the database file every ``interval`` seconds, from a thread
    with its own connection: WAL lets it run beside the writer's commits and the readers, so a
    checkpoint's commit never waits for the copy (SQLite's own crash-safe checkpoint)."""

    def __init__(self, path: Path, interval: float = 0.5):
        self._stop = threading.Event()
        self._conn = sqlite3.connect(path, timeout=10.0, check_same_thread=False,
                                     isolation_level=None)
        self._thread = threading.Thread(target=self._run, args=(interval,), daemon=True,
                                        name="nico-life-wal")
        self._thread.start()

    def _run(self, interval: float) -> None:
        while not self._stop.wait(interval):
            try:
                self._conn.execute("PRAGMA wal_checkpoint(PASSIVE)")
            except sqlite3.Error:  # busy, or the disk is full: the WAL keeps the data meanwhile
                pass

    def stop(self) -> None:
        self._stop.set()
        self._thread.join()
        self._conn.close()
