"""Compiled forward kinematics (numba): every frame of a joint tree for many poses in one pass.

Target sampling runs the arm's kinematics on thousands of random poses a step, and numpy's
stacked 3 x 3 products over them cost 3-4 ms a batch of 4096; this loop does the same products
pose by pose, in the same order (the numpy version in :func:`nico_life.body.kinematics.
frames_reference` is what the tests check it against: the plain kinematics from the joint table, which
lives with the table).
"""

from __future__ import annotations

import numba as nb
import numpy as np

__all__ = ["chain_frames"]


@nb.njit(cache=True, nogil=True)
def chain_frames(parent, xyz, fixed, K, KK, q_rad, needed, R_out, p_out):
    """Fill ``R_out`` (J, N, 3, 3) and ``p_out`` (J, N, 3) with each needed joint's frame.

    Args:
        parent: (J,) index of each joint's parent (-1: the torso); parents come first.
        xyz: (J, 3) origins in the parent frames; fixed: (J, 3, 3) fixed rotations.
        K, KK: (J, 3, 3) each axis's cross-product matrix and its square (Rodrigues).
        q_rad: (N, J) joint angles, radians.
        needed: (J,) which joints to compute (a needed joint's parent is needed).
    """
    n_poses, n_joints = q_rad.shape
    A = np.empty((3, 3))
    rot = np.empty((3, 3))
    for n in range(n_poses):
        for j in range(n_joints):
            if not needed[j]:
                continue
            par = parent[j]
            R = R_out[j, n]
            p = p_out[j, n]
            for r in range(3):
                if par < 0:
                    p[r] = xyz[j, r]
                    for c in range(3):
                        A[r, c] = fixed[j, r, c]
                else:
                    R0 = R_out[par, n]
                    p[r] = p_out[par, n, r] + (R0[r, 0] * xyz[j, 0] + R0[r, 1] * xyz[j, 1]
                                               + R0[r, 2] * xyz[j, 2])
                    for c in range(3):
                        A[r, c] = R0[r, 0] * fixed[j, 0, c] + R0[r, 1] * fixed[j, 1, c] \
                            + R0[r, 2] * fixed[j, 2, c]
            s, co = np.sin(q_rad[n, j]), np.cos(q_rad[n, j])
            for r in range(3):
                for c in range(3):
                    rot[r, c] = (1.0 if r == c else 0.0) + s * K[j, r, c] + (1.0 - co) * KK[j, r, c]
            for r in range(3):
                for c in range(3):
                    R[r, c] = A[r, 0] * rot[0, c] + A[r, 1] * rot[1, c] + A[r, 2] * rot[2, c]
