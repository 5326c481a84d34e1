"""What all joint events share: the joints a scenario may name."""

from __future__ import annotations

from nico_life.body.kinematics import HEAD, RIGHT_ARM
from nico_life.yaml_checks import Checker

__all__ = ["MOVABLE_JOINTS", "joint_arg"]

MOVABLE_JOINTS = HEAD + RIGHT_ARM


def joint_arg(ck: Checker, fields: dict, where: str) -> str | None:
    """The ``joint`` field, one of :data:`MOVABLE_JOINTS`, or None after reporting it."""
    return ck.choice(fields["joint"], f"{where}.joint", MOVABLE_JOINTS) if "joint" in fields else None
