"""The memory's digest: sha256 over every map and link, independent of the order rows were
written in, so that two memories that learnt the same have the same digest."""

from __future__ import annotations

import hashlib

import numpy as np

from nico_life.gwr import GWR
from nico_life.hebbian import Association
from nico_life.store.codec import f8

__all__ = ["digest", "digest_of"]


def digest(maps: dict[str, tuple], links: dict[str, tuple],
           models: dict[str, tuple] | None = None) -> str:
    """sha256 over ``maps`` ({name: (ids, weights, habituation, edges, edge_ages)}), ``links``
    ({name: (pairs, weights)}) and ``models`` ({map name: (ids, statistics rows)}), each sorted
    by id; maps without models add nothing (a memory whose readout keeps none has the digest
    it had before models existed)."""
    h = hashlib.sha256()
    for name in sorted(maps):
        ids, weights, hab, edges, ages = maps[name]
        order = np.argsort(ids, kind="stable")
        h.update(b"map\0" + name.encode() + b"\0")
        h.update(np.asarray(ids, "<i8")[order].tobytes())
        h.update(f8(np.asarray(weights)[order]))
        h.update(f8(np.asarray(hab)[order]))
        e = np.column_stack([np.asarray(edges, np.int64).reshape(-1, 2), ages]).astype("<i8")
        h.update(e[np.lexsort((e[:, 1], e[:, 0]))].tobytes())
    for name in sorted(links):
        pairs, weights = links[name]
        p = np.asarray(pairs, "<i8").reshape(-1, 2)
        order = np.lexsort((p[:, 1], p[:, 0]))
        h.update(b"links\0" + name.encode() + b"\0")
        h.update(p[order].tobytes())
        h.update(f8(np.asarray(weights)[order]))
    for name in sorted(models or {}):
        ids, rows = models[name]
        if not len(ids):
            continue
        order = np.argsort(ids, kind="stable")
        h.update(b"models\0" + name.encode() + b"\0")
        h.update(np.asarray(ids, "<i8")[order].tobytes())
        h.update(f8(np.asarray(rows)[order]))
    return h.hexdigest()


def digest_of(maps: dict[str, GWR], associations: dict[str, Association],
              models: dict | None = None) -> str:
    """The digest of in-memory maps, associations and neuron models (equals :func:`stats`' after
    a checkpoint)."""
    held = {}
    for n, m in (models or {}).items():
        snap = m.snapshot()
        held[n] = (snap.ids, snap.rows)
    return digest({n: (g.ids, g.weights, g.habituation, g.edges, g.edge_ages) for n, g in maps.items()},
                  {n: a.links for n, a in associations.items()}, held)
