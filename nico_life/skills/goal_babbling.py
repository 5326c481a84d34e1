"""Goal babbling: practice that aims at goals in the sensed space and learns from where it lands.

Rolf, Steil & Gienger's online goal babbling bootstraps an inverse model from its first motion:
pick a goal among the outcomes, try it with the inverse as it is now (plus exploratory noise),
and learn the pair (where it landed, what was commanded), which is exact whatever the goal was.
The goals come from an :class:`~nico_life.skills.tools.interest.Interest` model over the sensed
space (learning progress by region, or uniform goals: ``schedule.goals: interest | random``), so
the motions go where the inverse is still improving. Two skills practise so:

- **gaze**, goals in the right eye's image: the experimenter holds the ball at the image's centre
  (:meth:`~nico_life.senses.Senses.show_ball`), the head turns by what would bring a ball seen
  at the goal back to the centre, reversed (the gaze skill's own change, negated: nothing before
  its first motion), and every stop of the motion that sees the ball is a row (where it is seen,
  the change that centres it: the paper's samples, from one motion instead of two, as the head
  starts where the last one left it);
- **eye-hand**, goals where the hand may go (on the table's plane, or anywhere in free space):
  the hand carries the ball to the arm's joints for the goal (on a table: above it) and, as the
  table practice does (:class:`~nico_life.skills.practice.TablePractice`), puts it down there
  (on a table: comes down onto it until touch says it is down) or lets it go (free space), then
  withdraws and looks where it let go; the eyes place the ball (``sensing: simulator``: the
  physics reports the hand holding it). A row for the eye-hand skill and through it the arm,
  whatever the goal was; the miss from the goal is the interest's measure.

The exploratory noise scales with the region's latest error (:data:`ARM_NOISE_DEG_PER_CM`), from
:data:`ARM_NOISE_MAX_DEG` when nothing is known to :data:`ARM_NOISE_MIN_DEG`; the gaze's, as the
arm's, with its error in pixels.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from nico_life.body import HEAD
from nico_life.skills.base import Collected, Tick, World
from nico_life.skills.eye_hand import EyeHandSkill, head_angles
from nico_life.skills.gaze import BALL_DEPTH_CM, MAX_CHANGE_DEG, GazeSkill, swing
from nico_life.skills.tools.interest import Interest
from nico_life.skills.tools.workspace import TABLE_BALL_Z_CM, joint_bounds, sample_arm_configs
from nico_life.vision import SMALL_HEIGHT, SMALL_WIDTH

__all__ = ["ARM_NOISE_DEG_PER_CM", "ARM_NOISE_MAX_DEG", "ARM_NOISE_MIN_DEG", "GoalBabbling",
           "hand_goal_box"]

ARM_NOISE_MIN_DEG, ARM_NOISE_MAX_DEG = 1.0, 15.0  # each joint's exploratory noise (s.d.)
ARM_NOISE_DEG_PER_CM = 1.5  # ... grows with the region's latest miss
GAZE_NOISE_MIN_DEG, GAZE_NOISE_MAX_DEG = 0.5, 8.0
GAZE_NOISE_DEG_PER_PX = 0.4
MISSED_CM = 20.0  # the error of an attempt whose hand the eyes could not place
MISSED_PX = 40.0  # ... whose ball the eye lost
GAZE_SAMPLES_PER_MOTION = 6  # stops that record a row on a gaze goal's motion (the paper's 6.41)
# a practice look stops centring this near the image centre (the readout refines the head
# angles by the gaze's change for what is left; 0.75 px, the reaches' and the probe's, costs
# 1.4 saccades a look): 14 seeds from nothing, 95 % after 251 motions at the median
PRACTICE_CENTRED_PX = 2.0
HEAD_WANDER = 0.6  # the head goes back near the middle when it is this far to a limit
HAND_CELLS = {"table": (4, 4, 1), "free": (3, 3, 3)}
GAZE_CELLS = (4, 3)
_GAZE_MARGIN_PX = 6.0


@lru_cache(maxsize=None)
def hand_goal_box(workspace: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The box hand goals are drawn from (cm, torso frame): the 2nd to 98th percentiles of the
    workspace's reachable, visible hand positions (the URDF's kinematics, a fixed draw); on the
    table its height is the resting ball's."""
    _, hands, _ = sample_arm_configs(np.random.default_rng(0), 2000, workspace)
    low, high = np.percentile(hands, 2, axis=0), np.percentile(hands, 98, axis=0)
    if workspace == "table":
        low[2] = high[2] = TABLE_BALL_Z_CM
    return tuple(map(float, low)), tuple(map(float, high))


def _noise(latest: float | None, per: float, lo: float, hi: float) -> float:
    return hi if latest is None else float(np.clip(per * latest, lo, hi))


