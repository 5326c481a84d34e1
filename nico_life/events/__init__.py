"""Scenario events: one file a kind, on :mod:`nico_life.events.base`'s shape.

Every kind says what it takes, does and does to the ceiling (``nico-life scenario events``
prints the table; the README carries it). Several events may share a step; they apply in the
file's order.

Adding a kind: a file here with an :class:`~nico_life.events.base.EventKind`, and its line below.
"""

from __future__ import annotations

from nico_life.events.ball import Ball
from nico_life.events.base import EventKind, Subject
from nico_life.events.camera_offset import CameraOffset
from nico_life.events.encoder_offset import EncoderOffset
from nico_life.events.lock_joint import LockJoint
from nico_life.events.sensor_noise import SensorNoise
from nico_life.events.target_region import TargetRegion
from nico_life.events.tool import Tool
from nico_life.events.unlock_joint import UnlockJoint
from nico_life.events.weak_joint import WeakJoint

__all__ = ["EVENT_KINDS", "EventKind", "Subject", "event_kind", "event_rows"]

EVENT_KINDS: dict[str, EventKind] = {k.kind: k for k in (
    LockJoint(),
    UnlockJoint(),
    TargetRegion(),
    SensorNoise(),
    EncoderOffset(),
    CameraOffset(),
    Tool(),
    WeakJoint(),
    Ball(),
)}


def event_kind(kind: str) -> EventKind:
    """The kind named ``kind`` (as a scenario or a memory names it)."""
    return EVENT_KINDS[kind]


def event_rows() -> list[tuple[str, str, str, str]]:
    """(kind, arguments, what it does, what it does to the ceiling) for each kind: the docs' table."""
    return [(k.kind, k.arguments, k.does, k.on_ceiling) for k in EVENT_KINDS.values()]
