"""The right eye as the skills use it: the ball's centroid in the 80 x 60 image, or None."""

from __future__ import annotations

import numpy as np

from nico_life.body import NicoBody
from nico_life.vision import SMALL_HEIGHT, SMALL_WIDTH, find_ball

__all__ = ["CENTRE_PX", "Eye"]

# the image centre in pixel coordinates (centre of the top-left pixel at 0, 0)
CENTRE_PX = np.array([(SMALL_WIDTH - 1) / 2.0, (SMALL_HEIGHT - 1) / 2.0])


class Eye:
    """Looks for the ball.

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
        self.frames = 0

    def look(self) -> np.ndarray | None:
        """The ball's centroid (x, y) at 80 x 60, or None when it is not in view."""
        image = (self.body.render_eye(width=SMALL_WIDTH, height=SMALL_HEIGHT) if self.fast
                 else self.body.render_eye())
        self.frames += 1
        obs = find_ball(image)
        if obs is None:
            return None
        s = obs.xy
        if self.noise_px > 0:
            s = s + self.rng.normal(0.0, self.noise_px, 2)
        return s
