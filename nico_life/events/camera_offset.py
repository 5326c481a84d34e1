"""``camera_offset: {yaw_deg, pitch_deg, eye}``: an eye's camera turned in its mount relative to
the head (yaw to the left, pitch up, in the camera's frame); the right eye unless ``eye: left``."""

from __future__ import annotations

from nico_life.events.base import RepairedByZero, event_fields, number_label, ranged
from nico_life.yaml_checks import Checker

__all__ = ["CameraOffset"]

EYES = ("right", "left")
MAX_TURN_DEG = 15.0  # a third of the eye's vertical field: more and it may lose the table


class CameraOffset(RepairedByZero):
    kind = "camera_offset"
    arguments = "``yaw_deg``, ``pitch_deg`` (within ±15), ``eye`` (``right``, the default, or ``left``)"
    does = "the eye's camera turned in its mount relative to the head; zeros repair it"
    on_ceiling = "none (the arm is untouched)"

    def parse(self, ck: Checker, node, where: str) -> dict | None:
        f = event_fields(ck, node, where, ("yaw_deg", "pitch_deg"), ("eye",))
        yaw = ranged(ck, f, "yaw_deg", where, -MAX_TURN_DEG, MAX_TURN_DEG, unit=" degrees")
        pitch = ranged(ck, f, "pitch_deg", where, -MAX_TURN_DEG, MAX_TURN_DEG, unit=" degrees")
        eye = ck.choice(f["eye"], f"{where}.eye", EYES) if "eye" in f else "right"
        return None if yaw is None or pitch is None or eye is None else \
            {"yaw_deg": yaw, "pitch_deg": pitch, "eye": eye}

    def label(self, args: dict) -> str:
        if self.repairs(args):
            return f"{args['eye']} eye repaired"
        return (f"{args['eye']} eye turned {number_label(args['yaw_deg'])}° yaw, "
                f"{number_label(args['pitch_deg'])}° pitch")

    def apply(self, args: dict, subject) -> None:
        subject.body.set_camera_offset(args["eye"], yaw_deg=args["yaw_deg"],
                                       pitch_deg=args["pitch_deg"])

    def about(self, args: dict) -> str:
        return args["eye"]

    def repairs(self, args: dict) -> bool:
        return args["yaw_deg"] == 0 and args["pitch_deg"] == 0
