"""NICO's body schema: what its URDF says about where its eyes look and where its hand is, as a
function of the encoder readings, with no simulator behind it.

A physical NICO has its URDF; so does the learner. From the head's readings the schema gives each
eye camera's pose (the eyes' mounts in the head, :data:`~nico_life.body.kinematics.POINTS`, and
the cameras' pinhole model: 47 degrees vertical field of view), so a point seen in both images
can be triangulated, and a point seen by one eye put on a known plane (the table). From the
arm's readings it gives where the grasp point would be. Each is what a real robot would
compute: right as long as the body is as its URDF says, and wrong, as a real robot's is, when an
encoder reads off or an eye turns in its mount (only the other senses can tell then).
:func:`fit_hand` is the schema corrected by those senses: the arm's chain refitted (each joint's
zero, what reaches in the palm) to hands the eyes saw; :func:`fit_seen`, where the eyes' own
frame is what changed (an eye turned in its mount), a smooth map of where they see the hand.

Pixel coordinates are those of :mod:`nico_life.vision` (80 x 60, the top-left pixel's centre at
(0, 0), x right, y down); positions are cm in the torso frame.
"""

from __future__ import annotations

import numpy as np

from nico_life.body.entity import EYE_FOVY_DEG
from dataclasses import dataclass

from nico_life.body.kinematics import GRASP_IN_PALM, HEAD, RIGHT_ARM, forward_cm, frames
from nico_life.vision import SMALL_HEIGHT, SMALL_WIDTH

__all__ = ["FOCAL_PX", "SchemaFit", "SeenFit", "eye_rays", "fit_hand", "fit_seen", "hand_cm",
           "on_plane_cm", "triangulate_cm"]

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


@dataclass(frozen=True)
class SchemaFit:
    """The body schema recalibrated from what the eyes saw: the URDF's chain with each arm
    joint's zero moved (what an encoder that reads off needs) and what reaches anywhere in the
    palm (the grasp point, or a held tool's tip).

    Attributes:
        zeros_deg: (4,) added to the readings before the URDF's kinematics, degrees.
        tip_in_palm_m: (3,) what reaches, in the palm's frame (the URDF's grasp point: no change).
        residual_cm: the median distance between the refitted hands and the seen ones.
    """

    zeros_deg: tuple[float, ...]
    tip_in_palm_m: tuple[float, ...]
    residual_cm: float

    def hand_cm(self, arm_deg) -> np.ndarray:
        """Where the refitted schema puts what reaches for the readings ((N, 4) -> (N, 3), cm)."""
        return _reaching_cm(np.atleast_2d(np.asarray(arm_deg, np.float64)),
                            np.asarray(self.zeros_deg), np.asarray(self.tip_in_palm_m))


def _reaching_cm(q: np.ndarray, zeros: np.ndarray, tip: np.ndarray) -> np.ndarray:
    tip_point = {"tip": ("r_wrist_x", tuple(map(float, tip)))}
    return forward_cm(dict(zip(RIGHT_ARM, (q + zeros).T)), ("tip",), offsets=tip_point)["tip"]


# the fit's pull towards the URDF, per row (cm of residual a degree of zero, or a centimetre of
# tip, weighs as much as): rows on a table's plane leave some of the seven unobservable
_FIT_RIDGE = 0.05


