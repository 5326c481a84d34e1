"""Arm control: from a hand position (cm, torso frame) to the right arm's four joint angles.

Babbling (paper IV-C2): random joint values within the practical limits; each motion from one pose
to the next passes through intermediate poses, each settled and recorded as (hand position, joint
angles), which is how 1000 motions give about 14,910 samples. Every move is also proprioceptive
evidence of which joints obey (:class:`~nico_life.skills.tools.health.JointHealth`).

Experience rows (:data:`ArmSkill.layout`):

| field | width | unit | what |
|---|---|---|---|
| ``hand_cm`` | 3 | cm, torso frame (x forward, y left, z up) | the grasp point |
| ``arm_deg`` | 4 | degrees (r_shoulder_z, r_shoulder_y, r_arm_x, r_elbow_y) | the joints reached |

Maps: ``arm_sensory`` (hand_cm; a_T 0.5, h_T 0.7) and ``arm_motor`` (arm_deg; a_T 0.1, h_T 0.5),
linked by the association ``arm``.
"""

from __future__ import annotations

import numpy as np

from nico_life.body import RIGHT_ARM
from nico_life.gwr import GWRParams
from nico_life.skills.base import Collected, MapPairSkill, Tick, World
from nico_life.skills.catalog import ARM
from nico_life.skills.gaze import spread
from nico_life.skills.tools.health import JointHealth
from nico_life.skills.tools.readouts import Readout
from nico_life.skills.tools.workspace import joint_bounds
from nico_life.store.experience import ExperienceLayout

__all__ = ["ArmSkill", "SENSORY_PARAMS", "MOTOR_PARAMS", "ARM_SAMPLES", "REST_POSE", "arm_angles"]

SENSORY_PARAMS = GWRParams(0.5, 0.7)
MOTOR_PARAMS = GWRParams(0.1, 0.5)
ARM_SAMPLES = 14910  # the paper's interpolated data set size for 1000 babbling motions
REST_POSE = dict.fromkeys(RIGHT_ARM, 0.0)  # hanging down, out of the eye's view


def arm_angles(body) -> np.ndarray:
    return body.angles_of(RIGHT_ARM)


class ArmSkill(MapPairSkill):
    """Two GWR maps (hand position in cm; joints in degrees) and their Hebbian links, and the
    proprioceptive record of which joints obey; arguments as
    :class:`~nico_life.skills.base.MapPairSkill`'s."""

    name = ARM.name
    layout = ExperienceLayout(hand_cm=3, arm_deg=4)
    sensory_field, motor_field = "hand_cm", "arm_deg"
    sensory_params, motor_params = SENSORY_PARAMS, MOTOR_PARAMS

    def __init__(self, **kwargs):
        self.health = JointHealth(RIGHT_ARM)
        super().__init__(**kwargs)

    def _bind(self, readout: Readout) -> None:
        # a local readout corrects from the remembered samples nearest the plan
        self._inverse = readout.inverse(self.assoc, *joint_bounds(RIGHT_ARM), neighbours=12,
                                        iterations=5,
                                        samples=lambda: self.remembered("hand_cm", "arm_deg"))

    def get_state(self) -> dict:
        return {"health": self.health.get_state()}

    def set_state(self, state: dict) -> None:
        if "health" in state:
            self.health.set_state(state["health"])

    # ------------------------------------------------------------------------------- babbling
    def collect(self, world: World, iterations: int, *, samples: int | None = None,
                tick: Tick = None) -> Collected:
        """Babble the arm from its rest pose; rows (hand_cm, arm_deg)."""
        body, rng = world.body, world.rng
        body.move_to(REST_POSE)
        if iterations <= 0:
            return Collected(self.layout.empty())
        samples = round(ARM_SAMPLES * iterations / 1000) if samples is None else samples
        lo, hi = joint_bounds(RIGHT_ARM)
        H, Q = [], []
        start = arm_angles(body)
        for k in spread(samples, iterations):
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
        return Collected(self.layout.join(hand_cm=H, arm_deg=Q))

    # -------------------------------------------------------------------------------- control
    def command(self, target_cm: np.ndarray) -> np.ndarray:
        """Joint angles (degrees) that put the hand at ``target_cm``."""
        target = np.asarray(target_cm, np.float64)[None]
        return self._inverse(target, fixed=self.health.stuck())[0]

    def reach(self, body, target_cm: np.ndarray) -> float:
        """Move the hand to the target; return the remaining distance, cm."""
        body.move_to(dict(zip(RIGHT_ARM, self.command(target_cm))))
        return float(np.linalg.norm(body.hand_position_cm() - target_cm))
