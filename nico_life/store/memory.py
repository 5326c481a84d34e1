"""``MemoryStore``: one agent's memory in one SQLite file, checkpointed incrementally.

A checkpoint is one transaction that writes only what the maps', associations' and experience
buffers' journals say changed since the previous one, plus new metrics and events and the agent's
state (RNG, simulator, scenario position). SQLite's WAL journal makes each checkpoint atomic: a
process killed at any instant leaves the file at its last committed checkpoint. One process
writes (an exclusive ``flock`` on the file, released by the kernel when the process dies); any
number read, without blocking the writer, and see committed checkpoints only.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
import sqlite3
import struct
import threading
import time
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np

from nico_life import __version__
from nico_life.gwr import GWR, GWRParams, MapChanges
from nico_life.hebbian import Association, AssociationChanges
from nico_life.store.experience import ExperienceBuffer
from nico_life.store.schema import DDL, SCHEMA_VERSION

__all__ = ["MemoryStore", "StoreError", "CheckpointInfo", "digest_of", "stats"]

_SQLITE_MAGIC = b"SQLite format 3\x00"


class StoreError(Exception):
    """A memory file that cannot be used; the message names the file and says what to do."""


@dataclass(frozen=True)
class CheckpointInfo:
    step: int
    rows_written: int
    seconds: float


def _f8(a: np.ndarray) -> bytes:
    return np.ascontiguousarray(a, dtype="<f8").tobytes()


def _encode(value: Any) -> bytes:
    if isinstance(value, np.ndarray):
        head = json.dumps({"dtype": value.dtype.str, "shape": list(value.shape)}).encode()
        return b"A" + struct.pack("<I", len(head)) + head + np.ascontiguousarray(value).tobytes()
    return b"J" + json.dumps(value).encode()


def _decode(blob: bytes) -> Any:
    if blob[:1] == b"A":
        (n,) = struct.unpack("<I", blob[1:5])
        head = json.loads(blob[5:5 + n])
        return np.frombuffer(blob[5 + n:], dtype=head["dtype"]).reshape(head["shape"]).copy()
    return json.loads(blob[1:])


def _check_file(path: Path) -> None:
    if not path.exists():
        raise StoreError(f"{path}: no such memory file (start a run with `nico-life run "
                         f"SCENARIO --db {path}`)")
    if not path.is_file():
        raise StoreError(f"{path}: not a file")
    with open(path, "rb") as fh:
        head = fh.read(100)
    if len(head) < 100 or not head.startswith(_SQLITE_MAGIC):
        raise StoreError(f"{path}: not a nico-life memory (not an SQLite database)")


def _connect_ro(path: Path) -> sqlite3.Connection:
    # read-only: a reader never changes the file; WAL lets it read while the writer commits
    conn = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=10.0)
    conn.execute("PRAGMA query_only = ON")
    return conn


def _validate(conn: sqlite3.Connection, path: Path, *, thorough: bool) -> int:
    try:
        check = conn.execute("PRAGMA integrity_check" if thorough else "PRAGMA quick_check").fetchone()
        if not check or check[0] != "ok":
            raise StoreError(f"{path}: the database is corrupted ({check[0] if check else 'no answer'}); "
                             "restore it from a backup")
        row = conn.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone()
    except sqlite3.DatabaseError as exc:
        raise StoreError(f"{path}: not a readable nico-life memory ({exc})") from None
    if row is None:
        raise StoreError(f"{path}: not a nico-life memory (no schema version)")
    version = int(row[0])
    if version > SCHEMA_VERSION:
        raise StoreError(f"{path}: written by a newer nico-life (schema {version}, this one reads "
                         f"up to {SCHEMA_VERSION}); upgrade nico-life to open it")
    return version


class MemoryStore:
    """One agent's memory. Open with :meth:`create` (a new file) or :meth:`open`.

    The objects to checkpoint are registered with the ``track_*`` methods; :meth:`checkpoint`
    then writes what changed in them. ``restore_*`` rebuild them from the last checkpoint.
    """

    def __init__(self, path: Path, conn: sqlite3.Connection, *, writer: bool, lock_fd: int | None):
        self.path = path
        self._conn = conn
        self.writer = writer
        self._lock_fd = lock_fd
        self._maps: dict[str, GWR] = {}
        self._assocs: dict[str, Association] = {}
        self._experience: dict[str, ExperienceBuffer] = {}
        self._metrics: list[tuple[int, str, float]] = []
        self._events: list[tuple[int, str, str]] = []
        self._full = set()  # names whose journal was lost: write them whole next time
        self._folder: _WalFolder | None = None
        self._next_ids: dict[str, int] = {}  # as last written, per map

    # -------------------------------------------------------------------------------- opening
    @classmethod
    def create(cls, path, *, scenario: str, seed: int) -> "MemoryStore":
        """Create a new memory file; refuses one that exists."""
        path = Path(path)
        if path.exists():
            raise StoreError(f"{path}: already exists; resume it with `nico-life resume {path}` "
                             "or choose another --db")
        if not path.parent.exists():
            raise StoreError(f"{path}: the folder {path.parent} does not exist")
        tmp = path.with_name(path.name + ".creating")
        tmp.unlink(missing_ok=True)
        conn = sqlite3.connect(tmp)
        try:
            conn.execute("PRAGMA journal_mode = WAL")
            conn.executescript(DDL)
            conn.execute("INSERT INTO meta VALUES ('schema_version', ?)", (str(SCHEMA_VERSION),))
            conn.execute("INSERT INTO run VALUES (1, ?, ?, ?, ?)",
                         (scenario, int(seed), datetime.now(timezone.utc).isoformat(), __version__))
            conn.commit()
        finally:
            conn.close()
        os.replace(tmp, path)  # the file appears whole or not at all
        return cls.open(path, writer=True)

    @classmethod
    def open(cls, path, *, writer: bool = True) -> "MemoryStore":
        """Open an existing memory; a writer gets the file's exclusive lock or a StoreError."""
        path = Path(path)
        _check_file(path)
        lock_fd = None
        if writer:
            lock_fd = os.open(path, os.O_RDONLY)
            try:
                fcntl.flock(lock_fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(lock_fd)
                raise StoreError(f"{path}: another nico-life process is writing this memory; stop "
                                 "it first (readers such as `nico-life stats` need no lock)") from None
        try:
            ro = _connect_ro(path)
            try:
                _validate(ro, path, thorough=False)
            finally:
                ro.close()
            if writer:
                conn = sqlite3.connect(path, timeout=10.0, isolation_level=None)
                conn.execute("PRAGMA journal_mode = WAL")
                # NORMAL is durable against a killed process (WAL frames are written before
                # commit returns); only a power cut can lose the last checkpoints
                conn.execute("PRAGMA synchronous = NORMAL")
                conn.execute("PRAGMA cache_size = -65536")  # 64 MB: the whole memory stays hot
                # the WAL is folded into the file by a background checkpointer, not at commits
                conn.execute("PRAGMA wal_autocheckpoint = 0")
            else:
                conn = _connect_ro(path)
        except Exception:
            if lock_fd is not None:
                os.close(lock_fd)
            raise
        store = cls(path, conn, writer=writer, lock_fd=lock_fd)
        if writer:
            store._folder = _WalFolder(path)
        return store

    def close(self) -> None:
        if self._folder is not None:
            self._folder.stop()
            self._folder = None
        if self._conn is not None:
            if self.writer:
                try:
                    self._conn.execute("PRAGMA wal_checkpoint(TRUNCATE)")
                except sqlite3.OperationalError:  # a reader holds a snapshot: fold it next time
                    pass
            self._conn.close()
            self._conn = None
        if self._lock_fd is not None:
            os.close(self._lock_fd)  # releases the flock
            self._lock_fd = None

    def __enter__(self) -> "MemoryStore":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ---------------------------------------------------------------------------- registering
    def track_map(self, name: str, gwr: GWR) -> None:
        self._maps[name] = gwr
        if self.writer:
            self._conn.execute("INSERT OR IGNORE INTO maps VALUES (?, ?, ?, ?)",
                               (name, gwr.dim, json.dumps(gwr.params.to_dict()), gwr.next_id))

    def track_association(self, name: str, assoc: Association, *, sensory: str, motor: str) -> None:
        if self._maps.get(sensory) is not assoc.sensory or self._maps.get(motor) is not assoc.motor:
            raise ValueError(f"track_association({name!r}): track its maps {sensory!r} and "
                             f"{motor!r} first")
        self._assocs[name] = assoc
        if self.writer:
            self._conn.execute("INSERT OR IGNORE INTO associations VALUES (?, ?, ?, ?)",
                               (name, sensory, motor, assoc.alpha))

    def track_experience(self, skill: str, buffer: ExperienceBuffer) -> None:
        self._experience[skill] = buffer
        if self.writer:
            self._conn.execute("INSERT OR IGNORE INTO experience_sets VALUES (?, ?, ?, ?)",
                               (skill, buffer.width, buffer.capacity, buffer.seen))

    def record_metric(self, step: int, name: str, value: float) -> None:
        self._metrics.append((int(step), name, float(value)))

    def record_event(self, step: int, kind: str, args: dict) -> None:
        self._events.append((int(step), kind, json.dumps(args, sort_keys=True)))

    # ----------------------------------------------------------------------------- checkpoint
    def checkpoint(self, step: int, *, state: dict[str, Any]) -> CheckpointInfo:
        """Write everything that changed since the last checkpoint, in one transaction."""
        if not self.writer:
            raise StoreError(f"{self.path}: opened read-only")
        t0 = time.perf_counter()
        maps = {n: (g.snapshot() if n in self._full else g.drain_changes(), n in self._full)
                for n, g in self._maps.items()}
        assocs = {n: (a.snapshot() if n in self._full else a.drain_changes(), n in self._full)
                  for n, a in self._assocs.items()}
        exp = {n: b.drain_changes() for n, b in self._experience.items()}
        c = self._conn
        rows = 0
        try:
            c.execute("BEGIN IMMEDIATE")
            for name, (ch, whole) in maps.items():
                rows += self._write_map(name, ch, whole=whole)
            for name, (ch, whole) in assocs.items():
                rows += self._write_links(name, ch, whole=whole)
            for skill, ch in exp.items():
                buf = self._experience[skill]
                c.executemany("INSERT OR REPLACE INTO experience VALUES (?, ?, ?, ?)",
                              [(skill, int(s), int(st), _f8(r))
                               for s, st, r in zip(ch.slots, ch.steps, ch.rows)])
                c.execute("UPDATE experience_sets SET seen = ? WHERE skill = ?", (buf.seen, skill))
                rows += len(ch.slots) + 1
            c.executemany("INSERT INTO metrics VALUES (?, ?, ?)", self._metrics)
            rows += self._thin_history(int(step))
            c.executemany("INSERT INTO events VALUES (?, ?, ?)", self._events)
            c.executemany("INSERT OR REPLACE INTO agent_state VALUES (?, ?)",
                          [(k, _encode(v)) for k, v in state.items()])
            c.execute("INSERT OR REPLACE INTO agent_state VALUES ('step', ?)", (_encode(int(step)),))
            rows += len(self._metrics) + len(self._events) + len(state) + 1
            seconds = time.perf_counter() - t0
            c.execute("INSERT INTO checkpoints (step, wall_time, rows_written, seconds) "
                      "VALUES (?, ?, ?, ?)", (int(step), time.time(), rows + 1, seconds))
            c.execute("COMMIT")
        except BaseException:
            if c.in_transaction:
                c.execute("ROLLBACK")
            # the journals were drained: make the next checkpoint write these objects whole
            self._full.update(self._maps)
            self._full.update(self._assocs)
            raise
        self._full.clear()
        self._next_ids = {n: ch.next_id for n, (ch, _) in maps.items()}
        self._metrics.clear()
        self._events.clear()
        return CheckpointInfo(int(step), rows + 1, time.perf_counter() - t0)

    # metrics older than KEEP_STEPS keep one step in 10, older than 10 * KEEP_STEPS one in 100:
    # a lifelong run's history grows by a hundredth of its full rate
    KEEP_STEPS = 5000

    def _thin_history(self, step: int) -> int:
        c = self._conn
        done = 0
        for level, (age, stride) in enumerate(((self.KEEP_STEPS, 10), (10 * self.KEEP_STEPS, 100))):
            key = f"thinned_{level}"
            row = c.execute("SELECT value FROM meta WHERE key = ?", (key,)).fetchone()
            lo, hi = int(row[0]) if row else 0, step - age
            if hi - lo < self.KEEP_STEPS // 5:  # thin in batches, not at every checkpoint
                continue
            for table in ("metrics", "checkpoints"):
                done += c.execute(f"DELETE FROM {table} WHERE step >= ? AND step < ? AND step % ? != 0",
                                  (lo, hi, stride)).rowcount
            c.execute("INSERT OR REPLACE INTO meta VALUES (?, ?)", (key, str(hi)))
        return done

    def compact_wal(self) -> None:
        """Fold the write-ahead log into the database file and truncate it."""
        self._conn.execute("PRAGMA wal_checkpoint(TRUNCATE)")

    def _write_map(self, name: str, ch: MapChanges, *, whole: bool) -> int:
        c = self._conn
        if whole:
            c.execute("DELETE FROM neurons WHERE map = ?", (name,))
            c.execute("DELETE FROM edges WHERE map = ?", (name,))
        if self._next_ids.get(name) != ch.next_id:
            c.execute("UPDATE maps SET next_id = ? WHERE name = ?", (ch.next_id, name))
        # deletions first: an edge that was removed and made again is in both lists
        c.executemany("DELETE FROM edges WHERE map = ? AND a = ? AND b = ?",
                      [(name, a, b) for a, b in ch.removed_edges.tolist()])
        c.executemany("DELETE FROM neurons WHERE map = ? AND id = ?",
                      [(name, i) for i in ch.removed_ids.tolist()])
        blob = _f8(ch.weights)
        width = 8 * ch.weights.shape[1] if ch.weights.ndim == 2 else 0
        # an upsert updates a row in place; REPLACE would delete and insert it
        c.executemany("INSERT INTO neurons VALUES (?, ?, ?, ?) ON CONFLICT (map, id) DO UPDATE "
                      "SET weights = excluded.weights, habituation = excluded.habituation",
                      [(name, i, blob[k * width:(k + 1) * width], h) for k, (i, h) in
                       enumerate(zip(ch.ids.tolist(), ch.habituation.tolist()))])
        c.executemany("INSERT INTO edges VALUES (?, ?, ?, ?) ON CONFLICT (map, a, b) DO UPDATE "
                      "SET age = excluded.age",
                      [(name, a, b, age) for (a, b), age in
                       zip(ch.edges.tolist(), ch.edge_ages.tolist())])
        return 1 + len(ch.removed_edges) + len(ch.removed_ids) + len(ch.ids) + len(ch.edges)

    def _write_links(self, name: str, ch: AssociationChanges, *, whole: bool) -> int:
        c = self._conn
        if whole:
            c.execute("DELETE FROM links WHERE association = ?", (name,))
        c.executemany("DELETE FROM links WHERE association = ? AND s = ? AND m = ?",
                      [(name, s, m) for s, m in ch.removed_pairs.tolist()])
        c.executemany("INSERT INTO links VALUES (?, ?, ?, ?) ON CONFLICT (association, s, m) "
                      "DO UPDATE SET weight = excluded.weight",
                      [(name, s, m, w) for (s, m), w in zip(ch.pairs.tolist(), ch.weights.tolist())])
        return len(ch.removed_pairs) + len(ch.pairs)

    # -------------------------------------------------------------------------------- restore
    def last_step(self) -> int | None:
        row = self._conn.execute("SELECT value FROM agent_state WHERE key = 'step'").fetchone()
        return None if row is None else int(_decode(row[0]))

    def run_info(self) -> dict:
        scenario, seed, created, version = self._conn.execute(
            "SELECT scenario, seed, created, software_version FROM run").fetchone()
        return {"scenario": scenario, "seed": seed, "created": created, "software_version": version}

    def state(self) -> dict[str, Any]:
        """The agent state of the last checkpoint."""
        return {k: _decode(v) for k, v in self._conn.execute("SELECT key, value FROM agent_state")}

    def map_names(self) -> list[str]:
        return [r[0] for r in self._conn.execute("SELECT name FROM maps ORDER BY name")]

    def restore_map(self, name: str, *, rng: np.random.Generator) -> GWR:
        row = self._conn.execute("SELECT dim, params, next_id FROM maps WHERE name = ?",
                                 (name,)).fetchone()
        if row is None:
            raise StoreError(f"{self.path}: no map named {name!r}")
        dim, params, next_id = row
        gwr = GWR(dim, GWRParams(**json.loads(params)), rng=rng)
        ids, weights, hab = _neuron_rows(self._conn, name, dim)
        edges, ages = _edge_rows(self._conn, name)
        gwr.apply_changes(MapChanges(ids, ids, weights, hab, np.zeros(0, np.int64), edges, ages,
                                     next_id))
        gwr.drain_changes()
        self.track_map(name, gwr)
        return gwr

    def restore_association(self, name: str) -> Association:
        row = self._conn.execute("SELECT sensory, motor, alpha FROM associations WHERE name = ?",
                                 (name,)).fetchone()
        if row is None:
            raise StoreError(f"{self.path}: no association named {name!r}")
        sensory, motor, alpha = row
        assoc = Association(self._maps[sensory], self._maps[motor], alpha=alpha)
        pairs, weights = _link_rows(self._conn, name)
        assoc.apply_changes(AssociationChanges(pairs, weights, np.zeros((0, 2), np.int64)))
        assoc.drain_changes()
        self.track_association(name, assoc, sensory=sensory, motor=motor)
        return assoc

    def restore_experience(self, skill: str, *, rng: np.random.Generator) -> ExperienceBuffer:
        row = self._conn.execute("SELECT width, capacity, seen FROM experience_sets WHERE skill = ?",
                                 (skill,)).fetchone()
        if row is None:
            raise StoreError(f"{self.path}: no experience for skill {skill!r}")
        width, capacity, seen = row
        buf = ExperienceBuffer(width, capacity=capacity, rng=rng)
        data = self._conn.execute("SELECT slot, step, data FROM experience WHERE skill = ? "
                                  "ORDER BY slot", (skill,)).fetchall()
        if data:
            slots, steps, blobs = zip(*data)
            buf.restore(slots, np.frombuffer(b"".join(blobs), "<f8").reshape(-1, width), steps,
                        seen=seen)
        else:
            buf.seen = seen
        self.track_experience(skill, buf)
        return buf

    def metrics(self, name: str | None = None) -> list[tuple[int, str, float]]:
        q = "SELECT step, name, value FROM metrics"
        args: tuple = ()
        if name is not None:
            q += " WHERE name = ?"
            args = (name,)
        return list(self._conn.execute(q + " ORDER BY rowid", args))

    def events(self) -> list[tuple[int, str, dict]]:
        return [(s, k, json.loads(a)) for s, k, a in
                self._conn.execute("SELECT step, kind, args FROM events ORDER BY rowid")]


class _WalFolder:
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
            except sqlite3.Error:  # busy now: the next round will do it
                pass

    def stop(self) -> None:
        self._stop.set()
        self._thread.join()
        self._conn.close()


def _neuron_rows(conn, name: str, dim: int):
    rows = conn.execute("SELECT id, weights, habituation FROM neurons WHERE map = ? ORDER BY id",
                        (name,)).fetchall()
    if not rows:
        return np.zeros(0, np.int64), np.zeros((0, dim)), np.zeros(0)
    ids, blobs, hab = zip(*rows)
    return (np.array(ids, np.int64), np.frombuffer(b"".join(blobs), "<f8").reshape(-1, dim).copy(),
            np.array(hab, np.float64))


def _edge_rows(conn, name: str):
    rows = conn.execute("SELECT a, b, age FROM edges WHERE map = ? ORDER BY a, b", (name,)).fetchall()
    arr = np.array(rows, np.int64).reshape(-1, 3)
    return arr[:, :2], arr[:, 2]


def _link_rows(conn, name: str):
    rows = conn.execute("SELECT s, m, weight FROM links WHERE association = ? ORDER BY s, m",
                        (name,)).fetchall()
    if not rows:
        return np.zeros((0, 2), np.int64), np.zeros(0)
    s, m, w = zip(*rows)
    return np.column_stack([s, m]).astype(np.int64), np.array(w, np.float64)


# ------------------------------------------------------------------------------------- digest
def _digest(maps: dict[str, tuple], links: dict[str, tuple]) -> str:
    """sha256 over every map (ids, weights, habituation, edges with ages) and every link,
    each sorted by id, so that the order rows were written in does not matter."""
    h = hashlib.sha256()
    for name in sorted(maps):
        ids, weights, hab, edges, ages = maps[name]
        order = np.argsort(ids, kind="stable")
        h.update(b"map\0" + name.encode() + b"\0")
        h.update(np.asarray(ids, "<i8")[order].tobytes())
        h.update(_f8(np.asarray(weights)[order]))
        h.update(_f8(np.asarray(hab)[order]))
        e = np.column_stack([np.asarray(edges, np.int64).reshape(-1, 2), ages]).astype("<i8")
        h.update(e[np.lexsort((e[:, 1], e[:, 0]))].tobytes())
    for name in sorted(links):
        pairs, weights = links[name]
        p = np.asarray(pairs, "<i8").reshape(-1, 2)
        order = np.lexsort((p[:, 1], p[:, 0]))
        h.update(b"links\0" + name.encode() + b"\0")
        h.update(p[order].tobytes())
        h.update(_f8(np.asarray(weights)[order]))
    return h.hexdigest()


def digest_of(maps: dict[str, GWR], associations: dict[str, Association]) -> str:
    """The digest of in-memory maps and associations (equals :func:`stats`' after a checkpoint)."""
    return _digest({n: (g.ids, g.weights, g.habituation, g.edges, g.edge_ages) for n, g in maps.items()},
                   {n: a.links for n, a in associations.items()})


def stats(path) -> dict:
    """What a memory holds, read without disturbing a writer (the CLI's ``stats --json``)."""
    path = Path(path)
    _check_file(path)
    conn = _connect_ro(path)
    try:
        version = _validate(conn, path, thorough=False)
        conn.execute("BEGIN")  # one snapshot: never half of a checkpoint
        row = conn.execute("SELECT value FROM agent_state WHERE key = 'step'").fetchone()
        step = None if row is None else int(_decode(row[0]))
        maps_raw, out_maps = {}, {}
        for name, dim in conn.execute("SELECT name, dim FROM maps ORDER BY name").fetchall():
            ids, weights, hab = _neuron_rows(conn, name, dim)
            edges, ages = _edge_rows(conn, name)
            maps_raw[name] = (ids, weights, hab, edges, ages)
            connected = conn.execute(
                "SELECT COUNT(*) FROM (SELECT l.s AS id FROM links l JOIN associations a "
                "ON l.association = a.name WHERE a.sensory = ?1 UNION SELECT l.m FROM links l "
                "JOIN associations a ON l.association = a.name WHERE a.motor = ?1)", (name,)).fetchone()[0]
            out_maps[name] = {"neurons": len(ids), "edges": len(edges), "connected": connected}
        links_raw, out_assocs = {}, {}
        for (name,) in conn.execute("SELECT name FROM associations ORDER BY name").fetchall():
            links_raw[name] = _link_rows(conn, name)
            out_assocs[name] = {"links": len(links_raw[name][1])}
        experience = dict(conn.execute("SELECT s.skill, COUNT(e.slot) FROM experience_sets s "
                                       "LEFT JOIN experience e ON e.skill = s.skill "
                                       "GROUP BY s.skill ORDER BY s.skill").fetchall())
        count = conn.execute("SELECT COUNT(*) FROM checkpoints").fetchone()[0]
        last = conn.execute("SELECT step, rows_written, seconds FROM checkpoints "
                            "ORDER BY id DESC LIMIT 1").fetchone()
        conn.execute("COMMIT")
    except sqlite3.DatabaseError as exc:
        raise StoreError(f"{path}: not a readable nico-life memory ({exc})") from None
    finally:
        conn.close()
    return {
        "step": step,
        "maps": out_maps,
        "associations": out_assocs,
        "experience": experience,
        "checkpoints": {"count": count, "last": None if last is None else
                        {"step": last[0], "rows_written": last[1], "seconds": last[2]}},
        "file_bytes": path.stat().st_size + _wal_bytes(path),
        "schema_version": version,
        "digest": _digest(maps_raw, links_raw),
    }


def _wal_bytes(path: Path) -> int:
    wal = path.with_name(path.name + "-wal")
    return wal.stat().st_size if wal.exists() else 0
