"""The eye-hand skill's lifelong practice: what it does between reaches, and after one.

Babbling with the ball in the hand teaches the line of sight to a partly hidden ball (the fingers
hide part of it: its centroid sits ~2 px off the grasp point), while reaching looks at a whole
one. On a table the agent does better once it has its bootstrap: it puts the ball down where its
hand holds it, withdraws the hand and looks at the whole ball, a sample of the line of sight to
the very point its proprioception knows. After a successful reach it grasps the ball (it comes to
the grasp point) and does the same. In free space a ball cannot be put down: practice is the
paper's babbling, and a reach that touches the ball (within :data:`TOUCH_CM`) is a sample at the
hand.

That is the paper's world (:class:`PaperPractice`: the simulator reports the hand). In NICO's
world (:class:`NicoPractice`: ``sensing: senses``, and ``schema``) nothing here reads the truth.
Every row's hand is a ball the hand has let go, seen whole by the eyes
(:meth:`~nico_life.skills.world.World.resting_ball_cm`; ``schema``: the forward kinematics of the
joints that let it go): on a table the ball is let go when touch says it presses on the table
(the hand comes down onto it from above: :meth:`NicoPractice.set_down`); in free space it stays
where the hand let it go (a ball on a stand, or held there by the experimenter, as the paper's
experimenter puts it in the hand), and two eyes triangulate it. A reach succeeded when the hand
touches the ball. The same let-go samples are the bootstrap's eye-hand stage
(:meth:`NicoPractice.collect`) and the arm's lifelong practice (:meth:`NicoPractice.arm_practise`).
Until the arm knows anything (a start from nothing) two eyes place the ball the hand still holds.
"""

from __future__ import annotations

import numpy as np

from nico_life.body import HEAD, RIGHT_ARM, schema
from nico_life.skills.arm import REST_POSE, arm_angles
from nico_life.skills.base import Collected, Tick, World
from nico_life.skills.eye_hand import EyeHandSkill, babble_with_ball
from nico_life.skills.reaching import Reach
from nico_life.skills.tools.workspace import TABLE_BALL_Z_CM, centring_head_angles, joint_bounds

__all__ = ["ABOVE_CM", "LOWER_STEP_CM", "MAX_BELOW_CM", "NicoPractice", "PaperPractice", "TOUCH_CM",
           "TOUCH_HALVINGS", "TablePractice"]

TOUCH_CM = 1.0  # a reach this close counts as the hand being where the eye looked
# A ball is let go only this close to the table's height: one let go higher would fall and roll,
# and one eye's estimate knows a line of sight, the table its depth; a row at another height
# teaches the estimate the arm's error (an arm that misses puts balls down in mid-air)
PUT_DOWN_CM = 1.0
# NICO's world: a put-down comes down onto the table from ABOVE_CM above the spot, LOWER_STEP_CM a stop
# (one guarded motion), until touch says the ball presses on it, at most MAX_BELOW_CM below the
# spot; a stop presses the ball at most a step deep (the eyes then see a little less of it)
ABOVE_CM = 1.2
LOWER_STEP_CM = 0.4
MAX_BELOW_CM = 3.0
TOUCH_HALVINGS = 3  # the stop that met the table, halved: the hand stops within 0.05 cm of it
# ... and halved on while its joints still span more than this (an inverse that knows little
# plans long stops: the hand passed 7 cm into the simulated table in a start from nothing's
# first put-downs, and the ball, let go, lay on the table far from where the joints said)
TOUCH_SPAN_DEG = 0.25
MIN_LOOKS = 16  # remembered looks before the nearest one aims the head (the schema before)
# ... when its joints are this near the hand's (a readout with a forward model of the arm: else
# the head centres where that model puts the hand; a start from nothing's novel postures, whose
# nearest look was far: 1 look in 3 did not see the ball put down, seed 47)
NEAR_LOOK_DEG = 10.0
MAX_HALVINGS = 12


