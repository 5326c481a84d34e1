"""The reach: look for the ball, centre it, estimate where it is, send the hand there.

What the eye-hand skill knows (its estimate from a view), the gaze (centring) and the arm (the
joints for a hand position) together; the arm starts from its rest pose. A reach's record
(:class:`Reach`):

| field | unit | what |
|---|---|---|
| ``error_cm`` | cm | the hand's distance from the ball after the reach |
| ``gaze_error_px`` | px of the 80 x 60 image | how far from the centre the ball was after gazing (NaN: not seen) |
| ``look`` | | what the reach saw and did, or None when the eye did not find and centre the ball |
| ``one_shot_error_cm`` | cm | the hand's distance from the ball after the first sub-movement (equals ``error_cm`` without a corrective one) |

and its look (:class:`ReachLook`):

| field | unit | what |
|---|---|---|
| ``view`` | | the :class:`~nico_life.skills.eye_hand.View` the estimate came from |
| ``complete`` | | whether the view is the skill's whole view (False: a two-eyed skill whose left eye missed the ball reached from the right eye's head angles) |
| ``estimate_cm`` | cm, torso frame | where the estimate put the ball |
| ``before_deg``, ``command_deg``, ``reached_deg`` | degrees, the arm's joints | the arm before, as commanded, as reached |
| ``hand_cm`` | cm, torso frame | where the hand ended |

With :attr:`ReachController.corrective` a reach makes a second, corrective sub-movement from the
seen error (:meth:`~nico_life.skills.arm.ArmSkill.correct`); the look records where it ended.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nico_life.skills.arm import REST_POSE, arm_angles
from nico_life.skills.base import World
from nico_life.skills.eye_hand import EyeHandSkill, View
from nico_life.skills.tools.perception import CENTRE_PX
from nico_life.skills.tools.trial import succeeded

__all__ = ["Reach", "ReachController", "ReachLook"]


@dataclass(frozen=True)
class ReachLook:
    """What a reach that saw the ball saw and did (fields in the module's table)."""

    view: View
    complete: bool
    estimate_cm: np.ndarray
    before_deg: np.ndarray
    command_deg: np.ndarray
    reached_deg: np.ndarray
    hand_cm: np.ndarray


@dataclass(frozen=True)
class Reach:
    """One reach attempt (fields in the module's table)."""

    error_cm: float
    gaze_error_px: float
    look: ReachLook | None = None
    one_shot_error_cm: float | None = None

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

    def reach(self, world: World) -> Reach:
        """Look for the ball, centre it, reach for it (the arm starts from its rest pose)."""
        eh, body = self.eye_hand, world.body
        body.move_to(REST_POSE)
        ball = body.ball_position_cm()
        s = eh.gaze.centre(world)
        if s is None:
            return Reach(float(np.linalg.norm(body.hand_position_cm() - ball)), float("nan"))
        view = eh.view(world, s)  # None: a second eye did not see it; one eye's estimate then
        complete = view is not None
        view = view if complete else View(eh.looked_at(world, s))
        before = arm_angles(body)
        estimate = eh.estimate(view)
        command = eh.arm.command(estimate)
        reached = eh.arm.move(body, command)
        one_shot = float(np.linalg.norm(body.hand_position_cm() - ball))
        if self.corrective:
            reached = eh.arm.correct(body, estimate)
        hand = body.hand_position_cm()
        look = ReachLook(view, complete, estimate, before, command, reached, hand)
        return Reach(float(np.linalg.norm(hand - ball)), float(np.linalg.norm(s - CENTRE_PX)), look,
                     one_shot)
