"""What a memory holds, read in one snapshot without disturbing its writer (``stats --json``)."""

from __future__ import annotations

import sqlite3
from pathlib import Path

from nico_life.store.connection import check_file, connect_reader, memory_bytes
from nico_life.store.digest import digest
from nico_life.store.experience_rows import ExperienceRows
from nico_life.store.history import History
from nico_life.store.link_rows import LinkRows
from nico_life.store.map_rows import MapRows
from nico_life.store.model_rows import ModelRows
from nico_life.store.schema import check_memory
from nico_life.store.snapshots import SnapshotFolder, damaged

__all__ = ["file_breakdown", "peek_step", "stats"]


# tables that hold one thing between them, counted under its name
_PARTS = {"metric_values": "metrics", "metric_names": "metrics"}


def file_breakdown(path) -> dict[str, float] | None:
    """Where the memory file's bytes are, MB: each table with its indexes, and ``free`` (pages
    SQLite reuses before it grows the file). Reads the file as written back (run after
    :meth:`MemoryStore.compact_wal` to count what the WAL holds). None where this SQLite was
    built without its ``dbstat`` table.
    """
    conn = sqlite3.connect(f"file:{Path(path)}?mode=ro", uri=True)
    try:
        sizes: dict[str, float] = {}
        for table, mb in conn.execute(
                "SELECT coalesce(t.tbl_name, s.name), sum(s.pgsize) / 1e6 FROM dbstat s "
                "LEFT JOIN sqlite_master t ON t.name = s.name GROUP BY 1"):
            part = _PARTS.get(table, table)
            sizes[part] = sizes.get(part, 0.0) + mb
        page = conn.execute("PRAGMA page_size").fetchone()[0]
        sizes["free"] = conn.execute("PRAGMA freelist_count").fetchone()[0] * page / 1e6
    except sqlite3.OperationalError:
        return None
    finally:
        conn.close()
    return sizes


def stats(path) -> dict:
    """Step, maps (neurons, edges, connected, models), the physical moves, the commanded
    motions and the robot's clock (seconds of NICO's motion) made (in all, and in the bootstrap), links, experience, checkpoints, file size, schema
    version, digest (recomputed from the rows, and as the last checkpoint stored it), snapshots
    (step, bytes) and the fork it is ({parent, step} or None) of the memory at ``path``."""
    path = Path(path)
    check_file(path)
    conn = connect_reader(path)
    try:
        version = check_memory(conn, path)
        conn.execute("BEGIN")  # one snapshot: never half of a checkpoint
        out = _read(conn)
        conn.execute("COMMIT")
    except sqlite3.DatabaseError as exc:
        raise damaged(path, f"not a readable nico-life memory ({exc})") from None
    finally:
        conn.close()
    out["file_bytes"] = memory_bytes(path)
    out["schema_version"] = version
    out["snapshots"] = [{"step": s.step, "bytes": s.size_bytes} for s in SnapshotFolder(path).list()]
    return out


def _read(conn: sqlite3.Connection) -> dict:
    # only tables every schema version has: a reader never needs to upgrade a file for this
    map_rows, link_rows = MapRows(conn), LinkRows(conn)
    maps_raw, out_maps = {}, {}
    for name, dim in conn.execute("SELECT name, dim FROM maps ORDER BY name").fetchall():
        ids, weights, hab = map_rows.neurons(name, dim)
        edges, ages = map_rows.edges(name)
        maps_raw[name] = (ids, weights, hab, edges, ages)
        out_maps[name] = {"neurons": len(ids), "edges": len(edges),
                          "connected": link_rows.connected(name)}
    links_raw = {name: link_rows.links(name) for name in link_rows.names()}
    models_raw = _models(conn, {n: m[1].shape[1] for n, m in maps_raw.items()})
    for name, (ids, _) in models_raw.items():
        out_maps[name]["models"] = len(ids)
    count, last = History(conn).checkpoints()
    meta = dict(conn.execute("SELECT key, value FROM meta WHERE key IN "
                             "('digest', 'fork_parent', 'fork_step')").fetchall())
    fork = {"parent": meta["fork_parent"], "step": int(meta["fork_step"])} \
        if "fork_parent" in meta else None
    latest = {name: conn.execute("SELECT value FROM metrics WHERE name = ? ORDER BY step DESC "
                                 "LIMIT 1", (name,)).fetchone()
              for name in ("moves", "bootstrap_moves", "motions", "bootstrap_motions",
                           "clock_s", "bootstrap_clock_s")}
    counted = {name: None if row is None else (float(row[0]) if name.endswith("_s") else int(row[0]))
               for name, row in latest.items()}
    return {"step": History(conn).last_step(), "maps": out_maps,
            "moves": {"total": counted["moves"], "bootstrap": counted["bootstrap_moves"]},
            "motions": {"total": counted["motions"], "bootstrap": counted["bootstrap_motions"]},
            "clock_s": {"total": counted["clock_s"], "bootstrap": counted["bootstrap_clock_s"]},
            "associations": {n: {"links": len(w)} for n, (_, w) in links_raw.items()},
            "experience": ExperienceRows(conn).counts(),
            "checkpoints": {"count": count, "last": last},
            "digest": digest(maps_raw, links_raw, models_raw), "stored_digest": meta.get("digest"),
            "fork": fork}


def _models(conn: sqlite3.Connection, dims: dict[str, int]) -> dict[str, tuple]:
    """Each modelled map's (ids, statistics rows); none in a file from before schema 4 (a reader
    does not upgrade it)."""
    if conn.execute("SELECT 1 FROM sqlite_master WHERE name = 'model_sets'").fetchone() is None:
        return {}
    rows = ModelRows(conn)
    out = {}
    for name, outputs in conn.execute("SELECT map, outputs FROM model_sets ORDER BY map"):
        d = dims.get(name)
        if d is None:
            continue
        stored = rows.read(name, dim=d)
        out[name] = (stored.changes.ids, stored.changes.rows)
    return out


def peek_step(path) -> int | None:
    """The step of a memory's last checkpoint, or None (no file, not readable, no checkpoint).

    For progress displays that look often: no integrity check, one indexed read.
    """
    path = Path(path)
    if not path.is_file():
        return None
    try:
        conn = connect_reader(path)
        try:
            return History(conn).last_step()
        finally:
            conn.close()
    except sqlite3.DatabaseError:
        return None
