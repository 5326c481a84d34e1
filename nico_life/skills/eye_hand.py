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

Lifelong practice (:class:`~nico_life.skills.practice.TablePractice`): babbling
with the ball in the hand teaches the line of sight to a partly hidden ball (the fingers hide
part of it: its centroid sits ~2 px off the grasp point), while reaching looks at a whole one; on
a table the agent does better once it has its bootstrap. It puts the ball down where its hand
holds it, withdraws the hand and looks at the whole ball: a sample of the line of sight to the
very point its proprioception knows. After a successful reach it grasps the ball (the ball comes
to the grasp point) and does the same. In free space a ball cannot be put down: practice is the
paper's babbling, and a reach that touches the ball (within 1 cm) is a sample at the hand. Newer
samples supersede older ones within half a degree of head angle, so the memory follows the
better measurements.

This skill is what the eye-hand coordination knows: the head map, its links, the remembered
samples, and the estimate of where the ball is from a :class:`View`. What it does lives beside it:
the reach (:class:`~nico_life.skills.reaching.ReachController`: centre the ball -> head joints,
corrected by the gaze skill for what is left of the ball's offset when the readout refines looks
-> the estimate -> the arm skill -> joints) and the table practice.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

from nico_life.body import HEAD, RIGHT_ARM
from nico_life.gwr import GWR, GWRParams
from nico_life.hebbian import Association
from nico_life.neuron_models import MAPPING_PARAMS, NeuronModels
from nico_life.skills.arm import ArmSkill, arm_angles
from nico_life.skills.base import Collected, Link, Skill, Tick, World
from nico_life.skills.catalog import EYE_HAND
from nico_life.skills.gaze import GazeSkill
from nico_life.skills.tools.readouts import PaperReadout, Readout
from nico_life.store.experience import ExperienceBuffer, ExperienceLayout
from nico_life.streams import Streams, as_streams

__all__ = ["EyeHandSkill", "HEAD_PARAMS", "View", "babble_with_ball", "head_angles"]

HEAD_PARAMS = GWRParams(0.5, 0.9)
SUPERSEDE_DEG = 0.5  # a newer look within this much head angle replaces an older one


@dataclass(frozen=True)
class View:
    """What a look that centred the ball tells the eye-hand skill.

    Attributes:
        head_deg: (2,) the head angles (head_z, head_y) that centre the ball, degrees.
        disparity_px: (1,) how far right of the right eye's centroid the left eye sees it,
            pixels of the 80 x 60 image; None with one eye.
    """

    head_deg: np.ndarray
    disparity_px: np.ndarray | None = None

    def fields(self) -> dict[str, np.ndarray]:
        """The experience fields this view fills (``head_deg``, and ``disparity_px`` if any)."""
        out = {"head_deg": self.head_deg}
        if self.disparity_px is not None:
            out["disparity_px"] = self.disparity_px
        return out


def head_angles(body) -> np.ndarray:
    return body.angles_of(HEAD)


def babble_with_ball(skill: "EyeHandSkill", world: World, iterations: int,
                     look: Callable[[World, np.ndarray], np.ndarray | None], *, tick: Tick = None,
                     aim: Callable[[np.ndarray], np.ndarray] | None = None,
                     layout: ExperienceLayout | None = None, every_joint: bool = False
                     ) -> Collected:
    """Carry the ball in the hand to ``iterations`` poses of the world's pool and ``look`` after
    each (``look(world, the pose's hand position)``: a row, or None: cancelled); what babbling
    and the table practice share.

    Args:
        aim: the joints that put the hand at a pose's hand position (the arm's own readout:
            practice where the skill means to act, whatever the body has become); None, or an
            aim that answers None: the pool's joints (babbling).
        layout: the rows' layout (default: the skill's; the arm's practice on a table gives
            arm rows).
        every_joint: sensing, draw poses that move every joint, the stuck ones too (how
            proprioception sees a joint freed); otherwise those it finds stuck stay."""
    layout = skill.layout if layout is None else layout
    if iterations <= 0:
        return Collected(layout.empty())
    body = world.body
    rows, cancelled = [], 0
    # the joints known locked: the simulator's, or those proprioception finds stuck
    locked = world.known_locks({} if every_joint else
                               {RIGHT_ARM[j]: deg for j, deg in skill.arm.health.stuck().items()})
    poses, hands, _ = world.poses.draw(iterations, locked=locked)
    for q, hand in zip(poses, hands):
        command = None if aim is None else aim(hand)  # None: the arm knows nothing yet
        skill.carry_ball_to(body, q if command is None else command)
        row = look(world, hand)
        if row is None:
            cancelled += 1
        else:
            rows.append(row)
        if tick:
            tick(1)
    return Collected(np.vstack([layout.empty(), *rows]), cancelled)


