"""Compiled trimmed circle fit (numba) for :func:`nico_life.vision.ball_outline_centre`.

The outline of a ball in the hand is fitted by a circle, the points the fingers cut off are
dropped and the fit repeated (about three fits an outline, two a binocular look); in numpy each
fit was an SVD of an N x 3 system and a dozen array operations (0.025 ms), a third of the outline's
time. :func:`trimmed_circle_reference` (below) is the numpy version the tests check this against.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

__all__ = ["trimmed_circle", "trimmed_circle_reference"]


@nb.njit(cache=True, nogil=True)
def _fit(points, keep):
    """Kasa's least-squares circle through the kept points, about their mean (the normal
    equations are then well conditioned): centre x, y and radius."""
    n = 0
    mx = my = 0.0
    for i in range(points.shape[0]):
        if keep[i]:
            mx += points[i, 0]
            my += points[i, 1]
            n += 1
    mx /= n
    my /= n
    M = np.zeros((3, 3))
    b = np.zeros(3)
    for i in range(points.shape[0]):
        if keep[i]:
            u, v = points[i, 0] - mx, points[i, 1] - my
            row = (u, v, 1.0)
            rhs = u * u + v * v
            for a in range(3):
                b[a] += row[a] * rhs
                for c in range(3):
                    M[a, c] += row[a] * row[c]
    c = np.linalg.solve(M, b)
    cx, cy = c[0] / 2.0, c[1] / 2.0
    return cx + mx, cy + my, math.sqrt(max(c[2] + cx * cx + cy * cy, 0.0))


@nb.njit(cache=True, nogil=True)
def _trimmed(points, trim, min_points, iterations):
    n = points.shape[0]
    keep = np.ones(n, np.bool_)
    cx = cy = np.nan
    for _ in range(iterations):
        if keep.sum() < min_points:
            return np.nan, np.nan
        cx, cy, r = _fit(points, keep)
        changed = False
        for i in range(n):
            k = r - math.hypot(points[i, 0] - cx, points[i, 1] - cy) < trim
            if k != keep[i]:
                changed = True
                keep[i] = k
        if not changed:
            break
    return cx, cy


def trimmed_circle(points: np.ndarray, *, trim: float, min_points: int,
                   iterations: int) -> tuple[float, float] | None:
    """Fit a circle to ``points`` (N, 2), drop those more than ``trim`` inside it, refit until
    the kept points stop changing (at most ``iterations`` fits).

    Returns:
        The centre (x, y), or None when fewer than ``min_points`` points are left to fit.
    """
    cx, cy = _trimmed(np.ascontiguousarray(points, np.float64), float(trim), int(min_points),
                      int(iterations))
    return None if math.isnan(cx) else (cx, cy)


# ------------------------------------------------------------------ the numpy reference
def _fit_circle(points: np.ndarray) -> tuple[float, float, float]:
    """Least-squares circle through ``points`` (N, 2): centre x, y and radius (Kasa's fit)."""
    x, y = points[:, 0], points[:, 1]
    c = np.linalg.lstsq(np.column_stack([x, y, np.ones_like(x)]), x * x + y * y, rcond=None)[0]
    cx, cy = c[0] / 2.0, c[1] / 2.0
    return cx, cy, float(np.sqrt(max(c[2] + cx * cx + cy * cy, 0.0)))


def trimmed_circle_reference(points: np.ndarray, *, trim: float, min_points: int,
                             iterations: int) -> tuple[float, float] | None:
    """:func:`trimmed_circle` in numpy (the tests check one against the
    other)."""
    keep = np.ones(len(points), bool)
    for _ in range(iterations):
        if keep.sum() < min_points:
            return None
        cx, cy, r = _fit_circle(points[keep])
        inside = r - np.hypot(points[:, 0] - cx, points[:, 1] - cy)
        kept, keep = keep, inside < trim
        if np.array_equal(kept, keep):
            break
    return cx, cy
