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

__all__ = ["EVENT_KINDS", "EventKind", "Subject", "event_kind", "event_rows", "register"]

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


def register(kind: EventKind) -> EventKind:
    """Add a kind from your own code: scenarios parsed in this process may then name it (a
    memory that used it needs it registered again to be resumed; for keeps, add its file here
    and its line above).

    Raises:
        TypeError: not an :class:`EventKind`.
        ValueError: its name is taken.
    """
    if not isinstance(kind, EventKind):
        raise TypeError(f"register: expected an EventKind instance, got {type(kind).__name__}")
    if kind.kind in EVENT_KINDS:
        raise ValueError(f"register: an event kind {kind.kind!r} exists already "
                         f"({type(EVENT_KINDS[kind.kind]).__name__}); choose another name")
    EVENT_KINDS[kind.kind] = kind
    return kind


def event_kind(kind: str) -> EventKind:
    """The kind named ``kind`` (as a scenario or a memory names it)."""
    return EVENT_KINDS[kind]


def event_rows() -> list[tuple[str, str, str, str]]:
    """(kind, arguments, what it does, what it does to the ceiling) for each kind: the docs' table."""
    return [(k.kind, k.arguments, k.does, k.on_ceiling) for k in EVENT_KINDS.values()]
