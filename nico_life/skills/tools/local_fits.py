"""The local fits behind the interpolating readouts (:mod:`nico_life.skills.tools.readouts`).

Instead of the paper's answer (the motor neuron most strongly linked to the sensory BMU), the
answer is interpolated between neighbouring neurons or samples. For a one-to-one mapping (gaze: pixels -> head change; eye-hand: head angles -> hand position) it
  blends the link-weighted motor means of the few nearest linked sensory neurons. For the redundant
  arm (3-D hand position -> 4 joints) blending joint vectors could mix different arm postures, so
  it starts from the paper's answer and corrects it with a local linear forward model fitted, as
  locally weighted regression does, to the nearest remembered samples (joints -> hand). When
  proprioception reports a stuck joint it plans with the other joints only, starting from the
  remembered posture with that joint where it is stuck that put the hand nearest the target.
"""

from __future__ import annotations

import numpy as np

from nico_life.kernels.local_fit import blend, blend_at, inverse_steps, link_means_into
from nico_life.kernels.nearest import NO_INDEX, SortedIndex, k_nearest, sorted_index
from nico_life.hebbian import Association

RESTART_CM = 1.0  # an inverse whose answer the local model says misses by more starts again,
RESTARTS = 4  # from up to this many remembered postures (those that put the hand nearest)

__all__ = ["Blend", "LocalInverse"]


def _motor_link_means(assoc: Association) -> tuple[np.ndarray, np.ndarray]:
    """For each linked motor neuron: its id and the link-weighted mean of its sensory vectors."""
    s_ids, m_ids, w = assoc.table()
    ids, inverse = np.unique(m_ids, return_inverse=True)
    vectors = assoc.sensory.weights_of(s_ids)
    total = np.zeros((len(ids), vectors.shape[1]))
    np.add.at(total, inverse, w[:, None] * vectors)
    norm = np.bincount(inverse, weights=w, minlength=len(ids))
    return ids, total / norm[:, None]


class _LinkedNeurons:
    """The linked sensory neurons of an association as a one-to-one readout's points, each
    standing for the link-weighted mean of its motor vectors. A mean is computed when a query
    first needs it (a blend reads a dozen of them): flattening every link at each change of the
    links cost the gaze ~18 ms a step at 28,000 links (step 4000 of a life), and the links grow
    with the life."""

    def __init__(self, assoc: Association):
        self.assoc = assoc
        self._version = None

    def points(self) -> np.ndarray:
        if self._version != self.assoc.version:
            self._ids = self.assoc.linked_sensory_ids()
            self._points = self.assoc.sensory.weights_of(self._ids)
            self._means = np.zeros((len(self._ids), self.assoc.motor.dim))
            self._known = np.zeros(len(self._ids), bool)
            self._version = self.assoc.version
        return self._points

    def means_at(self, idx: np.ndarray) -> np.ndarray:
        """The means array, its rows ``idx`` (indices into :meth:`points`) filled."""
        need = np.unique(idx)
        need = need[~self._known[need]]
        if len(need):
            pairs, w = self.assoc.links_of(self._ids[need])  # ids sorted: need's order
            owner = np.searchsorted(self._ids[need], pairs[:, 0])
            link_means_into(owner, w, self.assoc.motor.weights_of(pairs[:, 1]), need, self._means)
            self._known[need] = True
        return self._means


class _RowIndex:
    """The index of the remembered inputs a readout searches, rebuilt only when its memory's
    rows change (:class:`~nico_life.store.experience.Remembered`'s key): rows are added once a
    step, at learning, and searched hundreds of times a step."""

    def __init__(self):
        self._key = None
        self._index = NO_INDEX

    def of(self, points: np.ndarray, found) -> SortedIndex:
        key = getattr(found, "key", None)
        if key is None:  # samples that say nothing of their version: search them whole
            return NO_INDEX
        if key != self._key:
            self._key, self._index = key, sorted_index(points)
        return self._index


def _remembered(samples) -> tuple[np.ndarray, np.ndarray] | None:
    """The remembered (sensory, motor) samples of a ``samples`` callable, or None when it is
    None or holds none."""
    if samples is not None:
        found = samples()  # as it came (a Remembered keeps its key)
        if len(found[0]):
            return found
    return None


class _MotorSource:
    """The (hand, joints) pairs a local inverse fits: the remembered samples when there are some,
    otherwise each linked motor neuron paired with the link-weighted mean of its sensory vectors
    (rebuilt only when the association changed)."""

    def __init__(self, assoc: Association, samples):
        self.assoc = assoc
        self.samples = samples  # callable -> (sensory, motor) rows of raw experience, or None
        self._version = None
        self._pairs = (np.zeros((0, 1)), np.zeros((0, 1)))

    def __call__(self) -> tuple[np.ndarray, np.ndarray]:
        found = _remembered(self.samples)
        if found is not None:
            return found
        if self._version != self.assoc.version:
            ids, means = _motor_link_means(self.assoc)
            self._pairs = (means, self.assoc.motor.weights_of(ids))
            self._version = self.assoc.version
        return self._pairs


