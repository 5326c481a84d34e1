"""``tool: {length_cm}``: NICO holds a stick in its right hand, pointing on along the line from the
wrist through the grasp point; its tip is what reaches and what holds the ball."""

from __future__ import annotations

from nico_life.events.base import RepairedByZero, event_fields, number_label, ranged
from nico_life.yaml_checks import Checker

__all__ = ["Tool"]

MAX_LENGTH_CM = 30.0


class Tool(RepairedByZero):
    kind = "tool"
    arguments = "``length_cm`` (0 to 30)"
    does = ("a stick in the right hand, on from the wrist through the grasp point: its tip is "
            "what reaches (within 3 cm of the ball) and what holds the ball; the eyes see it; "
            "``length_cm: 0`` puts it away")
    on_ceiling = "moves it: the tip's reach, from forward kinematics"

    def parse(self, ck: Checker, node, where: str) -> dict | None:
        f = event_fields(ck, node, where, ("length_cm",))
        length = ranged(ck, f, "length_cm", where, 0.0, MAX_LENGTH_CM, unit=" cm")
        return None if length is None else {"length_cm": length}

    def label(self, args: dict) -> str:
        return "tool put away" if self.repairs(args) else \
            f"{number_label(args['length_cm'])} cm tool"

    def apply(self, args: dict, subject) -> None:
        subject.body.set_tool(args["length_cm"])

    def about(self, args: dict) -> str:
        return "right hand"

    def repairs(self, args: dict) -> bool:
        return args["length_cm"] == 0
