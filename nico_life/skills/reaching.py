"""The reach: look for the ball, centre it, estimate where it is, send the hand there.

What the eye-hand skill knows (its estimate from a view), the gaze (centring) and the arm (the
joints for a hand position) together; the arm starts from its rest pose. The controller acts on
what the learner senses (:meth:`ReachController.attempt`); the scorer
(:func:`~nico_life.skills.tools.trial.score_reach`) measures the attempt against the truth. A
reach's record (:class:`Reach`, the scorer's):

| field | unit | what |
|---|---|---|
| ``error_cm`` | cm | the hand's distance from the ball after the reach |
| ``gaze_error_px`` | px of the 80 x 60 image | how far from the centre the ball was after gazing (NaN: not seen) |
| ``look`` | | what the reach saw and did, or None when the eye did not find and centre the ball |
| ``one_shot_error_cm`` | cm | the hand's distance from the ball after the first sub-movement (equals ``error_cm`` without a corrective one) |
| ``hand_cm`` | cm, torso frame | where the hand truly ended (None: not measured) |

and its look (:class:`ReachLook`, what the learner knows of it):

| field | unit | what |
|---|---|---|
| ``view`` | | the :class:`~nico_life.skills.eye_hand.View` the estimate came from |
| ``complete`` | | whether the view is the skill's whole view (False: a two-eyed skill whose left eye missed the ball reached from the right eye's head angles) |
| ``estimate_cm`` | cm, torso frame | where the estimate put the ball |
| ``before_deg``, ``command_deg``, ``reached_deg`` | degrees, the arm's joints | the arm before, as commanded, as reached |
| ``hand_cm`` | cm, torso frame | where the learner knows the hand ended: the simulator's hand, the schema's (``sensing: schema``), or None (``senses``: the empty hand is not located) |
| ``touched`` | | the hand felt the ball (None under ``sensing: simulator``, which decides by distance) |

With :attr:`ReachController.corrective` a reach makes a second, corrective sub-movement from the
seen error (:meth:`~nico_life.skills.arm.ArmSkill.correct`; ``sensing: simulator`` only); the look
records where it ended.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from nico_life.skills.arm import REST_POSE, arm_angles
from nico_life.skills.base import World
from nico_life.skills.eye_hand import EyeHandSkill, View
from nico_life.skills.tools.trial import score_reach, succeeded

__all__ = ["Attempt", "Reach", "ReachController", "ReachLook"]


@dataclass(frozen=True)
class ReachLook:
    """What a reach that saw the ball saw and did (fields in the module's table)."""

    view: View
    complete: bool
    estimate_cm: np.ndarray
    before_deg: np.ndarray
    command_deg: np.ndarray
    reached_deg: np.ndarray
    hand_cm: np.ndarray | None
    touched: bool | None = None


@dataclass(frozen=True)
class Attempt:
    """A reach as the learner made it: the ball's centroid after gazing (None: not found or not
    centred) and the look (None with it)."""

    seen_px: np.ndarray | None
    look: ReachLook | None


@dataclass(frozen=True)
class Reach:
    """One reach attempt, scored (fields in the module's table)."""

    error_cm: float
    gaze_error_px: float
    look: ReachLook | None = None
    one_shot_error_cm: float | None = None
    hand_cm: np.ndarray | None = None

    def __post_init__(self):
        if self.one_shot_error_cm is None:
            object.__setattr__(self, "one_shot_error_cm", self.error_cm)

    @property
    def seen(self) -> bool:
        return self.look is not None

    @property
    def success(self) -> bool:
        return bool(succeeded(self.error_cm))


class ReachController:
    """Reaches with the skills of one NICO.

    Args:
        eye_hand: the eye-hand skill (its gaze and arm skills centre and move).
        corrective: each reach makes a corrective sub-movement after the first (the paper's
            reach is one-shot).
    """

    def __init__(self, eye_hand: EyeHandSkill, *, corrective: bool = False):
        self.eye_hand = eye_hand
        self.corrective = corrective

    def reach(self, world: World, *, truth=None) -> Reach:
        """Look for the ball, centre it, reach for it (the arm starts from its rest pose), and
        score the attempt against ``truth`` (the simulated body; default: the world's body,
        which is it under ``sensing: simulator``)."""
        return score_reach(world, self, truth=truth)

    def attempt(self, world: World, *, after_first: Callable[[], None] | None = None) -> Attempt:
        """Look for the ball, centre it, reach for it, from what the learner senses.

        Args:
            after_first: called after the first sub-movement (the scorer measures it there).
        """
        eh, body = self.eye_hand, world.body
        body.move_to(REST_POSE)
        if any(skill.knows_nothing for skill in (eh.gaze, eh.arm, eh)):
            return Attempt(None, None)  # a start from nothing: no skill to reach with yet
        s = eh.gaze.centre(world)
        if s is None:
            return Attempt(None, None)
        view = eh.view(world, s)  # None: a second eye did not see it; one eye's estimate then
        complete = view is not None
        view = view if complete else View(eh.looked_at(world, s))
        before = arm_angles(body)
        estimate = eh.estimate(view)
        command = eh.arm.command(estimate)
        reached = eh.arm.move(body, command)
        if after_first is not None:
            after_first()
        if self.corrective:
            if not world.reports_hand:
                raise ValueError("a corrective sub-movement steps by the hand's seen error, which "
                                 "only sensing: simulator gives; set schedule.corrective: false "
                                 "or sensing: simulator")
            reached = eh.arm.correct(body, estimate)
        hand, touched = world.reach_ended(reached)
        return Attempt(s, ReachLook(view, complete, estimate, before, command, reached, hand,
                                    touched))
