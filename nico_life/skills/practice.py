"""The eye-hand skill's lifelong practice: what it does between reaches, and after one.

Babbling with the ball in the hand teaches the line of sight to a partly hidden ball (the fingers
hide part of it: its centroid sits ~2 px off the grasp point), while reaching looks at a whole
one. On a table the agent does better once it has its bootstrap: it puts the ball down where its
hand holds it, withdraws the hand and looks at the whole ball, a sample of the line of sight to
the very point its proprioception knows. After a successful reach it grasps the ball (it comes to
the grasp point) and does the same. In free space a ball cannot be put down: practice is the
paper's babbling, and a reach that touches the ball (within :data:`TOUCH_CM`) is a sample at the
hand.

Under ``sensing: senses`` (and ``schema``) nothing here reads the truth: the ball is let go when
touch says it presses on the table (the hand comes down onto it from above:
:meth:`TablePractice.set_down`), the row's hand is where the eyes then see the ball
(:func:`~nico_life.skills.tools.sight.resting_ball_cm`; ``schema``: the forward kinematics of the
joints that let it go), a reach succeeded when the hand touches the ball, and on a table the eyes'
put-down samples are the bootstrap's eye-hand stage too (:meth:`TablePractice.collect`).
"""

from __future__ import annotations

import numpy as np

from nico_life.body import HEAD, RIGHT_ARM
from nico_life.skills.arm import REST_POSE, arm_angles
from nico_life.skills.base import Collected, Tick, World
from nico_life.skills.eye_hand import EyeHandSkill, babble_with_ball
from nico_life.skills.reaching import Reach
from nico_life.skills.tools.sight import held_ball_cm, resting_ball_cm
from nico_life.skills.tools.workspace import TABLE_BALL_Z_CM

__all__ = ["ABOVE_CM", "LOWER_STEP_CM", "MAX_BELOW_CM", "TOUCH_CM", "TablePractice"]

