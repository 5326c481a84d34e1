"""``encoder_offset: {joint, degrees}``: a joint's sensor reads ``degrees`` more than its true
angle, and its commands are in the sensor's frame (a servo horn re-mounted a spline off)."""

from __future__ import annotations

from nico_life.events.base import RepairedByZero, event_fields, ranged
from nico_life.events.joints import joint_arg
from nico_life.yaml_checks import Checker

__all__ = ["EncoderOffset"]

MAX_OFFSET_DEG = 30.0


class EncoderOffset(RepairedByZero):
    kind = "encoder_offset"
    arguments = "``joint``, ``degrees`` (within ±30)"
    does = ("the joint's encoder reads that much more than its true angle, and commands are "
            "in the encoder's frame; ``degrees: 0`` repairs it")
    on_ceiling = "none (the joint still moves through its range)"

    def parse(self, ck: Checker, node, where: str) -> dict | None:
        f = event_fields(ck, node, where, ("joint", "degrees"))
        joint = joint_arg(ck, f, where)
        deg = ranged(ck, f, "degrees", where, -MAX_OFFSET_DEG, MAX_OFFSET_DEG, unit=" degrees")
        return None if joint is None or deg is None else {"joint": joint, "degrees": deg}

    def label(self, args: dict) -> str:
        if self.repairs(args):
            return f"{args['joint']} encoder repaired"
        return f"{args['joint']} encoder {args['degrees']:+g}°"

    def apply(self, args: dict, subject) -> None:
        subject.body.set_encoder_offset(args["joint"], args["degrees"])

    def about(self, args: dict) -> str:
        return args["joint"]

    def repairs(self, args: dict) -> bool:
        return args["degrees"] == 0