class EyeHandSkill(Skill):
    """The head map and its links to the arm's Cartesian (hand position) map.

    Args:
        arm: the arm skill whose maps are transferred and whose Cartesian map is linked to.
        gaze: the gaze skill that centres the hand and the ball.
        rng: the random streams (the head map and the memory draw from their own), or one
            generator they share.
        epochs: GWR epochs per :meth:`learn`.
        readout: how the links are read out (a two-eyed one reads this monocular skill as
            ``local`` does; :class:`~nico_life.skills.stereo.StereoEyeHandSkill` adds the second
            eye).
        experience_capacity: samples remembered for the local readout and replay.
    """

    name = EYE_HAND.name
    layout = ExperienceLayout(hand_cm=3, arm_deg=4, head_deg=2)
    supersede = ("head_deg", SUPERSEDE_DEG)  # on a table a line of sight is a place
    surprise_floor = 0.75  # cm: the estimate is good to ~0.5 cm

    def __init__(self, arm: ArmSkill, gaze: GazeSkill, *, rng: "Streams | np.random.Generator",
                 epochs: int = 40, readout: Readout = PaperReadout(),
                 experience_capacity: int = 50_000):
        streams = as_streams(rng)
        self.arm, self.gaze = arm, gaze
        self.head = GWR(2, replace(HEAD_PARAMS, epochs=epochs), rng=streams("map:eye_hand_head"))
        self.assoc = Association(self.head, arm.sensory)
        self.head_model = NeuronModels(self.head, 3, MAPPING_PARAMS)  # the hand each looks at
        self.memory = ExperienceBuffer(self.layout, capacity=experience_capacity,
                                       rng=streams(f"experience:{self.name}"),
                                       supersede=self.supersede)
        self.readout = readout

    def _bind(self, readout: Readout) -> None:
        # a local readout regresses on the remembered samples
        self._estimate = readout.mapping(self.assoc, k=12, models=self.head_model,
                                         samples=lambda: self.remembered("head_deg", "hand_cm"))

    def maps(self) -> dict[str, GWR]:
        return {"eye_hand_head": self.head}

    def models(self) -> dict[str, NeuronModels]:
        return {"eye_hand_head": self.head_model}

    def links(self) -> tuple[Link, ...]:
        return (Link(self.name, self.assoc, "eye_hand_head", "arm_sensory"),)

    def collect(self, world: World, iterations: int, *, tick: Tick = None) -> Collected:
        """Babble the arm in the world's workspace and centre the hand with the gaze skill;
        rows (hand_cm, arm_deg, head_deg) of the iterations not cancelled."""
        return babble_with_ball(self, world, iterations, self._look_at_hand, tick=tick)

    def _look_at_hand(self, world: World, aimed_cm: np.ndarray | None = None, *,
                      search: bool = True) -> np.ndarray | None:
        """Centre the ball in the hand (``search``: searching the scene when it is out of view);
        the row, or None when the eyes cannot centre it (or, sensing, cannot place it:
        :meth:`~nico_life.skills.world.World.holding_hand_cm`)."""
        body = world.body
        view = self.centred_view(world, search=search)
        if view is None:
            return None
        hand = world.holding_hand_cm(eyes=self.readout.eyes, fresh=False)
        if hand is None:
            return None
        return self.layout.join(hand_cm=hand, arm_deg=arm_angles(body), **view.fields())

    def carry_ball_to(self, body, command: np.ndarray) -> None:
        """Hold the ball in the open hand and move the arm to ``command`` (degrees); the move is
        proprioceptive evidence of which joints obey."""
        body.place_ball_in_hand()
        before = arm_angles(body)
        self.arm.health.observe(before, command, self.arm.move(body, command))

    def looked_at(self, world: World, s: np.ndarray) -> np.ndarray:
        """The head angles that centre a ball seen at ``s`` now: when the readout refines looks,
        the present angles plus the gaze skill's change for what is left of the offset (the gaze
        accepts up to 0.75 px, about a centimetre on the table); otherwise the angles."""
        head = head_angles(world.body)
        if not self.readout.refines_look:
            return head
        return head + self.gaze.command(np.asarray(s, np.float64))

    def view(self, world: World, s: np.ndarray) -> View | None:
        """The view of a look that centred the ball at ``s`` (one eye: its head angles; sighted
        by the ball's outline when the readout :attr:`~Readout.sights_outline`, the centroid
        ``s`` when the outline is too little); None when the look gives no usable view."""
        if self.readout.sights_outline:
            outline = world.eye.outline(eye="right")
            s = s if outline is None else outline
        return View(self.looked_at(world, s))

    def centred_view(self, world: World, *, search: bool = True) -> View | None:
        """Centre the ball with the gaze skill (``search``: :meth:`~nico_life.skills.gaze.
        GazeSkill.centre`'s) and take the view; None when either fails."""
        s = self.gaze.centre(world, search=search)
        return None if s is None else self.view(world, s)

    def learn(self, rows: np.ndarray, *, epochs: int | None = None) -> None:
        """Transfer: the arm learns the hand positions and joints; the head map learns the gaze
        directions; then the head -> hand links (when the readout reads links); the rows are
        remembered (an empty head map's first single row is only remembered: :meth:`starts`)."""
        if len(rows):
            f = self.fields(rows)
            self.arm.learn(self.arm.layout.join(hand_cm=f["hand_cm"], arm_deg=f["arm_deg"]),
                           epochs=epochs)
            if not self.starts(rows):
                self.memory.add(rows)
                return
            self.head.fit(f["head_deg"], epochs)
            self.teach_links(self.assoc, f["head_deg"], f["hand_cm"])
            self.teach_models(self.head_model, f["head_deg"], f["hand_cm"])
            self.memory.add(rows)

    def replay(self, rows: np.ndarray, *, epochs: int) -> None:
        """The head map replays; the arm replays its own memory (which holds these poses)."""
        if self.starts(rows):
            self.head.fit(self.fields(rows)["head_deg"], epochs)

    def prediction_errors(self, rows: np.ndarray) -> np.ndarray:
        """How far the estimate of each new row's view is from where its ball lay, cm."""
        if not len(self.memory):
            return np.full(len(rows), np.nan)
        f = self.fields(rows)
        views = [View(**{k: f[k][i] for k in f if k not in ("hand_cm", "arm_deg")})
                 for i in range(len(rows))]
        return np.array([np.linalg.norm(self.estimate(v) - h) for v, h in zip(views, f["hand_cm"])])

    def estimate(self, view: View) -> np.ndarray:
        """Where the hand should go (cm) for a ball seen as ``view``."""
        return self._estimate(np.asarray(view.head_deg, np.float64)[None])[0]
