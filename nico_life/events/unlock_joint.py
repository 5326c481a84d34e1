"""``unlock_joint: {joint}``: a locked servo repaired."""

from __future__ import annotations

from nico_life.events.base import EventKind
from nico_life.events.joints import joint_arg
from nico_life.events.lock_joint import LockJoint
from nico_life.yaml_checks import Checker, required_fields

__all__ = ["UnlockJoint"]


class UnlockJoint(EventKind):
    kind = "unlock_joint"
    undoes = LockJoint.kind
    arguments = "``joint``"
    does = "the lock released; the joint keeps its angle until commanded"
    on_ceiling = "back to the whole arm's"

    def parse(self, ck: Checker, node, where: str) -> dict | None:
        joint = joint_arg(ck, required_fields(ck, node, where, ("joint",)), where)
        return None if joint is None else {"joint": joint}

    def label(self, args: dict) -> str:
        return f"unlock {args['joint']}"

    def apply(self, args: dict, subject) -> None:
        subject.body.unlock_joint(args["joint"])

    def about(self, args: dict) -> str:
        return args["joint"]
