"""Gaze control: from where the ball is in the image to the head change that centres it.

Babbling (paper IV-C1): the ball starts at the image centre, the head makes a random change dM,
the eye sees the ball at S; the sample is (S, -dM), the command that would bring the ball back to
the centre. Each babbled motion is observed at several points along the way (real intermediate
observations, each with its own partial change), which is how 1000 motions give about 6400
samples: better than synthetic points, because parallax (the eye sits in front of the head's axes)
makes the true mapping depend on more than a straight line between two observations.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Callable

import numpy as np

from nico_life.body import HEAD, NicoBody
from nico_life.gwr import GWR, GWRParams
from nico_life.hebbian import Association
from nico_life.skills.perception import CENTRE_PX, Eye
from nico_life.skills.readout import Blend, check_method
from nico_life.skills.workspace import joint_bounds

__all__ = ["GazeSkill", "SENSORY_PARAMS", "MOTOR_PARAMS", "GAZE_SAMPLES", "SEARCH_POSES"]

SENSORY_PARAMS = GWRParams(0.5, 0.7)
MOTOR_PARAMS = GWRParams(0.9, 0.3)
GAZE_SAMPLES = 6410  # the paper's augmented data set size for 1000 babbling motions
MAX_CHANGE_DEG = np.array([28.0, 21.0])  # within the half field of view (30 x 23.5 degrees)
BALL_DEPTH_CM = (25.0, 55.0)
# where the head looks when the ball is out of view: the centre first, then further out
SEARCH_POSES = [(0, 0), (-30, 10), (30, 10), (-30, -15), (30, -15), (0, 20), (-55, 15), (55, 15),
                (-55, -20), (55, -20), (0, -30)]

Tick = Callable[[int], None] | None


def _spread(total: int, parts: int) -> np.ndarray:
    per = np.full(parts, total // parts)
    per[: total - per.sum()] += 1
    return per


class GazeSkill:
    """Two GWR maps (ball centroid in pixels; head change in degrees) and their Hebbian links.

    Args:
        rng: the generator every map draws from.
        epochs: GWR epochs per :meth:`learn`.
        method: readout, ``paper`` or ``local`` (see :mod:`nico_life.skills.readout`).
    """

    def __init__(self, *, rng: np.random.Generator, epochs: int = 40, method: str = "paper"):
        self.sensory = GWR(2, replace(SENSORY_PARAMS, epochs=epochs), rng=rng)
        self.motor = GWR(2, replace(MOTOR_PARAMS, epochs=epochs), rng=rng)
        self.assoc = Association(self.sensory, self.motor)
        self.method = check_method(method)
        self.rebind()

    def rebind(self) -> None:
        """Point the readout at the current association (after maps were restored)."""
        self._blend = Blend(self.assoc)

    # ------------------------------------------------------------------------------- babbling
    @staticmethod
    def collect(body: NicoBody, eye: Eye, rng: np.random.Generator, iterations: int, *,
                samples: int | None = None, tick: Tick = None) -> tuple[np.ndarray, np.ndarray]:
        """Babble the head ``iterations`` times; return (S pixels (N, 2), -dM degrees (N, 2)).

        Args:
            samples: total observations over all motions (default: 6.41 per motion, as the
                paper's 6410 for 1000).
        """
        samples = round(GAZE_SAMPLES * iterations / 1000) if samples is None else samples
        lo, hi = joint_bounds(HEAD)
        S, M = [], []
        for k in _spread(samples, iterations):
            reached = body.move_to(dict(zip(HEAD, rng.uniform(lo, hi))))
            start = np.array([reached[j] for j in HEAD])
            pos, R = body.camera_pose()
            body.place_ball(pos + R @ np.array([0.0, 0.0, -rng.uniform(*BALL_DEPTH_CM)]))
            goal = np.clip(start + rng.uniform(-MAX_CHANGE_DEG, MAX_CHANGE_DEG), lo, hi)
            for t in np.arange(1, k + 1) / k:
                reached = body.move_to(dict(zip(HEAD, start + t * (goal - start))))
                s = eye.look()
                if s is not None:
                    S.append(s)
                    M.append(start - np.array([reached[j] for j in HEAD]))
            if tick:
                tick(1)
        return np.array(S).reshape(-1, 2), np.array(M).reshape(-1, 2)

    def learn(self, S: np.ndarray, M: np.ndarray, *, epochs: int | None = None) -> None:
        """Train both maps on the samples (continuing them), then link the pairs."""
        if len(S):
            self.sensory.fit(S, epochs)
            self.motor.fit(M, epochs)
            self.assoc.learn(S, M)

    # -------------------------------------------------------------------------------- control
    def command(self, s: np.ndarray) -> np.ndarray:
        """The head change (degrees, head_z and head_y) that centres a ball seen at ``s``."""
        if self.method == "local":
            return self._blend(s)[0]
        return self.assoc.predict(np.asarray(s, np.float64)[None])[0]

    def centre(self, body: NicoBody, eye: Eye, *, max_saccades: int = 6, tol_px: float = 0.75,
               search: bool = True) -> np.ndarray | None:
        """Saccade until the ball is centred; search the scene when it is out of view.

        Returns:
            The ball's final centroid, or None when it could not be found or centred.
        """
        s = eye.look()
        if s is None and search:
            for pose in SEARCH_POSES:
                body.move_to(dict(zip(HEAD, pose)))
                s = eye.look()
                if s is not None:
                    break
        if s is None:
            return None
        for _ in range(max_saccades):
            if np.linalg.norm(s - CENTRE_PX) <= tol_px:
                return s
            body.change_angles(dict(zip(HEAD, self.command(s))))
            s = eye.look()
            if s is None:
                return None
        return s if np.linalg.norm(s - CENTRE_PX) <= 3 * tol_px else None
