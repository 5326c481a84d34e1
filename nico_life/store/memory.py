"""``MemoryStore``: one agent's memory in one SQLite file, checkpointed incrementally.

The file's parts each have their room: :mod:`~nico_life.store.connection` (what counts as a
memory, the writer's lock, pragmas, the WAL folder), :mod:`~nico_life.store.schema` and
:mod:`~nico_life.store.migrations` (the tables and their upgrades), one row mapper per kind of
object (:mod:`~nico_life.store.map_rows`, :mod:`~nico_life.store.link_rows`,
:mod:`~nico_life.store.experience_rows`, :mod:`~nico_life.store.history`), the transaction
(:mod:`~nico_life.store.checkpoint`) and :mod:`~nico_life.store.stats`. This class puts them
together: open a file, say what to track, checkpoint it, load it back.
"""

from __future__ import annotations

import os
import sqlite3
from contextlib import contextmanager
from dataclasses import replace
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Callable, Iterator, NamedTuple

import numpy as np

from nico_life import __version__
from nico_life.gwr import GWR
from nico_life.hebbian import Association
from nico_life.map_view import MapView
from nico_life.neuron_models import NeuronModels
from nico_life.store.checkpoint import CheckpointInfo, Checkpointer
from nico_life.store.connection import (WalFolder, WriterLock, check_file, check_writable,
                                        connect_reader, connect_writer)
from nico_life.store.errors import StoreError
from nico_life.store.experience import ExperienceBuffer
from nico_life.store.experience_rows import ExperienceRows
from nico_life.store.history import History
from nico_life.store.link_rows import LinkRows
from nico_life.store.map_rows import MapRows
from nico_life.store.model_rows import ModelRows
from nico_life.store.migrations import upgrade, upgraded_copy
from nico_life.store.schema import DDL, SCHEMA_VERSION, check_memory
from nico_life.store.snapshots import Snapshot, SnapshotFolder

__all__ = ["MemoryStore", "Recorded"]


class Recorded(NamedTuple):
    """A metric (``what`` "metric": ``name``, ``value`` a float) or an event ("event": ``name``
    its kind, ``value`` its arguments) as the agent records it at ``step``."""

    what: str
    step: int
    name: str
    value: Any


