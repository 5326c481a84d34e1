"""NICO's masses and servos, and what gravity asks of them: the statics of a weak servo.

The tables are what the MJCF entity is built from (:mod:`nico_life.body.entity`); the statics run
on forward kinematics alone (no simulator), for thousands of poses at once, so that the ceiling
of a body with a weak servo (:func:`~nico_life.skills.tools.reachability.ceiling`) is as cheap as
a locked one's. ``tests/test_changes.py`` checks them against MuJoCo's own.
"""

from __future__ import annotations

import numpy as np

from nico_life.body.kinematics import JOINTS, frames

__all__ = ["LINK_INERTIA", "ROBOT_SPEED_DEG_S", "ROBOT_SPEED_FRACTION", "SERVO_DAMPING",
           "SERVO_FORCE_NM", "SERVO_KP", "gravity_torque_nm", "holdable"]

# The robot's clock: NICO's own software (nicomotion's setAngle) moves its MX-64 servos at a
# fraction of full speed, moving_speed = 1000 x fraction in pypot's deg/s, and its examples use
# fractions 0.05-0.1 (a 40-degree swing at 0.05 with 2 s waits). A move (NicoBody's clock_s) lasts its longest joint's
# travel at 0.05's 50 deg/s: a lower bound of the robot's time (no acceleration, no waits)
ROBOT_SPEED_FRACTION = 0.05
ROBOT_SPEED_DEG_S = 1000.0 * ROBOT_SPEED_FRACTION

# (mass kg, centre of mass in the link frame m) from NICO's robot description
LINK_INERTIA = {
    "torso": (0.607828, (0.01632, -0.000121, 0.649656)),
    "neck": (0.090439, (0.0, 0.000266, 0.050352)),
    "head": (0.294137, (0.01525, -0.023771, 0.09423)),
    "r_shoulder": (0.084038, (0.005637, 0.000876, 0.033153)),
    "r_collarbone": (0.024811, (0.0, -0.041345, -0.002364)),
    "r_upper_arm": (0.189729, (-0.02306, -0.000321, -0.0866)),
    "r_lower_arm": (0.076793, (0.0, 0.022485, -0.081055)),
    "r_wrist": (0.028397, (0.000031, -0.011056, -0.0675)),
    "r_palm": (0.005332, (-0.029511, 0.002253, -0.023968)),
}

# Position servos: stiff enough that gravity bends a settled joint by well under 0.5 degree,
# damped close to critically for the link's inertia (timestep 8 ms, implicit integration).
SERVO_KP = {"head_z": 20.0, "head_y": 40.0, "r_shoulder_z": 120.0, "r_shoulder_y": 300.0,
            "r_arm_x": 300.0, "r_elbow_y": 120.0}
SERVO_DAMPING = {"head_z": 0.8, "head_y": 1.2, "r_shoulder_z": 2.5, "r_shoulder_y": 5.0,
                 "r_arm_x": 4.0, "r_elbow_y": 1.5}
SERVO_FORCE_NM = 30.0  # every servo's torque limit

# the link each right-arm joint turns (the MJCF body it moves), down the chain
_ARM_LINKS = {"r_shoulder_z": "r_shoulder", "r_shoulder_y": "r_collarbone",
              "r_arm_x": "r_upper_arm", "r_elbow_y": "r_lower_arm", "r_wrist_z": "r_wrist",
              "r_wrist_x": "r_palm"}
_GRAVITY = np.array([0.0, 0.0, -9.81])


def gravity_torque_nm(angles_deg: dict[str, np.ndarray], joint: str) -> np.ndarray:
    """Gravity's torque about ``joint`` (one of the right arm's), N m, for each pose.

    Args:
        angles_deg: the right arm's joints -> (N,) angles in degrees.
        joint: the joint whose servo holds the links below it.

    Returns:
        (N,) torques about the joint's axis (positive: gravity turns it the positive way).
    """
    chain = list(_ARM_LINKS)
    below = chain[chain.index(joint):]
    tf = frames(angles_deg, joints=(chain[-1],))
    R, p = tf[joint]
    axis = R @ np.asarray(JOINTS[joint].axis, np.float64)
    torque = np.zeros(len(p))
    for name in below:
        mass, com = LINK_INERTIA[_ARM_LINKS[name]]
        Rl, pl = tf[name]
        lever = pl + Rl @ np.asarray(com) - p
        torque += np.einsum("ij,ij->i", axis, np.cross(lever, mass * _GRAVITY))
    return torque


def holdable(angles_deg: dict[str, np.ndarray], strength: dict[str, float]) -> np.ndarray:
    """Which poses the servos can hold at rest, their stiffness scaled by ``strength``
    ({joint: share}).

    A position servo of stiffness ``kp * share`` holds its joint where its command minus the
    angle, times the stiffness, balances gravity: the pose is holdable when the command it needs
    lies within the joint's range (and the torque within the servo's limit).

    Returns:
        (N,) booleans.
    """
    n = len(next(iter(angles_deg.values())))
    ok = np.ones(n, bool)
    for joint, share in strength.items():
        if joint not in _ARM_LINKS or share >= 1.0:
            continue
        tau = gravity_torque_nm(angles_deg, joint)
        spec = JOINTS[joint]
        command = np.asarray(angles_deg[joint]) + np.rad2deg(tau / (SERVO_KP[joint] * share))
        ok &= (np.abs(tau) <= SERVO_FORCE_NM) & \
            (command >= spec.lower_deg) & (command <= spec.upper_deg)
    return ok
