"""The URDF's own answers: what a roboticist would try first, with no learning at all.

Each answer is NICO's URDF and its cameras' nominal pinhole model (:mod:`nico_life.body.schema`),
never what the body did: the gaze turns the head by the angle under which the pinhole model sees
the ball's offset; two eyes triangulate the ball; the arm inverts the URDF's forward kinematics.
On an ideal body (``reality: ideal``) they are as exact as the eyes' pixels allow; on a real one
they miss by what the robot's build, servos and lens make of the model.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from nico_life.body import schema
from nico_life.skills.tools.perception import CENTRE_PX
from nico_life.skills.tools.workspace import TABLE_BALL_Z_CM

__all__ = ["UrdfGaze", "UrdfInverse", "UrdfMonoSight", "UrdfSight", "urdf_rows"]

URDF_ROWS = 3000  # postures the arm's inverse fits the URDF over (exact from ~100: a chain)


class UrdfGaze:
    """Ball pixels -> the head change that centres it: the pinhole model's angles of the offset
    (head_z turns left, head_y looks down)."""

    def __call__(self, X) -> np.ndarray:
        X = np.atleast_2d(np.asarray(X, np.float64))
        off = (X - CENTRE_PX) / schema.FOCAL_PX
        return np.degrees(np.stack([-np.arctan(off[:, 0]), np.arctan(off[:, 1])], 1))


class UrdfSight:
    """Head angles and weighted disparity -> where the two eyes' lines of sight meet (cm): the
    right eye centred on the ball, the left seeing it ``disparity`` pixels to the right.

    Args:
        disparity_weight: the inputs' weight of the disparity.
    """

    def __init__(self, *, disparity_weight: float):
        self.weight = float(disparity_weight)
        self._mono = UrdfMonoSight()

    def __call__(self, X) -> np.ndarray:
        X = np.atleast_2d(np.asarray(X, np.float64))
        out = np.empty((len(X), 3))
        for n, x in enumerate(X):
            left = CENTRE_PX + (x[2] / self.weight, 0.0)
            p = schema.triangulate_cm(x[:2], CENTRE_PX, left)
            out[n] = self._mono(x[None, :2])[0] if p is None else p
        return out


class UrdfMonoSight:
    """Head angles -> where the right eye's line of sight through the image centre meets the
    plane of a ball resting on the table (one eye knows no other depth)."""

    def __call__(self, X) -> np.ndarray:
        X = np.atleast_2d(np.asarray(X, np.float64))
        out = np.full((len(X), 3), np.nan)
        for n, head in enumerate(X):
            p = schema.on_plane_cm(head, CENTRE_PX, z_cm=TABLE_BALL_Z_CM)
            if p is not None:
                out[n] = p
        return out


@lru_cache(maxsize=1)
def urdf_rows() -> tuple[np.ndarray, np.ndarray]:
    """(hands (N, 3) cm, joints (N, 4) degrees): the URDF's grasp point over postures spread
    through the arm's range (a fixed generator: the same rows in every run)."""
    from nico_life.body.kinematics import JOINTS, RIGHT_ARM

    lo = np.array([JOINTS[j].lower_deg for j in RIGHT_ARM])
    hi = np.array([JOINTS[j].upper_deg for j in RIGHT_ARM])
    Q = np.random.default_rng(0).uniform(lo, hi, (URDF_ROWS, len(RIGHT_ARM)))
    return schema.hand_cm(Q), Q


def UrdfInverse(lower, upper):
    """The arm's inverse of the URDF: Gauss-Newton on its forward kinematics (fitted exactly
    over :func:`urdf_rows` in a revolute chain's basis), the fixed joints held."""
    from nico_life.skills.tools.chain_fits import ChainInverse

    rows = urdf_rows()
    return ChainInverse(lower, upper, samples=lambda: rows)
