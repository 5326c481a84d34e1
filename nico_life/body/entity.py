"""The NICO robot as an MJCF entity (dm_control.mjcf): torso, head with the two eye cameras,
the right arm with an open hand, a fixed left arm.

Joint origins, axes and practical ranges come from :mod:`nico_life.body.kinematics`; masses and
centres of mass are NICO's official figures. Geoms are simple shapes that never collide: the paper's
babbling moves the arm freely, and a collision would make the reached angle depend on the path.
"""

from __future__ import annotations

import mujoco
import numpy as np
from dm_control import mjcf

from nico_life.body.kinematics import (GRASP_IN_PALM, HEAD, JOINTS, LEFT_EYE_IN_HEAD, RIGHT_ARM,
                                       RIGHT_EYE_IN_HEAD, rpy_matrix, tool_tip_in_palm)
from nico_life.body.mechanics import LINK_INERTIA, SERVO_DAMPING, SERVO_FORCE_NM, SERVO_KP

__all__ = ["NicoEntity", "EYE_FOVY_DEG", "EYE_WIDTH", "EYE_HEIGHT", "OUT_OF_SIGHT_GROUP",
           "TOOL_GROUP", "TOOL_RADIUS_M"]

EYE_WIDTH, EYE_HEIGHT = 640, 480
# the eye's field of view is not documented for the hardware; the simulator the paper used
# defaults to 60 degrees across the wider side, 47 degrees vertical at 4:3
EYE_FOVY_DEG = 47.0

WHITE = (0.92, 0.92, 0.90, 1.0)
GREY = (0.45, 0.47, 0.50, 1.0)
DARK = (0.15, 0.15, 0.17, 1.0)

ARMATURE = 0.01  # rotor inertia of the Dynamixel servos, also keeps small links stable
# a backlash joint's own damping and inertia: a few per cent of a servo's, so that the slack
# stays a free play the links' weight takes up, and the integration stays stable
SLACK_DAMPING, SLACK_ARMATURE = 0.005, 0.0005


def _quat(rpy) -> np.ndarray:
    """URDF roll-pitch-yaw as a MuJoCo quaternion (w, x, y, z)."""
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, rpy_matrix(rpy).ravel())
    return q


def _inertial(body, link: str, size: float) -> None:
    mass, com = LINK_INERTIA[link]
    i = mass * size * size / 6.0  # a cube of edge `size`: close enough for servo dynamics
    body.add("inertial", pos=com, mass=mass, diaginertia=[i, i, i])


# Geoms no eye ever sees (segmentation renders of both eyes over 1500 head and arm poses,
# the joint limits' corners among them): the body below and behind the eyes, the head around
# them. The eyes' renderers skip this group (half the geoms an eye's render call would draw);
# the scene camera for people draws it.
OUT_OF_SIGHT_GROUP = 2
# The stick NICO may hold (a scenario's ``tool`` event): drawn only while it is held, so a body
# without one renders exactly as before. Its length is set at run time (NicoBody.set_tool).
TOOL_GROUP = 3
TOOL_RADIUS_M = 0.006
TOOL_COLOUR = (0.55, 0.38, 0.20, 1.0)  # wood: nothing like the ball's red


def _geom(body, *, seen: bool = True, **kw):
    return body.add("geom", contype=0, conaffinity=0, group=1 if seen else OUT_OF_SIGHT_GROUP, **kw)


