"""Hebbian associations as rows: ``associations`` (which maps they join) and ``links``."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from nico_life.hebbian import Association, AssociationChanges
from nico_life.store.rows import Rows

__all__ = ["LinkRows", "StoredAssociation"]


# one association as the file holds it: the maps it joins, its rate, its links
StoredAssociation = NamedTuple("StoredAssociation", [("sensory", str), ("motor", str),
                                                     ("alpha", float), ("changes", AssociationChanges)])


class LinkRows(Rows):
    """Reads and writes the associations of one connection."""

    table, key = "associations", "name"


    def register(self, name: str, assoc: Association, *, sensory: str, motor: str) -> None:
        self.conn.execute("INSERT OR IGNORE INTO associations VALUES (?, ?, ?, ?)",
                          (name, sensory, motor, assoc.alpha))

    def write(self, name: str, ch: AssociationChanges, *, whole: bool) -> int:
        """Write one association's changes (``whole``: replace its links); return rows written."""
        c = self.conn
        if whole:
            c.execute("DELETE FROM links WHERE association = ?", (name,))
        c.executemany("DELETE FROM links WHERE association = ? AND s = ? AND m = ?",
                      [(name, s, m) for s, m in ch.removed_pairs.tolist()])
        c.executemany("INSERT INTO links VALUES (?, ?, ?, ?) ON CONFLICT (association, s, m) "
                      "DO UPDATE SET weight = excluded.weight",
                      [(name, s, m, w) for (s, m), w in zip(ch.pairs.tolist(), ch.weights.tolist())])
        return len(ch.removed_pairs) + len(ch.pairs)

    def read(self, name: str) -> StoredAssociation | None:
        row = self.conn.execute("SELECT sensory, motor, alpha FROM associations WHERE name = ?",
                                (name,)).fetchone()
        if row is None:
            return None
        pairs, weights = self.links(name)
        return StoredAssociation(row[0], row[1], row[2],
                                 AssociationChanges(pairs, weights, np.zeros((0, 2), np.int64)))

    def links(self, name: str):
        rows = self.conn.execute("SELECT s, m, weight FROM links WHERE association = ? "
                                 "ORDER BY s, m", (name,)).fetchall()
        if not rows:
            return np.zeros((0, 2), np.int64), np.zeros(0)
        s, m, w = zip(*rows)
        return np.column_stack([s, m]).astype(np.int64), np.array(w, np.float64)

    def counts(self, map_name: str) -> tuple[np.ndarray, np.ndarray]:
        """(neuron ids, links each carries) of ``map_name``'s neurons with a link, in every
        association, on either side; ids ascending."""
        rows = self.conn.execute(
            "SELECT id, COUNT(*) FROM (SELECT l.s AS id FROM links l JOIN associations a "
            "ON l.association = a.name WHERE a.sensory = ?1 UNION ALL SELECT l.m FROM links l "
            "JOIN associations a ON l.association = a.name WHERE a.motor = ?1) "
            "GROUP BY id ORDER BY id", (map_name,)).fetchall()
        arr = np.array(rows, np.int64).reshape(-1, 2)
        return arr[:, 0], arr[:, 1]

    def connected(self, map_name: str) -> int:
        """Neurons of ``map_name`` with a link in any association, on either side."""
        return self.conn.execute(
            "SELECT COUNT(*) FROM (SELECT l.s AS id FROM links l JOIN associations a "
            "ON l.association = a.name WHERE a.sensory = ?1 UNION SELECT l.m FROM links l "
            "JOIN associations a ON l.association = a.name WHERE a.motor = ?1)",
            (map_name,)).fetchone()[0]
