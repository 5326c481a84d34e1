"""The eye-hand skill's lifelong practice: what it does between reaches, and after one.

Babbling with the ball in the hand teaches the line of sight to a partly hidden ball (the fingers
hide part of it: its centroid sits ~2 px off the grasp point), while reaching looks at a whole
one. On a table the agent does better once it has its bootstrap: it puts the ball down where its
hand holds it, withdraws the hand and looks at the whole ball, a sample of the line of sight to
the very point its proprioception knows. After a successful reach it grasps the ball (it comes to
the grasp point) and does the same. In free space a ball cannot be put down: practice is the
paper's babbling, and a reach that touches the ball (within :data:`TOUCH_CM`) is a sample at the
hand.
"""

from __future__ import annotations

import numpy as np

from nico_life.body import HEAD
from nico_life.skills.arm import REST_POSE, arm_angles
from nico_life.skills.base import Collected, Tick, World
from nico_life.skills.eye_hand import EyeHandSkill, babble_with_ball
from nico_life.skills.reaching import Reach
from nico_life.skills.tools.workspace import TABLE_BALL_Z_CM

__all__ = ["TOUCH_CM", "TablePractice"]

TOUCH_CM = 1.0  # a reach this close counts as the hand being where the eye looked
# A ball is let go only this close to the table's height: one let go higher would fall and roll,
# and one eye's estimate knows a line of sight, the table its depth; a row at another height
# teaches the estimate the arm's error (an arm that misses puts balls down in mid-air)
PUT_DOWN_CM = 1.0


class TablePractice:
    """How the eye-hand skill gathers experience in the lifelong loop.

    Args:
        eye_hand: the skill that learns from it.
    """

    def __init__(self, eye_hand: EyeHandSkill):
        self.eye_hand = eye_hand

    def practise(self, world: World, iterations: int, *, tick: Tick = None) -> Collected:
        """On a table: carry the ball to random spots on it with the arm's own readout (what it
        would do to put a ball there, so the practice follows a changed body), put it down, look
        at it (see :meth:`put_down_and_look`); elsewhere the skill's babbling."""
        if world.workspace != "table":
            return self.eye_hand.collect(world, iterations, tick=tick)
        return babble_with_ball(self.eye_hand, world, iterations, self.put_down_and_look,
                                tick=tick, aim=self.eye_hand.arm.command)

    def put_down_and_look(self, world: World) -> np.ndarray | None:
        """Put the ball down where the hand holds it, withdraw the hand to its rest pose, look
        where the ball was put (the head angles of the remembered look nearest it) and centre it.

        Returns:
            The row (hand_cm, arm_deg, head_deg), or None when the hand was not at the table's
            height (:data:`PUT_DOWN_CM`) or the eye could not centre the ball.
        """
        eh, body = self.eye_hand, world.body
        hand, q = body.hand_position_cm(), arm_angles(body)
        if abs(hand[2] - TABLE_BALL_Z_CM) > PUT_DOWN_CM:
            return None
        body.place_ball(hand)
        body.move_to(REST_POSE)
        if len(eh.memory):
            heads, hands = eh.remembered("head_deg", "hand_cm")
            body.move_to(dict(zip(HEAD, heads[np.argmin(((hands - hand) ** 2).sum(1))])))
        view = eh.centred_view(world)
        return None if view is None else eh.layout.join(hand_cm=hand, arm_deg=q, **view.fields())

    def after_reach(self, world: World, reach: Reach) -> np.ndarray:
        """The experience a reach gives, as rows (none, or one).

        On a table a successful reach grasps the ball, brings it to the table's height and puts
        it down again (:meth:`put_down_and_look`); elsewhere a reach that touches the ball (within
        :data:`TOUCH_CM`) with the skill's whole view is a sample at the hand: a 3 cm miss
        recorded as "here is where I looked" would teach the head -> hand map a 3 cm error.
        """
        eh, look = self.eye_hand, reach.look
        if look is None:
            return eh.layout.empty()
        if world.workspace == "table":
            if not reach.success:
                return eh.layout.empty()
            self._set_down(world)
            row = self.put_down_and_look(world)
            return eh.layout.empty() if row is None else row
        if reach.error_cm > TOUCH_CM or not look.complete:
            return eh.layout.empty()
        return eh.layout.join(hand_cm=look.hand_cm, arm_deg=look.reached_deg, **look.view.fields())

    def _set_down(self, world: World) -> None:
        """Grasp the ball (it comes to the grasp point) and bring the hand to the table's height
        where it is: a reach ends where the estimate put it, a little above or below the table,
        and a ball left there would teach the estimate its own height error back."""
        eh, body = self.eye_hand, world.body
        body.place_ball_in_hand()
        target = body.hand_position_cm()
        target[2] = TABLE_BALL_Z_CM
        eh.carry_ball_to(body, eh.arm.command(target))
