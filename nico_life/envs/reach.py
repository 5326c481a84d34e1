"""``nico_life/Reach-v0``: NICO reaching the red ball, as a Gymnasium environment.

One episode is one reach: the ball is placed at a fresh target of the workspace (a point the
whole right arm can put its grasp point on, seen by the right eye; the head turns to centre it
unless the agent moves the head itself), the arm starts from its home pose (every joint at 0°,
hanging), and each action is one physical move of the arm (and the head with ``head=True``) that
the simulator settles before the step returns. The episode terminates when the grasp point is
within 3 cm of the ball's centre (the paper's success) and is truncated after
``max_episode_steps`` moves (50 when made with :func:`gymnasium.make`).

Actions (float32 Box in [-1, 1]; 4 values, 6 with ``head=True``: the arm's r_shoulder_z,
r_shoulder_y, r_arm_x, r_elbow_y, then head_z, head_y):

====================  ============================================================================
``action="delta"``    each value times ``max_delta_deg`` (default 10°) is added to the joint's angle
``action="absolute"`` each value is the joint's target within its range (-1: lower limit, 1: upper)
====================  ============================================================================

Observations, ``obs="state"`` (float32 Box in [-1, 1], 9 values):

=====  ===============  ====================================================================
index  field            value
=====  ===============  ====================================================================
0      ``ball_x``       the ball's centroid in the right eye's 80x60 image, (x - 39.5) / 39.5
1      ``ball_y``       (y - 29.5) / 29.5 (image rows grow downwards); 0 when not seen
2      ``ball_seen``    1 when the right eye sees the ball, else 0
3      ``head_z``       the angle scaled to its range: -1 at -65°, 1 at 65°
4      ``head_y``       -1 at -45°, 1 at 25°
5      ``r_shoulder_z`` -1 at -75°, 1 at 55°
6      ``r_shoulder_y`` -1 at -30°, 1 at 100°
7      ``r_arm_x``      -1 at -118°, 1 at 87°
8      ``r_elbow_y``    -1 at -100°, 1 at 0°
=====  ===============  ====================================================================

``obs="pixels"``: a Dict of ``image`` (the right eye's 80x60 RGB image, uint8 (60, 80, 3)) and
``angles`` (fields 3-8 above, float32).

``obs="goal"``: goal-conditioned, as Gymnasium-Robotics' FetchReach (for hindsight experience
replay): a Dict of ``observation`` (fields 3-8 above), ``achieved_goal`` (the grasp point, m,
torso frame) and ``desired_goal`` (the ball's centre, m); the reward is then sparse,
``compute_reward`` (:meth:`ReachEnv.goal_reward`; only a goal env has it): 0 within 3 cm, else -1.

Reward: minus the grasp point's distance to the ball in cm after the move, plus
:data:`SUCCESS_BONUS` on the move that ends within 3 cm. ``info``: ``distance_cm``,
``is_success``, ``moves`` (physical moves since the last seeded reset: every settled move of
the arm or head, the resets' own included) and ``episode_index`` (the episode's number; not
``episode``, the key of Gymnasium's and SB3's episode statistics). :meth:`ReachEnv.ceiling` says what share of
targets the body can reach at all (a locked joint lowers it).

A scenario (``scenario="scenarios/shoulder_lock.yaml"``) brings its body and world changes: an
event ``at: N`` happens at the reset that starts episode N (episodes count from 0; a
``reset(seed=...)`` starts the scenario over), so a lock lasts across the episodes after it, as in
a continual-learning run. ``reset(options={"target_cm": [x, y, z]})`` places the ball at a given
target (torso frame, cm) instead of a fresh one: an evaluation on held-out targets. ``render_mode="rgb_array"`` renders the third-person scene camera (the
one ``nico-life video`` films).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from nico_life.body.kinematics import HEAD, JOINTS, RIGHT_ARM
from nico_life.body.nico_body import NicoBody
from nico_life.events import event_kind
from nico_life.skills.tools.perception import CENTRE_PX, Eye
from nico_life.skills.tools.reachability import ceiling
from nico_life.skills.tools.trial import SUCCESS_CM
from nico_life.skills.tools.workspace import (WORKSPACES, PosePool, centring_head_angles,
                                              targets_in_region)
from nico_life.vision import SMALL_HEIGHT, SMALL_WIDTH

__all__ = ["ReachEnv", "SUCCESS_BONUS", "STATE_FIELDS"]

SUCCESS_BONUS = 50.0
STATE_FIELDS = ("ball_x", "ball_y", "ball_seen", *HEAD, *RIGHT_ARM)
# the simulated time of one move (a 10-degree change settles in 20 physics steps of 8 ms, the
# median over random moves): a rendered episode plays at the speed NICO moves
MOVE_SECONDS = 0.16


class ReachEnv(gym.Env):
    """NICO's right arm reaching the red ball (see the module's docstring for the spaces).

    Args:
        workspace: ``table`` (targets on the table in front of NICO) or ``free``.
        obs: ``state`` or ``pixels``.
        head: the agent moves the head too (else the head centres the ball at each reset).
        action: ``delta`` (joint changes) or ``absolute`` (joint targets).
        max_delta_deg: the largest change of one ``delta`` action, degrees.
        scenario: a scenario file whose events change the body and the world, by episode.
        render_mode: None or ``rgb_array``.
        render_size: (width, height) of a rendered frame.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": round(1 / MOVE_SECONDS)}

    def __init__(self, *, workspace: str = "table", obs: str = "state", head: bool = False,
                 action: str = "delta", max_delta_deg: float = 10.0,
                 scenario: str | Path | None = None, render_mode: str | None = None,
                 render_size: tuple[int, int] = (640, 480)):
        _choice("workspace", workspace, WORKSPACES)
        _choice("obs", obs, ("state", "pixels", "goal"))
        _choice("action", action, ("delta", "absolute"))
        _choice("render_mode", render_mode, (None, *self.metadata["render_modes"]))
        if not max_delta_deg > 0:
            raise ValueError(f"ReachEnv: max_delta_deg must be positive, got {max_delta_deg!r}")
        self.workspace, self.obs_mode, self.head, self.action_mode = workspace, obs, head, action
        self.max_delta_deg = float(max_delta_deg)
        self.render_mode, self.render_size = render_mode, tuple(render_size)
        self.events = _events_of(scenario)
        self.joints = (*RIGHT_ARM, *HEAD) if head else RIGHT_ARM
        self._lo = np.array([JOINTS[j].lower_deg for j in self.joints])
        self._hi = np.array([JOINTS[j].upper_deg for j in self.joints])
        self._angle_lo = np.array([JOINTS[j].lower_deg for j in (*HEAD, *RIGHT_ARM)])
        self._angle_hi = np.array([JOINTS[j].upper_deg for j in (*HEAD, *RIGHT_ARM)])
        self.action_space = spaces.Box(-1.0, 1.0, (len(self.joints),), np.float32)
        angles = spaces.Box(-1.0, 1.0, (len(HEAD) + len(RIGHT_ARM),), np.float32)
        place = spaces.Box(-2.0, 2.0, (3,), np.float32)  # metres, torso frame
        self.observation_space = {
            "state": spaces.Box(-1.0, 1.0, (len(STATE_FIELDS),), np.float32),
            "pixels": spaces.Dict({
                "image": spaces.Box(0, 255, (SMALL_HEIGHT, SMALL_WIDTH, 3), np.uint8),
                "angles": angles}),
            "goal": spaces.Dict({"observation": angles, "achieved_goal": place,
                                 "desired_goal": place}),
        }[obs]
        if obs == "goal":  # what a goal env offers hindsight relabelling (the others have none)
            self.compute_reward = self.goal_reward
        self.body = NicoBody(table=workspace == "table")
        self._born = self.body.get_state()  # what a seeded reset starts from
        self.eye = Eye(self.body, rng=np.random.default_rng(0))  # its rng: each seeded reset's
        self.target_region: dict | None = None  # what a target_region event sets
        self.moves = 0
        self.episode = -1
        self._applied = 0  # events applied so far (they are sorted by step)
        self._pool: PosePool | None = None

    # ---------------------------------------------------------------------------- the API
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None or self._pool is None:  # a seed starts the life (and scenario) over
            self._start_over()
        self.episode += 1
        while self._applied < len(self.events) and self.events[self._applied].at <= self.episode:
            e = self.events[self._applied]
            event_kind(e.kind).apply(e.args, self)
            self._applied += 1
        given = (options or {}).get("target_cm")
        target = targets_in_region(self._pool, 1, self.target_region)[0] if given is None else \
            np.asarray(given, np.float64).reshape(3)
        self.body.place_ball(target)
        head = {} if self.head else dict(zip(HEAD, self._head_for(target)))
        self._move({**{j: 0.0 for j in RIGHT_ARM}, **head})
        observation = self._observe()
        return observation, self._info(self._distance_cm())

    def step(self, action):
        a = np.clip(np.asarray(action, np.float64).reshape(self.action_space.shape), -1.0, 1.0)
        if self.action_mode == "delta":
            now = np.array([self.body.angles()[j] for j in self.joints])
            targets = np.clip(now + self.max_delta_deg * a, self._lo, self._hi)
        else:
            targets = self._lo + (a + 1.0) / 2.0 * (self._hi - self._lo)
        self._move(dict(zip(self.joints, targets.tolist())))
        d = self._distance_cm()
        success = d <= SUCCESS_CM
        reward = -d + (SUCCESS_BONUS if success else 0.0) if self.obs_mode != "goal" else \
            float(self.goal_reward(self._hand_m(), self._ball_m(), {}))
        return self._observe(), float(reward), bool(success), False, self._info(d)

    def goal_reward(self, achieved_goal, desired_goal, info) -> np.ndarray:
        """``obs="goal"``'s sparse reward, for any batch of goals (what HER relabels with, as
        the env's ``compute_reward``): 0 where the grasp point is within 3 cm of the ball, else
        -1."""
        d = np.linalg.norm(np.asarray(achieved_goal) - np.asarray(desired_goal), axis=-1)
        return np.where(d > SUCCESS_CM / 100.0, -1.0, 0.0).astype(np.float32)

    def render(self):
        if self.render_mode == "rgb_array":
            return self.body.render_scene(width=self.render_size[0], height=self.render_size[1])
        return None

    def close(self) -> None:
        self.body.close()

    # ------------------------------------------------------------------------ what it offers
    def ceiling(self, targets: int = 200, *, seed: int = 0) -> float:
        """The share of ``targets`` fresh targets the arm can bring its grasp point within 3 cm
        of, with its locks (forward kinematics, no learning): what a perfect learner reaches."""
        hand = PosePool(np.random.default_rng(seed), self.workspace).draw(targets)[1]
        return ceiling(hand, **self.body.reach_limits(), within_cm=SUCCESS_CM)

    # ------------------------------------------------------------------------------- inside
    def _start_over(self) -> None:
        for joint in list(self.body.locked()):
            self.body.unlock_joint(joint)
        self.body.set_state(self._born)  # the same physics, to the last bit, after every seed
        # the eye's noise (a sensor_noise event) draws from the episode's generator
        self.eye.rng, self.eye.noise_px, self.target_region = self.np_random, 0.0, None
        self._pool = PosePool(self.np_random, self.workspace)
        self.episode, self._applied, self.moves = -1, 0, 0

    def _head_for(self, target: np.ndarray) -> np.ndarray:
        angles, _ = centring_head_angles(target[None])
        return angles[0]

    def _move(self, targets: dict[str, float]) -> None:
        self.body.move_to(targets)
        self.moves += 1

    def _distance_cm(self) -> float:
        return float(np.linalg.norm(self.body.hand_position_cm() - self.body.ball_position_cm()))

    def _angles(self) -> np.ndarray:
        q = self.body.angles_of((*HEAD, *RIGHT_ARM))
        return (2.0 * (q - self._angle_lo) / (self._angle_hi - self._angle_lo) - 1.0).clip(-1, 1)

    def _hand_m(self) -> np.ndarray:
        return self.body.hand_position_cm() / 100.0

    def _ball_m(self) -> np.ndarray:
        return self.body.ball_position_cm() / 100.0

    def _observe(self):
        if self.obs_mode == "goal":
            return {"observation": self._angles().astype(np.float32),
                    "achieved_goal": self._hand_m().astype(np.float32),
                    "desired_goal": self._ball_m().astype(np.float32)}
        if self.obs_mode == "pixels":
            image = self.body.render_eye(width=SMALL_WIDTH, height=SMALL_HEIGHT)
            return {"image": image, "angles": self._angles().astype(np.float32)}
        xy = self.eye.look()  # the centroid at 80 x 60, with the eye's noise
        ball = np.zeros(3) if xy is None else \
            np.array([*((xy - CENTRE_PX) / CENTRE_PX).clip(-1, 1), 1.0])
        return np.concatenate([ball, self._angles()]).astype(np.float32)

    def _info(self, distance_cm: float) -> dict[str, Any]:
        return {"distance_cm": distance_cm, "is_success": distance_cm <= SUCCESS_CM,
                "moves": self.moves, "episode_index": self.episode}


def _choice(name: str, value, choices) -> None:
    if value not in choices:
        raise ValueError(f"ReachEnv: {name}={value!r}; choose one of {', '.join(map(repr, choices))}")


def _events_of(scenario) -> tuple:
    """The scenario file's events, by step (its other fields are the lifelong agent's)."""
    if scenario is None:
        return ()
    from nico_life.scenario import load_scenario

    return tuple(load_scenario(scenario).events)
