"""Hebbian links between a sensory and a motor GWR map (the paper's eq. 9).

For each training pair (S, M): s = BMU of S in the sensory map, m = BMU of M in the motor map,
w_sm += alpha * a_s * a_m, with a = exp(-distance to the BMU). Query: the BMU of an observed S,
then the motor neuron it is most strongly linked to; that neuron's weights are the command.

Links are sparse (a dict per sensory neuron), keyed by the maps' stable neuron ids, so a map may
grow, move and prune neurons between calls; links of neurons that left a map are dropped.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import chain

import numpy as np

from nico_life.gwr import GWR

__all__ = ["Association", "AssociationChanges"]

SIDES = ("sensory", "motor")


@dataclass(frozen=True)
class AssociationChanges:
    """Links changed since the last :meth:`Association.drain_changes`.

    ``pairs`` (k x 2: sensory id, motor id) with their current ``weights`` were created or
    strengthened; ``removed_pairs`` no longer exist.
    """

    pairs: np.ndarray
    weights: np.ndarray
    removed_pairs: np.ndarray

    @property
    def is_empty(self) -> bool:
        return self.pairs.size == 0 and self.removed_pairs.size == 0


def _pairs(keys) -> np.ndarray:
    return np.array(sorted(keys), dtype=np.int64).reshape(-1, 2)


class Association:
    """Sparse Hebbian association from a sensory map to a motor map.

    Args:
        sensory: the map whose BMU is looked up at query time.
        motor: the map whose linked neuron's weights are returned.
        alpha: the Hebbian learning rate (the paper uses 0.5).
        max_links: links kept per sensory neuron; beyond it the weakest goes. The readout uses the
            strongest, so this bounds memory in a lifelong run without changing answers.
    """

    def __init__(self, sensory: GWR, motor: GWR, *, alpha: float = 0.5, max_links: int = 16):
        if not (isinstance(sensory, GWR) and isinstance(motor, GWR)):
            raise ValueError("Association: sensory and motor must be GWR maps")
        if not (isinstance(alpha, (int, float)) and np.isfinite(alpha) and alpha > 0):
            raise ValueError(f"Association.alpha must be a positive number; got {alpha!r}")
        self.sensory = sensory
        self.motor = motor
        self.alpha = float(alpha)
        if max_links < 1:
            raise ValueError(f"Association.max_links must be positive; got {max_links!r}")
        self.max_links = int(max_links)
        self._w: dict[int, dict[int, float]] = {}  # sensory id -> {motor id: weight}
        self._linked_to: dict[int, set[int]] = {}  # motor id -> the sensory ids linked to it
        self._best: dict[int, int] = {}  # cache: sensory id -> strongest motor id
        self._upserted: set[tuple[int, int]] = set()
        self._removed: set[tuple[int, int]] = set()
        self._seen_removals = (sensory.removed_total, motor.removed_total)
        self._version = 0

    # ---------------------------------------------------------------------------------- learning
    def learn(self, S, M) -> None:
        """Strengthen the links between the BMUs of each (S, M) pair (one pair or batches)."""
        S = np.asarray(S, np.float64)
        M = np.asarray(M, np.float64)
        S2 = S[None, :] if S.ndim == 1 else S
        M2 = M[None, :] if M.ndim == 1 else M
        if len(S2) != len(M2):
            raise ValueError(f"Association.learn: {len(S2)} sensory rows but {len(M2)} motor rows")
        if len(S2) == 0:
            return
        s_ids, s_dist = self.sensory.bmu(S2)
        m_ids, m_dist = self.motor.bmu(M2)
        self._prune()
        self._version += 1
        gain = self.alpha * np.exp(-s_dist) * np.exp(-m_dist)
        for s, m, g in zip(s_ids.tolist(), m_ids.tolist(), gain.tolist()):
            row = self._w.setdefault(s, {})
            if m not in row:
                row[m] = 0.0
                self._linked_to.setdefault(m, set()).add(s)
            row[m] += g
            self._best.pop(s, None)
            key = (s, m)
            self._upserted.add(key)
            self._removed.discard(key)
            if len(row) > self.max_links:
                self._drop(s, min(row, key=lambda k: (row[k], -k)))

    def weaken(self, factor: float) -> None:
        """Scale every link's weight by ``factor`` in (0, 1]: after a change of the body the
        links learnt before it keep their order, but new co-activations outweigh them at once."""
        if not 0.0 < factor <= 1.0:
            raise ValueError(f"Association.weaken: factor must be in (0, 1]; got {factor!r}")
        for s, row in self._w.items():
            for m in row:
                row[m] *= factor
                self._upserted.add((s, m))
        self._best.clear()
        self._version += 1

    def _prune(self) -> None:
        """Drop links whose neurons have left either map since the last look."""
        now = (self.sensory.removed_total, self.motor.removed_total)
        if now == self._seen_removals:
            return
        self._seen_removals = now
        if not self._w:
            return
        s_keys = np.fromiter(self._w.keys(), np.int64, len(self._w))
        for s in s_keys[~self.sensory.contains(s_keys)].tolist():
            for m in list(self._w[s]):
                self._drop(s, m)
        if self._linked_to:
            m_keys = np.fromiter(self._linked_to.keys(), np.int64, len(self._linked_to))
            for m in m_keys[~self.motor.contains(m_keys)].tolist():
                for s in sorted(self._linked_to[m]):
                    self._drop(s, m)

    def _drop(self, s: int, m: int) -> None:
        self._version += 1
        row = self._w[s]
        del row[m]
        if not row:
            del self._w[s]
        self._best.pop(s, None)
        linked = self._linked_to[m]
        linked.discard(s)
        if not linked:
            del self._linked_to[m]
        self._upserted.discard((s, m))
        self._removed.add((s, m))

    # ---------------------------------------------------------------------------------- queries
    def best_motor_ids(self, S) -> np.ndarray:
        """For each row of S: the motor neuron most strongly linked to its sensory BMU.

        A BMU without links falls back to the nearest sensory neuron that has links.
        """
        self._prune()
        if not self._w:
            raise ValueError("Association: no links yet; call learn() with training pairs first")
        S = np.asarray(S, np.float64)
        s_ids, _ = self.sensory.bmu(S[None, :] if S.ndim == 1 else S)
        has = np.fromiter((s in self._w for s in s_ids.tolist()), bool, len(s_ids))
        if not np.all(has):
            linked = np.fromiter(self._w.keys(), np.int64, len(self._w))
            W = self.sensory.weights_of(linked)
            Q = self.sensory.weights_of(s_ids[~has])
            nearest = np.empty(len(Q), np.int64)
            for a in range(0, len(Q), 512):  # chunks keep the distance block small
                d2 = ((Q[a:a + 512, None, :] - W[None, :, :]) ** 2).sum(-1)
                nearest[a:a + 512] = linked[d2.argmin(axis=1)]
            s_ids = s_ids.copy()
            s_ids[~has] = nearest
        return np.array([self._strongest(s) for s in s_ids.tolist()], np.int64)

    def _strongest(self, s: int) -> int:
        best = self._best.get(s)
        if best is None:
            row = self._w[s]
            best = min(row, key=lambda m: (-row[m], m))  # ties go to the smaller id
            self._best[s] = best
        return best

    def predict(self, S) -> np.ndarray:
        """Motor vectors for the sensory observations S (rows), by the paper's readout."""
        out = self.motor.weights_of(self.best_motor_ids(S))
        return out[0] if np.asarray(S).ndim == 1 else out

    def linked(self, s: int) -> dict[int, float]:
        """The links of sensory neuron ``s``: {motor id: weight} (a copy)."""
        self._prune()
        return dict(self._w.get(int(s), {}))

    def connected(self, side: str) -> int:
        """How many neurons of the ``"sensory"`` or ``"motor"`` map have at least one link."""
        if side not in SIDES:
            raise ValueError(f"Association.connected: side must be 'sensory' or 'motor', not {side!r}")
        self._prune()
        return len(self._w) if side == "sensory" else len(self._linked_to)

    @property
    def version(self) -> tuple[int, int, int]:
        """Changes whenever the links or either map change."""
        self._prune()
        return (self._version, self.sensory.version, self.motor.version)

    def table(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """All links as flat arrays: (sensory ids, motor ids, weights)."""
        pairs, weights = self.links
        return pairs[:, 0], pairs[:, 1], weights

    @property
    def n_links(self) -> int:
        self._prune()
        return sum(len(row) for row in self._w.values())

    @property
    def has_links(self) -> bool:
        """Whether any link exists (what a readout asks before each answer: ``n_links`` counts
        every row, 5.4 million generator steps in 100 steps of the speed benchmark)."""
        self._prune()
        return bool(self._w)  # a sensory neuron's row goes with its last link

    @property
    def links(self) -> tuple[np.ndarray, np.ndarray]:
        """(pairs, weights): k x 2 (sensory id, motor id) sorted, and their weights."""
        self._prune()
        rows = self._w
        lengths = np.fromiter(map(len, rows.values()), np.int64, len(rows))
        n = int(lengths.sum())
        # flattened with C-level iterators (a generator per link cost ~50 ms at 60,000 links)
        s_ids = np.repeat(np.fromiter(rows.keys(), np.int64, len(rows)), lengths)
        m_ids = np.fromiter(chain.from_iterable(rows.values()), np.int64, n)
        weights = np.fromiter(chain.from_iterable(map(dict.values, rows.values())), np.float64, n)
        order = np.lexsort((m_ids, s_ids))  # by sensory id, then motor id
        return np.column_stack([s_ids[order], m_ids[order]]), weights[order]

    def linked_sensory_ids(self) -> np.ndarray:
        """The sensory neurons with at least one link, sorted (as ``table()``'s unique ids)."""
        self._prune()
        return np.sort(np.fromiter(self._w.keys(), np.int64, len(self._w)))

    def links_of(self, sensory_ids) -> tuple[np.ndarray, np.ndarray]:
        """The links of some sensory neurons, as :attr:`links` lists them (sorted by sensory id,
        then motor id): (pairs, weights); cost ~ their links, not all of them.

        Args:
            sensory_ids: linked sensory neurons (see :meth:`linked_sensory_ids`), sorted.
        """
        self._prune()
        rows = [self._w[s] for s in np.asarray(sensory_ids, np.int64).tolist()]
        motor = [sorted(row) for row in rows]
        lengths = np.fromiter(map(len, motor), np.int64, len(motor))
        n = int(lengths.sum())
        s_ids = np.repeat(np.asarray(sensory_ids, np.int64), lengths)
        m_ids = np.fromiter(chain.from_iterable(motor), np.int64, n)
        weights = np.fromiter((row[m] for row, ms in zip(rows, motor) for m in ms), np.float64, n)
        return np.column_stack([s_ids, m_ids]), weights

    # ---------------------------------------------------------------------------------- journal
    def drain_changes(self) -> AssociationChanges:
        """What changed since the last call (cost ~ the change); clears the journal."""
        self._prune()
        pairs = _pairs(self._upserted)
        weights = np.array([self._w[s][m] for s, m in pairs.tolist()], np.float64)
        changes = AssociationChanges(pairs, weights, _pairs(self._removed))
        self._upserted.clear()
        self._removed.clear()
        return changes

    def snapshot(self) -> AssociationChanges:
        pairs, weights = self.links
        return AssociationChanges(pairs, weights, np.zeros((0, 2), np.int64))

    def apply_changes(self, changes: AssociationChanges) -> None:
        """Replay a change set (from :meth:`drain_changes` or :meth:`snapshot`)."""
        for s, m in np.asarray(changes.removed_pairs, np.int64).reshape(-1, 2).tolist():
            if m in self._w.get(s, {}):
                self._drop(s, m)
        self._version += 1
        pairs = np.asarray(changes.pairs, np.int64).reshape(-1, 2)
        weights = np.asarray(changes.weights, np.float64).ravel()
        if len(pairs) != len(weights) or not np.all(np.isfinite(weights)):
            raise ValueError("AssociationChanges: pairs and weights must match and be finite")
        for (s, m), w in zip(pairs.tolist(), weights.tolist()):
            row = self._w.setdefault(s, {})
            if m not in row:
                self._linked_to.setdefault(m, set()).add(s)
            row[m] = w
            self._best.pop(s, None)
            self._upserted.add((s, m))
            self._removed.discard((s, m))
