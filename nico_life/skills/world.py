"""The world skills act in: what they may sense and do there, asked of one object.

A skill never tests a setting. It asks its :class:`World` what it may know (where the hand that
holds the ball is, where a reach ended, whether it touched) and has the world do the acts that
are the world's (showing the ball to the eyes). The paper's world answers from the simulator,
as the paper's did; NICO's world from the senses (:mod:`nico_life.senses`), never the truth.
Where the two need two paths of a skill, the skill keeps one for each, named for its world, and
asks :attr:`World.reports_hand` which to take (:mod:`nico_life.skills.practice`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from nico_life.body import RIGHT_ARM, schema
from nico_life.senses import SCHEMA, SIMULATOR
from nico_life.skills.tools.sight import seen_ball_cm

if TYPE_CHECKING:  # the simulator is imported by whoever builds a world, not by this module
    from nico_life.body.nico_body import NicoBody
    from nico_life.senses import Senses
    from nico_life.skills.tools.perception import Eye
    from nico_life.skills.tools.workspace import PosePool

__all__ = ["World"]


@dataclass(frozen=True)
class World:
    """What skills act in and sense with.

    Attributes:
        body: the NICO the skills move and sense with: the simulated body itself under
            ``sensing: simulator``, its :class:`~nico_life.senses.Senses` (no truth in it)
            otherwise.
        eye: its eyes (rendering through ``body``).
        rng: the generator every random choice of babbling draws from.
        workspace: where eye-hand babbling puts the hand (``table`` or ``free``).
        poses: the arm poses babbling draws (default: a pool of the workspace's, seeded from
            ``rng``); part of the state a run checkpoints.
        sensing: what the learner knows of where its hand is (:data:`~nico_life.senses.SENSINGS`).
    """

    body: "NicoBody | Senses"
    eye: "Eye"
    rng: np.random.Generator
    workspace: str = "table"
    poses: "PosePool | None" = None
    sensing: str = SIMULATOR

    @classmethod
    def build(cls, body: "NicoBody", eye: "Eye", streams, workspace: str, *,
              sensing: str = SIMULATOR, robot=None) -> "World":
        """The world of ``body`` and ``eye``: babbling draws from ``streams``' ``babbling``, its
        poses from ``poses:babble``. With a ``sensing`` other than ``simulator`` the skills get
        the body's :class:`~nico_life.senses.Senses`, and an eye like ``eye`` that renders
        through it; with a ``robot`` (a physical NICO), that robot and ``eye`` as they are.

        Raises:
            ValueError: no such sensing, or a physical NICO asked for the simulator's hand.
        """
        from nico_life.senses import Senses, check_sensing
        from nico_life.skills.tools.perception import Eye
        from nico_life.skills.tools.workspace import PosePool

        check_sensing(sensing)
        if robot is not None:
            if sensing == SIMULATOR:
                raise ValueError("a physical NICO has no simulator to report where its hand is; "
                                 "use sensing: senses (or schema)")
            learner = robot
        elif sensing == SIMULATOR:
            learner = body
        else:
            learner = Senses(body)
            if not isinstance(eye.body, Senses):
                eye = Eye(learner, rng=eye.rng, fast=eye.fast, noise_px=eye.noise_px)
        return cls(learner, eye, streams("babbling"), workspace,
                   PosePool(streams("poses:babble"), workspace), sensing)

    def __post_init__(self):
        if self.poses is None:
            from nico_life.skills.tools.workspace import PosePool

            object.__setattr__(self, "poses", PosePool(self.rng, self.workspace))

    @property
    def reports_hand(self) -> bool:
        """Whether the physics reports the hand to the learner (the paper's world); otherwise
        it knows only what NICO senses, and its schema."""
        return self.sensing == SIMULATOR

    def holding_hand_cm(self, *, eyes: int, fresh: bool = True) -> np.ndarray | None:
        """Where the hand that holds the ball is: the physics' grasp point; the eyes' sighting
        of the ball (two eyes; one cannot place a held ball: :func:`~nico_life.skills.tools.
        sight.seen_ball_cm`, ``fresh``: a look now); or the schema's forward kinematics of the
        arm's readings. None: not seen well enough."""
        if self.reports_hand:
            return self.body.hand_position_cm()
        if self.sensing == SCHEMA:
            return schema.hand_cm(self.body.angles_of(RIGHT_ARM))
        return seen_ball_cm(self, eyes=eyes, fresh=fresh)

    def resting_ball_cm(self, *, eyes: int, released_deg: np.ndarray,
                        fresh: bool = False) -> np.ndarray | None:
        """Where a ball the hand has just let go lies, as the eyes see it (their last images,
        after centring it; ``fresh``: a look now): two eyes triangulate it, one eye's line of
        sight meets the table's plane (on a table only); under ``schema``, the forward
        kinematics of the joints that let it go. The paper's world never asks: its hand is
        reported."""
        if self.reports_hand:
            raise ValueError(f"resting_ball_cm: sensing {SIMULATOR!r} knows the hand itself")
        if self.sensing == SCHEMA:
            return schema.hand_cm(released_deg)
        return seen_ball_cm(self, eyes=eyes, fresh=fresh, on_table=self.workspace == "table",
                            whole=True)

    def reach_ended(self, reached_deg: np.ndarray) -> tuple[np.ndarray | None, bool | None]:
        """(where the hand ended, whether it touched the ball) after a reach, as the learner
        knows them: the physics' hand and no touch (the paper's success is the distance), or
        touch and the schema's hand of the readings (``schema``; ``senses``: None, an empty
        hand is not located)."""
        if self.reports_hand:
            return self.body.hand_position_cm(), None
        hand = schema.hand_cm(reached_deg) if self.sensing == SCHEMA else None
        return hand, self.body.touching_ball()

    def babbled_hands_cm(self, joints_deg: np.ndarray, reported: list) -> np.ndarray:
        """The hands of an arm's first babbling: those the physics reported at each stop, or
        (no truth) the body schema's of the readings, which seed the maps."""
        return np.reshape(reported, (-1, 3)) if self.reports_hand else \
            schema.hand_cm(np.reshape(joints_deg, (-1, 4)))

    def known_locks(self, stuck: dict[str, float]) -> dict[str, float]:
        """{joint: degrees} of the arm's joints known locked: the simulator's, or ``stuck``
        (those proprioception finds stuck)."""
        return self.body.locked() if self.reports_hand else stuck

    def show_ball(self, depth_cm: float) -> None:
        """The ball ``depth_cm`` before the right eye, at the image's centre: the world places
        it there (the paper's), or the experimenter holds it up (NICO's)."""
        if self.reports_hand:
            self.body.place_ball(self.body.before_eye_cm(depth_cm))
        else:
            self.body.show_ball(depth_cm)
