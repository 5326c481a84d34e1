"""Gaze control: from where the ball is in the image to the head change that centres it.

Babbling (paper IV-C1): the ball starts at the image centre, the head makes a random change dM,
the eye sees the ball at S; the sample is (S, -dM), the command that would bring the ball back to
the centre. Each babbled motion is observed at several points along the way (real intermediate
observations, each with its own partial change), which is how 1000 motions give about 6400
samples: better than synthetic points, because parallax (the eye sits in front of the head's axes)
makes the true mapping depend on more than a straight line between two observations.

Experience rows (:data:`GazeSkill.layout`):

| field | width | unit | what |
|---|---|---|---|
| ``ball_px`` | 2 | pixels of the 80 x 60 image | the ball's centroid (x right, y down) |
| ``head_change_deg`` | 2 | degrees (head_z, head_y) | the head change that centres it |

Maps: ``gaze_sensory`` (ball_px; a_T 0.5, h_T 0.7) and ``gaze_motor`` (head_change_deg; a_T 0.9,
h_T 0.3), linked by the association ``gaze``.
"""

from __future__ import annotations

from contextlib import contextmanager
from typing import Iterator

import numpy as np

from nico_life.body import HEAD
from nico_life.gwr import GWRParams
from nico_life.neuron_models import MAPPING_PARAMS
from nico_life.skills.base import Collected, MapPairSkill, Tick, World
from nico_life.skills.catalog import GAZE
from nico_life.skills.tools.perception import CENTRE_PX
from nico_life.skills.tools.readouts import Readout
from nico_life.skills.tools.workspace import joint_bounds
from nico_life.store.experience import ExperienceLayout

__all__ = ["GazeSkill", "SENSORY_PARAMS", "MOTOR_PARAMS", "GAZE_SAMPLES", "SEARCH_POSES",
           "spread", "swing"]

SENSORY_PARAMS = GWRParams(0.5, 0.7)
MOTOR_PARAMS = GWRParams(0.9, 0.3)
GAZE_SAMPLES = 6410  # the paper's augmented data set size for 1000 babbling motions
MAX_CHANGE_DEG = np.array([28.0, 21.0])  # within the half field of view (30 x 23.5 degrees)
BALL_DEPTH_CM = (25.0, 55.0)
CENTRED_PX = 0.75  # how near the image centre a centring stops (see :meth:`GazeSkill.centre`)
# where the head looks when the ball is out of view: the centre first, then further out
SEARCH_POSES = [(0, 0), (-30, 10), (30, 10), (-30, -15), (30, -15), (0, 20), (-55, 15), (55, 15),
                (-55, -20), (55, -20), (0, -30)]


