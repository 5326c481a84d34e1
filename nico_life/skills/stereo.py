"""Binocular eye-hand coordination: depth from the disparity between NICO's two eyes.

From one eye's gaze a point's depth along the line of sight is ambiguous: on the table its height
settles it, in free space nothing does. Once the right eye has centred the ball, the skill looks
once with the left eye (7 cm to the left, parallel): the ball appears right of the left image's
centre by the disparity f * baseline / depth (f ~ 69 px at 80 x 60: ~12 px at 40 cm, ~0.3 cm
of depth per 0.1 px there).

Experience rows (:data:`StereoEyeHandSkill.layout`), those of the monocular skill and one more:

| field | width | unit | what |
|---|---|---|---|
| ``hand_cm`` | 3 | cm, torso frame | the grasp point (the ball's centre) |
| ``arm_deg`` | 4 | degrees, the arm's joints | the arm pose that put it there |
| ``head_deg`` | 2 | degrees (head_z, head_y), absolute | the head pose that centres it |
| ``disparity_px`` | 1 | pixels of the 80 x 60 image | how far right of the right eye's centroid the left eye sees it |

Maps: ``eye_hand_head`` (head_deg, as the monocular skill's: the fallback when the left eye does
not see the ball) and ``eye_hand_stereo`` (head_deg and the disparity, weighted by
:data:`DISPARITY_WEIGHT_DEG`; the head map's parameters, and with ``maps-stereo`` an a_T of
:data:`MAPS_ACTIVITY`), linked to the arm's ``arm_sensory`` by ``eye_hand_stereo``.

Why this route: it is the paper's framework with one more sensory dimension, as a map of its own
rather than a wider ``eye_hand_head``: the Hebbian links, the arm and the readouts are unchanged,
the monocular map keeps its meaning (and a fallback), and a memory without the stereo map is
still a complete monocular one. The readout interpolates (as ``local``) over the remembered
samples in the stereo map's input space.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from nico_life.gwr import GWR
from nico_life.hebbian import Association
from nico_life.neuron_models import MAPPING_PARAMS, NeuronModels
from nico_life.skills.base import Link, World
from nico_life.skills.arm import STALE_WEIGHT
from nico_life.skills.eye_hand import EyeHandSkill, View
from nico_life.skills.tools import perception
from nico_life.skills.tools.readouts import Readout, StereoReadout
from nico_life.store.experience import ExperienceLayout
from nico_life.streams import Streams, as_streams

__all__ = ["DISPARITY_WEIGHT_DEG", "StereoEyeHandSkill"]

# One pixel of disparity counts as this many degrees of head angle in the stereo map's input.
# At 30-40 cm a degree across is 0.5-0.7 cm and a pixel of disparity 1.9-3.3 cm of depth, so 4
# would make space isotropic; twice that picks neighbours closer in depth, what one eye lacks
# (free space, 1000 babbling samples: 96.7 % / 0.84 cm against 95.7 % / 0.93 cm with 4).
DISPARITY_WEIGHT_DEG = 8.0
SUPERSEDE_CM = 0.5  # a newer look at a grasp point within this distance replaces an older one
# The stereo map's a_T when its neurons carry models (maps-stereo; the others keep the head map's
# 0.5, so their memories resume as they were). scenarios/free_stereo.yaml without the lock,
# maps-stereo, seed 7, steps 100-500: a_T 0.5 grows 2313 -> 6000 neurons (the cap by ~450),
# probes 95-98 %, within 1 cm 47-63 %; 0.2: 1667 -> 4362, 95-98 %, 53-65 %; 0.1: 1354 -> 3344,
# 97-100 %, 54-68 %; 0.05: 1116 -> 2685 (slowing), 99-100 %, 63-72 %.
MAPS_ACTIVITY = 0.05


class StereoEyeHandSkill(EyeHandSkill):
    """The eye-hand skill with two eyes; arguments as :class:`EyeHandSkill`'s (its readout a
    two-eyed one)."""

    layout = ExperienceLayout(hand_cm=3, arm_deg=4, head_deg=2, disparity_px=1)
    # in free space one line of sight holds many places: a look supersedes one at the same place
    supersede = ("hand_cm", SUPERSEDE_CM)

    def __init__(self, arm, gaze, *, rng: "Streams | np.random.Generator", epochs: int = 40,
                 readout: Readout = StereoReadout(), experience_capacity: int = 50_000):
        super().__init__(arm, gaze, rng=rng, epochs=epochs, readout=readout,
                         experience_capacity=experience_capacity)
        params = replace(self.head.params, activity_threshold=MAPS_ACTIVITY) \
            if readout.uses_models else self.head.params
        self.stereo = GWR(3, params, rng=as_streams(rng)("map:eye_hand_stereo"))
        self.stereo_assoc = Association(self.stereo, arm.sensory)
        self.stereo_model = NeuronModels(self.stereo, 3, MAPPING_PARAMS)
        self._bind(readout)

    def _bind(self, readout: Readout) -> None:
        super()._bind(readout)
        if "stereo_assoc" in vars(self):  # the monocular skill binds before the stereo map exists
            self._stereo_estimate = readout.stereo_mapping(
                self.stereo_assoc, k=12, models=self.stereo_model, samples=self._stereo_samples,
                weighted=self._stereo_weighted, disparity_weight=DISPARITY_WEIGHT_DEG)

    def maps(self) -> dict[str, GWR]:
        return {**super().maps(), "eye_hand_stereo": self.stereo}

    def models(self) -> dict[str, NeuronModels]:
        return {**super().models(), "eye_hand_stereo": self.stereo_model}

    def links(self) -> tuple[Link, ...]:
        return (*super().links(),
                Link("eye_hand_stereo", self.stereo_assoc, "eye_hand_stereo", "arm_sensory"))

    @staticmethod
    def stereo_input(head_deg, disparity) -> np.ndarray:
        """The stereo map's input: (head_z, head_y, weighted disparity), (N, 3)."""
        head = np.asarray(head_deg, np.float64).reshape(-1, 2)
        d = np.asarray(disparity, np.float64).reshape(-1, 1)
        return np.hstack([head, DISPARITY_WEIGHT_DEG * d])

    def _stereo_samples(self) -> tuple[np.ndarray, np.ndarray]:
        head, d, hand = self.remembered("head_deg", "disparity_px", "hand_cm")
        return self.stereo_input(head, d), hand

    def _stereo_weighted(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        head, d, hand, w = self.remembered_weighted("head_deg", "disparity_px", "hand_cm",
                                                    stale=STALE_WEIGHT)
        return self.stereo_input(head, d), hand, w

    def view(self, world: World, s: np.ndarray) -> View | None:
        """The right eye's head angles and the disparity: the left eye looks once, with the head
        where the right eye centred the ball, and the disparity is that of the ball's outline in
        the two images (the centroids of a ball half hidden in the hand differ by ~0.5 px more
        than a whole ball's: ~1.5 cm of depth at 40 cm). None when the left eye does not see it."""
        eye = world.eye
        if eye.look(eye="left") is None:
            return None
        right, left = eye.outline(eye="right"), eye.outline(eye="left")
        if right is None or left is None:
            return None
        return View(self.looked_at(world, right), np.array([perception.disparity_px(right, left)]))

    def estimate(self, view: View) -> np.ndarray:
        """Where the hand should go (cm) for a ball seen as ``view``: from its head angles and
        disparity; without a disparity, the monocular estimate."""
        if view.disparity_px is None:
            return super().estimate(view)
        return self._stereo_estimate(self.stereo_input(view.head_deg, view.disparity_px))[0]

    def learn(self, rows: np.ndarray, *, epochs: int | None = None) -> None:
        """As the monocular skill's, and the stereo map and its links on the same rows."""
        started = self.starts(rows)  # before the monocular maps learn
        super().learn(rows, epochs=epochs)
        if len(rows) and started:
            f = self.fields(rows)
            x = self.stereo_input(f["head_deg"], f["disparity_px"])
            self.stereo.fit(x, epochs)
            self.teach_links(self.stereo_assoc, x, f["hand_cm"])
            self.teach_models(self.stereo_model, x, f["hand_cm"])

    def replay(self, rows: np.ndarray, *, epochs: int) -> None:
        super().replay(rows, epochs=epochs)
        if not self.starts(rows):
            return
        f = self.fields(rows)
        self.stereo.fit(self.stereo_input(f["head_deg"], f["disparity_px"]), epochs)
