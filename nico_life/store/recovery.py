"""Checking a memory through and putting a snapshot back: ``nico-life verify`` and ``restore``.

``verify`` reads the whole file (SQLite's integrity check, not the quick one every open makes),
its schema, and recomputes the digest of every map and link from the rows against the digest the
last checkpoint wrote with them, so a file that SQLite can read but that holds pages of two
checkpoints (a write-ahead log deleted half folded, say) is found too.

``restore`` moves the memory aside (``life.sqlite.damaged-20261218T101500``, with its ``-wal``;
never deleted) and copies a snapshot in its place; ``resume`` then continues from the snapshot's
step, and with the run's seed relearns exactly what the lost steps had learnt.
"""

from __future__ import annotations

import os
import sqlite3
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

from nico_life.store.connection import check_file, connect_reader, memory_bytes, writer_pid
from nico_life.store.errors import StoreError
from nico_life.store.schema import SCHEMA_VERSION
from nico_life.store.snapshots import Snapshot, SnapshotFolder, copy_consistent, is_sound
from nico_life.store.stats import stats

__all__ = ["Finding", "restore", "verify"]


@dataclass(frozen=True)
class Finding:
    """One line of ``verify``: what was checked, whether it holds, what was found."""

    check: str
    ok: bool
    text: str


def verify(path) -> list[Finding]:
    """Check the memory at ``path`` through; stops at the first check that fails.

    Returns:
        One finding per check: the file, integrity, schema, digest, last checkpoint.
    """
    path = Path(path)
    try:
        check_file(path)
    except StoreError as exc:
        return [Finding("file", False, str(exc).split(": ", 1)[-1])]
    out = [Finding("file", True, f"{memory_bytes(path) / 1e6:.2f} MB an SQLite database")]
    try:
        conn = connect_reader(path)
        try:
            rows = [r[0] for r in conn.execute("PRAGMA integrity_check(5)").fetchall()]
        finally:
            conn.close()
    except sqlite3.DatabaseError as exc:
        rows = [str(exc)]
    if rows != ["ok"]:
        return out + [Finding("integrity", False, "; ".join(rows))]
    out.append(Finding("integrity", True, "every page and index sound (integrity_check)"))
    try:
        report = stats(path)
    except StoreError as exc:
        return out + [Finding("schema", False, str(exc).split(": ", 1)[-1])]
    version = report["schema_version"]
    out.append(Finding("schema", True, f"{version}" + (" (current)" if version == SCHEMA_VERSION
                       else f" (a writer upgrades it to {SCHEMA_VERSION})")))
    stored, again = report["stored_digest"], report["digest"]
    if stored is None:
        out.append(Finding("digest", True, f"{again[:16]} recomputed; none stored (written before "
                           "nico-life stored one)"))
    elif stored != again:
        return out + [Finding("digest", False, f"the rows give {again[:16]}, the last checkpoint "
                              f"wrote {stored[:16]}: the file holds parts of two checkpoints")]
    else:
        out.append(Finding("digest", True, f"{again[:16]} recomputed from the rows = stored"))
    last = report["checkpoints"]["last"]
    if report["step"] is not None and (last is None or last["step"] != report["step"]):
        return out + [Finding("checkpoint", False, f"the agent state is of step {report['step']}, "
                              f"the last checkpoint row of {last and last['step']}")]
    out.append(Finding("checkpoint", True, "none yet" if report["step"] is None
                       else f"step {report['step']}, state and checkpoint rows agree"))
    return out


def restore(path, *, step: int | None = None) -> tuple[Snapshot, Path | None]:
    """Put a snapshot back in place of the memory at ``path``; the memory is kept aside.

    Args:
        path: the memory file (it may be damaged, truncated or gone).
        step: the snapshot's step; None: the newest that passes SQLite's quick check.

    Returns:
        The snapshot put back, and where the memory that was there now is (None: there was none).

    Raises:
        StoreError: a writer is running, no such snapshot, or none that is sound.
    """
    path = Path(path)
    pid = writer_pid(path) if path.exists() else None
    if pid is not None:
        raise StoreError(f"{path}: process {pid} is writing this memory; stop it before restoring")
    folder = SnapshotFolder(path)
    if step is None:
        snap = folder.newest_good()
        if snap is None:
            raise StoreError(f"{path}: no sound snapshot in {folder.folder} to restore from")
    else:
        snap = folder.at(step)
        if not is_sound(snap.path):
            raise StoreError(f"{snap.path}: the snapshot of step {step} is damaged too; "
                             "`nico-life restore` without --step takes the newest sound one")
    aside = _set_aside(path)
    src = sqlite3.connect(f"file:{snap.path}?mode=ro", uri=True)
    try:
        copy_consistent(src, path)
    except (sqlite3.Error, OSError) as exc:
        raise StoreError(f"{path}: restoring the snapshot of step {snap.step} failed ({exc}); "
                         f"the memory that was there is {aside}") from None
    finally:
        src.close()
    return snap, aside


def _set_aside(path: Path) -> Path | None:
    """Move the memory and its -wal/-shm to ``<name>.damaged-<UTC time>``; None if none."""
    if not path.exists():
        return None
    stamp = datetime.now(timezone.utc).strftime("%Y%m%dT%H%M%S")
    aside = path.with_name(f"{path.name}.damaged-{stamp}")
    n = 1
    while aside.exists():
        n += 1
        aside = path.with_name(f"{path.name}.damaged-{stamp}-{n}")
    for suffix in ("-wal", "-shm"):
        part = path.with_name(path.name + suffix)
        if part.exists():
            os.replace(part, aside.with_name(aside.name + suffix))
    os.replace(path, aside)
    return aside