class TablePractice:
    """How the eye-hand skill gathers experience in the lifelong loop, in the world it is in:
    each act asks the world (:attr:`~nico_life.skills.world.World.reports_hand`) whose path it
    takes, :class:`PaperPractice` or :class:`NicoPractice`; each path lives once.

    Args:
        eye_hand: the skill that learns from it.
    """

    def __init__(self, eye_hand: EyeHandSkill):
        self.eye_hand = eye_hand
        self.paper, self.nico = PaperPractice(eye_hand), NicoPractice(eye_hand)

    def in_world(self, world: World) -> "PaperPractice | NicoPractice":
        """The path of ``world``: the paper's where the physics reports the hand."""
        return self.paper if world.reports_hand else self.nico

    def practise(self, world: World, iterations: int, *, tick: Tick = None) -> Collected:
        """The eye-hand skill's practice between reaches (the world's ``practise``)."""
        return self.in_world(world).practise(world, iterations, tick=tick)

    def arm_practise(self, world: World, iterations: int, *, tick: Tick = None) -> Collected:
        """The arm's practice between reaches (the world's ``arm_practise``)."""
        return self.in_world(world).arm_practise(world, iterations, tick=tick)

    def collect(self, world: World, iterations: int, *, tick: Tick = None) -> Collected:
        """The eye-hand stage of the bootstrap (the world's ``collect``)."""
        return self.in_world(world).collect(world, iterations, tick=tick)

    def goal_aim(self, world: World):
        """Goal babbling: where the arm's inverse carries the ball for a goal."""
        return self.in_world(world).goal_aim(world)

    def goal_look(self, world: World):
        """Goal babbling: the row of the ball the hand carried to a goal."""
        return self.in_world(world).goal_look

    def after_reach(self, world: World, reach: Reach) -> np.ndarray:
        """The experience a reach gives, as rows (none, or one; the world's)."""
        if reach.look is None:
            return self.eye_hand.layout.empty()
        return self.in_world(world).after_reach(world, reach)


class PaperPractice:
    """The paper's world's practice: the simulator reports the hand, and the world places the
    ball where the hand lets it go.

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

    def arm_practise(self, world: World, iterations: int, *, tick: Tick = None) -> Collected:
        """The arm's babbling (:meth:`~nico_life.skills.arm.ArmSkill.practise`)."""
        return self.eye_hand.arm.practise(world, iterations, tick=tick)

    def collect(self, world: World, iterations: int, *, tick: Tick = None) -> Collected:
        """The skill's babbling."""
        return self.eye_hand.collect(world, iterations, tick=tick)

    def goal_aim(self, world: World):
        """The arm's inverse carries the ball to the goal itself."""
        return self.eye_hand.arm.command

    def goal_look(self, world: World, goal_cm: np.ndarray) -> np.ndarray | None:
        """The hand holding the ball, centred."""
        return self.eye_hand._look_at_hand(world)

    def put_down_and_look(self, world: World, aimed_cm: np.ndarray | None = None, *,
                          carried: bool = False) -> np.ndarray | None:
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
        """On a table a successful reach grasps the ball, brings it to the table's height and
        puts it down again (:meth:`put_down_and_look`); elsewhere a reach that touches the ball
        (within :data:`TOUCH_CM`) with the skill's whole view is a sample at the hand: a 3 cm
        miss recorded as "here is where I looked" would teach the head -> hand map a 3 cm error.
        """
        eh, look = self.eye_hand, reach.look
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


