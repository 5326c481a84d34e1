"""Compiled local fits (numba) for the interpolating readouts of :mod:`nico_life.skills.tools.local_fits`.

A readout answers one query at a time from a dozen neighbours: a weighted linear fit (the gaze
and eye-hand blend) or a few Gauss-Newton steps on a local forward model (the arm's inverse). In
numpy each query made some forty small arrays and calls (0.35 ms a blend, 1.4 ms an inverse of
five steps); compiled, the same arithmetic runs in microseconds. :func:`blend_reference` and
:func:`inverse_steps_reference` are the numpy versions the tests check these against.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from nico_life.kernels.nearest import NO_INDEX, SortedIndex, _k_nearest_indexed

__all__ = ["blend", "blend_at", "blend_reference", "link_means_into", "inverse_steps",
           "inverse_steps_reference"]


@nb.njit(cache=True, nogil=True)
def _blend_fit(points, means, X, idx, d2, out):
    dim = X.shape[1]
    k = idx.shape[1]
    for i in range(X.shape[0]):
        dd = d2[i]
        med = np.median(dd)
        w = np.exp(-dd / (2.0 * max(med, 1e-9)))
        Y = means[idx[i]]
        if k <= dim + 1:  # too few neighbours for a linear fit: weighted mean
            out[i] = (w.reshape(-1, 1) * Y).sum(axis=0) / w.sum()
            continue
        A = np.ones((k, dim + 1))
        A[:, 1:] = points[idx[i]] - X[i]
        AtW = A.T * w
        M = AtW @ A
        for c in range(1, dim + 1):  # ridge on the slope only
            M[c, c] += 1e-6 * med
        for c in range(dim + 1):
            M[c, c] += 1e-12
        out[i] = np.linalg.solve(M, AtW @ Y)[0]


@nb.njit(cache=True, nogil=True)
def _blend(points, means, X, k, order, keys, axis, out):
    idx = np.empty((X.shape[0], k), np.int64)
    d2 = np.empty((X.shape[0], k))
    _k_nearest_indexed(points, order, keys, axis, X, k, idx, d2)
    _blend_fit(points, means, X, idx, d2, out)


def blend(points: np.ndarray, means: np.ndarray, X: np.ndarray, k: int, *,
          index: SortedIndex = NO_INDEX) -> np.ndarray:
    """Locally weighted linear regression at each row of ``X`` over its ``k`` nearest ``points``.

    Args:
        points: (N, dim) inputs; means: (N, out) the outputs they stand for; N >= k >= 1.
        X: (Q, dim) queries.
        index: :func:`~nico_life.kernels.nearest.sorted_index` of ``points`` (the same answers,
            sooner over many points).

    Returns:
        (Q, out): the fit's value at each query (a weighted mean when k <= dim + 1). Weights are
        Gaussian in the distance, the width set by the median squared distance of the k.
    """
    points = np.asarray(points, np.float64)
    means = np.asarray(means, np.float64)
    X = np.ascontiguousarray(np.atleast_2d(X), np.float64)
    if not 1 <= k <= len(points):
        raise ValueError(f"blend: k must lie in 1..{len(points)}, got {k}")
    out = np.empty((len(X), means.shape[1]))
    _blend(points, means, X, k, index.order, index.keys, index.axis, out)
    return out


def blend_at(points: np.ndarray, means: np.ndarray, X: np.ndarray, idx: np.ndarray,
             d2: np.ndarray) -> np.ndarray:
    """:func:`blend` with the neighbours already found (:func:`~nico_life.kernels.nearest.k_nearest`
    of ``X`` in ``points``): only the rows of ``means`` that ``idx`` names are read, so a caller
    whose outputs are dear to compute fills just those.

    Args:
        idx, d2: (Q, k) the neighbours of each query, nearest first, and their squared distances.
    """
    points = np.asarray(points, np.float64)
    means = np.asarray(means, np.float64)
    X = np.ascontiguousarray(np.atleast_2d(X), np.float64)
    out = np.empty((len(X), means.shape[1]))
    _blend_fit(points, means, X, np.ascontiguousarray(idx, np.int64),
               np.ascontiguousarray(d2, np.float64), out)
    return out


@nb.njit(cache=True, nogil=True)
def _link_means_into(owner, weights, vectors, rows, means):
    total = np.zeros((rows.shape[0], vectors.shape[1]))
    norm = np.zeros(rows.shape[0])
    for j in range(owner.shape[0]):  # in the links' order, as np.add.at and np.bincount add
        o = owner[j]
        for c in range(vectors.shape[1]):
            total[o, c] += weights[j] * vectors[j, c]
        norm[o] += weights[j]
    for i in range(rows.shape[0]):
        for c in range(vectors.shape[1]):
            means[rows[i], c] = total[i, c] / norm[i]


def link_means_into(owner: np.ndarray, weights: np.ndarray, vectors: np.ndarray,
                    rows: np.ndarray, means: np.ndarray) -> None:
    """Weighted means of link groups, written into ``means[rows]``: group ``i`` is the links
    with ``owner == i``, each weighing its row of ``vectors`` by its weight. The sums run in the
    links' order, so a mean is the same to the bit as ``np.add.at`` and ``np.bincount`` make it.

    Args:
        owner: (L,) the group of each link, 0..len(rows)-1; weights: (L,); vectors: (L, dim).
        rows: (G,) where each group's mean goes; means: (N, dim), written in place.
    """
    c = np.ascontiguousarray
    _link_means_into(c(owner, np.int64), c(weights, np.float64), c(vectors, np.float64),
                     c(rows, np.int64), means)


def blend_reference(points: np.ndarray, means: np.ndarray, X: np.ndarray, k: int) -> np.ndarray:
    """:func:`blend` in plain numpy."""
    from nico_life.kernels.nearest import k_nearest_reference

    X = np.atleast_2d(np.asarray(X, np.float64))
    dim = X.shape[1]
    near, d2 = k_nearest_reference(points, X, k)
    out = np.empty((len(X), means.shape[1]))
    for i, idx in enumerate(near):
        dd = d2[i]
        w = np.exp(-dd / (2 * max(float(np.median(dd)), 1e-9)))
        if k <= dim + 1:
            out[i] = (w[:, None] * means[idx]).sum(0) / w.sum()
            continue
        A = np.column_stack([np.ones(k), points[idx] - X[i]])
        AtW = A.T * w
        reg = 1e-6 * np.diag([0.0] + [float(np.median(dd))] * dim)
        out[i] = np.linalg.solve(AtW @ A + reg + 1e-12 * np.eye(dim + 1), AtW @ means[idx])[0]
    return out


@nb.njit(cache=True, nogil=True)
def _inverse_steps(Q, H, p, q, free, k, iterations, lower, upper, order, keys, axis):
    n_joints = q.shape[0]
    idx = np.empty((1, k), np.int64)
    d2s = np.empty((1, k))
    q = q.copy()
    for _ in range(iterations):
        _k_nearest_indexed(Q, order, keys, axis, q.reshape(1, -1), k, idx, d2s)
        near, d2 = idx[0], d2s[0]
        sigma2 = max(np.median(d2), 1e-6)
        w = np.exp(-d2 / (2.0 * sigma2))
        X = np.ones((k, n_joints + 1))
        X[:, 1:] = Q[near] - q
        XtW = X.T * w
        M = XtW @ X
        for c in range(n_joints + 1):
            M[c, c] += 1e-6
        B = np.linalg.solve(M, XtW @ H[near])
        offset = B[0]
        J = B[1:].T.copy()  # hand ~ offset + J (q' - q)
        for j in range(n_joints):
            if not free[j]:  # a stuck joint cannot help
                J[:, j] = 0.0
        err = p - offset
        JJt = J @ J.T
        for c in range(JJt.shape[0]):
            JJt[c, c] += 1e-3
        step = J.T @ np.linalg.solve(JJt, err)
        limit = 2.0 * np.sqrt(sigma2)  # trust region: stay where the local model was fitted
        norm = np.sqrt((step * step).sum())
        if norm > limit:
            step *= limit / norm
        q = np.minimum(np.maximum(q + step, lower), upper)
    return q


def inverse_steps(joints: np.ndarray, hands: np.ndarray, target: np.ndarray, start: np.ndarray,
                  free: np.ndarray, *, k: int, iterations: int, lower: np.ndarray,
                  upper: np.ndarray, index: SortedIndex = NO_INDEX) -> np.ndarray:
    """Gauss-Newton steps from ``start`` towards the joints that put the hand at ``target``.

    Each step fits a local linear forward model (joints -> hand) to the ``k`` remembered samples
    nearest the present joints (Gaussian weights), solves it for the target with the joints that
    are not ``free`` held, moves at most two neighbourhood widths and clips to the limits.

    Args:
        joints: (N, J) remembered joint vectors; hands: (N, 3) the hand positions they gave.
        target: (3,) the hand position wanted; start: (J,) joints to start from.
        free: (J,) bool, the joints that may move.
        index: :func:`~nico_life.kernels.nearest.sorted_index` of ``joints`` (the same answer,
            sooner over many rows).

    Returns:
        (J,) joints.
    """
    args = [np.asarray(a, np.float64) for a in (joints, hands, target, start, lower, upper)]
    Q, H, p, q, lo, hi = args
    return _inverse_steps(Q, H, p, q, np.asarray(free, np.bool_), int(k), int(iterations), lo, hi,
                          index.order, index.keys, index.axis)


def inverse_steps_reference(joints, hands, target, start, free, *, k, iterations, lower, upper):
    """:func:`inverse_steps` in plain numpy."""
    from nico_life.kernels.nearest import k_nearest_reference

    Q, H, p = (np.asarray(a, np.float64) for a in (joints, hands, target))
    q = np.array(start, np.float64)
    free = np.asarray(free, bool)
    for _ in range(iterations):
        near, d2 = (a[0] for a in k_nearest_reference(Q, q[None], k))
        dq = Q[near] - q
        sigma2 = max(float(np.median(d2)), 1e-6)
        w = np.exp(-d2 / (2 * sigma2))
        X = np.column_stack([np.ones(k), dq])
        XtW = X.T * w
        B = np.linalg.solve(XtW @ X + 1e-6 * np.eye(X.shape[1]), XtW @ H[near])
        offset, J = B[0], B[1:].T
        J = J * free
        err = p - offset
        step = J.T @ np.linalg.solve(J @ J.T + 1e-3 * np.eye(3), err)
        limit = 2.0 * np.sqrt(sigma2)
        norm = np.linalg.norm(step)
        if norm > limit:
            step *= limit / norm
        q = np.clip(q + step, lower, upper)
    return q