class Blend:
    """Locally weighted linear regression over the k nearest linked sensory neurons, each standing
    for the link-weighted mean of its motor vectors (a one-to-one mapping's interpolating readout);
    or, given ``samples``, over the nearest remembered sensorimotor samples themselves.
    """

    def __init__(self, assoc: Association, *, k: int | None = None, samples=None):
        self.assoc = assoc
        self.k = k
        self.samples = samples  # callable -> (sensory, motor) rows of raw experience, or None
        self._linked = _LinkedNeurons(assoc)
        self._index = _RowIndex()

    def __call__(self, X) -> np.ndarray:
        X = np.atleast_2d(np.asarray(X, np.float64))
        k_wanted = self.k or 4 * (X.shape[1] + 1)
        found = _remembered(self.samples)
        if found is not None:
            points, means = found
            return blend(points, means, X, min(k_wanted, len(points)),
                         index=self._index.of(points, found))
        points = self._linked.points()
        k = min(k_wanted, len(points))
        if k < 1:
            raise ValueError("Association: no links yet; call learn() with training pairs first")
        idx, d2 = k_nearest(points, X, k)
        return blend_at(points, self._linked.means_at(idx), X, idx, d2)


class LocalInverse:
    """Inverse of the arm from a local forward model (joints -> hand) around the paper's answer.

    Args:
        assoc: the hand (sensory) -> joints (motor) association.
        lower, upper: joint limits, degrees.
        neighbours: motor neurons in each local fit.
        iterations: Gauss-Newton steps.
    """

    def __init__(self, assoc: Association, lower, upper, *, neighbours: int = 16,
                 iterations: int = 3, samples=None):
        self.assoc = assoc
        self.lower = np.asarray(lower, np.float64)
        self.upper = np.asarray(upper, np.float64)
        self.neighbours = neighbours
        self.iterations = iterations
        # the local fits are around joint vectors: the motor neurons stand in for samples
        self._source = _MotorSource(assoc, samples)
        self._joint_index = _RowIndex()  # the local fits search joint space

    def _refresh(self) -> None:
        found = self._source()
        self._hands, self._joints = found
        self._near = self._joint_index.of(self._joints, found)

    def __call__(self, targets, *, fixed: dict[int, float] | None = None) -> np.ndarray:
        """Joint vectors for the target hand positions.

        Args:
            fixed: joints (by index) known to be stuck at an angle: they keep that angle and the
                others make up for them.
        """
        self._refresh()
        targets = np.atleast_2d(np.asarray(targets, np.float64))
        start = self.assoc.predict(targets)
        return np.array([self._solve(p, q, fixed or {}) for p, q in zip(targets, start)])

    def _solve(self, p: np.ndarray, q: np.ndarray, fixed: dict[int, float]) -> np.ndarray:
        Q, H = self._joints, self._hands
        k = min(self.neighbours, len(Q))
        if k < Q.shape[1] + 2:
            return q
        q = q.copy()
        free = np.ones(len(q), bool)
        if fixed:
            # with a stuck joint the links (learnt mostly before it stuck) are stale starting
            # points: start from the remembered posture that put the hand nearest the target
            # with the joint where it is stuck
            ok = np.ones(len(Q), bool)
            for j, angle in fixed.items():
                ok &= np.abs(Q[:, j] - angle) < 2.0
            if ok.any():
                idx = np.flatnonzero(ok)
                q = Q[idx[np.argmin(((H[idx] - p) ** 2).sum(1))]].copy()
        for j, angle in fixed.items():
            q[j] = angle
            free[j] = False
        steps = dict(k=k, iterations=self.iterations, lower=self.lower, upper=self.upper,
                     index=self._near)
        found = inverse_steps(Q, H, p, q, free, **steps)
        miss = self._predicted_miss(found, p, k)
        if miss <= RESTART_CM:
            return found
        # the local model says the answer misses (a changed body: the links' starting point is
        # stale, or the fits near it thin): start again from the remembered posture that put the
        # hand nearest the target, and keep the answer the model says lands nearer
        d2 = ((H - p) ** 2).sum(1)
        nearest = np.argpartition(d2, RESTARTS)[:RESTARTS] if len(d2) > RESTARTS else \
            np.arange(len(d2))
        for i in nearest[np.argsort(d2[nearest])]:
            near = Q[i].copy()
            for j, angle in fixed.items():
                near[j] = angle
            other = inverse_steps(Q, H, p, near, free, **steps)
            other_miss = self._predicted_miss(other, p, k)
            if other_miss < miss:
                found, miss = other, other_miss
            if miss <= RESTART_CM:
                break
        return found

    def _predicted_miss(self, q: np.ndarray, p: np.ndarray, k: int) -> float:
        """How far from ``p`` the local forward model (the remembered samples nearest ``q`` in
        joint space) puts the hand for joints ``q``, cm."""
        return float(np.linalg.norm(blend(self._joints, self._hands, q[None], k,
                                          index=self._near)[0] - p))