def spread(total: int, parts: int) -> np.ndarray:
    """``total`` split into ``parts`` near-equal whole numbers (samples per babbled motion)."""
    per = np.full(parts, total // parts)
    per[: total - per.sum()] += 1
    return per


def swing(world: World, start: np.ndarray, goal: np.ndarray, stops: int, S: list,
          M: list) -> np.ndarray | None:
    """Turn the head from ``start`` to ``goal`` (degrees) in one motion of ``stops`` stops, the
    ball shown at the image's centre at ``start``; each stop that sees it adds a row to ``S``
    (where it is seen) and ``M`` (the change back to ``start``, which centres it). Returns where
    the last stop saw the ball (None: not seen)."""
    body, eye, seen = world.body, world.eye, None
    for i, t in enumerate(np.arange(1, stops + 1) / stops):
        reached = body.move_to(dict(zip(HEAD, start + t * (goal - start))), along=i > 0)
        seen = eye.look()
        if seen is not None:
            S.append(seen)
            M.append(start - np.array([reached[j] for j in HEAD]))
    return seen


class GazeSkill(MapPairSkill):
    """Two GWR maps (ball centroid in pixels; head change in degrees) and their Hebbian links;
    arguments as :class:`~nico_life.skills.base.MapPairSkill`'s."""

    name = GAZE.name
    layout = ExperienceLayout(ball_px=2, head_change_deg=2)
    sensory_field, motor_field = "ball_px", "head_change_deg"
    sensory_params, motor_params = SENSORY_PARAMS, MOTOR_PARAMS
    model_params = MAPPING_PARAMS  # each sensory neuron: the head change for pixels near it
    _saccade_rows: list | None = None  # open: :meth:`learning_from_saccades`
    centred_px = CENTRED_PX  # how near the image centre a centring stops
    # no surprise test: the gaze reads its maps and links, not remembered rows (a turnover would
    # change only what it replays), and its errors vary with the ball's offset by tens of times

    def _bind(self, readout: Readout) -> None:
        self._command = readout.gaze_mapping(
            self.assoc, models=self.model,
            samples=lambda: self.remembered("ball_px", "head_change_deg"))

    # ------------------------------------------------------------------------------- babbling
    def collect(self, world: World, iterations: int, *, samples: int | None = None,
                tick: Tick = None) -> Collected:
        """Babble the head ``iterations`` times; rows (ball_px, head_change_deg).

        Args:
            samples: total observations over all motions (default: 6.41 per motion, as the
                paper's 6410 for 1000).
        """
        if iterations <= 0:
            return Collected(self.layout.empty())
        body, rng = world.body, world.rng
        samples = round(GAZE_SAMPLES * iterations / 1000) if samples is None else samples
        lo, hi = joint_bounds(HEAD)
        S, M = [], []
        for k in spread(samples, iterations):
            reached = body.move_to(dict(zip(HEAD, rng.uniform(lo, hi))))
            start = np.array([reached[j] for j in HEAD])
            world.show_ball(rng.uniform(*BALL_DEPTH_CM))
            goal = np.clip(start + rng.uniform(-MAX_CHANGE_DEG, MAX_CHANGE_DEG), lo, hi)
            swing(world, start, goal, k, S, M)
            if tick:
                tick(1)
        return Collected(self.layout.join(ball_px=S, head_change_deg=M))

    # -------------------------------------------------------------------------------- control
    def command(self, s: np.ndarray) -> np.ndarray:
        """The head change (degrees, head_z and head_y) that centres a ball seen at ``s``."""
        return self._command(np.asarray(s, np.float64)[None])[0]

    def centre(self, world: World, *, max_saccades: int = 6, tol_px: float | None = None,
               search: bool = True) -> np.ndarray | None:
        """Saccade until the ball is centred; search the scene when it is out of view.

        Returns:
            The ball's final centroid, or None when it could not be found or centred (a skill
            that knows nothing yet centres nothing).
        """
        if self.knows_nothing:
            return None
        tol_px = self.centred_px if tol_px is None else tol_px
        body, eye = world.body, world.eye
        s = eye.look()
        if s is None and search:
            for pose in SEARCH_POSES:
                body.move_to(dict(zip(HEAD, pose)))
                s = eye.look()
                if s is not None:
                    break
        if s is None:
            return None
        looks = []  # (where the ball was seen, the head's angles then) before each saccade
        for _ in range(max_saccades):
            if np.linalg.norm(s - CENTRE_PX) <= tol_px:
                if self._saccade_rows is not None and looks:
                    # what is left of the offset, as the mapping's change from the centre's:
                    # its answer at the centre is its own bias, which rows that kept it would
                    # teach it again (under reality nico, seed 23 from nothing with goals by
                    # interest: 0 % of the probe for 40 steps with the bias kept, 94 % at step
                    # 40 without)
                    rest = self.command(s) - self.command(CENTRE_PX)
                    self._keep_saccades(looks, body.angles_of(HEAD) + rest)
                return s
            looks.append((s, body.angles_of(HEAD)))
            body.change_angles(dict(zip(HEAD, self.command(s))))
            s = eye.look()
            if s is None:
                return None
        return s if np.linalg.norm(s - CENTRE_PX) <= 3 * tol_px else None

    @contextmanager
    def centring_within(self, px: float) -> Iterator[None]:
        """While open, a centring stops within ``px`` of the image centre (a look whose head
        angles the readout refines by the gaze's change for what is left: one saccade less)."""
        before, self.centred_px = self.centred_px, float(px)
        try:
            yield
        finally:
            self.centred_px = before

    @contextmanager
    def learning_from_saccades(self) -> Iterator[list[np.ndarray]]:
        """While open, every centring that ends centred keeps its looks as rows, yielded: a look
        at ``s`` with the head at ``h`` and the head at ``h_end`` once the ball is centred is a
        sample (s, h_end - h) of the change that centres it (the ball did not move); ``h_end``
        has the change for what is left of the offset added (a fraction of a degree: the mapping's
        change from its answer at the centre)."""
        self._saccade_rows = rows = []
        try:
            yield rows
        finally:
            self._saccade_rows = None

    def _keep_saccades(self, looks: list, centred_deg: np.ndarray) -> None:
        self._saccade_rows.extend(self.layout.join(ball_px=s[None], head_change_deg=(
            centred_deg - h)[None]) for s, h in looks)
