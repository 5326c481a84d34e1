"""Neuron models as rows: ``model_sets`` (one row a modelled map) and ``neuron_models`` (one row a
neuron that holds a model, written as changes)."""

from __future__ import annotations

import json
from typing import NamedTuple

import numpy as np

from nico_life.neuron_models import ModelChanges, ModelParams, NeuronModels, row_width
from nico_life.store.codec import f4, f4_rows
from nico_life.store.rows import Rows

__all__ = ["ModelRows", "StoredModels"]


# one map's models as the file holds them: their outputs, parameters and what builds them
StoredModels = NamedTuple("StoredModels", [("outputs", int), ("params", ModelParams),
                                           ("changes", ModelChanges)])


class ModelRows(Rows):
    """Reads and writes the neuron models of one connection."""

    table, key = "model_sets", "map"

    def register(self, name: str, models: NeuronModels) -> None:
        self.conn.execute("INSERT OR IGNORE INTO model_sets VALUES (?, ?, ?)",
                          (name, models.outputs, json.dumps(vars(models.params))))

    def write(self, name: str, ch: ModelChanges, *, whole: bool, width: int) -> int:
        """Write one map's model changes (``whole``: replace them all); return rows written."""
        c = self.conn
        if whole:
            c.execute("DELETE FROM neuron_models WHERE map = ?", (name,))
        c.executemany("DELETE FROM neuron_models WHERE map = ? AND id = ?",
                      [(name, i) for i in ch.removed_ids.tolist()])
        blob = f4(ch.rows)  # the statistics are float32 values (NeuronModels rounds them)
        size = 4 * width
        c.executemany("INSERT INTO neuron_models VALUES (?, ?, ?) ON CONFLICT (map, id) DO UPDATE "
                      "SET stats = excluded.stats",
                      [(name, i, blob[k * size:(k + 1) * size]) for k, i in enumerate(ch.ids.tolist())])
        return len(ch.removed_ids) + len(ch.ids)

    def read(self, name: str, *, dim: int) -> StoredModels | None:
        """One map's models (``dim``: the map's inputs), or None when none are stored."""
        row = self.conn.execute("SELECT outputs, params FROM model_sets WHERE map = ?",
                                (name,)).fetchone()
        if row is None:
            return None
        params = ModelParams(**json.loads(row[1]))
        width = row_width(dim, row[0], params.degree)
        rows = self.conn.execute("SELECT id, stats FROM neuron_models WHERE map = ? ORDER BY id",
                                 (name,)).fetchall()
        ids = np.array([r[0] for r in rows], np.int64)
        stats = f4_rows([r[1] for r in rows], width) if rows else np.zeros((0, width))
        return StoredModels(row[0], params, ModelChanges(ids, stats, np.zeros(0, np.int64)))

    def outputs(self, name: str) -> int | None:
        """How many values the models of map ``name`` predict (None: it has none)."""
        row = self.conn.execute("SELECT outputs FROM model_sets WHERE map = ?", (name,)).fetchone()
        return None if row is None else int(row[0])

    def count(self, name: str) -> int:
        return self.conn.execute("SELECT COUNT(*) FROM neuron_models WHERE map = ?",
                                 (name,)).fetchone()[0]
