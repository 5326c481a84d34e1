"""Snapshots: whole, consistent copies of a memory, kept beside it, to restore or fork from.

``life.sqlite`` keeps its snapshots in ``life.sqlite.snapshots/step-000500.sqlite`` (the step is
the checkpoint's: the next step the agent runs). A snapshot is made with SQLite's online backup
from the writer's own connection right after a checkpoint's commit, so it holds exactly that
checkpoint; readers of the memory are not blocked (WAL) and never see the copy being made. The
copy is written under a ``.partial`` name and renamed when whole: a kill mid-copy leaves no half
snapshot (a stale ``.partial`` is removed by the next snapshot and never listed). A snapshot is
itself a memory (one file, no WAL): ``stats``, ``report`` and ``video`` read it.

Which are kept: the newest ``keep``; and of the older ones, for each of every x 10, every x 100,
... the newest at or below it, so a long life keeps a snapshot per decade of its steps (at step
100,000 with ``every: 500, keep: 5``: 98,000 to 100,000, and 5,000 and 50,000).
"""

from __future__ import annotations

import os
import re
import sqlite3
from dataclasses import dataclass
from pathlib import Path

from nico_life.store.errors import StoreError

__all__ = ["Snapshot", "SnapshotFolder", "copy_consistent", "damaged", "is_sound", "kept_steps",
           "restore_hint"]

_NAME = re.compile(r"^step-(\d{6,})\.sqlite$")


@dataclass(frozen=True)
class Snapshot:
    """One snapshot file: the checkpoint's step, the file, its size."""

    step: int
    path: Path
    size_bytes: int


def copy_consistent(source: sqlite3.Connection, dest: Path) -> None:
    """Copy the database of ``source`` into ``dest`` whole and consistent (SQLite's backup API),
    under a ``.partial`` name renamed at the end; ``dest`` ends in rollback-journal mode, one file.

    Raises:
        sqlite3.Error, OSError: the copy failed; nothing is left at ``dest``.
    """
    partial = dest.with_name(dest.name + ".partial")
    partial.unlink(missing_ok=True)
    try:
        out = sqlite3.connect(partial, isolation_level=None)
        try:
            source.backup(out)
            out.execute("PRAGMA journal_mode = DELETE")  # one file: no -wal beside a snapshot
        finally:
            out.close()
        with open(partial, "rb+") as fh:  # on the disk before its name says it is whole
            os.fsync(fh.fileno())
        os.replace(partial, dest)
    except BaseException:
        partial.unlink(missing_ok=True)
        raise


def kept_steps(steps: list[int], *, every: int, keep: int) -> set[int]:
    """The snapshot steps to keep of ``steps``: the newest ``keep``, and the newest at or below
    each of ``every`` x 10, x 100, ... (below the newest).

    Args:
        steps: the snapshots' steps.
        every: the scenario's steps between snapshots.
        keep: how many of the newest to keep.

    Returns:
        The steps to keep.
    """
    ordered = sorted(set(steps))
    kept = set(ordered[-keep:]) if keep > 0 else set()
    if not ordered:
        return kept
    mark = every * 10
    while mark <= ordered[-1]:
        below = [s for s in ordered if s <= mark]
        if below:
            kept.add(below[-1])
        mark *= 10
    return kept


class SnapshotFolder:
    """The snapshots of the memory at ``memory``: ``<memory>.snapshots/``.

    Args:
        memory: the memory file.
    """

    def __init__(self, memory: Path):
        self.memory = Path(memory)
        self.folder = self.memory.with_name(self.memory.name + ".snapshots")

    def path_of(self, step: int) -> Path:
        return self.folder / f"step-{int(step):06d}.sqlite"

    def list(self) -> list[Snapshot]:
        """Every whole snapshot, oldest first (none when the folder does not exist)."""
        try:
            entries = list(os.scandir(self.folder))
        except OSError:
            return []
        out = []
        for e in entries:
            m = _NAME.match(e.name)
            if m and e.is_file():
                out.append(Snapshot(int(m.group(1)), Path(e.path), e.stat().st_size))
        return sorted(out, key=lambda s: s.step)

    def at(self, step: int) -> Snapshot:
        """The snapshot of ``step``.

        Raises:
            StoreError: none of that step (the message lists the steps there are).
        """
        for s in self.list():
            if s.step == step:
                return s
        have = ", ".join(str(s.step) for s in self.list()) or "none"
        raise StoreError(f"{self.memory}: no snapshot of step {step} (snapshots: {have})")

    def take(self, conn: sqlite3.Connection, step: int, *, every: int, keep: int) -> Snapshot:
        """Copy the memory as it is now (the checkpoint of ``step``), then drop the snapshots
        no longer kept (:func:`kept_steps`).

        Raises:
            sqlite3.Error, OSError: the copy failed; the older snapshots are untouched.
        """
        self.folder.mkdir(exist_ok=True)
        self.clear_partials()
        dest = self.path_of(step)
        copy_consistent(conn, dest)
        snaps = self.list()
        kept = kept_steps([s.step for s in snaps], every=every, keep=keep)
        for s in snaps:
            if s.step not in kept:
                s.path.unlink(missing_ok=True)
        return Snapshot(step, dest, dest.stat().st_size)

    def clear_partials(self) -> None:
        """Remove what a kill mid-copy left (``*.partial``: never listed, never whole)."""
        for stale in self.folder.glob("*.partial"):
            stale.unlink(missing_ok=True)

    def newest_good(self) -> Snapshot | None:
        """The newest snapshot that passes SQLite's quick check, or None."""
        for s in reversed(self.list()):
            if is_sound(s.path):
                return s
        return None


def is_sound(path: Path) -> bool:
    """Whether ``path`` is an SQLite file that passes ``PRAGMA quick_check``."""
    try:
        conn = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
        try:
            row = conn.execute("PRAGMA quick_check").fetchone()
            return bool(row) and row[0] == "ok"
        finally:
            conn.close()
    except sqlite3.Error:
        return False


def restore_hint(path: Path) -> str | None:
    """How to get a damaged memory back, in a few words; None when it has no snapshots at all
    (snapshots off, or not a memory)."""
    folder = SnapshotFolder(path)
    if not folder.folder.is_dir():
        return None
    good = folder.newest_good()
    if good is None:
        return f"none of its snapshots ({folder.folder}) is readable"
    return (f"its newest good snapshot is of step {good.step}: `nico-life restore {path}` puts "
            "it back (the damaged file is kept aside)")


def damaged(path: Path, what: str) -> StoreError:
    """The one-line error for a damaged memory: what is wrong, and the way back if there is one.

    Args:
        path: the memory file.
        what: what is wrong with it, e.g. "not a readable nico-life memory (...)".
    """
    hint = restore_hint(path)
    return StoreError(f"{path}: {what}" + (f"; {hint}" if hint else ""))
