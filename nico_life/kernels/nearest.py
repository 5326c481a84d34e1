"""Compiled k-nearest search over remembered samples (numba), for the local readouts.

A readout asks for the few nearest of up to tens of thousands of samples, one query at a time;
numpy's version (a difference array, its squares, their sums, a partition) passes over the
samples four times and allocates each time. This passes once and keeps the k best in a small
sorted list. :func:`k_nearest` in numpy is the reference the tests check it against.
"""

from __future__ import annotations

import numba as nb
import numpy as np

__all__ = ["k_nearest", "k_nearest_reference"]


@nb.njit(cache=True, nogil=True)
def _k_nearest(points, X, k, out_idx, out_d2):
    n, dim = points.shape
    for q in range(X.shape[0]):
        best_d = out_d2[q]
        best_i = out_idx[q]
        best_d[:] = np.inf
        filled = 0
        for i in range(n):
            d = 0.0
            for c in range(dim):
                t = points[i, c] - X[q, c]
                d += t * t
            if filled < k or d < best_d[k - 1]:
                # insertion into the sorted list of the k best so far
                j = min(filled, k - 1)
                while j > 0 and best_d[j - 1] > d:
                    best_d[j] = best_d[j - 1]
                    best_i[j] = best_i[j - 1]
                    j -= 1
                best_d[j] = d
                best_i[j] = i
                if filled < k:
                    filled += 1


def k_nearest(points: np.ndarray, X: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """The ``k`` points nearest each row of ``X``, nearest first.

    Args:
        points: (N, dim) samples, N >= k >= 1.
        X: (Q, dim) queries.

    Returns:
        (indices (Q, k) into ``points``, squared distances (Q, k)).
    """
    points = np.asarray(points, np.float64)  # a strided view (a field of the rows) is fine
    X = np.ascontiguousarray(np.atleast_2d(X), np.float64)
    if not 1 <= k <= len(points):
        raise ValueError(f"k_nearest: k must lie in 1..{len(points)}, got {k}")
    idx = np.empty((len(X), k), np.int64)
    d2 = np.empty((len(X), k))
    _k_nearest(points, X, k, idx, d2)
    return idx, d2


def k_nearest_reference(points: np.ndarray, X: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """:func:`k_nearest` in plain numpy."""
    X = np.atleast_2d(X)
    d2 = ((X[:, None, :] - points[None]) ** 2).sum(-1)
    idx = np.argsort(d2, axis=1, kind="stable")[:, :k]
    return idx, np.take_along_axis(d2, idx, 1)
