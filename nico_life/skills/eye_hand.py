"""Eye-hand coordination: gaze at the ball, then reach for it.

Babbling (paper IV-C3): a random arm command puts the hand (with the ball in its open grasp)
somewhere in the workspace; the gaze skill centres the hand, searching when it is out of view;
iterations whose hand cannot be centred are cancelled and counted. Each kept iteration records
(hand position, arm joints, absolute head joints). A head map (a_T 0.5, h_T 0.9) is linked to the
arm's Cartesian map, and the arm maps keep training on the new data (transfer learning).

Reach: centre the ball -> head joints -> the linked hand position -> the arm skill -> joints.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from nico_life.body import HEAD, RIGHT_ARM, NicoBody
from nico_life.gwr import GWR, GWRParams
from nico_life.hebbian import Association
from nico_life.skills.arm import REST_POSE, ArmSkill, arm_angles
from nico_life.skills.gaze import GazeSkill, Tick
from nico_life.skills.perception import CENTRE_PX, Eye
from nico_life.skills.readout import Blend, check_method
from nico_life.skills.workspace import sample_arm_configs
from nico_life.store.experience import ExperienceBuffer

__all__ = ["EyeHandSkill", "HEAD_PARAMS", "Reach", "SUCCESS_CM"]

HEAD_PARAMS = GWRParams(0.5, 0.9)
SUCCESS_CM = 3.0  # graspable: the hand within 3 cm of the ball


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

    @property
    def success(self) -> bool:
        return self.error_cm <= SUCCESS_CM


def head_angles(body: NicoBody) -> np.ndarray:
    a = body.angles()
    return np.array([a[j] for j in HEAD])


class EyeHandSkill:
    """The head map and its links to the arm's Cartesian (hand position) map.

    Args:
        arm: the arm skill whose maps are transferred and whose Cartesian map is linked to.
        rng: the generator the head map draws from.
        epochs: GWR epochs per :meth:`learn`.
        method: readout, ``paper`` or ``local``.
    """

    def __init__(self, arm: ArmSkill, *, rng: np.random.Generator, epochs: int = 40,
                 method: str = "paper", experience_capacity: int = 50_000):
        self.arm = arm
        self.head = GWR(2, replace(HEAD_PARAMS, epochs=epochs), rng=rng)
        self.assoc = Association(self.head, arm.sensory)
        self.method = check_method(method)
        # (hand cm, arm joints, head joints): the local readout regresses on these samples
        self.memory = ExperienceBuffer(9, capacity=experience_capacity, rng=rng)
        self.rebind()

    def rebind(self) -> None:
        """Point the readout at the current association (after maps were restored)."""
        self._blend = Blend(self.assoc, k=12, samples=lambda: (self.memory.rows[:, 7:],
                                                              self.memory.rows[:, :3]))

    def collect(self, body: NicoBody, eye: Eye, gaze: GazeSkill, rng: np.random.Generator,
                iterations: int, workspace: str, *, tick: Tick = None):
        """Babble the arm in ``workspace`` and centre the hand with the gaze skill.

        Returns:
            (hand positions cm (N, 3), arm joints deg (N, 4), head joints deg (N, 2), cancelled).
        """
        commands, _, _ = sample_arm_configs(rng, iterations, workspace, locked=body.locked())
        H, Q, A = [], [], []
        cancelled = 0
        body.place_ball_in_hand()
        for q in commands:
            before = arm_angles(body)
            body.move_to(dict(zip(RIGHT_ARM, q)))
            self.arm.health.observe(before, q, arm_angles(body))
            if gaze.centre(body, eye) is None:
                cancelled += 1
            else:
                H.append(body.hand_position_cm())
                Q.append(arm_angles(body))
                A.append(head_angles(body))
            if tick:
                tick(1)
        return (np.array(H).reshape(-1, 3), np.array(Q).reshape(-1, 4),
                np.array(A).reshape(-1, 2), cancelled)

    def learn(self, H: np.ndarray, Q: np.ndarray, A: np.ndarray, *,
              epochs: int | None = None) -> None:
        """Transfer: the arm maps keep training on the new data; the head map learns the gaze
        directions; then the head -> hand links."""
        if len(H):
            self.arm.learn(H, Q, epochs=epochs)
            self.head.fit(A, epochs)
            self.assoc.learn(A, H)
            self.memory.add(np.hstack([H, Q, A]))

    def estimate(self, head_deg: np.ndarray) -> np.ndarray:
        """Where the hand should go (cm) for a ball centred at these head angles."""
        head = np.asarray(head_deg, np.float64)[None]
        if self.method == "local":
            return self._blend(head)[0]
        return self.assoc.predict(head)[0]

    def reach(self, body: NicoBody, eye: Eye, gaze: GazeSkill) -> Reach:
        """Look for the ball, centre it, reach for it (the arm starts from its rest pose)."""
        body.move_to(REST_POSE)
        ball = body.ball_position_cm()
        s = gaze.centre(body, eye)
        if s is None:
            return Reach(float(np.linalg.norm(body.hand_position_cm() - ball)), False, np.nan)
        head = head_angles(body)
        before = arm_angles(body)
        command = self.arm.command(self.estimate(head))
        body.move_to(dict(zip(RIGHT_ARM, command)))
        return Reach(float(np.linalg.norm(body.hand_position_cm() - ball)), True,
                     float(np.linalg.norm(s - CENTRE_PX)), before, command, arm_angles(body), head)
