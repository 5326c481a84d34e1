"""Camera image -> the red ball's centroid, as in the paper: downscale by 8 to 80 x 60, threshold red
in HSV, take the centroid from image moments.

The moments are taken over a soft mask (the red pixels weighted by their saturation), so the
pixels that INTER_AREA blends at the ball's rim count in proportion to how much ball they hold:
that is what gives sub-pixel precision at 80 x 60.

Pixel coordinates put the centre of the top-left pixel at (0, 0); x grows to the right, y down.

Part of a ball held in the hand is hidden behind the arm and fingers, and the centroid is that of
the visible part (1-2 px off the ball's centre at 80 x 60). :func:`ball_outline_centre` fits a
circle to the blob's outline instead, dropping the outline the occluder makes (it lies inside the
ball's circle): the binocular readout takes the disparity from it.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

__all__ = ["BallObservation", "ball_outline_centre", "find_ball", "redness", "DOWNSCALE",
           "SMALL_WIDTH", "SMALL_HEIGHT"]

DOWNSCALE = 8
SMALL_WIDTH, SMALL_HEIGHT = 80, 60
# Red in OpenCV's HSV (hue 0..180 wraps around red). Saturation well above that of the white
# robot, grey floor and blue-grey table; value above shadows.
_HUE_BAND = 12
_MIN_SATURATION = 60
_MIN_VALUE = 40
_MIN_AREA = 0.5  # pixels of the 80 x 60 image: less than half a pixel of red is no ball


@dataclass(frozen=True)
class BallObservation:
    """Where the ball is in the image.

    Attributes:
        x, y: centroid in pixels of the 80 x 60 image (sub-pixel).
        area: blob area in pixels of the 80 x 60 image (soft count).
        x_full, y_full: centroid in pixels of the full-resolution image.
    """

    x: float
    y: float
    area: float
    x_full: float
    y_full: float

    @property
    def xy(self) -> np.ndarray:
        return np.array([self.x, self.y])


def red_weight(image_rgb: np.ndarray) -> np.ndarray:
    """Per-pixel redness in [0, 1]: red hue, saturation above the floor, weighted by saturation."""
    hsv = cv2.cvtColor(image_rgb, cv2.COLOR_RGB2HSV)
    hue, sat, val = hsv[..., 0], hsv[..., 1].astype(np.float32), hsv[..., 2]
    red = ((hue <= _HUE_BAND) | (hue >= 180 - _HUE_BAND)) & (sat >= _MIN_SATURATION) & (val >= _MIN_VALUE)
    return np.where(red, sat / 255.0, 0.0).astype(np.float32)


def _small(image: np.ndarray) -> np.ndarray:
    """The image at 80 x 60: as it is when rendered so (multisampled: its rims blend like
    INTER_AREA), else downscaled by 8 with INTER_AREA."""
    h, w = image.shape[:2]
    if (w, h) == (SMALL_WIDTH, SMALL_HEIGHT):
        return image
    return cv2.resize(image, (w // DOWNSCALE, h // DOWNSCALE), interpolation=cv2.INTER_AREA)


def redness(image: np.ndarray) -> np.ndarray:
    """:func:`red_weight` of the image at 80 x 60 (what :func:`find_ball` and
    :func:`ball_outline_centre` read; computed once, it serves both)."""
    return red_weight(_small(np.asarray(image)))


def _centroid(weight: np.ndarray) -> tuple[float, float, float] | None:
    mom = cv2.moments(weight, binaryImage=False)
    if mom["m00"] <= 0:
        return None
    return mom["m10"] / mom["m00"], mom["m01"] / mom["m00"], mom["m00"]


def find_ball(image: np.ndarray, *, redness_80x60: np.ndarray | None = None
              ) -> BallObservation | None:
    """Find the red ball in an RGB camera image.

    Args:
        image: uint8 RGB image, (H, W, 3): 640 x 480 from :meth:`NicoBody.render_eye` (downscaled
            here by 8 with INTER_AREA), or an image rendered at 80 x 60 directly.
        redness_80x60: :func:`redness` of ``image``, when the caller has it already.

    Returns:
        The ball's centroid at 80 x 60 (and at full resolution), or None when no ball is in view.
    """
    image = np.asarray(image)
    if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
        raise ValueError(f"find_ball: expected a uint8 RGB image (H, W, 3), got {image.dtype} "
                         f"{image.shape}")
    h, w = image.shape[:2]
    small = _small(image)
    weight = red_weight(small) if redness_80x60 is None else redness_80x60
    found = _centroid(weight)
    if found is None or found[2] < _MIN_AREA:
        return None
    x, y, _ = found
    area = float(np.count_nonzero(weight > 0.5 * weight.max()))
    if small is image:  # no full-resolution image: scale the centroid up
        return BallObservation(float(x), float(y), area, (x + 0.5) * DOWNSCALE - 0.5,
                               (y + 0.5) * DOWNSCALE - 0.5)
    # full resolution: only the window around the blob
    ys, xs = np.nonzero(weight)
    x0 = max(0, (xs.min() - 1) * DOWNSCALE)
    x1 = min(w, (xs.max() + 2) * DOWNSCALE)
    y0 = max(0, (ys.min() - 1) * DOWNSCALE)
    y1 = min(h, (ys.max() + 2) * DOWNSCALE)
    full = _centroid(red_weight(np.ascontiguousarray(image[y0:y1, x0:x1])))
    xf, yf = (x0 + full[0], y0 + full[1]) if full else ((x + 0.5) * DOWNSCALE - 0.5,
                                                          (y + 0.5) * DOWNSCALE - 0.5)
    return BallObservation(float(x), float(y), area, float(xf), float(yf))


_OUTLINE_UPSAMPLE = 4  # the outline is traced on the redness upsampled 4x: sub-pixel points
_OUTLINE_TRIM_PX = 0.5  # outline points this far inside the fitted circle are an occluder's
_MIN_OUTLINE_POINTS = 12


def ball_outline_centre(image: np.ndarray, *, iterations: int = 10,
                        redness_80x60: np.ndarray | None = None) -> np.ndarray | None:
    """The centre of the circle that fits the red ball's outline, pixels of the 80 x 60 image.

    The outline (where the redness crosses half its peak) is fitted by a circle; points well
    inside that circle are where something in front of the ball (the arm, a finger, the image's
    edge) cuts it off, and the fit is repeated without them until it keeps the same points (at
    most ``iterations`` fits). On a whole ball it agrees with the centroid; on one half hidden in
    the hand it lands nearer the whole ball's centre (0.6 px at the median, the centroid 1.7).

    Args:
        image: uint8 RGB, 80 x 60 or a size :func:`find_ball` accepts.
        redness_80x60: :func:`redness` of ``image``, when the caller has it already.

    Returns:
        (x, y), or None when there is no ball or too little of its outline.
    """
    weight = redness(image) if redness_80x60 is None else redness_80x60
    peak = float(weight.max())
    if peak <= 0:
        return None
    up = _OUTLINE_UPSAMPLE
    h, w = weight.shape
    big = cv2.resize(weight, (w * up, h * up), interpolation=cv2.INTER_LINEAR)
    contours, _ = cv2.findContours((big >= 0.5 * peak).astype(np.uint8), cv2.RETR_EXTERNAL,
                                   cv2.CHAIN_APPROX_NONE)
    if not contours:
        return None
    points = max(contours, key=cv2.contourArea)[:, 0, :].astype(np.float64)
    from nico_life.kernels.circle import trimmed_circle  # compiled; the CLI's quick paths skip it

    centre = trimmed_circle(points, trim=_OUTLINE_TRIM_PX * up, min_points=_MIN_OUTLINE_POINTS,
                            iterations=iterations)
    if centre is None:
        return None
    cx, cy = centre
    # contour points are pixel centres of the upsampled image: back to the 80 x 60 grid
    return np.array([(cx + 0.5) / up - 0.5, (cy + 0.5) / up - 0.5])


def pinhole_project(point_cam: np.ndarray, *, width: int, height: int, fovy_deg: float):
    """Project a point given in camera coordinates (x right, y up, z backward, as MuJoCo's
    cameras) to pixel coordinates of a width x height image; None when it is behind the camera."""
    x, y, z = np.asarray(point_cam, np.float64)
    if z >= 0:
        return None
    f = (height / 2) / np.tan(np.deg2rad(fovy_deg) / 2)
    return np.array([(width - 1) / 2 + f * x / -z, (height - 1) / 2 - f * y / -z])
