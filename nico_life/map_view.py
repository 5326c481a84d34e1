"""A GWR map as arrays to look at: its neurons, their habituation, its edges, and how many
Hebbian links each neuron carries; read from a memory (:meth:`MemoryStore.map_view`) or from a
running agent's own maps (:meth:`MapView.of`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

import numpy as np

from nico_life.gwr import GWR
from nico_life.hebbian import Association

__all__ = ["MapView"]


@dataclass(frozen=True)
class MapView:
    """One map, row for row by neuron id (ascending).

    ============  ==========  ====================================================
    field         shape       meaning
    ============  ==========  ====================================================
    name          -           the map's name (``arm_sensory``, ``gaze_motor``, ...)
    dim           -           the width of a neuron's weights
    ids           (n,)        neuron ids, ascending
    weights       (n, dim)    each neuron's weights, in the map's units
    habituation   (n,)        1 for a new neuron, falling towards 1 - 1/kappa with use
    edges         (k, 2)      neuron ids joined by an edge, smaller first
    links         (n,)        the Hebbian links the neuron carries, in every association
    ============  ==========  ====================================================
    """

    name: str
    dim: int
    ids: np.ndarray
    weights: np.ndarray
    habituation: np.ndarray
    edges: np.ndarray
    links: np.ndarray

    @classmethod
    def of(cls, name: str, gwr: GWR, associations: Iterable[Association] = ()) -> "MapView":
        """The view of a live map, its links counted in ``associations`` (either side)."""
        ids = gwr.ids
        order = np.argsort(ids)
        links = np.zeros(len(ids), np.int64)
        for assoc in associations:
            side = 0 if assoc.sensory is gwr else 1 if assoc.motor is gwr else None
            if side is None:
                continue
            linked, counts = np.unique(assoc.links[0][:, side], return_counts=True)
            links[np.searchsorted(ids[order], linked)] += counts
        return cls(name, gwr.dim, ids[order], gwr.weights[order], gwr.habituation[order],
                   gwr.edges, links)
