"""``lock_joint: {joint, angle_deg}``: a servo stuck at an angle (the paper's locked shoulder)."""

from __future__ import annotations

from nico_life.body.kinematics import JOINTS
from nico_life.events.base import EventKind, number_label
from nico_life.events.joints import joint_arg
from nico_life.yaml_checks import Checker, required_fields

__all__ = ["LockJoint"]


class LockJoint(EventKind):
    kind = "lock_joint"
    arguments = "``joint``, ``angle_deg``"
    does = "the joint's servo stuck at the angle (the paper's locked shoulder)"
    on_ceiling = "lowers it: the arm with that joint fixed (forward kinematics)"

    def parse(self, ck: Checker, node, where: str) -> dict | None:
        f = required_fields(ck, node, where, ("joint", "angle_deg"))
        joint = joint_arg(ck, f, where)
        angle = ck.number(f["angle_deg"], f"{where}.angle_deg") if "angle_deg" in f else None
        if joint and angle is not None:
            spec = JOINTS[joint]
            if not spec.lower_deg <= angle <= spec.upper_deg:
                ck.error(f["angle_deg"], f"{where}.angle_deg", f"{angle} degrees is outside "
                         f"{joint}'s range [{spec.lower_deg}, {spec.upper_deg}]")
                return None
        return None if joint is None or angle is None else {"joint": joint, "angle_deg": angle}

    def label(self, args: dict) -> str:
        return f"lock {args['joint']} at {number_label(args['angle_deg'])}°"

    def apply(self, args: dict, subject) -> None:
        subject.body.lock_joint(args["joint"], args["angle_deg"])

    def about(self, args: dict) -> str:
        return args["joint"]
