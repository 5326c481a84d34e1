"""One Grow-When-Required map (Marsland, Shapiro & Nehmzow 2002), as the paper uses it.

The algorithm, per input x (the paper's printed formulas drop the increments; this is the
standard form): b, s = nearest and second-nearest neuron; connect b-s (or reset that edge's age);
activity a = exp(-|x - w_b|); if a < a_T and h_b < h_T and the map has room, add r with
w_r = (w_b + x) / 2, h_r = 1, edges r-b and r-s, and remove b-s; otherwise w_b += eps_b h_b (x - w_b)
and each neighbour n: w_n += eps_n h_n (x - w_n); habituate h_b += tau_b kappa (1 - h_b) - tau_b (and
the neighbours with tau_n; kappa = 1.05); age b's edges by one, drop edges older than max_age and
the neurons they leave isolated. A new map starts from two random samples with h = 1.

The per-sample step runs compiled (:mod:`nico_life.kernels.gwr`); an exact spatial hash grid
keeps the nearest-neighbour search cheap in maps of thousands of neurons. Every change is journaled
so that a store can write checkpoints whose cost follows the change, not the map.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import KW_ONLY, dataclass

import numpy as np

from nico_life.kernels import gwr as K

__all__ = ["GWR", "GWRParams", "MapChanges"]

# queries of fewer rows are searched on the calling thread (a readout asks for one or a few)
_PARALLEL_ROWS = 256


def _check_range(name: str, value: float, lo: float, hi: float, *, lo_open: bool, hi_open: bool):
    number = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
    ok = number and math.isfinite(value) and \
        (value > lo if lo_open else value >= lo) and (value < hi if hi_open else value <= hi)
    if not ok:
        lb = "(" if lo_open else "["
        rb = ")" if hi_open else "]"
        raise ValueError(f"GWRParams.{name} must lie in {lb}{lo}, {hi}{rb}; got {value!r}")


def _check_int(name: str, value: int, lo: int):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < lo:
        raise ValueError(f"GWRParams.{name} must be an integer >= {lo}; got {value!r}")


@dataclass(frozen=True)
class GWRParams:
    """Hyper-parameters of one GWR map; the defaults are the paper's Table I.

    Args:
        activity_threshold: a_T in (0, 1]: a neuron is added when the BMU's activity
            exp(-distance) falls below it (and the BMU is habituated).
        habituation_threshold: h_T in (0, 1]: only BMUs habituated below it spawn neurons.
        epochs: passes over the data in :meth:`GWR.fit`.
        max_age: edges older than this are removed.
        max_neurons: the map never grows beyond this.
        eps_b: the BMU's learning rate, 0 < eps_n < eps_b <= 1.
        eps_n: its neighbours' learning rate.
        tau_b: the BMU's habituation rate, 0 < tau_n < tau_b, tau * kappa <= 1.
        tau_n: its neighbours' habituation rate.
        kappa: habituation constant (> 1); habituation falls from 1 towards 1 - 1/kappa.
    """

    activity_threshold: float
    habituation_threshold: float
    _: KW_ONLY
    epochs: int = 40
    max_age: int = 5
    max_neurons: int = 6000
    eps_b: float = 0.5
    eps_n: float = 0.01
    tau_b: float = 0.3
    tau_n: float = 0.1
    kappa: float = 1.05

    def __post_init__(self):
        _check_range("activity_threshold", self.activity_threshold, 0, 1, lo_open=True, hi_open=False)
        _check_range("habituation_threshold", self.habituation_threshold, 0, 1,
                     lo_open=True, hi_open=False)
        _check_int("epochs", self.epochs, 1)
        _check_int("max_age", self.max_age, 1)
        _check_int("max_neurons", self.max_neurons, 2)
        _check_range("eps_b", self.eps_b, 0, 1, lo_open=True, hi_open=False)
        _check_range("eps_n", self.eps_n, 0, 1, lo_open=True, hi_open=False)
        if self.eps_n >= self.eps_b:
            raise ValueError(f"GWRParams.eps_n ({self.eps_n}) must be smaller than eps_b ({self.eps_b})")
        _check_range("kappa", self.kappa, 1, 1e3, lo_open=True, hi_open=False)
        for name in ("tau_b", "tau_n"):
            tau = getattr(self, name)
            _check_range(name, tau, 0, 1 / self.kappa, lo_open=True, hi_open=False)
        if self.tau_n >= self.tau_b:
            raise ValueError(f"GWRParams.tau_n ({self.tau_n}) must be smaller than tau_b ({self.tau_b})")

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class MapChanges:
    """What changed in a map since the previous :meth:`GWR.drain_changes`.

    ``ids``/``weights``/``habituation`` are the current rows of every live neuron that was added
    or moved (``added_ids`` names the new ones). ``removed_ids`` left the map (with their edges).
    ``removed_edges`` (k x 2 ids, smaller id first) were removed since the last drain;
    ``edges`` with ``edge_ages`` are the current edges that were added or re-aged. To apply a
    change: remove the neurons, upsert the rows, delete ``removed_edges``, then upsert ``edges``
    (an edge removed and made again is in both lists).
    ``next_id`` is the id the next new neuron will get.
    """

    added_ids: np.ndarray
    ids: np.ndarray
    weights: np.ndarray
    habituation: np.ndarray
    removed_ids: np.ndarray
    edges: np.ndarray
    edge_ages: np.ndarray
    next_id: int
    removed_edges: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 2), np.int64))

    @property
    def is_empty(self) -> bool:
        return self.ids.size == 0 and self.removed_ids.size == 0


def _as_samples(X, dim: int, what: str) -> np.ndarray:
    X = np.asarray(X, dtype=np.float64)
    if X.ndim == 1:
        X = X[None, :]
    if X.ndim != 2 or X.shape[1] != dim:
        raise ValueError(f"{what}: expected samples of dimension {dim}, got an array of shape {X.shape}")
    if not np.all(np.isfinite(X)):
        bad = int(np.argwhere(~np.isfinite(X))[0, 0])
        raise ValueError(f"{what}: row {bad} holds NaN or infinite values; clean the data first")
    return np.ascontiguousarray(X)


class GWR:
    """A Grow-When-Required self-organising map.

    Args:
        dim: dimension of the input samples.
        params: hyper-parameters (:class:`GWRParams`).
        rng: the numpy Generator that picks the two starting samples and the order of each epoch.
    """

    def __init__(self, dim: int, params: GWRParams, *, rng: np.random.Generator):
        if isinstance(dim, bool) or not isinstance(dim, (int, np.integer)) or dim < 1:
            raise ValueError(f"GWR.dim must be a positive integer; got {dim!r}")
        if not isinstance(params, GWRParams):
            raise ValueError(f"GWR.params must be a GWRParams, got {type(params).__name__}")
        if not isinstance(rng, np.random.Generator):
            raise ValueError("GWR.rng must be a numpy.random.Generator (np.random.default_rng(seed))")
        self.dim = int(dim)
        self.params = params
        self._rng = rng
        cap = min(16, params.max_neurons)
        p = params
        par = np.array([p.activity_threshold, p.habituation_threshold, p.eps_b, p.eps_n,
                        p.tau_b, p.tau_n, p.kappa, p.max_age, p.max_neurons, 1.0])
        self._a = K.GWRArrays.empty(self.dim, cap, par)  # every array, passed whole to the kernels
        self._drained_next_id = 0
        self._removed_total = 0
        self.version = 0  # bumped by every change, so that derived tables know when to rebuild

    def set_max_neurons(self, max_neurons: int) -> None:
        """Change the cap (a restored map keeps the cap it grew under, when the code's default
        moved since); the map never grows beyond it from now on."""
        self.params = dataclasses.replace(self.params, max_neurons=max_neurons)
        self._a.par[K.P_MAX_N] = float(self.params.max_neurons)

    # ----------------------------------------------------------------------------------- training
    def fit(self, X, epochs: int | None = None) -> "GWR":
        """Train over X for ``epochs`` passes (default ``params.epochs``), in a fresh random order
        each pass. An empty map starts from two random samples of X; a trained one continues.

        Returns:
            self.
        """
        X = _as_samples(X, self.dim, "GWR.fit")
        epochs = self.params.epochs if epochs is None else epochs
        if isinstance(epochs, bool) or not isinstance(epochs, (int, np.integer)) or epochs < 1:
            raise ValueError(f"GWR.fit: epochs must be a positive integer; got {epochs!r}")
        if len(X) == 0:
            return self
        if self.n_neurons < 2:
            if self.n_neurons + len(X) < 2:
                raise ValueError("GWR.fit: an empty map needs at least 2 samples to start from")
            for j in self._rng.choice(len(X), 2 - self.n_neurons, replace=False):
                self._add_neuron(X[j])
        for _ in range(epochs):
            self._run(X, self._rng.permutation(len(X)))
        return self

    def partial_fit(self, x) -> "GWR":
        """One sample, same algorithm; the first two samples into an empty map become its neurons.

        Returns:
            self.
        """
        X = _as_samples(x, self.dim, "GWR.partial_fit")
        for row in X:
            if self.n_neurons < 2:
                self._add_neuron(row)
            else:
                self._run(row[None, :], np.zeros(1, np.int64))
        return self

    def _run(self, X: np.ndarray, order: np.ndarray) -> None:
        self.version += 1
        start = 0
        while True:
            start, status = K.train_map(X, order, start, self._a)
            if status == K.OK:
                return
            self._grow(status)

    def _grow(self, status: int) -> None:
        if status == K.NEED_NEURONS:
            self._resize(min(2 * self._a.W.shape[0], self.params.max_neurons))
        elif status == K.NEED_DEGREE:
            self._widen(2 * self._a.nbr.shape[1])
        elif status == K.NEED_IDS:
            self._grow_ids(2 * self._a.id_slot.shape[0])
        elif status == K.NEED_LOG:
            a = self._a
            self._a = a._replace(**{k: np.concatenate([getattr(a, k), np.zeros_like(getattr(a, k))])
                                    for k in ("dlog", "rlog", "elog")})
        elif status == K.NEED_REGRID:
            self._regrid()
        else:  # pragma: no cover - the kernel returns only the codes above
            raise RuntimeError(f"unknown GWR kernel status {status}")

    # ------------------------------------------------------------------------------ array growth
    def _resize(self, cap: int) -> None:
        self._a = self._a.resized(cap, self.n_neurons)
        self._regrid()

    def _widen(self, width: int) -> None:
        nbr = np.full((self._a.nbr.shape[0], width), -1, np.int32)
        age = np.zeros((self._a.nbr.shape[0], width), np.int32)
        nbr[:, : self._a.nbr.shape[1]] = self._a.nbr
        age[:, : self._a.nbr.shape[1]] = self._a.age
        self._a = self._a._replace(nbr=nbr, age=age)

    def _grow_ids(self, size: int) -> None:
        table = np.full(size, -1, np.int32)
        table[: self._a.id_slot.shape[0]] = self._a.id_slot
        self._a = self._a._replace(id_slot=table)

    def _ensure(self, *, neurons: int = 0, ids_below: int = 0, log: int = 0, degree: int = 0):
        cap = self._a.W.shape[0]
        if neurons > cap:
            self._resize(max(neurons, min(2 * cap, self.params.max_neurons)))
        while ids_below > self._a.id_slot.shape[0]:
            self._grow_ids(2 * self._a.id_slot.shape[0])
        while self._a.ctr[K.C_DCOUNT] + log > self._a.dlog.shape[0] or \
                self._a.ctr[K.C_RCOUNT] + log > self._a.rlog.shape[0] or \
                self._a.ctr[K.C_ECOUNT] + log > self._a.elog.shape[0]:
            self._grow(K.NEED_LOG)
        width = self._a.nbr.shape[1]
        while degree + 2 > width:
            width *= 2
        if width != self._a.nbr.shape[1]:
            self._widen(width)

    def _regrid(self) -> None:
        """Rebuild the search grid with a cell size matched to the current neuron spacing."""
        n = self.n_neurons
        if n < K.GRID_MIN_NEURONS:
            self._a.ctr[K.C_USE_GRID] = 0
            return
        W = self._a.W[:n]
        probe = W[np.linspace(0, n - 1, min(n, 256)).astype(np.int64)]
        d2 = ((probe[:, None, :] - W[None, :, :]) ** 2).sum(-1)
        d2[d2 == 0] = np.inf  # a neuron is not its own neighbour
        nn = np.sqrt(d2.min(axis=1))
        nn = nn[np.isfinite(nn)]
        cell = float(np.median(nn)) if nn.size else 0.0
        if not cell > 0:
            extent = float(np.max(W.max(0) - W.min(0)))
            cell = extent / n ** (1 / self.dim) if extent > 0 else 1.0
        size = 64
        while size < 2 * self._a.W.shape[0]:
            size *= 2
        if self._a.gh.shape[0] != size:
            self._a = self._a._replace(gh=np.full(size, -1, np.int32))
        self._a.par[K.P_HINV] = 1.0 / (K.CELL_PER_SPACING * cell)
        self._a.ctr[K.C_GRID_N] = n
        self._a.ctr[K.C_USE_GRID] = 1
        K.grid_rebuild_map(n, self._a)

    def _add_neuron(self, w: np.ndarray) -> None:
        self._apply(np.zeros(0, np.int64), np.array([self.next_id]), w[None, :], np.ones(1),
                    np.zeros((0, 2), np.int64), np.zeros(0, np.int64))

    # ---------------------------------------------------------------------------------- queries
    def bmu(self, X) -> tuple[np.ndarray, np.ndarray]:
        """Best-matching neuron of each row of X.

        Returns:
            (ids, distances): the id of each row's nearest neuron and the Euclidean distance to it.
        """
        X = _as_samples(X, self.dim, "GWR.bmu")
        if self.n_neurons == 0:
            raise ValueError("GWR.bmu: the map is empty; train it first (fit or partial_fit)")
        slots = np.empty(len(X), np.int64)
        d2 = np.empty(len(X))
        search = K.bmu_batch_map if len(X) >= _PARALLEL_ROWS else K.bmu_rows_map
        search(X, self._a, slots, d2)
        return self._a.ids[slots], np.sqrt(d2)

    def weights_of(self, ids) -> np.ndarray:
        """Weight rows of the given live neuron ids."""
        return self._a.W[self._slots_of(ids)]

    def contains(self, ids) -> np.ndarray:
        """Boolean mask: which of ``ids`` name live neurons."""
        ids = np.asarray(ids, np.int64)
        ok = (ids >= 0) & (ids < self._a.id_slot.shape[0])
        ok[ok] = self._a.id_slot[ids[ok]] >= 0
        return ok

    def _slots_of(self, ids) -> np.ndarray:
        ids = np.asarray(ids, np.int64)
        if not np.all(self.contains(ids)):
            raise KeyError(f"GWR: ids {ids[~self.contains(ids)][:5].tolist()} are not in the map")
        return self._a.id_slot[ids].astype(np.int64)

    @property
    def n_neurons(self) -> int:
        return int(self._a.ctr[K.C_N])

    @property
    def next_id(self) -> int:
        return int(self._a.ctr[K.C_NEXT_ID])

    @property
    def removed_total(self) -> int:
        """How many neurons this map object has removed (lets associations notice removals)."""
        return self._removed_total + int(self._a.ctr[K.C_RCOUNT])

    @property
    def ids(self) -> np.ndarray:
        return self._a.ids[: self.n_neurons].copy()

    @property
    def weights(self) -> np.ndarray:
        return self._a.W[: self.n_neurons].copy()

    @property
    def habituation(self) -> np.ndarray:
        return self._a.H[: self.n_neurons].copy()

    def _edge_table(self) -> tuple[np.ndarray, np.ndarray]:
        n = self.n_neurons
        deg, nbr = self._a.deg[:n], self._a.nbr[:n]
        live = np.arange(nbr.shape[1])[None, :] < deg[:, None]
        src = np.repeat(np.arange(n), deg)
        dst = nbr[live].astype(np.int64)
        ages = self._a.age[:n][live]
        a, b = self._a.ids[src], self._a.ids[dst]
        keep = a < b
        edges = np.stack([a[keep], b[keep]], axis=1)
        order = np.lexsort((edges[:, 1], edges[:, 0]))
        return edges[order], ages[keep][order]

    @property
    def edges(self) -> np.ndarray:
        """k x 2 array of neuron ids, smaller id first, sorted."""
        return self._edge_table()[0]

    @property
    def edge_ages(self) -> np.ndarray:
        """Ages of :attr:`edges`, row for row."""
        return self._edge_table()[1]

    def nbytes(self) -> int:
        """Bytes held by the map's arrays (weights, edges, journal, search grid)."""
        return self._a.nbytes

    # ---------------------------------------------------------------------------------- journal
    def drain_changes(self) -> MapChanges:
        """Return what changed since the last call and clear the journal (cost ~ the change)."""
        dcount = int(self._a.ctr[K.C_DCOUNT])
        slots, edges, ages = K.drain_map(dcount, self._a)
        ids = self._a.ids[slots]
        removed = self._a.rlog[: self._a.ctr[K.C_RCOUNT]].copy()
        gone = np.unique(self._a.elog[: self._a.ctr[K.C_ECOUNT]], axis=0).reshape(-1, 2)
        changes = MapChanges(
            added_ids=ids[ids >= self._drained_next_id], ids=ids, weights=self._a.W[slots].copy(),
            habituation=self._a.H[slots].copy(), removed_ids=removed, edges=edges, edge_ages=ages,
            next_id=self.next_id, removed_edges=gone)
        self._removed_total += len(removed)
        self._a.ctr[K.C_DCOUNT] = 0
        self._a.ctr[K.C_RCOUNT] = 0
        self._a.ctr[K.C_ECOUNT] = 0
        self._drained_next_id = self.next_id
        # a long stretch without a drain grew the journal: give that memory back
        keep = max(256, 2 * self.n_neurons)
        if len(self._a.dlog) > 4 * keep:
            self._a = self._a._replace(dlog=np.zeros(keep, np.int64), rlog=np.zeros(keep, np.int64),
                                       elog=np.zeros((keep, 2), np.int64))
        return changes

    def snapshot(self) -> MapChanges:
        """The whole map as one change set (what an empty map needs to become this one)."""
        edges, ages = self._edge_table()
        ids = self.ids
        return MapChanges(added_ids=ids, ids=ids, weights=self.weights,
                          habituation=self.habituation, removed_ids=np.zeros(0, np.int64),
                          edges=edges, edge_ages=ages, next_id=self.next_id)

    def apply_changes(self, changes: MapChanges) -> None:
        """Replay a change set (from :meth:`drain_changes` or :meth:`snapshot`) onto this map."""
        removed = np.asarray(changes.removed_ids, np.int64).ravel()
        ids = np.asarray(changes.ids, np.int64).ravel()
        W = np.asarray(changes.weights, np.float64).reshape(-1, self.dim)
        H = np.asarray(changes.habituation, np.float64).ravel()
        edges = np.asarray(changes.edges, np.int64).reshape(-1, 2)
        ages = np.asarray(changes.edge_ages, np.int64).ravel()
        rm_edges = np.asarray(changes.removed_edges, np.int64).reshape(-1, 2)
        if not (len(W) == len(H) == len(ids) and len(edges) == len(ages)):
            raise ValueError("MapChanges: ids, weights and habituation (and edges, edge_ages) "
                             "must have matching lengths")
        if ids.size and ids.min() < 0 or removed.size and removed.min() < 0:
            raise ValueError("MapChanges: neuron ids must be non-negative")
        if not np.all(np.isfinite(W)) or not np.all(np.isfinite(H)):
            raise ValueError("MapChanges: weights and habituation must be finite")
        if edges.size:
            alive_after = set(self.ids.tolist()) - set(removed.tolist()) | set(ids.tolist())
            if not set(edges.ravel().tolist()) <= alive_after or np.any(edges[:, 0] == edges[:, 1]):
                raise ValueError("MapChanges: an edge names a neuron that is not in the map, "
                                 "or joins a neuron to itself")
        self._apply(removed, ids, W, H, edges, ages, rm_edges)
        self._a.ctr[K.C_NEXT_ID] = max(self.next_id, int(changes.next_id))
        self._ensure(ids_below=self.next_id + 1)
        self._regrid()

    def _apply(self, removed, ids, W, H, edges, ages, rm_edges=None) -> None:
        rm_edges = np.zeros((0, 2), np.int64) if rm_edges is None else rm_edges
        top = max([self.next_id] + [int(a.max()) + 1 for a in (ids, removed, edges) if a.size])
        new = int((~self.contains(ids)).sum())
        incident = np.bincount(edges.ravel(), minlength=top) if edges.size else np.zeros(1, int)
        self._ensure(neurons=self.n_neurons + new, ids_below=top + 1,
                     log=self.n_neurons + new + len(removed) + 2 * int(self._a.deg.sum())
                     + len(rm_edges) + 2,
                     degree=int(self._a.deg.max(initial=0)) + int(incident.max()))
        self._a.ctr[K.C_NEXT_ID] = max(self.next_id, top)
        self.version += 1
        K.apply(removed, ids, W, H, rm_edges, edges, ages, self._a)
        if self._a.ctr[K.C_USE_GRID] == 0 and self.n_neurons >= K.GRID_MIN_NEURONS:
            self._regrid()