class GoalBabbling:
    """The goal-directed practice of the gaze and eye-hand skills of one NICO.

    Args:
        gaze: the gaze skill.
        eye_hand: the eye-hand skill (its arm moves, its gaze centres).
        workspace: where the hand's goals lie (``table`` or ``free``).
        mode: ``interest`` or ``random`` (:mod:`~nico_life.skills.tools.interest`).
    """

    def __init__(self, gaze: GazeSkill, eye_hand: EyeHandSkill, *, workspace: str, mode: str):
        self.gaze_skill, self.eye_hand = gaze, eye_hand
        self.mode = mode
        low, high = hand_goal_box(workspace)
        self.hand_goals = Interest(low, high, HAND_CELLS[workspace], mode=mode)
        m = _GAZE_MARGIN_PX
        self.gaze_goals = Interest((m, m), (SMALL_WIDTH - 1 - m, SMALL_HEIGHT - 1 - m),
                                   GAZE_CELLS, mode=mode)

    # ------------------------------------------------------------------------------- gaze
    def gaze(self, world: World, iterations: int, *, tick: Tick = None) -> Collected:
        """``iterations`` gaze goals; rows (ball_px, head_change_deg) as the gaze skill's."""
        skill = self.gaze_skill
        body, rng = world.body, world.rng
        lo, hi = joint_bounds(HEAD)
        S, M = [], []
        for _ in range(iterations):
            start = head_angles(body)
            if np.any(np.abs(start) > HEAD_WANDER * np.minimum(-lo, hi)):
                body.move_to(dict(zip(HEAD, 0.3 * rng.uniform(lo, hi))))  # back near the middle
                start = head_angles(body)
            world.show_ball(rng.uniform(*BALL_DEPTH_CM))
            goal = self.gaze_goals.choose(rng)
            latest = self._latest(self.gaze_goals, goal)
            if skill.knows_nothing:  # nothing to invert yet: the paper's random change
                change = rng.uniform(-MAX_CHANGE_DEG, MAX_CHANGE_DEG)
            else:  # to see it at the goal: the change that would centre a ball there, reversed
                change = -skill.command(goal) + rng.normal(0.0, _noise(
                    latest, GAZE_NOISE_DEG_PER_PX, GAZE_NOISE_MIN_DEG, GAZE_NOISE_MAX_DEG), 2)
            seen = swing(world, start, np.clip(start + change, lo, hi), GAZE_SAMPLES_PER_MOTION,
                         S, M)
            self.gaze_goals.update(goal, MISSED_PX if seen is None else
                                   float(np.linalg.norm(seen - goal)))
            if tick:
                tick(1)
        return Collected(skill.layout.join(ball_px=S, head_change_deg=M))

    # --------------------------------------------------------------------------- eye-hand
    def hand(self, world: World, iterations: int, *, aim, look, tick: Tick = None) -> Collected:
        """``iterations`` hand goals; rows (hand_cm, arm_deg, head_deg[, disparity_px]) as the
        eye-hand skill's, of the attempts whose ball the eyes centred and placed.

        Args:
            aim: ``aim(goal)``: the joints the arm's inverse gives for a goal (on a table: above
                it, where a put-down starts).
            look: ``look(world, goal)``: the row of the ball the hand holds there (put down at
                the goal, let go, seen), or None.
        """
        eh = self.eye_hand
        body, rng = world.body, world.rng
        lo, hi = joint_bounds()
        rows, cancelled = [], 0
        if self.gaze_skill.knows_nothing:  # no look could centre the ball: no attempt yet
            return Collected(eh.layout.empty(), iterations)
        for _ in range(iterations):
            goal = self.hand_goals.choose(rng)
            sd = _noise(self._latest(self.hand_goals, goal), ARM_NOISE_DEG_PER_CM,
                        ARM_NOISE_MIN_DEG, ARM_NOISE_MAX_DEG)
            if eh.arm.knows_nothing:  # its first motions: a posture of the workspace's pool
                command = world.poses.draw(1)[0][0]
            else:  # the inverse as it is now, and exploratory noise
                command = np.clip(aim(goal) + rng.normal(0.0, sd, len(lo)), lo, hi)
            eh.carry_ball_to(body, command)
            with self.gaze_skill.centring_within(PRACTICE_CENTRED_PX):
                row = look(world, goal)
            if row is None:
                cancelled += 1
                self.hand_goals.update(goal, MISSED_CM)
            else:
                hand = eh.fields(row[None])["hand_cm"][0]
                self.hand_goals.update(goal, float(np.linalg.norm(hand - goal)))
                rows.append(row)
            if tick:
                tick(1)
        return Collected(np.vstack([eh.layout.empty(), *rows]), cancelled)

    @staticmethod
    def _latest(interest: Interest, goal: np.ndarray) -> float | None:
        """The latest error in the goal's region (None: never tried)."""
        e = interest.errors[interest.region_of(goal)]
        return e[-1] if e else None

    # ------------------------------------------------------------------------------ state
    def get_state(self) -> dict:
        return {"hand": self.hand_goals.get_state(), "look": self.gaze_goals.get_state()}

    def set_state(self, state: dict) -> None:
        self.hand_goals.set_state(state.get("hand", {}))
        self.gaze_goals.set_state(state.get("look", {}))
