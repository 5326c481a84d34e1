"""The memory's digest: sha256 over every map and link, independent of the order rows were
written in, so that two memories that learnt the same have the same digest."""

from __future__ import annotations

import hashlib

import numpy as np

from nico_life.gwr import GWR
from nico_life.hebbian import Association
from nico_life.store.codec import f8

__all__ = ["digest", "digest_of"]


def digest(maps: dict[str, tuple], links: dict[str, tuple]) -> str:
    """sha256 over ``maps`` ({name: (ids, weights, habituation, edges, edge_ages)}) and ``links``
    ({name: (pairs, weights)}), each sorted by id."""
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
    return h.hexdigest()


def digest_of(maps: dict[str, GWR], associations: dict[str, Association]) -> str:
    """The digest of in-memory maps and associations (equals :func:`stats`' after a checkpoint)."""
    return digest({n: (g.ids, g.weights, g.habituation, g.edges, g.edge_ages) for n, g in maps.items()},
                  {n: a.links for n, a in associations.items()})