TOUCH_CM = 1.0  # a reach this close counts as the hand being where the eye looked
# A ball is let go only this close to the table's height: one let go higher would fall and roll,
# and one eye's estimate knows a line of sight, the table its depth; a row at another height
# teaches the estimate the arm's error (an arm that misses puts balls down in mid-air)
PUT_DOWN_CM = 1.0
# sensing: a put-down comes down onto the table from ABOVE_CM above the spot, LOWER_STEP_CM a stop
# (one guarded motion), until touch says the ball presses on it, at most MAX_BELOW_CM below the
# spot; a stop presses the ball at most a step deep (the eyes then see a little less of it)
ABOVE_CM = 3.0
LOWER_STEP_CM = 0.4
MAX_BELOW_CM = 3.0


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
        if world.senses_only:  # carried to above the spot, then set down from there
            return babble_with_ball(self.eye_hand, world, iterations, self._carried_down,
                                    tick=tick, aim=self.aim_above)
        return babble_with_ball(self.eye_hand, world, iterations, self.put_down_and_look,
                                tick=tick, aim=self.eye_hand.arm.command)

    def _carried_down(self, world: World, aimed_cm: np.ndarray) -> np.ndarray | None:
        return self.put_down_and_look(world, aimed_cm, carried=True)

    def arm_practise(self, world: World, iterations: int, *, tick: Tick = None) -> Collected:
        """The arm's lifelong practice: its babbling (:meth:`~nico_life.skills.arm.ArmSkill.
        practise`), but sensing on a table, where the eyes place best what the hand has put
        down (and one eye places nothing else): the table practice's put-downs, as arm rows."""
        arm = self.eye_hand.arm
        if world.workspace != "table" or not world.senses_only:
            return arm.practise(world, iterations, tick=tick)
        got = self.practise(world, iterations, tick=tick)
        f = self.eye_hand.fields(got.rows)
        return Collected(arm.layout.join(hand_cm=f["hand_cm"], arm_deg=f["arm_deg"]),
                         got.cancelled)

    def collect(self, world: World, iterations: int, *, tick: Tick = None) -> Collected:
        """The eye-hand stage of the bootstrap: the skill's babbling; sensing on a table, the
        pool's poses put the ball down and the eyes look at it (a held ball's place is what the
        eyes see worst, one eye's not at all)."""
        if world.workspace == "table" and world.senses_only:
            return babble_with_ball(self.eye_hand, world, iterations, self.put_down_and_look,
                                    tick=tick)
        return self.eye_hand.collect(world, iterations, tick=tick)

    def put_down_and_look(self, world: World, aimed_cm: np.ndarray | None = None, *,
                          carried: bool = False) -> np.ndarray | None:
        """Put the ball down where the hand holds it, withdraw the hand to its rest pose, look
        where the ball was put (the head angles of the remembered look nearest it) and centre it.

        Args:
            aimed_cm: where the ball is to go down (sensing: :meth:`set_down` there; without
                it, no row).
            carried: sensing: the hand was carried to above that spot (:meth:`aim_above`).

        Returns:
            The row (hand_cm, arm_deg, head_deg), or None when the hand was not at the table's
            height (:data:`PUT_DOWN_CM`; sensing: the ball did not touch the table) or the eye
            could not centre the ball (sensing: or place it).
        """
        if world.senses_only:
            return self._put_down_sensed(world, aimed_cm, carried=carried)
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

    def set_down(self, world: World, aimed_cm: np.ndarray, *, carried: bool = False) -> bool:
        """Sensing: bring the ball the hand holds down onto the table at ``aimed_cm``, as a
        robot does without knowing the table's height to the millimetre: from
        :data:`ABOVE_CM` above it, down in stops of :data:`LOWER_STEP_CM` (one guarded motion)
        until touch says the ball presses on the table. A ball that presses at the first stop
        may press deep (the arm that put it there is off): once more from twice as high.

        Args:
            carried: the hand was carried to above the spot (the descent goes on along that
                motion); otherwise its first stop is a motion of its own.

        Returns:
            Whether the ball touched the table (then the hand holds it there).
        """
        body, arm = world.body, self.eye_hand.arm
        aimed = np.asarray(aimed_cm, np.float64)
        for k, above in enumerate((ABOVE_CM, 2 * ABOVE_CM)):
            drops = np.arange(0.0, above + MAX_BELOW_CM + 1e-9, LOWER_STEP_CM)
            for i, drop in enumerate(drops):
                target = aimed + (0.0, 0.0, above - drop)
                body.move_to(dict(zip(RIGHT_ARM, arm.command(target))),
                             along=i > 0 or (carried and k == 0))
                if body.ball_on_table():
                    if i > 0:
                        return True
                    break  # it pressed at once: from higher
            else:
                return False  # it never met the table
        return False

    def aim_above(self, hand_cm: np.ndarray) -> np.ndarray:
        """The joints that carry the ball to :data:`ABOVE_CM` above ``hand_cm`` (sensing: a
        put-down comes down onto the table from there)."""
        return self.eye_hand.arm.command(np.asarray(hand_cm, np.float64) + (0.0, 0.0, ABOVE_CM))

    def _put_down_sensed(self, world: World, aimed_cm: np.ndarray | None, *,
                         carried: bool = False) -> np.ndarray | None:
        """:meth:`put_down_and_look` from the senses: touch decides, the eyes place the ball."""
        eh, body = self.eye_hand, world.body
        if aimed_cm is None or not self.set_down(world, aimed_cm, carried=carried):
            return None
        q = arm_angles(body)
        body.release_ball()
        body.move_to(REST_POSE)
        if len(eh.memory):  # look as the remembered look with the nearest joints did
            heads, arms = eh.remembered("head_deg", "arm_deg")
            body.move_to(dict(zip(HEAD, heads[np.argmin(((arms - q) ** 2).sum(1))])))
        view = eh.centred_view(world)
        if view is None:
            return None
        hand = resting_ball_cm(world, eyes=eh.readout.eyes, released_deg=q)
        return None if hand is None else eh.layout.join(hand_cm=hand, arm_deg=q, **view.fields())

    def _after_reach_sensed(self, world: World, reach: Reach) -> np.ndarray:
        """:meth:`after_reach` from the senses: the hand touched the ball or nothing is learnt;
        on a table it grasps the ball and puts it down; in free space it grasps it, centres it
        in the hand and the eyes place it (a sample at the hand, as babbling's)."""
        eh, look, body = self.eye_hand, reach.look, world.body
        if not look.touched or not body.grasp_ball():
            return eh.layout.empty()
        if world.workspace == "table":  # from above where the eyes saw it lie
            row = self._put_down_sensed(world, look.estimate_cm)
            return eh.layout.empty() if row is None else row
        if not look.complete:
            return eh.layout.empty()
        view = eh.centred_view(world)
        hand = None if view is None else held_ball_cm(world, eyes=eh.readout.eyes, fresh=False)
        if hand is None:
            return eh.layout.empty()
        return eh.layout.join(hand_cm=hand, arm_deg=arm_angles(body), **view.fields())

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
        if world.senses_only:
            return self._after_reach_sensed(world, reach)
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
