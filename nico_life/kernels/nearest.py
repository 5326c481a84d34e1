"""Compiled k-nearest search over remembered samples (numba), for the local readouts.

A readout asks for the few nearest of up to tens of thousands of samples, one query at a time;
numpy's version (a difference array, its squares, their sums, a partition) passes over the
samples four times and allocates each time. This passes once and keeps the k best in a small
sorted list. :func:`k_nearest` in numpy is the reference the tests check it against.

Over many samples a :class:`SortedIndex` (the samples sorted along their widest axis) lets a
query visit only those whose gap along that axis is within its k-th distance: the remembered
rows of a long life grow to tens of thousands, and the search over all of them grew with them.
Its answers are the full search's to the bit: the same squared distances, summed in the same
order, and the same k (the smallest by distance, then by row, as the full search keeps them).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np

__all__ = ["INDEX_MIN_POINTS", "NO_INDEX", "SortedIndex", "k_nearest", "k_nearest_reference",
           "sorted_index"]

INDEX_MIN_POINTS = 256  # fewer samples: the full search is as quick as the index's upkeep


@dataclass(frozen=True)
class SortedIndex:
    """Samples sorted along one axis: ``keys`` their coordinates on ``axis`` in ascending order,
    ``order`` the rows they belong to. An empty index: search every sample."""

    order: np.ndarray
    keys: np.ndarray
    axis: int


NO_INDEX = SortedIndex(np.zeros(0, np.int64), np.zeros(0), 0)


def sorted_index(points: np.ndarray) -> SortedIndex:
    """The index of ``points`` (N, dim) along the axis they spread widest on; :data:`NO_INDEX`
    for fewer than :data:`INDEX_MIN_POINTS` of them. Valid while ``points`` do not change."""
    points = np.asarray(points, np.float64)
    if len(points) < INDEX_MIN_POINTS:
        return NO_INDEX
    axis = int(np.argmax(points.max(axis=0) - points.min(axis=0)))
    order = np.argsort(points[:, axis], kind="stable")
    return SortedIndex(order.astype(np.int64), np.ascontiguousarray(points[order, axis]), axis)


@nb.njit(cache=True, nogil=True, inline="always")
def _sq_distance(points, i, X, q):
    d = 0.0
    for c in range(points.shape[1]):
        t = points[i, c] - X[q, c]
        d += t * t
    return d


@nb.njit(cache=True, nogil=True, inline="always")
def _insert(best_d, best_i, filled, k, d, i):
    """Sample ``i`` at ``d`` into the k best so far, sorted by distance, then by row; returns
    how many are held. The caller has checked that it belongs there."""
    j = min(filled, k - 1)
    while j > 0 and (best_d[j - 1] > d or (best_d[j - 1] == d and best_i[j - 1] > i)):
        best_d[j] = best_d[j - 1]
        best_i[j] = best_i[j - 1]
        j -= 1
    best_d[j] = d
    best_i[j] = i
    return filled + 1 if filled < k else filled


@nb.njit(cache=True, nogil=True)
def _k_nearest(points, X, k, out_idx, out_d2):
    for q in range(X.shape[0]):
        best_d, best_i = out_d2[q], out_idx[q]
        best_d[:] = np.inf
        filled = 0
        for i in range(points.shape[0]):
            d = _sq_distance(points, i, X, q)
            if filled < k or d < best_d[k - 1]:  # in row order: of two at one distance, the first
                filled = _insert(best_d, best_i, filled, k, d, i)


@nb.njit(cache=True, nogil=True)
def _k_nearest_sorted(points, order, keys, axis, X, k, out_idx, out_d2):
    n = points.shape[0]
    for q in range(X.shape[0]):
        best_d, best_i = out_d2[q], out_idx[q]
        best_d[:] = np.inf
        filled = 0
        x = X[q, axis]
        hi = np.searchsorted(keys, x)  # the first key >= x; outwards from there, nearer first
        lo = hi - 1
        while lo >= 0 or hi < n:
            if hi >= n or (lo >= 0 and x - keys[lo] <= keys[hi] - x):
                gap = x - keys[lo]
                i = order[lo]
                lo -= 1
            else:
                gap = keys[hi] - x
                i = order[hi]
                hi += 1
            # a distance is at least its term on the axis (a sum of non-negative terms): past
            # the k-th distance on the nearer side, every sample left is further
            if filled == k and gap * gap > best_d[k - 1]:
                break
            d = _sq_distance(points, i, X, q)
            # out of row order: of two at one distance, the lower row, as the full search keeps
            if filled < k or d < best_d[k - 1] or (d == best_d[k - 1] and i < best_i[k - 1]):
                filled = _insert(best_d, best_i, filled, k, d, i)


@nb.njit(cache=True, nogil=True)
def _k_nearest_indexed(points, order, keys, axis, X, k, out_idx, out_d2):
    """:func:`_k_nearest` through an index when it has one (the same answers)."""
    if order.shape[0] == points.shape[0] and order.shape[0] > 0:
        _k_nearest_sorted(points, order, keys, axis, X, k, out_idx, out_d2)
    else:
        _k_nearest(points, X, k, out_idx, out_d2)


def k_nearest(points: np.ndarray, X: np.ndarray, k: int, *,
              index: SortedIndex = NO_INDEX) -> tuple[np.ndarray, np.ndarray]:
    """The ``k`` points nearest each row of ``X``, nearest first (ties: the lower row first).

    Args:
        points: (N, dim) samples, N >= k >= 1.
        X: (Q, dim) queries.
        index: :func:`sorted_index` of ``points`` (the same answers, sooner over many points).

    Returns:
        (indices (Q, k) into ``points``, squared distances (Q, k)).
    """
    points = np.asarray(points, np.float64)  # a strided view (a field of the rows) is fine
    X = np.ascontiguousarray(np.atleast_2d(X), np.float64)
    if not 1 <= k <= len(points):
        raise ValueError(f"k_nearest: k must lie in 1..{len(points)}, got {k}")
    idx = np.empty((len(X), k), np.int64)
    d2 = np.empty((len(X), k))
    _k_nearest_indexed(points, index.order, index.keys, index.axis, X, k, idx, d2)
    return idx, d2


def k_nearest_reference(points: np.ndarray, X: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """:func:`k_nearest` in plain numpy."""
    X = np.atleast_2d(X)
    d2 = ((X[:, None, :] - points[None]) ** 2).sum(-1)
    idx = np.argsort(d2, axis=1, kind="stable")[:, :k]
    return idx, np.take_along_axis(d2, idx, 1)