class MemoryStore:
    """One agent's memory. Open with :meth:`create` (a new file) or :meth:`open`.

    Objects to checkpoint are registered with the ``track_*`` methods; :meth:`checkpoint` then
    writes what changed in them. ``load_*`` fill an agent's own (empty) objects from the last
    checkpoint; ``restore_*`` build new ones, for reading.
    """

    def __init__(self, path: Path, conn: sqlite3.Connection, *, lock: WriterLock | None,
                 upgraded_from: int | None = None):
        self.path = path
        self.writer = lock is not None
        self.upgraded_from = upgraded_from  # the schema the file had when opened, if older
        self._conn = conn
        self._lock = lock
        self._cp = Checkpointer(conn, path)
        self._folder = WalFolder(path) if self.writer else None
        # called with each metric and event as it is recorded (a live recording of the run)
        self._listeners: list[Callable[[Recorded], None]] = []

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
        try:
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
        except (sqlite3.Error, OSError) as exc:
            tmp.unlink(missing_ok=True)
            raise StoreError(f"{path}: cannot create the memory ({exc}); check that the folder is "
                             "writable and the disk has space") from None
        return cls.open(path, writer=True)

    @classmethod
    def open(cls, path, *, writer: bool = True) -> "MemoryStore":
        """Open an existing memory; a writer gets the file's exclusive lock or a StoreError.

        A memory of an older schema is upgraded: in the file by a writer (one transaction), in
        an in-memory copy for a reader.
        """
        path = Path(path)
        check_file(path)
        lock = WriterLock(path) if writer else None
        try:
            if writer:
                check_writable(path)
            ro = connect_reader(path)
            try:
                version = check_memory(ro, path)
            except BaseException:
                ro.close()
                raise
            if not writer:
                conn = ro if version == SCHEMA_VERSION else upgraded_copy(ro, path, version)
                return cls(path, conn, lock=None, upgraded_from=_older(version))
            ro.close()
            SnapshotFolder(path).clear_partials()  # a copy a killed writer left half made
            conn = connect_writer(path)
            try:
                upgrade(conn, path, version)
            except BaseException:
                conn.close()
                raise
        except BaseException:
            if lock is not None:
                lock.release()
            raise
        return cls(path, conn, lock=lock, upgraded_from=_older(version))

    def close(self) -> None:
        if self._folder is not None:
            self._folder.stop()
            self._folder = None
        if self._conn is not None:
            if self.writer:
                try:
                    self._conn.execute("PRAGMA wal_checkpoint(TRUNCATE)")
                except sqlite3.Error:  # a reader holds a snapshot, or the disk is full: later
                    pass
            self._conn.close()
            self._conn = None
        if self._lock is not None:
            self._lock.release()
            self._lock = None

    @contextmanager
    def snapshot(self) -> Iterator["MemoryStore"]:
        """Read in one snapshot inside the block: a reader then never sees two checkpoints of a
        running writer mixed (each read outside a block sees the latest one)."""
        if self.writer:
            yield self  # the writer's own reads see what it wrote
            return
        self._conn.execute("BEGIN")
        try:
            yield self
        finally:
            self._conn.execute("COMMIT")

    def __enter__(self) -> "MemoryStore":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ---------------------------------------------------------------------------- registering
    def track_map(self, name: str, gwr: GWR) -> None:
        self._cp.maps[name] = gwr

    def track_association(self, name: str, assoc: Association, *, sensory: str, motor: str) -> None:
        maps = self._cp.maps
        if maps.get(sensory) is not assoc.sensory or maps.get(motor) is not assoc.motor:
            raise ValueError(f"track_association({name!r}): track its maps {sensory!r} and "
                             f"{motor!r} first")
        self._cp.track_link(name, assoc, sensory, motor)

    def track_experience(self, skill: str, buffer: ExperienceBuffer) -> None:
        self._cp.experience[skill] = buffer

    def track_models(self, map_name: str, models: NeuronModels) -> None:
        if self._cp.maps.get(map_name) is not models.gwr:
            raise ValueError(f"track_models({map_name!r}): track the map {map_name!r} first")
        self._cp.models[map_name] = models

    def record_metric(self, step: int, name: str, value: float) -> None:
        self._cp.record_metric(step, name, value)
        for listener in self._listeners:
            listener(Recorded("metric", step, name, value))

    def record_event(self, step: int, kind: str, args: dict) -> None:
        self._cp.record_event(step, kind, args)
        for listener in self._listeners:
            listener(Recorded("event", step, kind, args))

    def listen(self, listener: Callable[["Recorded"], None]) -> Callable[[], None]:
        """Call ``listener`` with every metric and event as it is recorded (before the checkpoint
        that writes it); returns the function that stops it."""
        self._listeners.append(listener)
        return lambda: self._listeners.remove(listener)

    def checkpoint(self, step: int, *, state: dict[str, Any]) -> CheckpointInfo:
        """Write everything that changed since the last good checkpoint, in one transaction.

        Raises:
            CheckpointError: the write failed; the file keeps its last good checkpoint and the
                next checkpoint writes what this one would have.
        """
        if not self.writer:
            raise StoreError(f"{self.path}: opened read-only")
        return self._cp.checkpoint(step, state)

    def take_snapshot(self, *, every: int, keep: int) -> Snapshot:
        """A whole copy of the memory as of its last checkpoint, beside it
        (:mod:`~nico_life.store.snapshots`); older ones beyond ``keep`` are dropped.

        Raises:
            StoreError: the copy failed (the memory itself is untouched).
        """
        if not self.writer:
            raise StoreError(f"{self.path}: opened read-only")
        step = self.last_step()
        try:
            return SnapshotFolder(self.path).take(self._conn, step, every=every, keep=keep)
        except (sqlite3.Error, OSError) as exc:
            raise StoreError(f"{self.path}: snapshot of step {step} failed ({exc}); the memory "
                             "is unharmed, the next snapshot tries again") from None

    def compact_wal(self) -> None:
        """Fold the write-ahead log into the database file and truncate it."""
        self._conn.execute("PRAGMA wal_checkpoint(TRUNCATE)")

    # -------------------------------------------------------------------------------- reading
    def last_step(self) -> int | None:
        return History(self._conn).last_step()

    def run_info(self) -> dict:
        scenario, seed, created, version = self._conn.execute(
            "SELECT scenario, seed, created, software_version FROM run").fetchone()
        return {"scenario": scenario, "seed": seed, "created": created, "software_version": version}

    def state(self) -> dict[str, Any]:
        """The agent state of the last checkpoint."""
        return History(self._conn).state()

    def map_names(self) -> list[str]:
        return MapRows(self._conn).names()

    def map_view(self, name: str) -> MapView:
        """The stored map ``name`` as arrays to look at (no GWR is built).

        Raises:
            StoreError: no map of that name.
        """
        stored = self._read(MapRows, name, "map")
        ids = stored.changes.ids
        linked, counts = LinkRows(self._conn).counts(name)
        links = np.zeros(len(ids), np.int64)
        links[np.searchsorted(ids, linked)] = counts
        return MapView(name, stored.dim, ids, stored.changes.weights,
                       stored.changes.habituation, stored.changes.edges, links)

    def metrics(self, name: str | None = None, *,
                prefix: str | None = None) -> list[tuple[int, str, float]]:
        return History(self._conn).metrics(name, prefix=prefix)

    def events(self) -> list[tuple[int, str, dict]]:
        return History(self._conn).events()

    # -------------------------------------------------------------------------------- loading
    def load_map(self, name: str, into: GWR) -> GWR:
        """Fill the empty map ``into`` with the stored map ``name`` and track it."""
        return self._fill_map(name, self._read(MapRows, name, "map"), into)

    def load_association(self, name: str, into: Association) -> Association:
        """Fill the empty association ``into`` with the stored links ``name`` and track it."""
        return self._fill_links(name, self._read(LinkRows, name, "association"), into)

    def load_models(self, map_name: str, into: NeuronModels) -> NeuronModels:
        """Fill the empty models ``into`` with those stored for ``map_name`` (none stored: they
        stay empty) and track them; load the map first. They go on with the parameters they
        were stored with (an older memory's affine models stay affine)."""
        stored = ModelRows(self._conn).read(map_name, dim=into.gwr.dim)
        if stored is not None:
            if stored.outputs != into.outputs:
                raise StoreError(f"{self.path}: the models of {map_name!r} were stored with "
                                 f"{stored.outputs} outputs, not {into.outputs}")
            if stored.params != into.params:
                into.adopt(stored.params)
            into.apply_changes(stored.changes)
            into.drain_changes()
        self.track_models(map_name, into)
        return into

    def load_experience(self, skill: str, into: ExperienceBuffer) -> ExperienceBuffer:
        """Fill the empty buffer ``into`` with the stored experience of ``skill`` and track it."""
        return self._fill_experience(skill, self._read(ExperienceRows, skill, "experience"), into)

    def restore_map(self, name: str, *, rng: np.random.Generator) -> GWR:
        """A new map rebuilt from the stored one (tracked)."""
        stored = self._read(MapRows, name, "map")
        return self._fill_map(name, stored, GWR(stored.dim, stored.params, rng=rng))

    def model_outputs(self, map_name: str) -> int | None:
        """How many values the stored models of ``map_name`` predict (None: it has none)."""
        return ModelRows(self._conn).outputs(map_name)

    def restore_models(self, map_name: str) -> NeuronModels | None:
        """New neuron models of ``map_name`` rebuilt from the stored ones (None: the map has none),
        on its map, which must be restored (tracked) first."""
        gwr = self._cp.maps.get(map_name)
        if gwr is None:
            raise ValueError(f"restore_models({map_name!r}): restore the map {map_name!r} first")
        stored = ModelRows(self._conn).read(map_name, dim=gwr.dim)
        if stored is None:
            return None
        return self.load_models(map_name, NeuronModels(gwr, stored.outputs, stored.params))

    def restore_association(self, name: str) -> Association:
        """A new association rebuilt from the stored one; its maps must be tracked already."""
        stored = self._read(LinkRows, name, "association")
        maps = self._cp.maps
        if stored.sensory not in maps or stored.motor not in maps:
            raise ValueError(f"restore_association({name!r}): restore its maps {stored.sensory!r} "
                             f"and {stored.motor!r} first")
        assoc = Association(maps[stored.sensory], maps[stored.motor], alpha=stored.alpha)
        return self._fill_links(name, stored, assoc)

    def restore_experience(self, skill: str, *, rng: np.random.Generator) -> ExperienceBuffer:
        """A new experience buffer rebuilt from the stored one (tracked)."""
        stored = self._read(ExperienceRows, skill, "experience")
        buf = ExperienceBuffer(stored.layout, capacity=stored.capacity, rng=rng)
        return self._fill_experience(skill, stored, buf)

    # each object is read from the file once, then put into a new or an agent's own object
    def _read(self, mapper, name: str, what: str):
        stored = mapper(self._conn).read(name)
        if stored is None:
            raise StoreError(f"{self.path}: no {what} named {name!r}")
        return stored

    def _fill_map(self, name: str, stored, into: GWR) -> GWR:
        if stored.dim == into.dim and stored.params == replace(into.params,
                                                               max_neurons=stored.params.max_neurons):
            # no scenario sets a cap: a map keeps the one it grew under (the maps readouts' arm
            # was capped at 3000 neurons after memories with 6000 were made)
            into.set_max_neurons(stored.params.max_neurons)
        if stored.dim != into.dim or stored.params != into.params:
            raise StoreError(f"{self.path}: map {name!r} was stored with dim {stored.dim} and "
                             f"{stored.params}, not dim {into.dim} and {into.params}; resume it "
                             "with the scenario it was started with")
        into.apply_changes(stored.changes)
        into.drain_changes()
        self.track_map(name, into)
        return into

    def _fill_links(self, name: str, stored, into: Association) -> Association:
        into.apply_changes(stored.changes)
        into.drain_changes()
        self.track_association(name, into, sensory=stored.sensory, motor=stored.motor)
        return into

    def _fill_experience(self, skill: str, stored, into: ExperienceBuffer) -> ExperienceBuffer:
        if stored.layout != into.layout:
            raise StoreError(f"{self.path}: the experience of {skill!r} has the fields "
                             f"{stored.layout}, this nico-life expects {into.layout}")
        stored.into(into)
        self.track_experience(skill, into)
        return into


def _older(version: int) -> int | None:
    return version if version < SCHEMA_VERSION else None
