"""What can happen to NICO's body and world besides a lock: the record of the changes in force.

| field | unit | what | none |
|---|---|---|---|
| ``encoder_offset_deg`` | degrees, by joint | the joint's sensor reads this much more than its true angle; commands are in the sensor's frame | ``{}`` |
| ``camera_offset_deg`` | degrees, by eye: [yaw, pitch] | the eye turned in its mount (yaw to the left, pitch up, in the camera's own frame) | ``{}`` |
| ``tool_cm`` | cm | a stick held in the right hand, pointing on from the wrist through the grasp point; its tip is the effector | 0 |
| ``strength`` | share, by joint, in (0, 1] | the servo's stiffness scaled by this | ``{}`` |
| ``ball_radius_cm`` | cm | the ball's radius | the paper's 2.5 |

:class:`~nico_life.body.nico_body.NicoBody` keeps one of these and its state carries it, so a
resumed run has the same body; the events of :mod:`nico_life.events` set its fields.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

__all__ = ["BodyChanges", "PAPER_BALL_RADIUS_CM"]

PAPER_BALL_RADIUS_CM = 2.5  # the arena's BALL_RADIUS_M (this module loads without the simulator)


@dataclass
class BodyChanges:
    """The changes in force (fields in the module's table); the default is NICO as built."""

    encoder_offset_deg: dict[str, float] = field(default_factory=dict)
    camera_offset_deg: dict[str, list[float]] = field(default_factory=dict)
    tool_cm: float = 0.0
    strength: dict[str, float] = field(default_factory=dict)
    ball_radius_cm: float = PAPER_BALL_RADIUS_CM

    def to_json(self) -> dict:
        return asdict(self)

    @classmethod
    def from_json(cls, state: dict | None) -> "BodyChanges":
        s = dict(state or {})
        return cls(encoder_offset_deg={str(k): float(v) for k, v in
                                       s.get("encoder_offset_deg", {}).items()},
                   camera_offset_deg={str(k): [float(a) for a in v] for k, v in
                                      s.get("camera_offset_deg", {}).items()},
                   tool_cm=float(s.get("tool_cm", 0.0)),
                   strength={str(k): float(v) for k, v in s.get("strength", {}).items()},
                   ball_radius_cm=float(s.get("ball_radius_cm", PAPER_BALL_RADIUS_CM)))
