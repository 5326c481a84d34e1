"""NICO's body schema: what its URDF says about where its eyes look and where its hand is, as a
function of the encoder readings, with no simulator behind it.

A physical NICO has its URDF; so does the learner. From the head's readings the schema gives each
eye camera's pose (the eyes' mounts in the head, :data:`~nico_life.body.kinematics.POINTS`, and
the cameras' pinhole model: 47 degrees vertical field of view), so a point seen in both images
can be triangulated, and a point seen by one eye put on a known plane (the table). From the
arm's readings it gives where the grasp point would be. Each is what a real robot would
compute: right as long as the body is as its URDF says, and wrong, as a real robot's is, when an
encoder reads off or an eye turns in its mount (only the other senses can tell then).

Pixel coordinates are those of :mod:`nico_life.vision` (80 x 60, the top-left pixel's centre at
(0, 0), x right, y down); positions are cm in the torso frame.
"""

from __future__ import annotations

import numpy as np

from nico_life.body.entity import EYE_FOVY_DEG
from nico_life.body.kinematics import HEAD, RIGHT_ARM, forward_cm, frames
from nico_life.vision import SMALL_HEIGHT, SMALL_WIDTH

__all__ = ["FOCAL_PX", "eye_rays", "hand_cm", "on_plane_cm", "triangulate_cm"]

# the eyes' focal length in pixels of the 80 x 60 image (MuJoCo's pinhole: fovy spans the height)
FOCAL_PX = (SMALL_HEIGHT / 2) / np.tan(np.deg2rad(EYE_FOVY_DEG) / 2)
# an eye camera's axes in the head_y frame (the MJCF's xyaxes 0 -1 0, 0 0 1): image right is the
# head's right (-y), image up its up (+z), and the camera looks along its -z, the head's forward
_CAMERA_IN_HEAD = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, 0.0, 0.0]]).T
_CENTRE = np.array([(SMALL_WIDTH - 1) / 2.0, (SMALL_HEIGHT - 1) / 2.0])
_MIN_ANGLE_RAD = 1e-4  # rays closer to parallel than this meet nowhere useful


def eye_rays(head_deg, pixels: dict[str, np.ndarray]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The line of sight through a pixel of each named eye, for the head at ``head_deg``.

    Args:
        head_deg: (head_z, head_y) as the encoders read them, degrees.
        pixels: eye (``right``, ``left``) -> (x, y), pixels of the 80 x 60 image.

    Returns:
        eye -> (the eye's optical centre (3,), cm; the unit direction (3,)).
    """
    angles = dict(zip(HEAD, np.asarray(head_deg, np.float64)))
    centres = forward_cm(angles, tuple(f"{eye}_eye" for eye in pixels))
    R = frames(angles, joints=("head_y",))["head_y"][0][0] @ _CAMERA_IN_HEAD
    out = {}
    for eye, px in pixels.items():
        u, v = (np.asarray(px, np.float64) - _CENTRE) / FOCAL_PX
        d = R @ np.array([u, -v, -1.0])
        out[eye] = (centres[f"{eye}_eye"][0], d / np.linalg.norm(d))
    return out


def triangulate_cm(head_deg, right_px, left_px) -> np.ndarray | None:
    """The point both eyes see at ``right_px`` and ``left_px``: the midpoint of the two lines of
    sight where they pass closest (cm, torso frame); None when the lines do not meet in front
    of the eyes (parallel, or crossing behind them: not one point seen twice).

    Args:
        head_deg: (head_z, head_y) as read, degrees.
        right_px, left_px: the point in each eye's image, pixels of the 80 x 60 image.
    """
    rays = eye_rays(head_deg, {"right": right_px, "left": left_px})
    (p1, d1), (p2, d2) = rays["right"], rays["left"]
    b = float(d1 @ d2)
    den = 1.0 - b * b
    if den < _MIN_ANGLE_RAD ** 2:
        return None
    w = p1 - p2
    d, e = float(d1 @ w), float(d2 @ w)
    s, t = (b * e - d) / den, (e - b * d) / den
    if s <= 0 or t <= 0:
        return None
    return 0.5 * (p1 + s * d1 + p2 + t * d2)


def on_plane_cm(head_deg, px, *, z_cm: float, eye: str = "right") -> np.ndarray | None:
    """Where one eye's line of sight through ``px`` meets the horizontal plane at ``z_cm`` (what
    one eye can sense of depth: a ball on the table lies on the plane of its centre); None when
    the line does not reach the plane in front of the eye."""
    centre, d = eye_rays(head_deg, {eye: px})[eye]
    if abs(d[2]) < _MIN_ANGLE_RAD:
        return None
    s = (z_cm - centre[2]) / d[2]
    return None if s <= 0 else centre + s * d


def hand_cm(arm_deg) -> np.ndarray:
    """Where the URDF puts the grasp point for the arm's readings (r_shoulder_z, r_shoulder_y,
    r_arm_x, r_elbow_y; (4,) or (N, 4), degrees): (3,) or (N, 3), cm. A prior, never the truth:
    an encoder that reads off moves it by the offset, and a held tool is not in it."""
    q = np.asarray(arm_deg, np.float64)
    out = forward_cm(dict(zip(RIGHT_ARM, np.atleast_2d(q).T)), ("r_grasp",))["r_grasp"]
    return out[0] if q.ndim == 1 else out
