"""``weak_joint: {joint, strength}``: a servo's stiffness scaled by ``strength`` in (0, 1]; under
gravity the joint stops short of its command (its encoder reads where it is)."""

from __future__ import annotations

from nico_life.events.base import RepairedByZero, event_fields, number_label, ranged
from nico_life.events.joints import joint_arg
from nico_life.yaml_checks import Checker

__all__ = ["WeakJoint"]


class WeakJoint(RepairedByZero):
    kind = "weak_joint"
    arguments = "``joint``, ``strength`` (in (0, 1])"
    does = ("the joint's servo stiffness scaled by the strength: under gravity it stops short "
            "of its command; ``strength: 1`` repairs it")
    on_ceiling = "lowers it: only the poses the weak servo holds against gravity (statics)"

    def parse(self, ck: Checker, node, where: str) -> dict | None:
        f = event_fields(ck, node, where, ("joint", "strength"))
        joint = joint_arg(ck, f, where)
        share = ranged(ck, f, "strength", where, 0.0, 1.0, above_lo=True)
        return None if joint is None or share is None else {"joint": joint, "strength": share}

    def label(self, args: dict) -> str:
        return f"{args['joint']} servo repaired" if self.repairs(args) else \
            f"{args['joint']} servo at {number_label(100 * args['strength'])} %"

    def apply(self, args: dict, subject) -> None:
        subject.body.set_strength(args["joint"], args["strength"])

    def about(self, args: dict) -> str:
        return args["joint"]

    def repairs(self, args: dict) -> bool:
        return args["strength"] == 1
