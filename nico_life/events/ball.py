"""``ball: {radius_cm}``: another ball to reach (the paper's is 2.5 cm); success stays within 3 cm
of its centre."""

from __future__ import annotations

from nico_life.body.changes import PAPER_BALL_RADIUS_CM
from nico_life.events.base import RepairedByZero, event_fields, number_label, ranged
from nico_life.yaml_checks import Checker

__all__ = ["Ball"]

RADIUS_CM = (0.5, 8.0)


class Ball(RepairedByZero):
    kind = "ball"
    arguments = "``radius_cm`` (0.5 to 8)"
    does = "another ball (the paper's: 2.5 cm); a reach succeeds within 3 cm of its centre"
    on_ceiling = "none (its centre is where targets are drawn)"

    def parse(self, ck: Checker, node, where: str) -> dict | None:
        f = event_fields(ck, node, where, ("radius_cm",))
        r = ranged(ck, f, "radius_cm", where, *RADIUS_CM, unit=" cm")
        return None if r is None else {"radius_cm": r}

    def label(self, args: dict) -> str:
        return f"{number_label(args['radius_cm'])} cm ball"

    def apply(self, args: dict, subject) -> None:
        subject.body.set_ball_radius(args["radius_cm"])

    def about(self, args: dict) -> str:
        return "ball"

    def repairs(self, args: dict) -> bool:
        return args["radius_cm"] == PAPER_BALL_RADIUS_CM
