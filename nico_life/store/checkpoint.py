"""The checkpoint transaction: everything that changed since the last good checkpoint, at once.

Maps, associations and experience keep journals of their changes; a checkpoint drains them and
writes them, with the new metrics, events and the agent state, in one transaction. When the
transaction fails nothing is lost: maps and associations are written whole next time (their
journals were drained), experience slots are marked unwritten again, and metrics and events stay
queued; so the next checkpoint that succeeds writes all that the failed ones would have.
"""

from __future__ import annotations

import json
import sqlite3
import time
from pathlib import Path
from typing import Any, NamedTuple

from nico_life.gwr import GWR
from nico_life.hebbian import Association
from nico_life.neuron_models import NeuronModels
from nico_life.store.digest import digest_of
from nico_life.store.experience import ExperienceBuffer
from nico_life.store.experience_rows import ExperienceRows
from nico_life.store.connection import read_only_part
from nico_life.store.faults import diagnose, read_only
from nico_life.store.history import History
from nico_life.store.link_rows import LinkRows
from nico_life.store.map_rows import MapRows
from nico_life.store.model_rows import ModelRows

__all__ = ["CheckpointInfo", "Checkpointer"]


# what a checkpoint wrote: the step, the rows, the seconds it took
CheckpointInfo = NamedTuple("CheckpointInfo", [("step", int), ("rows_written", int),
                                               ("seconds", float)])


class Checkpointer:
    """What a writer tracks, and the transaction that writes it.

    Args:
        conn: the writer's connection (autocommit; the transaction is explicit).
        path: the file, for error messages.
    """

    def __init__(self, conn: sqlite3.Connection, path: Path):
        self.conn, self.path = conn, path
        self.maps: dict[str, GWR] = {}
        self.links: dict[str, tuple[Association, str, str]] = {}  # name -> (it, sensory, motor)
        self.experience: dict[str, ExperienceBuffer] = {}
        self.models: dict[str, NeuronModels] = {}  # by the name of the map that carries them
        self._metrics: list[tuple[int, str, float]] = []
        self._events: list[tuple[int, str, str]] = []
        self._whole: set[str] = set()  # maps / associations whose journal was lost
        self._next_ids: dict[str, int] = {}  # as last written, per map

    def record_metric(self, step: int, name: str, value: float) -> None:
        self._metrics.append((int(step), name, float(value)))

    def record_event(self, step: int, kind: str, args: dict) -> None:
        self._events.append((int(step), kind, json.dumps(args, sort_keys=True)))

    def track_link(self, name: str, assoc: Association, sensory: str, motor: str) -> None:
        self.links[name] = (assoc, sensory, motor)

    def checkpoint(self, step: int, state: dict[str, Any]) -> CheckpointInfo:
        """Write everything that changed since the last good checkpoint, in one transaction.

        Raises:
            CheckpointError: the write failed (cause and fix in the message); nothing is lost.
        """
        part = read_only_part(self.path)  # an open file can still be written: honour the bits
        if part is not None:
            raise read_only(self.path, part)
        t0 = time.perf_counter()
        maps = {n: (g.snapshot() if n in self._whole else g.drain_changes(), n in self._whole)
                for n, g in self.maps.items()}
        links = {n: (a.snapshot() if n in self._whole else a.drain_changes(), n in self._whole)
                 for n, (a, _, _) in self.links.items()}
        models = {n: (m.snapshot() if ("models", n) in self._whole else m.drain_changes(),
                      ("models", n) in self._whole) for n, m in self.models.items()}
        exp = {n: b.drain_changes() for n, b in self.experience.items()}
        try:
            rows = self._transaction(step, state, maps, links, exp, t0, models)
        except BaseException as exc:  # also e.g. KeyboardInterrupt mid-write: recover, re-raise
            self._rollback()
            self._whole.update(self.maps, self.links)
            self._whole.update(("models", n) for n in self.models)
            for name, ch in exp.items():
                self.experience[name].requeue(ch)
            if isinstance(exc, (sqlite3.Error, OSError)):
                raise diagnose(self.path, exc) from exc
            raise
        self._whole.clear()
        self._next_ids = {n: ch.next_id for n, (ch, _) in maps.items()}
        self._metrics.clear()
        self._events.clear()
        return CheckpointInfo(int(step), rows, time.perf_counter() - t0)

    def _transaction(self, step, state, maps, links, exp, t0, models) -> int:
        c = self.conn
        map_rows, link_rows, exp_rows, history = MapRows(c), LinkRows(c), ExperienceRows(c), History(c)
        model_rows = ModelRows(c)
        c.execute("BEGIN IMMEDIATE")
        for name, gwr in self.maps.items():  # registration is part of the first checkpoint
            map_rows.register(name, gwr)
        for name, (assoc, sensory, motor) in self.links.items():
            link_rows.register(name, assoc, sensory=sensory, motor=motor)
        for name, buf in self.experience.items():
            exp_rows.register(name, buf)
        rows = 0
        for name, (ch, whole) in maps.items():
            rows += map_rows.write(name, ch, whole=whole, next_id_written=self._next_ids.get(name))
        for name, (ch, whole) in links.items():
            rows += link_rows.write(name, ch, whole=whole)
        for name, (ch, whole) in models.items():
            if ch.is_empty and not whole:
                continue
            if ch.ids.size:  # a map's models are registered once it has some (local has none)
                model_rows.register(name, self.models[name])
            rows += model_rows.write(name, ch, whole=whole, width=self.models[name].row_width)
        for name, ch in exp.items():
            rows += exp_rows.write(name, ch, seen=self.experience[name].seen)
        rows += history.thin(int(step))
        rows += history.write(self._metrics, self._events, state, step) + 1
        # what the rows must give when recomputed (`nico-life verify`): written with them
        c.execute("INSERT OR REPLACE INTO meta VALUES ('digest', ?)", (digest_of(
            self.maps, {n: a for n, (a, _, _) in self.links.items()}, self.models),))
        history.log_checkpoint(step, rows, time.perf_counter() - t0)
        c.execute("COMMIT")
        return rows

    def _rollback(self) -> None:
        try:
            if self.conn.in_transaction:
                self.conn.execute("ROLLBACK")
        except sqlite3.Error:  # SQLite rolled it back itself
            pass