class NicoPractice:
    """NICO's world's practice: nothing here reads the truth. Every row's hand is a ball the
    hand has let go, seen whole by the eyes (:meth:`~nico_life.skills.world.World.
    resting_ball_cm`; ``schema``: the forward kinematics of the joints that let it go); on a
    table touch says when it presses on the table (:meth:`set_down`). An arm that knows nothing
    yet carries the ball to a posture of the workspace's pool, and two eyes place the ball it
    still holds.

    Args:
        eye_hand: the skill that learns from it.
    """

    def __init__(self, eye_hand: EyeHandSkill):
        self.eye_hand = eye_hand

    def practise(self, world: World, iterations: int, *, tick: Tick = None) -> Collected:
        """Carry the ball to random spots (on a table, to above them) with the arm's own
        readout, put it down (in free space, let it go) and look at it."""
        return babble_with_ball(self.eye_hand, world, iterations, self._carried_down,
                                tick=tick, aim=self.goal_aim(world))

    def arm_practise(self, world: World, iterations: int, *, tick: Tick = None) -> Collected:
        """The arm's practice: the eyes place a ball the hand has let go (whole, where a held
        one's fingers hide part of it: the median sighting is 0.23 cm from the truth against
        0.54, and one eye places a ball only on the table), so the arm carries the ball to one
        of the pool's postures (all its joints commanded), lets it go as the table practice does
        and keeps the arm's part of each row, seen without centring."""
        # carried by the pool's own postures, every joint commanded as babbling does (a joint
        # proprioception found stuck, or the readout's plans keep still, would else never be
        # commanded again once it is freed, and never be seen free), then set down from above
        return babble_with_ball(self.eye_hand, world, iterations, self._arm_put_down, tick=tick,
                                layout=self.eye_hand.arm.layout, every_joint=True)

    def collect(self, world: World, iterations: int, *, tick: Tick = None) -> Collected:
        """The eye-hand stage of the bootstrap: the pool's poses put the ball down (or, in free
        space, let it go) and the eyes look at it (a held ball's place is what the eyes see
        worst, one eye's not at all)."""
        return babble_with_ball(self.eye_hand, world, iterations, self.put_down_and_look,
                                tick=tick)

    def goal_aim(self, world: World):
        """Where a practice carries the ball for a spot (above it, on a table): joints, or None
        while the arm knows nothing (a posture of the pool, then)."""
        return self.aim_above if world.workspace == "table" else self._aim_at

    def _aim_at(self, hand_cm: np.ndarray) -> np.ndarray | None:
        return None if self.eye_hand.arm.knows_nothing else self.eye_hand.arm.command(hand_cm)

    def goal_look(self, world: World, goal_cm: np.ndarray) -> np.ndarray | None:
        """Put the ball down at a goal (:meth:`put_down_and_look`; the held ball where the
        descent never met the table); the head turns to where it let go, no search of the scene
        (a motion each pose)."""
        return self.put_down_and_look(world, goal_cm, carried=True, search=False, or_held=True)

    def _carried_down(self, world: World, aimed_cm: np.ndarray) -> np.ndarray | None:
        return self.put_down_and_look(world, aimed_cm, carried=True)

    def _arm_put_down(self, world: World, aimed_cm: np.ndarray) -> np.ndarray | None:
        return self.put_down_and_look(world, aimed_cm, centre=False)

    def put_down_and_look(self, world: World, aimed_cm: np.ndarray | None = None, *,
                          carried: bool = False, centre: bool = True, search: bool = True,
                          or_held: bool = False) -> np.ndarray | None:
        """Put the ball down where the hand holds it (touch decides: :meth:`set_down`; in free
        space let it go there), withdraw the hand to its rest pose, look where it let go
        (:meth:`look_towards`) and centre the ball; the eyes place it. Where the arm knows
        nothing yet, two eyes place the ball the hand still holds (:meth:`held_look`).

        Args:
            aimed_cm: where the ball is to go down (:meth:`set_down` there; without it, on a
                table, no row).
            carried: the hand was carried to above that spot (:meth:`aim_above`).
            centre: False: the eyes place the ball without centring it (a look each, the head
                turned to where the hand let it go): an arm row, (hand_cm, arm_deg).
            search: the gaze searches the scene when the ball is out of view.
            or_held: where the descent never met the table (an inverse that knows little), the
                held ball's row (:meth:`held_look`) rather than none.

        Returns:
            The row (hand_cm, arm_deg, head_deg), or None when the ball did not touch the table
            or the eyes could not centre or place it.
        """
        eh, body = self.eye_hand, world.body
        if eh.arm.knows_nothing:  # no descent to a table it knows nothing of
            return self.held_look(world, centre=centre)
        if world.workspace == "table" and (aimed_cm is None or
                                           not self.set_down(world, aimed_cm, carried=carried)):
            return self.held_look(world, centre=centre) if or_held else None
        q = arm_angles(body)
        body.release_ball()
        body.move_to({**REST_POSE, **self.look_towards(world, q)})  # withdraw, and look there
        if not centre:
            hand = world.resting_ball_cm(eyes=eh.readout.eyes, released_deg=q, fresh=True)
            return None if hand is None else eh.arm.layout.join(hand_cm=hand, arm_deg=q)
        view = eh.centred_view(world, search=search)
        if view is None:
            return None
        hand = world.resting_ball_cm(eyes=eh.readout.eyes, released_deg=q)
        return None if hand is None else eh.layout.join(hand_cm=hand, arm_deg=q, **view.fields())

    def held_look(self, world: World, *, centre: bool = True) -> np.ndarray | None:
        """The row of the ball the hand still holds, placed by the eyes (two eyes; the fingers
        hide part of it: 0.54 cm at the median against 0.23 let go): the head turns to where
        the hand is (:meth:`look_towards`) and looks there, no search; None where it is not
        held any more, or not seen well enough."""
        eh, body = self.eye_hand, world.body
        if not body.ball_in_hand:
            return None
        q = arm_angles(body)
        body.move_to(self.look_towards(world, q))
        if centre:
            return eh._look_at_hand(world, search=False)  # the head looks where it is
        hand = world.holding_hand_cm(eyes=eh.readout.eyes, fresh=True)
        return None if hand is None else eh.arm.layout.join(hand_cm=hand, arm_deg=q)

    def after_reach(self, world: World, reach: Reach) -> np.ndarray:
        """The hand touched the ball or nothing is learnt; it grasps the ball (the ball comes to
        the grasp point) and puts it down where it was (in free space lets it go there), and the
        eyes place it."""
        eh, look, body = self.eye_hand, reach.look, world.body
        if not look.touched or not body.grasp_ball():
            return eh.layout.empty()
        # on a table set down from above where the eyes saw it lie; in free space let go there
        row = self.put_down_and_look(world, look.estimate_cm)
        return eh.layout.empty() if row is None else row

    def set_down(self, world: World, aimed_cm: np.ndarray, *, carried: bool = False) -> bool:
        """Sensing: bring the ball the hand holds down onto the table at ``aimed_cm``, as a
        robot does without knowing the table's height to the millimetre: from
        :data:`ABOVE_CM` above it, down in stops of about :data:`LOWER_STEP_CM` (one guarded
        motion) until touch says the ball presses on the table, at most :data:`MAX_BELOW_CM`
        below the spot. A ball that presses at the first stop may press deep (the arm that put
        it there is off): once more from four times as high.

        Args:
            carried: the hand was carried to above the spot (the descent goes on along that
                motion); otherwise its first stop is a motion of its own.

        Returns:
            Whether the ball touched the table (then the hand holds it there).
        """
        body, arm = world.body, self.eye_hand.arm
        aimed = np.asarray(aimed_cm, np.float64)
        bottom = arm.command(aimed - (0.0, 0.0, MAX_BELOW_CM))
        for k, above in enumerate((ABOVE_CM, 4 * ABOVE_CM)):
            # a straight descent in joint space from above the spot (where a carry there left
            # the hand) to below it: over a few centimetres the hand goes down nearly straight
            top = arm_angles(body) if carried and k == 0 else \
                arm.command(aimed + (0.0, 0.0, above))
            stops = int(np.ceil((above + MAX_BELOW_CM) / LOWER_STEP_CM))
            path = lambda t: dict(zip(RIGHT_ARM, top + t * (bottom - top)))
            for i in range(stops + 1):
                body.move_to(path(i / stops), along=i > 0 or (carried and k == 0))
                if body.ball_on_table():
                    if i > 0:
                        self._first_touch(body, path, (i - 1) / stops, i / stops)
                        return True
                    break  # it pressed at once: from higher
            else:
                return False  # it never met the table
        return False

    @staticmethod
    def _first_touch(body, path, free: float, touching: float) -> None:
        """Halve the last stop of a descent :data:`TOUCH_HALVINGS` times, and on while its
        joints span more than :data:`TOUCH_SPAN_DEG` (stops on the same motion), ending where
        the ball touches the table: a hand stopped by the table, not one pressed a stop deep into
        it (the simulated table lets the hand through)."""
        span = lambda: np.abs(np.array(list(path(touching).values())) -
                              np.array(list(path(free).values()))).max()
        for k in range(MAX_HALVINGS):
            if k >= TOUCH_HALVINGS and span() <= TOUCH_SPAN_DEG:
                break
            mid = 0.5 * (free + touching)
            body.move_to(path(mid), along=True)
            if body.ball_on_table():
                touching = mid
            else:
                free = mid
        if not body.ball_on_table():
            body.move_to(path(touching), along=True)

    def aim_above(self, hand_cm: np.ndarray) -> np.ndarray | None:
        """The joints that carry the ball to :data:`ABOVE_CM` above ``hand_cm`` (a put-down
        comes down onto the table from there); None while the arm knows nothing."""
        if self.eye_hand.arm.knows_nothing:
            return None
        return self.eye_hand.arm.command(np.asarray(hand_cm, np.float64) + (0.0, 0.0, ABOVE_CM))


    def look_towards(self, world: World, released_deg: np.ndarray) -> dict[str, float]:
        """The head angles to look where the hand let the ball go: those of the remembered look
        with the nearest joints, or (fewer than :data:`MIN_LOOKS` remembered: a start from
        nothing's first looks, whose nearest may be far) those that centre where the body
        schema puts the hand, or (the nearest look's joints further than
        :data:`NEAR_LOOK_DEG`, and the arm's readout has a forward model) where that model puts
        it; {} where it cannot be centred, but for a readout with a forward model, whose head
        turns as far as it goes."""
        eh = self.eye_hand
        expected = eh.arm.expected_hand(released_deg)  # None: the readout has no forward model
        if len(eh.memory) >= MIN_LOOKS:
            heads, arms = eh.remembered("head_deg", "arm_deg")
            d2 = ((arms - released_deg) ** 2).sum(1)
            if expected is None or d2.min() <= NEAR_LOOK_DEG ** 2:
                return dict(zip(HEAD, heads[np.argmin(d2)]))
        point = schema.hand_cm(released_deg) if expected is None or len(eh.memory) < MIN_LOOKS \
            else expected
        head, ok = centring_head_angles(point[None])
        if not ok[0] and expected is None:
            return {}  # the head stays (the readouts without a forward model: their figures)
        lo, hi = joint_bounds(HEAD)
        # out of the head's range (a hand low and near: head_y 27-33 deg where it stops at 25)
        # it turns as far as it goes: the ball is seen off centre, and the gaze centres it
        return dict(zip(HEAD, np.clip(head[0], lo, hi)))
