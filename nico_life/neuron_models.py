"""Neurons that carry what a readout needs: a local model on every neuron of a GWR map.

The paper's readout snaps to a neuron; an interpolating one needs more than a neuron's position.
Here each neuron of a map also models the skill's other side around itself (Ritter, Martinetz
& Schulten's visuomotor map kept joint angles and a local Jacobian per neuron): for the arm's
motor map, where the hand is for joints near the neuron (joints -> hand, a forward Jacobian);
for the gaze's sensory map, the head change for pixels near it; for the eye-hand head map, the
hand for head angles near it. Every sample the skill learns from (babbling, practice, a reach's
outcome) updates the models of the few neurons nearest it, so the maps carry the accuracy and
need no raw rows to answer.

Each model is a weighted least-squares fit held as its sufficient statistics (exact, whatever
order the samples come in) around the neuron's anchor (where it was when it first learnt), with
exponential forgetting; the statistics are rounded to float32 after each update (half the file;
the memory holds exactly what the file does, so a resumed run goes on bit for bit): a neuron's
older samples count less each time it learns, so a changed body overwrites what it knew near
where the body now moves. The statistics are kept by neuron id (a map grows, moves and prunes
neurons between calls; models of neurons that left are dropped) and journaled, so a checkpoint
writes the neurons that learnt since the last.

A model is affine (``degree`` 1: the value and slopes, z = [1, dx]) or quadratic (``degree`` 2:
z adds the products dx_i dx_j, i <= j; the arm's, whose kinematics curve within a neuron's reach).
A quadratic model with too little mass fits its affine part alone, and any neuron with less
than ``poor_mass`` answers, in a blend, with the affine fit over the statistics of the neurons
nearest the query (:class:`~nico_life.kernels.neuron_models.Pool`): a neuron that has seen two
samples cannot fit five parameters, its neighbours together can. That is a function of the
stored statistics alone, so a restored map answers the same.

| statistic | shape (``d`` inputs, ``m`` outputs, ``t`` terms: d+1, or 1+d+d(d+1)/2) | what |
|---|---|---|
| ``anchor`` | d | where the model is expanded |
| ``mass`` | 1 | the forgotten-down sum of sample weights |
| ``zz`` | t x t | sum of g z z^T (stored as its distinct moments, each once) |
| ``yz`` | m x t | sum of g y z^T |
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nico_life.gwr import GWR
from nico_life.kernels import neuron_models as K

__all__ = ["MAPPING_PARAMS", "ModelChanges", "ModelParams", "NeuronModels", "row_width"]


@dataclass(frozen=True)
class ModelParams:
    """How a map's neuron models learn and answer.

    Args:
        neighbours: the neurons nearest a sample that learn from it.
        forgetting: each time a neuron learns, its earlier samples' weight is multiplied by this.
        ridge: the slopes' shrinkage towards zero, per unit of a neuron's mass (input units^2).
        blend: the neurons nearest a query whose predictions are blended.
        pool: a data-poor blended neuron (mass below ``poor_mass``) answers with the fit over
            the statistics of the ``pool`` neurons nearest the query (0: never).
        poor_mass: below this mass (the forgotten-down sum of sample weights) a neuron pools.
        degree: 1, an affine model a neuron; 2, a quadratic one (the curvature of a body's
            kinematics: the arm's forward model is several times nearer with it).
        quadratic_mass: a quadratic model with less mass than this fits its affine part alone.
    """

    neighbours: int = 5
    forgetting: float = 0.97
    ridge: float = 1e-3
    blend: int = 4
    pool: int = 16
    poor_mass: float = 3.0
    degree: int = 1
    quadratic_mass: float = 30.0

    def __post_init__(self):
        if not (isinstance(self.neighbours, int) and self.neighbours >= 1):
            raise ValueError(f"ModelParams.neighbours must be a positive integer; got {self.neighbours!r}")
        if not (isinstance(self.blend, int) and self.blend >= 1):
            raise ValueError(f"ModelParams.blend must be a positive integer; got {self.blend!r}")
        if not 0.0 < self.forgetting <= 1.0:
            raise ValueError(f"ModelParams.forgetting must lie in (0, 1]; got {self.forgetting!r}")
        if not self.ridge >= 0.0:
            raise ValueError(f"ModelParams.ridge must be >= 0; got {self.ridge!r}")
        if not (isinstance(self.pool, int) and self.pool >= 0):
            raise ValueError(f"ModelParams.pool must be an integer >= 0 (0: no pooling); got {self.pool!r}")
        if not self.poor_mass >= 0.0:
            raise ValueError(f"ModelParams.poor_mass must be >= 0; got {self.poor_mass!r}")
        if self.degree not in (1, 2):
            raise ValueError(f"ModelParams.degree must be 1 (affine) or 2 (quadratic); got {self.degree!r}")
        if not self.quadratic_mass >= 0.0:
            raise ValueError(f"ModelParams.quadratic_mass must be >= 0; got {self.quadratic_mass!r}")


# A one-to-one mapping from a noisy low-dimensional sense (the gaze's ball pixels, the eye-hand
# head angles) fits wider neighbourhoods: the eval's protocol, seed 0, median errors with
# (neighbours, blend) (5, 4): gaze 1.85 px, eye-hand estimate 1.91 cm; (16, 12): 1.50, 1.51;
# (24, 16): 1.51, 1.39 (the remembered rows' local blend: 1.46, 1.48). The arm's forward model
# (four joints, a deterministic body) was best narrow while affine: the defaults (0.27 cm; (8, 4)
# 0.33); quadratic, it takes 30 neighbours (:data:`nico_life.skills.arm.MODEL_PARAMS`).
MAPPING_PARAMS = ModelParams(neighbours=24, blend=16)


def row_width(dim: int, outputs: int, degree: int = 1) -> int:
    """Floats in one neuron's statistics row: anchor, mass, zz (affine: its upper triangle;
    quadratic: its distinct moments), yz."""
    terms = K.n_features(dim, degree)
    return dim + 1 + len(_moments(dim, degree)[1][0]) + outputs * terms


def _moments(dim: int, degree: int) -> tuple[np.ndarray, tuple[np.ndarray, np.ndarray]]:
    """zz's entries as the moments they hold: (for each entry (a, b), the index of its moment;
    one entry (a, b) a moment, the first in row order of the upper triangle). An affine model's
    moments are its upper triangle; a quadratic model's entries repeat moments (dx_0 dx_0 dx_1
    is both (dx_0, dx_0 dx_1) and (dx_0 dx_0, dx_1)): a row stores each once."""
    terms = K.n_features(dim, degree)
    powers = np.zeros((terms, dim), np.int64)  # each term's exponents
    powers[1:dim + 1] = np.eye(dim, dtype=np.int64)
    pairs = [(i, j) for i in range(dim) for j in range(i, dim)][:terms - dim - 1]
    for p, (i, j) in enumerate(pairs):
        powers[dim + 1 + p, i] += 1
        powers[dim + 1 + p, j] += 1
    a, b = np.triu_indices(terms)
    _, first, inverse = np.unique(powers[a] + powers[b], axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)  # moments in the order their first entries come
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    of = np.zeros((terms, terms), np.int64)
    of[a, b] = rank[inverse.ravel()]
    of[b, a] = of[a, b]
    return of, (a[first[order]], b[first[order]])


@dataclass(frozen=True)
class ModelChanges:
    """Models changed since the last :meth:`NeuronModels.drain_changes`: ``ids`` with their
    statistics ``rows`` (one flat row a neuron: anchor, mass, the upper triangle of zz, yz) were
    learnt or weakened; ``removed_ids`` no longer have one."""

    ids: np.ndarray
    rows: np.ndarray
    removed_ids: np.ndarray

    @property
    def is_empty(self) -> bool:
        return self.ids.size == 0 and self.removed_ids.size == 0


class NeuronModels:
    """The models of one map's neurons (inputs: the map's space; ``outputs`` values).

    Args:
        gwr: the map whose neurons carry the models.
        outputs: how many values a model predicts.
        params: how they learn and answer.
    """

    def __init__(self, gwr: GWR, outputs: int, params: ModelParams = ModelParams()):
        if not isinstance(gwr, GWR):
            raise ValueError("NeuronModels: gwr must be a GWR map")
        self.gwr, self.outputs = gwr, int(outputs)
        self._configure(params)

    def _configure(self, params: ModelParams) -> None:
        self.params = params
        d, t = self.gwr.dim, K.n_features(self.gwr.dim, params.degree)
        self._moment_of, self._moment_entries = _moments(d, params.degree)
        self._anchor = np.zeros((0, d))
        self._mass = np.zeros(0)
        self._zz = np.zeros((0, t, t))
        self._yz = np.zeros((0, self.outputs, t))
        self._coef = np.zeros((0, self.outputs, t))
        self._unsolved: set[int] = set()
        self._changed: set[int] = set()
        self._removed: set[int] = set()
        self._seen_removals = self.gwr.removed_total
        self._version = 0
        self._cache_key = None
        self._outputs = None

    def adopt(self, params: ModelParams) -> None:
        """Learn and answer with ``params`` from now on (a memory's models keep the parameters
        they were learnt with: an older memory's affine arm stays affine). Only while empty.

        Raises:
            ValueError: the models have learnt already.
        """
        if self.n_models:
            raise ValueError("NeuronModels.adopt: these models have learnt already; adopt the "
                             "stored parameters before applying the stored changes")
        self._configure(params)

    # --------------------------------------------------------------------------------- learning
    def learn(self, X, Y, *, weight: float = 1.0) -> None:
        """Fold samples (X in the map's space, Y the outputs) into the nearest neurons' models
        (``weight``: what each counts, 1 a sample sensed; a prior's samples count less)."""
        X = np.atleast_2d(np.asarray(X, np.float64))
        Y = np.atleast_2d(np.asarray(Y, np.float64))
        if X.shape[1] != self.gwr.dim or Y.shape != (len(X), self.outputs):
            raise ValueError(f"NeuronModels.learn: X must be (N, {self.gwr.dim}) and Y (N, "
                             f"{self.outputs}), row for row; got {X.shape} and {Y.shape}")
        if not len(X) or self.gwr.n_neurons == 0:
            return
        self._prune()
        self._ensure(self.gwr.next_id)
        touched = np.zeros(len(self._mass), bool)
        p = self.params
        K.learn(self.gwr.weights, self.gwr.ids, X, Y, k=p.neighbours, forgetting=p.forgetting,
                anchor=self._anchor, mass=self._mass, zz=self._zz, yz=self._yz, touched=touched,
                weights=None if weight == 1.0 else np.full(len(X), float(weight)))
        self._round(np.flatnonzero(touched))
        ids = np.flatnonzero(touched).tolist()
        self._unsolved.update(ids)
        self._changed.update(ids)
        self._version += 1

    def weaken(self, factor: float) -> None:
        """Scale every model's statistics by ``factor`` (after a surprise: what comes next
        outweighs what came before, and the models keep their answers until it does)."""
        live = np.flatnonzero(self._mass > 0)
        self._mass[live] *= factor
        self._zz[live] *= factor
        self._yz[live] *= factor
        self._round(live)
        self._unsolved.update(live.tolist())
        self._changed.update(live.tolist())
        self._version += 1

    def _round(self, ids: np.ndarray) -> None:
        """The statistics of ``ids`` as float32 values, each moment one value wherever zz
        repeats it (what the store keeps)."""
        a, b = self._moment_entries
        self._zz[ids] = self._zz[ids][:, a, b][:, self._moment_of]
        for arr in (self._anchor, self._mass, self._zz, self._yz):
            arr[ids] = arr[ids].astype(np.float32)

    def _ensure(self, size: int) -> None:
        old = len(self._mass)
        if size <= old:
            return
        grow = max(size, 2 * old) - old
        d, m = self.gwr.dim, self.outputs
        self._anchor = np.concatenate([self._anchor, np.zeros((grow, d))])
        self._mass = np.concatenate([self._mass, np.zeros(grow)])
        t = self._zz.shape[1]
        self._zz = np.concatenate([self._zz, np.zeros((grow, t, t))])
        self._yz = np.concatenate([self._yz, np.zeros((grow, m, t))])
        self._coef = np.concatenate([self._coef, np.zeros((grow, m, t))])

    def _prune(self) -> None:
        """Drop the models of neurons that left the map."""
        if self.gwr.removed_total == self._seen_removals:
            return
        self._seen_removals = self.gwr.removed_total
        held = self.ids
        gone = held[~self.gwr.contains(held)]
        self._clear(gone)

    def _clear(self, ids: np.ndarray) -> None:
        self._mass[ids] = 0.0
        self._zz[ids] = 0.0
        self._yz[ids] = 0.0
        self._coef[ids] = 0.0
        self._anchor[ids] = 0.0
        gone = set(ids.tolist())
        self._unsolved -= gone
        self._changed -= gone
        self._removed |= gone
        self._version += 1

    # -------------------------------------------------------------------------------- answering
    @property
    def ids(self) -> np.ndarray:
        """The ids of the neurons that hold a model, ascending."""
        return np.flatnonzero(self._mass > 0)

    @property
    def n_models(self) -> int:
        return int(np.count_nonzero(self._mass > 0))

    @property
    def version(self) -> tuple[int, int]:
        return (self._version, self.gwr.version)

    def table(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The live modelled neurons as the kernels read them: their current weights, their
        models (value at the anchor, then slopes) and their anchors, row for row."""
        self._prune()
        if self._cache_key != self.version:
            if self._unsolved:
                K.solve(sorted(self._unsolved), ridge=self.params.ridge, mass=self._mass,
                        zz=self._zz, yz=self._yz, coef=self._coef, dim=self.gwr.dim,
                        linear_below=self.params.quadratic_mass)
                self._unsolved.clear()
            ids = self.ids
            ids = ids[self.gwr.contains(ids)]
            self._table = (self.gwr.weights_of(ids), self._coef[ids], self._anchor[ids])
            p, d1 = self.params, self.gwr.dim + 1  # a pool reads the affine terms alone
            self._pool = K.Pool(self._mass[ids], self._zz[ids, :d1, :d1], self._yz[ids, :, :d1],
                                p.ridge, p.pool, p.poor_mass)
            self._outputs = None
            self._cache_key = self.version
        return self._table

    def predict(self, X) -> np.ndarray:
        """The blended models' outputs at each row of ``X`` (N, d) -> (N, outputs).

        Raises:
            ValueError: no neuron holds a model yet (call :meth:`learn` first).
        """
        points, coef, anchor = self.table()
        if not len(points):
            raise ValueError("NeuronModels: no neuron has learnt yet; call learn() with samples first")
        return K.predict(points, coef, anchor, X, m=self.params.blend, pool=self.pool())

    def pool(self) -> K.Pool:
        """The statistics of the modelled neurons, row for row with :meth:`table`, for the
        data-poor ones to pool (:class:`~nico_life.kernels.neuron_models.Pool`)."""
        self.table()
        return self._pool

    def outputs_at_neurons(self) -> np.ndarray:
        """Each modelled neuron's output at its own weights (the rows of :meth:`table`)."""
        points, coef, anchor = self.table()
        if self._outputs is None:  # computed once per change of the map or the models
            terms = K.features_reference(points - anchor, coef.shape[2])  # (n, terms)
            self._outputs = np.einsum("nif,fn->ni", coef, np.ascontiguousarray(terms.T))
        return self._outputs

    def outputs_by_neuron(self) -> tuple[np.ndarray, np.ndarray]:
        """(ids, outputs): each modelled neuron's id and its output at its own weights."""
        outputs = self.outputs_at_neurons()
        ids = self.ids
        return ids[self.gwr.contains(ids)], outputs

    # --------------------------------------------------------------------------------- journal
    def _rows(self, ids: np.ndarray) -> np.ndarray:
        a, b = self._moment_entries
        return np.hstack([self._anchor[ids], self._mass[ids, None], self._zz[ids][:, a, b],
                          self._yz[ids].reshape(len(ids), self._yz.shape[1] * self._yz.shape[2])])

    @property
    def row_width(self) -> int:
        return row_width(self.gwr.dim, self.outputs, self.params.degree)

    def drain_changes(self) -> ModelChanges:
        """What changed since the last drain (and forget it)."""
        self._prune()
        ids = np.array(sorted(self._changed), np.int64)
        out = ModelChanges(ids, self._rows(ids), np.array(sorted(self._removed), np.int64))
        self._changed.clear()
        self._removed.clear()
        return out

    def snapshot(self) -> ModelChanges:
        """Every model, as changes that build them from empty."""
        self._prune()
        ids = self.ids
        return ModelChanges(ids, self._rows(ids), np.zeros(0, np.int64))

    def apply_changes(self, ch: ModelChanges) -> None:
        """Take back what :meth:`drain_changes` or :meth:`snapshot` gave (a restore)."""
        d, t = self.gwr.dim, self._zz.shape[1]
        if ch.removed_ids.size:
            self._clear(ch.removed_ids)
            self._removed -= set(ch.removed_ids.tolist())
        if not ch.ids.size:
            return
        self._ensure(int(ch.ids.max()) + 1)
        rows = np.asarray(ch.rows, np.float64).reshape(len(ch.ids), self.row_width)
        ids = ch.ids
        n_moments = len(self._moment_entries[0])
        self._anchor[ids] = rows[:, :d]
        self._mass[ids] = rows[:, d]
        self._zz[ids] = rows[:, d + 1:d + 1 + n_moments][:, self._moment_of]
        self._yz[ids] = rows[:, d + 1 + n_moments:].reshape(len(ids), self.outputs, t)
        self._unsolved.update(ids.tolist())
        self._version += 1
        self._seen_removals = self.gwr.removed_total

    @property
    def nbytes(self) -> int:
        return self.n_models * self.row_width * 4
