"""Arm control: from a hand position (cm, torso frame) to the right arm's four joint angles.

Babbling (paper IV-C2): random joint values within the practical limits; each motion from one pose
to the next passes through intermediate poses, each settled and recorded as (hand position, joint
angles), which is how 1000 motions give about 14,910 samples.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from nico_life.body import RIGHT_ARM, NicoBody
from nico_life.gwr import GWR, GWRParams
from nico_life.hebbian import Association
from nico_life.skills.gaze import Tick, _spread
from nico_life.skills.health import JointHealth
from nico_life.skills.readout import LocalInverse, check_method
from nico_life.skills.workspace import joint_bounds
from nico_life.store.experience import ExperienceBuffer

__all__ = ["ArmSkill", "SENSORY_PARAMS", "MOTOR_PARAMS", "ARM_SAMPLES", "REST_POSE"]

SENSORY_PARAMS = GWRParams(0.5, 0.7)
MOTOR_PARAMS = GWRParams(0.1, 0.5)
ARM_SAMPLES = 14910  # the paper's interpolated data set size for 1000 babbling motions
REST_POSE = dict.fromkeys(RIGHT_ARM, 0.0)  # hanging down, out of the eye's view


def arm_angles(body: NicoBody) -> np.ndarray:
    a = body.angles()
    return np.array([a[j] for j in RIGHT_ARM])


class ArmSkill:
    """Two GWR maps (hand position in cm; joints in degrees) and their Hebbian links.

    Args:
        rng: the generator every map draws from.
        epochs: GWR epochs per :meth:`learn`.
        method: readout, ``paper`` or ``local`` (see :mod:`nico_life.skills.readout`).
    """

    def __init__(self, *, rng: np.random.Generator, epochs: int = 40, method: str = "paper",
                 experience_capacity: int = 50_000):
        self.sensory = GWR(3, replace(SENSORY_PARAMS, epochs=epochs), rng=rng)
        self.motor = GWR(4, replace(MOTOR_PARAMS, epochs=epochs), rng=rng)
        self.assoc = Association(self.sensory, self.motor)
        self.method = check_method(method)
        # the local readout corrects from neighbouring samples: keep a bounded reservoir of them
        self.memory = ExperienceBuffer(7, capacity=experience_capacity, rng=rng)
        self.health = JointHealth(RIGHT_ARM)
        self.rebind()

    def rebind(self) -> None:
        """Point the readout at the current association (after maps were restored)."""
        self._inverse = LocalInverse(self.assoc, *joint_bounds(RIGHT_ARM), neighbours=12,
                                     iterations=5, samples=lambda: self.experience)

    def collect(self, body: NicoBody, rng: np.random.Generator, iterations: int, *,
                samples: int | None = None, tick: Tick = None) -> tuple[np.ndarray, np.ndarray]:
        """Babble the arm; return (hand positions cm (N, 3), joint angles degrees (N, 4)).

        Every move is also proprioceptive evidence of which joints obey (:attr:`health`).
        """
        samples = round(ARM_SAMPLES * iterations / 1000) if samples is None else samples
        lo, hi = joint_bounds(RIGHT_ARM)
        H, Q = [], []
        start = arm_angles(body)
        for k in _spread(samples, iterations):
            goal = rng.uniform(lo, hi)
            for t in np.arange(1, k + 1) / k:
                before = arm_angles(body)
                command = start + t * (goal - start)
                body.move_to(dict(zip(RIGHT_ARM, command)))
                H.append(body.hand_position_cm())
                Q.append(arm_angles(body))
                self.health.observe(before, command, Q[-1])
            start = Q[-1]
            if tick:
                tick(1)
        return np.array(H).reshape(-1, 3), np.array(Q).reshape(-1, 4)

    def learn(self, H: np.ndarray, Q: np.ndarray, *, epochs: int | None = None) -> None:
        """Train both maps on the samples (continuing them), then link the pairs."""
        if len(H):
            self.sensory.fit(H, epochs)
            self.motor.fit(Q, epochs)
            self.assoc.learn(H, Q)
            self.memory.add(np.hstack([H, Q]))

    @property
    def experience(self) -> tuple[np.ndarray, np.ndarray]:
        """The remembered (hand positions, joint angles) samples."""
        rows = self.memory.rows
        return rows[:, :3], rows[:, 3:]

    def command(self, target_cm: np.ndarray) -> np.ndarray:
        """Joint angles (degrees) that put the hand at ``target_cm``."""
        target = np.asarray(target_cm, np.float64)[None]
        if self.method == "local":
            return self._inverse(target, fixed=self.health.stuck())[0]
        return self.assoc.predict(target)[0]

    def reach(self, body: NicoBody, target_cm: np.ndarray) -> float:
        """Move the hand to the target; return the remaining distance, cm."""
        body.move_to(dict(zip(RIGHT_ARM, self.command(target_cm))))
        return float(np.linalg.norm(body.hand_position_cm() - target_cm))
