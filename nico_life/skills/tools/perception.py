"""NICO's eyes as the skills use them: the ball's centroid in an 80 x 60 image, or None.

Every skill looks with the right eye; the binocular eye-hand readout also looks with the left
one, once the right eye has centred the ball, for the disparity between them (see
:func:`disparity_px`).
"""

from __future__ import annotations

import numpy as np

from nico_life.body import NicoBody
from nico_life.vision import SMALL_HEIGHT, SMALL_WIDTH, ball_outline_centre, find_ball, redness

__all__ = ["CENTRE_PX", "Eye", "disparity_px"]

# the image centre in pixel coordinates (centre of the top-left pixel at 0, 0)
CENTRE_PX = np.array([(SMALL_WIDTH - 1) / 2.0, (SMALL_HEIGHT - 1) / 2.0])


def disparity_px(right: np.ndarray, left: np.ndarray) -> float:
    """The ball's horizontal disparity: how far right of where the right eye sees it the left
    eye sees it, pixels of the 80 x 60 image. The eyes look parallel, so it is f * baseline /
    depth (about 12 px at 40 cm) and shrinks with the depth."""
    return float(left[0] - right[0])


class Eye:
    """Looks for the ball with either eye.

    Args:
        body: the simulated NICO.
        rng: draws the sensor noise (only when ``noise_px`` > 0).
        fast: render at 80 x 60 directly (multisampled: as precise as downscaling, 5x cheaper);
            False renders 640 x 480 and downscales by 8 as the paper does.
        noise_px: standard deviation of Gaussian noise added to each centroid, pixels.
    """

    def __init__(self, body: NicoBody, *, rng: np.random.Generator, fast: bool = True,
                 noise_px: float = 0.0):
        self.body = body
        self.rng = rng
        self.fast = fast
        self.noise_px = float(noise_px)
        self.frames = 0  # images rendered, both eyes
        self._last: dict[str, np.ndarray] = {}  # each eye's last image
        self._area: dict[str, float] = {}  # the ball's area in it, pixels of 80 x 60 (0: none)
        self._redness: dict[str, np.ndarray] = {}  # its redness at 80 x 60 (the outline's too)

    def look(self, *, eye: str = "right") -> np.ndarray | None:
        """The ball's centroid (x, y) at 80 x 60 in ``eye``'s image, or None when it is not in
        view."""
        image = (self.body.render_eye(width=SMALL_WIDTH, height=SMALL_HEIGHT, eye=eye) if self.fast
                 else self.body.render_eye(eye=eye))
        self.frames += 1
        self._last[eye] = image
        self._redness[eye] = seen = redness(image)
        obs = find_ball(image, redness_80x60=seen)
        self._area[eye] = 0.0 if obs is None else obs.area
        return None if obs is None else self._noisy(obs.xy)

    def last_image(self, *, eye: str = "right") -> np.ndarray | None:
        """The image ``eye`` last looked with (uint8 RGB, as rendered), or None before its first
        look; for looking at what the skills saw (a live recording), renders nothing."""
        return self._last.get(eye)

    def area_px(self, *, eye: str = "right") -> float:
        """How much of ``eye``'s last image the ball covers, pixels of the 80 x 60 image (its
        pixels above half the peak redness; 0: not in view)."""
        if eye not in self._area:
            raise RuntimeError(f"Eye.area_px: the {eye} eye has not looked yet; call look(eye="
                               f"{eye!r}) first")
        return self._area[eye]

    def outline(self, *, eye: str = "right") -> np.ndarray | None:
        """The centre of the ball's outline (see :func:`~nico_life.vision.ball_outline_centre`)
        in ``eye``'s last image, rendering none: call it after :meth:`look` with that eye, before
        the head or the ball moves. None when that image shows too little of the ball."""
        if eye not in self._last:
            raise RuntimeError(f"Eye.outline: the {eye} eye has not looked yet; call look(eye="
                               f"{eye!r}) first")
        centre = ball_outline_centre(self._last[eye], redness_80x60=self._redness[eye])
        return None if centre is None else self._noisy(centre)

    def _noisy(self, s: np.ndarray) -> np.ndarray:
        if self.noise_px > 0:
            s = s + self.rng.normal(0.0, self.noise_px, 2)
        return s
