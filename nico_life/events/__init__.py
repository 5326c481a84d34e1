"""Scenario events: one file a kind, on :mod:`nico_life.events.base`'s shape.

| kind | arguments | what it does |
|---|---|---|
| ``lock_joint`` | ``joint``, ``angle_deg`` | the joint's servo stuck at the angle |
| ``unlock_joint`` | ``joint`` | the lock released |
| ``target_region`` | ``center_cm`` [x, y, z], ``radius_cm`` | reach targets within that ball |
| ``sensor_noise`` | ``pixels`` | Gaussian noise (standard deviation) on each centroid |

Adding a kind: a file here with an :class:`~nico_life.events.base.EventKind`, and its line below.
"""

from __future__ import annotations

from nico_life.events.base import EventKind, Subject
from nico_life.events.lock_joint import LockJoint
from nico_life.events.sensor_noise import SensorNoise
from nico_life.events.target_region import TargetRegion
from nico_life.events.unlock_joint import UnlockJoint

__all__ = ["EVENT_KINDS", "EventKind", "Subject", "event_kind"]

EVENT_KINDS: dict[str, EventKind] = {k.kind: k for k in (
    LockJoint(),
    UnlockJoint(),
    TargetRegion(),
    SensorNoise(),
)}


def event_kind(kind: str) -> EventKind:
    """The kind named ``kind`` (as a scenario or a memory names it)."""
    return EVENT_KINDS[kind]