def fit_hand(arm_deg, seen_cm, *, iterations: int = 15) -> SchemaFit:
    """The schema that best explains where the eyes saw the hand for the readings: the arm's four
    zeros and the reaching point in the palm, by Gauss-Newton from the URDF's, pulled a little
    towards it (least squares over the rows).

    Args:
        arm_deg: (N, 4) the readings.
        seen_cm: (N, 3) where the eyes placed the hand (the ball it let go), cm.
    """
    q = np.atleast_2d(np.asarray(arm_deg, np.float64))
    seen = np.atleast_2d(np.asarray(seen_cm, np.float64))
    x0 = np.r_[np.zeros(len(RIGHT_ARM)), 100.0 * np.asarray(GRASP_IN_PALM)]  # degrees, cm
    x = x0.copy()
    ridge = _FIT_RIDGE * np.sqrt(len(q))

    def residuals(x):
        r = (_reaching_cm(q, x[:4], x[4:] / 100.0) - seen).ravel()
        return np.r_[r, ridge * (x - x0)]

    for _ in range(iterations):
        r = residuals(x)
        J = np.empty((r.size, x.size))
        for k in range(x.size):
            dx = np.zeros_like(x)
            dx[k] = 1e-4
            J[:, k] = (residuals(x + dx) - r) / 1e-4
        step = np.linalg.lstsq(J, -r, rcond=None)[0]
        x += step
        if np.abs(step).max() < 1e-5:
            break
    fit = SchemaFit(tuple(map(float, x[:4])), tuple(map(float, x[4:] / 100.0)), 0.0)
    miss = np.linalg.norm(fit.hand_cm(q) - seen, axis=1)
    return SchemaFit(fit.zeros_deg, fit.tip_in_palm_m, float(np.median(miss)))


@dataclass(frozen=True)
class SeenFit:
    """Where the eyes see the URDF's hand when their own frame is off (an eye turned in its
    mount: a ball triangulated with the turned eye lands 3-4 cm from where it is, bent through
    the table's space, not a change of the arm's chain): a quadratic map of the URDF's hand.

    Attributes:
        coefficients: (10, 3) of the monomials up to the second degree of the hand's offset from
            ``centre_cm``, in ``scale_cm`` units.
        centre_cm, scale_cm: (3,) and the scale of the offsets.
        residual_cm: the median leave-one-out miss of the seen hands.
    """

    coefficients: tuple[tuple[float, ...], ...]
    centre_cm: tuple[float, ...]
    scale_cm: float
    residual_cm: float

    def hand_cm(self, arm_deg) -> np.ndarray:
        """Where the eyes would see the hand for the readings ((N, 4) -> (N, 3), cm)."""
        return _seen_features(hand_cm(np.atleast_2d(np.asarray(arm_deg, np.float64))),
                              self.centre_cm, self.scale_cm) @ np.asarray(self.coefficients)


def _seen_features(H: np.ndarray, centre, scale: float) -> np.ndarray:
    x, y, z = ((np.atleast_2d(H) - np.asarray(centre)) / scale).T
    return np.stack([np.ones_like(x), x, y, z, x * x, x * y, x * z, y * y, y * z, z * z], axis=1)


_SEEN_RIDGE = 1e-3  # per row, towards the map that changes nothing


def fit_seen(arm_deg, seen_cm) -> SeenFit:
    """The quadratic map of the URDF's hand that best explains where the eyes saw it (least
    squares, pulled a little towards the identity; its residual left-one-out, as ten terms an
    axis fit a dozen rows to nothing)."""
    q = np.atleast_2d(np.asarray(arm_deg, np.float64))
    seen = np.atleast_2d(np.asarray(seen_cm, np.float64))
    urdf = hand_cm(q)
    centre, scale = urdf.mean(axis=0), 10.0
    F = _seen_features(urdf, centre, scale)
    identity = np.zeros((F.shape[1], 3))
    identity[0], identity[1:4] = centre, scale * np.eye(3)
    ridge = _SEEN_RIDGE * len(F) * np.eye(F.shape[1])
    inverse = np.linalg.inv(F.T @ F + ridge)
    W = identity + inverse @ F.T @ (seen - F @ identity)
    leverage = np.einsum("ij,jk,ik->i", F, inverse, F)
    loo = np.linalg.norm(seen - F @ W, axis=1) / np.maximum(1.0 - leverage, 1e-6)
    return SeenFit(tuple(map(tuple, W.tolist())), tuple(map(float, centre)), scale,
                   float(np.median(loo)))
