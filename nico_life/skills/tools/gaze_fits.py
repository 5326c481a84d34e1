"""The gaze's mapping as one smooth fit over every remembered look: for a start from nothing.

A ball seen at pixel (x, y) of a pinhole eye lies in the direction (x - cx, y - cy, f); the head
change that centres it turns that direction onto the optical axis: two angles that are smooth,
nearly odd functions of the offset from the image centre (about atan(offset / f), coupled a
little by the tilt, and by parallax: the eye sits in front of the head's axes). A cubic in the
offset (ten terms) follows them to a fraction of a pixel over the whole image; least squares over
the remembered (ball_px, head_change_deg) rows learns it from a few dozen looks, where a blend
of the nearest neurons, fed the first motions' few rows, gets stuck a couple of pixels from the
centre (measured from nothing: centrings that end 2 px off after six saccades). Below
:data:`ROWS_PER_TERM` rows a term, the fit is linear (three terms).
"""

from __future__ import annotations

import numpy as np

from nico_life.skills.tools.perception import CENTRE_PX

__all__ = ["GazeFit", "gaze_features"]

ROWS_PER_TERM = 3  # rows a term before the cubic's ten are fitted (the linear's three before)
MIN_ROWS = 3  # before these, the fallback answers
RIDGE = 1e-6  # per row, on features of order one


def gaze_features(ball_px: np.ndarray, *, cubic: bool = True) -> np.ndarray:
    """(N, 10) the monomials of the offset from the image centre up to the third degree, in
    half-image units (about x / 40, y / 30); (N, 3) up to the first degree when not ``cubic``."""
    u, v = (np.atleast_2d(np.asarray(ball_px, np.float64)) - CENTRE_PX).T / CENTRE_PX[:, None]
    one = np.ones_like(u)
    if not cubic:
        return np.stack([one, u, v], axis=1)
    return np.stack([one, u, v, u * u, u * v, v * v, u ** 3, u * u * v, u * v * v, v ** 3], axis=1)


class GazeFit:
    """Ball pixels -> the head change that centres it, fitted over every remembered row.

    Args:
        samples: ``samples()`` -> (ball_px (N, 2), head_change_deg (N, 2)), the remembered rows.
        fallback: the mapping that answers before :data:`MIN_ROWS` rows are remembered.
    """

    def __init__(self, *, samples, fallback):
        self.samples, self.fallback = samples, fallback
        self._fitted: tuple | None = None  # (fingerprint of the rows, cubic, coefficients)

    def __call__(self, X) -> np.ndarray:
        X = np.atleast_2d(np.asarray(X, np.float64))
        S, M = self.samples()
        if len(S) < MIN_ROWS:
            return self.fallback(X)
        key = (len(S), float(S.sum()), float(M.sum()), S[-1].tobytes(), M[0].tobytes())
        if self._fitted is None or self._fitted[0] != key:
            cubic = len(S) >= ROWS_PER_TERM * 10
            F = gaze_features(S, cubic=cubic)
            A = F.T @ F + RIDGE * len(F) * np.eye(F.shape[1])
            self._fitted = (key, cubic, np.linalg.solve(A, F.T @ M))
        _, cubic, W = self._fitted
        return gaze_features(X, cubic=cubic) @ W
