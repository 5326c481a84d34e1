"""GWR maps as rows: ``maps`` (one row a map), ``neurons`` and ``edges`` (written as changes)."""

from __future__ import annotations

import json
from typing import NamedTuple

import numpy as np

from nico_life.gwr import GWR, GWRParams, MapChanges
from nico_life.store.codec import f8, f8_rows
from nico_life.store.rows import Rows

__all__ = ["MapRows", "StoredMap"]


# one map as the file holds it: its shape, its parameters and what builds it from empty
StoredMap = NamedTuple("StoredMap", [("dim", int), ("params", GWRParams), ("changes", MapChanges)])


class MapRows(Rows):
    """Reads and writes the maps of one connection."""

    table, key = "maps", "name"


    def register(self, name: str, gwr: GWR) -> None:
        self.conn.execute("INSERT OR IGNORE INTO maps VALUES (?, ?, ?, ?)",
                          (name, gwr.dim, json.dumps(gwr.params.to_dict()), gwr.next_id))

    def write(self, name: str, ch: MapChanges, *, whole: bool, next_id_written: int | None) -> int:
        """Write one map's changes (``whole``: replace every row); return the rows written."""
        c = self.conn
        if whole:
            c.execute("DELETE FROM neurons WHERE map = ?", (name,))
            c.execute("DELETE FROM edges WHERE map = ?", (name,))
        if next_id_written != ch.next_id:
            c.execute("UPDATE maps SET next_id = ? WHERE name = ?", (ch.next_id, name))
        # deletions first: an edge that was removed and made again is in both lists
        c.executemany("DELETE FROM edges WHERE map = ? AND a = ? AND b = ?",
                      [(name, a, b) for a, b in ch.removed_edges.tolist()])
        c.executemany("DELETE FROM neurons WHERE map = ? AND id = ?",
                      [(name, i) for i in ch.removed_ids.tolist()])
        blob = f8(ch.weights)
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

    def read(self, name: str) -> StoredMap | None:
        row = self.conn.execute("SELECT dim, params, next_id FROM maps WHERE name = ?",
                                (name,)).fetchone()
        if row is None:
            return None
        dim, params, next_id = row
        ids, weights, hab = self.neurons(name, dim)
        edges, ages = self.edges(name)
        changes = MapChanges(ids, ids, weights, hab, np.zeros(0, np.int64), edges, ages, next_id)
        return StoredMap(dim, GWRParams(**json.loads(params)), changes)

    def neurons(self, name: str, dim: int):
        rows = self.conn.execute("SELECT id, weights, habituation FROM neurons WHERE map = ? "
                                 "ORDER BY id", (name,)).fetchall()
        if not rows:
            return np.zeros(0, np.int64), np.zeros((0, dim)), np.zeros(0)
        ids, blobs, hab = zip(*rows)
        return np.array(ids, np.int64), f8_rows(blobs, dim), np.array(hab, np.float64)

    def edges(self, name: str):
        rows = self.conn.execute("SELECT a, b, age FROM edges WHERE map = ? ORDER BY a, b",
                                 (name,)).fetchall()
        arr = np.array(rows, np.int64).reshape(-1, 3)
        return arr[:, :2], arr[:, 2]
