"""Eye-hand coordination: gaze at the ball, then reach for it.

Babbling (paper IV-C3): a random arm command puts the hand (with the ball in its open grasp)
somewhere in the workspace; the gaze skill centres the hand, searching when it is out of view;
iterations whose hand cannot be centred are cancelled and counted. A head map (a_T 0.5, h_T 0.9)
is linked to the arm's Cartesian map, and the arm maps keep training on the new data (transfer
learning).

Experience rows (:data:`EyeHandSkill.layout`):

| field | width | unit | what |
|---|---|---|---|
| ``hand_cm`` | 3 | cm, torso frame | the grasp point (the ball's centre) |
| ``arm_deg`` | 4 | degrees, the arm's joints | the arm pose that put it there |
| ``head_deg`` | 2 | degrees (head_z, head_y), absolute | the head pose that centres it |

Maps: ``eye_hand_head`` (head_deg), linked to the arm's ``arm_sensory`` by the association
``eye_hand``.

Lifelong practice (:meth:`EyeHandSkill.practise`, :meth:`EyeHandSkill.after_reach`): babbling
with the ball in the hand teaches the line of sight to a partly hidden ball (the fingers hide
part of it: its centroid sits ~2 px off the grasp point), while reaching looks at a whole one; on
a table the agent does better once it has its bootstrap. It puts the ball down where its hand
holds it, withdraws the hand and looks at the whole ball: a sample of the line of sight to the
very point its proprioception knows. After a successful reach it grasps the ball (the ball comes
to the grasp point) and does the same. In free space a ball cannot be put down: practice is the
paper's babbling, and a reach that touches the ball (within 1 cm) is a sample at the hand. Newer
samples supersede older ones within half a degree of head angle, so the memory follows the
better measurements.

Reach: centre the ball -> head joints (with the local readout, corrected by the gaze skill for
what is left of the ball's offset from the image centre) -> the linked hand position -> the arm
skill -> joints.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from nico_life.body import HEAD, RIGHT_ARM
from nico_life.gwr import GWR, GWRParams
from nico_life.hebbian import Association
from nico_life.skills.arm import REST_POSE, ArmSkill, arm_angles
from nico_life.skills.base import Collected, Link, Skill, Tick, World
from nico_life.skills.catalog import EYE_HAND
from nico_life.skills.gaze import GazeSkill
from nico_life.skills.tools.perception import CENTRE_PX
from nico_life.skills.tools.readouts import PaperReadout, Readout
from nico_life.skills.tools.trial import succeeded
from nico_life.skills.tools.workspace import TABLE_BALL_Z_CM
from nico_life.store.experience import ExperienceBuffer, ExperienceLayout

__all__ = ["EyeHandSkill", "HEAD_PARAMS", "Reach", "TOUCH_CM", "head_angles"]

HEAD_PARAMS = GWRParams(0.5, 0.9)
TOUCH_CM = 1.0  # a reach this close counts as the hand being where the eye looked
SUPERSEDE_DEG = 0.5  # a newer look within this much head angle replaces an older one


@dataclass(frozen=True)
class Reach:
    """Outcome of one reach attempt."""

    error_cm: float  # distance from the hand to the ball after the reach
    seen: bool  # whether the eye found and centred the ball
    gaze_error_px: float  # how far from the image centre the ball was after gazing
    before: np.ndarray | None = None  # arm joints before the reach (degrees)
    command: np.ndarray | None = None  # the joints commanded
    reached: np.ndarray | None = None  # the joints reached
    head: np.ndarray | None = None  # head joints that centred the ball
    estimate_cm: np.ndarray | None = None  # where the eye-hand map put the ball
    hand_cm: np.ndarray | None = None  # where the hand ended
    view: dict | None = None  # the sensory fields the estimate came from (see EyeHandSkill.view)

    @property
    def success(self) -> bool:
        return bool(succeeded(self.error_cm))


def head_angles(body) -> np.ndarray:
    return body.angles_of(HEAD)


class EyeHandSkill(Skill):
    """The head map and its links to the arm's Cartesian (hand position) map.

    Args:
        arm: the arm skill whose maps are transferred and whose Cartesian map is linked to.
        gaze: the gaze skill that centres the hand and the ball.
        rng: the generator the head map draws from.
        epochs: GWR epochs per :meth:`learn`.
        readout: how the links are read out (a two-eyed one reads this monocular skill as
            ``local`` does; :class:`~nico_life.skills.stereo.StereoEyeHandSkill` adds the second
            eye).
        experience_capacity: samples remembered for the local readout and replay.
    """

    name = EYE_HAND.name
    layout = ExperienceLayout(hand_cm=3, arm_deg=4, head_deg=2)
    supersede = ("head_deg", SUPERSEDE_DEG)  # on a table a line of sight is a place

    def __init__(self, arm: ArmSkill, gaze: GazeSkill, *, rng: np.random.Generator,
                 epochs: int = 40, readout: Readout = PaperReadout(),
                 experience_capacity: int = 50_000):
        self.arm, self.gaze = arm, gaze
        self.head = GWR(2, replace(HEAD_PARAMS, epochs=epochs), rng=rng)
        self.assoc = Association(self.head, arm.sensory)
        self.memory = ExperienceBuffer(self.layout, capacity=experience_capacity, rng=rng,
                                       supersede=self.supersede)
        self.readout = readout

    def _bind(self, readout: Readout) -> None:
        # a local readout regresses on the remembered samples
        self._estimate = readout.mapping(self.assoc, k=12,
                                         samples=lambda: self.remembered("head_deg", "hand_cm"))

    def maps(self) -> dict[str, GWR]:
        return {"eye_hand_head": self.head}

    def links(self) -> tuple[Link, ...]:
        return (Link("eye_hand", self.assoc, "eye_hand_head", "arm_sensory"),)

    def collect(self, world: World, iterations: int, *, tick: Tick = None) -> Collected:
        """Babble the arm in the world's workspace and centre the hand with the gaze skill;
        rows (hand_cm, arm_deg, head_deg) of the iterations not cancelled."""
        if iterations <= 0:
            return Collected(self.layout.empty())
        body = world.body
        commands = world.poses.draw(iterations, locked=body.locked())[0]
        rows, cancelled = [], 0
        for q in commands:
            self._carry_ball_to(body, q)
            s = self.gaze.centre(world)
            view = None if s is None else self.view(world, s)
            if view is None:
                cancelled += 1
            else:
                rows.append(self.layout.join(hand_cm=body.hand_position_cm(),
                                             arm_deg=arm_angles(body), **view))
            if tick:
                tick(1)
        return Collected(np.vstack([self.layout.empty(), *rows]), cancelled)

    def practise(self, world: World, iterations: int, *, tick: Tick = None) -> Collected:
        """On a table: carry the ball to random poses on it, put it down, look at it (see
        :meth:`put_down_and_look`); elsewhere the babbling of :meth:`collect`."""
        if world.workspace != "table" or iterations <= 0:
            return self.collect(world, iterations, tick=tick)
        body = world.body
        commands = world.poses.draw(iterations, locked=body.locked())[0]
        rows, cancelled = [], 0
        for q in commands:
            self._carry_ball_to(body, q)
            row = self.put_down_and_look(world)
            if row is None:
                cancelled += 1
            else:
                rows.append(row)
            if tick:
                tick(1)
        return Collected(np.vstack([self.layout.empty(), *rows]), cancelled)

    def put_down_and_look(self, world: World) -> np.ndarray | None:
        """Put the ball down where the hand holds it, withdraw the hand to its rest pose, look
        where the ball was put (the head angles of the remembered look nearest it) and centre it.

        Returns:
            The row (hand_cm, arm_deg, head_deg), or None when the eye could not centre the ball.
        """
        body = world.body
        hand, q = body.hand_position_cm(), arm_angles(body)
        body.place_ball(hand)
        body.move_to(REST_POSE)
        if len(self.memory):
            heads, hands = self.remembered("head_deg", "hand_cm")
            body.move_to(dict(zip(HEAD, heads[np.argmin(((hands - hand) ** 2).sum(1))])))
        s = self.gaze.centre(world)
        view = None if s is None else self.view(world, s)
        if view is None:
            return None
        return self.layout.join(hand_cm=hand, arm_deg=q, **view)

    def after_reach(self, world: World, reach: "Reach") -> np.ndarray:
        """The experience a reach gives, as rows (none, or one).

        On a table a successful reach grasps the ball, brings it to the table's height and puts
        it down again (:meth:`put_down_and_look`); elsewhere a reach that touches the ball (within
        :data:`TOUCH_CM`) is a sample at the hand: a 3 cm miss recorded as "here is where I
        looked" would teach the head -> hand map a 3 cm error.
        """
        if not reach.seen:
            return self.layout.empty()
        if world.workspace == "table":
            if not reach.success:
                return self.layout.empty()
            self._set_down(world)
            row = self.put_down_and_look(world)
            return self.layout.empty() if row is None else row
        if reach.error_cm > TOUCH_CM or reach.view is None:
            return self.layout.empty()
        return self.layout.join(hand_cm=reach.hand_cm, arm_deg=reach.reached, **reach.view)

    def _carry_ball_to(self, body, command: np.ndarray) -> None:
        """Hold the ball in the open hand and move the arm to ``command`` (degrees); the move is
        proprioceptive evidence of which joints obey."""
        body.place_ball_in_hand()
        before = arm_angles(body)
        body.move_to(dict(zip(RIGHT_ARM, command)))
        self.arm.health.observe(before, command, arm_angles(body))

    def _set_down(self, world: World) -> None:
        """Grasp the ball (it comes to the grasp point) and bring the hand to the table's height
        where it is: a reach ends where the estimate put it, a little above or below the table,
        and a ball left there would teach the estimate its own height error back."""
        body = world.body
        body.place_ball_in_hand()
        target = body.hand_position_cm()
        target[2] = TABLE_BALL_Z_CM
        self._carry_ball_to(body, self.arm.command(target))

    def looked_at(self, world: World, s: np.ndarray) -> np.ndarray:
        """The head angles that centre a ball seen at ``s`` now: with an interpolating readout
        the present angles plus the gaze skill's change for what is left of the offset (the gaze
        accepts up to 0.75 px, about a centimetre on the table); the paper's: the angles."""
        head = head_angles(world.body)
        if not self.readout.refines_look:
            return head
        return head + self.gaze.command(np.asarray(s, np.float64))

    def view(self, world: World, s: np.ndarray) -> dict[str, np.ndarray] | None:
        """The sensory fields of a look that centred the ball at ``s`` (one eye: ``head_deg``);
        None when the look gives no usable view."""
        return {"head_deg": self.looked_at(world, s)}

    def learn(self, rows: np.ndarray, *, epochs: int | None = None) -> None:
        """Transfer: the arm learns the hand positions and joints; the head map learns the gaze
        directions; then the head -> hand links; the rows are remembered."""
        if len(rows):
            f = self.fields(rows)
            self.arm.learn(self.arm.layout.join(hand_cm=f["hand_cm"], arm_deg=f["arm_deg"]),
                           epochs=epochs)
            self.head.fit(f["head_deg"], epochs)
            self.assoc.learn(f["head_deg"], f["hand_cm"])
            self.memory.add(rows)

    def replay(self, rows: np.ndarray, *, epochs: int) -> None:
        """The head map replays; the arm replays its own memory (which holds these poses)."""
        self.head.fit(self.fields(rows)["head_deg"], epochs)

    def estimate(self, head_deg: np.ndarray) -> np.ndarray:
        """Where the hand should go (cm) for a ball centred at these head angles."""
        return self._estimate(np.asarray(head_deg, np.float64)[None])[0]

    def reach(self, world: World) -> Reach:
        """Look for the ball, centre it, reach for it (the arm starts from its rest pose)."""
        body = world.body
        body.move_to(REST_POSE)
        ball = body.ball_position_cm()
        s = self.gaze.centre(world)
        if s is None:
            return Reach(float(np.linalg.norm(body.hand_position_cm() - ball)), False, np.nan)
        view = self.view(world, s)  # None: the second eye did not see it; one eye's estimate
        cues = view or {"head_deg": self.looked_at(world, s)}
        before = arm_angles(body)
        estimate = self.estimate(**cues)
        command = self.arm.command(estimate)
        body.move_to(dict(zip(RIGHT_ARM, command)))
        hand = body.hand_position_cm()
        return Reach(float(np.linalg.norm(hand - ball)), True, float(np.linalg.norm(s - CENTRE_PX)),
                     before, command, arm_angles(body), cues["head_deg"], estimate, hand, view)