class NicoEntity:
    """The robot's MJCF model. Attach :attr:`mjcf_model` to an arena.

    The root body is NICO's ``torso:11`` frame, so positions in the arena's frame are positions in
    NICO's torso frame when the arena puts the robot at its origin.

    Args:
        servos: the servos of a reality profile (:class:`~nico_life.body.reality.
            ServoBehaviour`): their stiffness, damping, friction, armature and torque, and a
            backlash joint after each servo's (the link's slack on the encoder's shaft); None
            builds the ideal servos of :mod:`~nico_life.body.mechanics`.
    """

    def __init__(self, *, servos=None):
        self.servos = servos
        self.mjcf_model = mjcf.RootElement(model="nico")
        self.mjcf_model.compiler.angle = "radian"
        self.joints: dict[str, mjcf.Element] = {}
        self.actuators: dict[str, mjcf.Element] = {}
        torso = self.mjcf_model.worldbody.add("body", name="torso")
        _inertial(torso, "torso", 0.15)
        self._build_torso(torso)
        self._build_head(torso)
        self._build_right_arm(torso)
        self._build_left_arm(torso)

    def _joint(self, body, name: str):
        spec = JOINTS[name]
        lo, hi = np.deg2rad([spec.lower_deg, spec.upper_deg])
        real = self.servos
        joint = body.add("joint", name=name, type="hinge", axis=spec.axis, range=[lo, hi],
                         limited=True,
                         damping=SERVO_DAMPING[name] if real is None else real.damping_nm_s_per_rad,
                         armature=ARMATURE if real is None else real.armature_kg_m2,
                         frictionloss=0.0 if real is None else real.friction_nm)
        self.joints[name] = joint
        kp, force = (SERVO_KP[name], SERVO_FORCE_NM) if real is None else \
            (real.stiffness_nm_per_rad, real.torque_limit_nm)
        self.actuators[name] = self.mjcf_model.actuator.add(
            "position", name=name, joint=joint, kp=kp, ctrlrange=[lo, hi],
            ctrllimited=True, forcerange=[-force, force], forcelimited=True)
        if real is not None and real.backlash_deg > 0:
            # the link's slack on the shaft the encoder reads: a free joint of +-half the slack
            half = np.deg2rad(real.backlash_deg) / 2
            body.add("joint", name=f"{name}_slack", type="hinge", axis=spec.axis,
                     range=[-half, half], limited=True, damping=SLACK_DAMPING,
                     armature=SLACK_ARMATURE)
        # inactive until the joint is locked (a damaged servo): then q = polycoef[0]
        self.mjcf_model.equality.add("joint", name=f"lock_{name}", joint1=joint,
                                     polycoef=[0, 0, 0, 0, 0], active=False)
        return joint

    def _child(self, parent, name: str, link: str):
        spec = JOINTS[name]
        return parent.add("body", name=link, pos=spec.xyz, quat=_quat(spec.rpy))

    def _build_torso(self, torso) -> None:
        _geom(torso, name="torso", type="box", size=[0.06, 0.075, 0.12], pos=[0.0, 0.0, 0.63],
              rgba=WHITE, seen=False)
        _geom(torso, name="hips", type="box", size=[0.06, 0.08, 0.04], pos=[0.0, 0.0, 0.47],
              rgba=GREY, seen=False)
        for side, y in (("r", -0.05), ("l", 0.05)):  # thighs along the seat, shanks hanging
            _geom(torso, name=f"{side}_thigh", type="capsule", size=[0.035],
                  fromto=[0.0, y, 0.44, 0.2, y, 0.44], rgba=WHITE, seen=False)
            _geom(torso, name=f"{side}_shank", type="capsule", size=[0.03],
                  fromto=[0.2, y, 0.44, 0.22, y, 0.2], rgba=WHITE, seen=False)
        _geom(torso, name="neck_base", type="cylinder", size=[0.025, 0.01],
              pos=[0.0, 0.0, 0.755], rgba=GREY, seen=False)

    def _build_head(self, torso) -> None:
        neck = self._child(torso, "head_z", "neck")
        _inertial(neck, "neck", 0.05)
        self._joint(neck, "head_z")
        _geom(neck, name="neck", type="capsule", size=[0.02], fromto=[0, 0, 0.0, 0, 0, 0.07],
              rgba=GREY, seen=False)
        head = self._child(neck, "head_y", "head")
        _inertial(head, "head", 0.15)
        self._joint(head, "head_y")
        # The face ends 2 mm behind the eye so that the camera never looks out through the head.
        _geom(head, name="head", type="ellipsoid", size=[0.068, 0.075, 0.1],
              pos=[0.0, RIGHT_EYE_IN_HEAD[1] + 0.035, 0.095], rgba=WHITE, seen=False)
        # MuJoCo cameras look along their -z with +y up: x_cam = -y_head, y_cam = +z_head. The
        # two eyes look straight ahead, parallel (no vergence), with the same intrinsics.
        for name, pos in (("right_eye", RIGHT_EYE_IN_HEAD), ("left_eye", LEFT_EYE_IN_HEAD)):
            lens = np.add(pos, (-0.008, 0.0, 0.0))  # behind the camera, not around it
            _geom(head, name=f"{name}_lens", type="sphere", size=[0.006], pos=lens, rgba=DARK,
                  seen=False)
            head.add("camera", name=name, pos=pos, xyaxes=[0, -1, 0, 0, 0, 1], fovy=EYE_FOVY_DEG)
            head.add("site", name=name, pos=pos, size=[0.004], group=4)

    def _build_right_arm(self, torso) -> None:
        shoulder = self._child(torso, "r_shoulder_z", "r_shoulder")
        _inertial(shoulder, "r_shoulder", 0.05)
        self._joint(shoulder, "r_shoulder_z")
        shoulder.add("site", name="r_shoulder", size=[0.005], group=4)
        _geom(shoulder, name="r_shoulder", type="cylinder", size=[0.03, 0.02], pos=[0, -0.01, 0.02],
              rgba=WHITE, seen=False)
        collar = self._child(shoulder, "r_shoulder_y", "r_collarbone")
        _inertial(collar, "r_collarbone", 0.04)
        self._joint(collar, "r_shoulder_y")
        _geom(collar, name="r_collarbone", type="capsule", size=[0.025],
              fromto=[0, 0, 0, *JOINTS["r_arm_x"].xyz], rgba=GREY)
        upper = self._child(collar, "r_arm_x", "r_upper_arm")
        _inertial(upper, "r_upper_arm", 0.17)
        self._joint(upper, "r_arm_x")
        _geom(upper, name="r_upper_arm", type="capsule", size=[0.028],
              fromto=[0, 0, -0.01, *np.add(JOINTS["r_elbow_y"].xyz, (0, 0, 0.01))], rgba=WHITE)
        lower = self._child(upper, "r_elbow_y", "r_lower_arm")
        _inertial(lower, "r_lower_arm", 0.13)
        self._joint(lower, "r_elbow_y")
        lower.add("site", name="r_elbow", size=[0.005], group=4)
        wrist_z = JOINTS["r_wrist_z"].xyz
        _geom(lower, name="r_lower_arm", type="capsule", size=[0.024],
              fromto=[0, 0, 0, *wrist_z], rgba=WHITE)
        wrist = self._child(lower, "r_wrist_z", "r_wrist")
        _inertial(wrist, "r_wrist", 0.07)
        _geom(wrist, name="r_wrist", type="capsule", size=[0.02],
              fromto=[0, 0, 0, *JOINTS["r_wrist_x"].xyz], rgba=WHITE)
        palm = self._child(wrist, "r_wrist_x", "r_palm")
        _inertial(palm, "r_palm", 0.04)
        palm.add("site", name="r_wrist", size=[0.005], group=4)
        palm.add("site", name="r_grasp", pos=GRASP_IN_PALM, size=[0.005], group=4)
        # the stick: 10 cm at build time, resized by NicoBody.set_tool; massless (the palm's
        # inertia is given), so holding it changes no physics
        palm.add("site", name="r_tool_tip", pos=tool_tip_in_palm(10.0), size=[0.005], group=4)
        palm.add("geom", name="r_tool", type="capsule", size=[TOOL_RADIUS_M], contype=0,
                 conaffinity=0, group=TOOL_GROUP, rgba=TOOL_COLOUR, mass=0,
                 fromto=[*GRASP_IN_PALM, *tool_tip_in_palm(10.0)])
        # an open hand: the palm plate behind the grasp point, fingers and thumb spread around it
        _geom(palm, name="r_palm", type="box", size=[0.025, 0.006, 0.03],
              pos=[-0.018, -0.004, -0.025], rgba=WHITE)
        for name, x in (("r_index", -0.001), ("r_ring", -0.036)):
            _geom(palm, name=name, type="capsule", size=[0.007],
                  fromto=[x, 0.0, -0.05, x, 0.018, -0.085], rgba=WHITE)
        _geom(palm, name="r_thumb", type="capsule", size=[0.007],
              fromto=[-0.0275, 0.02, -0.008, -0.02, 0.045, -0.02], rgba=WHITE)

    def _build_left_arm(self, torso) -> None:
        # mirror of the right arm hanging at q = 0; it never moves in the paper's experiments
        y0, z0 = 0.05, 0.749
        _geom(torso, name="l_upper_arm", type="capsule", size=[0.028],
              fromto=[0.05, y0 + 0.1, z0 - 0.01, 0.05, y0 + 0.12, z0 - 0.17], rgba=WHITE,
              seen=False)
        _geom(torso, name="l_lower_arm", type="capsule", size=[0.024],
              fromto=[0.05, y0 + 0.12, z0 - 0.17, 0.06, y0 + 0.11, z0 - 0.36], rgba=WHITE,
              seen=False)


ALL_JOINTS = HEAD + RIGHT_ARM
