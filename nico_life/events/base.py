"""The shape every kind of scenario event fills in.

An event kind is the YAML key of a scenario's event (``lock_joint: {joint: ..., angle_deg: ...}``)
and three things: how its arguments are read and checked (every problem as ``file:line: field:
message``), a short label for tables and plots, and what it does to a running NICO. Adding a kind
is one file in this package and one line in :data:`nico_life.events.EVENT_KINDS`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING, Any, ClassVar, Protocol

from nico_life.yaml_checks import Checker

if TYPE_CHECKING:  # the simulator is imported by whoever applies an event, not by this module
    from nico_life.body.nico_body import NicoBody
    from nico_life.skills.tools.perception import Eye

__all__ = ["EventKind", "Subject", "number_label"]


class Subject(Protocol):
    """What an event changes: the body, its eye and where reach targets are drawn."""

    body: "NicoBody"
    eye: "Eye"
    target_region: dict | None


class EventKind(ABC):
    """One kind of event.

    Attributes:
        kind: the YAML key, also the name stored in a memory's events.
        undoes: the kind of event this one undoes for the same :meth:`about` (an unlock undoes a
            lock of its joint), so that the probe can measure what the body kept through it.
    """

    kind: ClassVar[str]
    undoes: ClassVar[str | None] = None

    @abstractmethod
    def parse(self, ck: Checker, node, where: str) -> dict[str, Any] | None:
        """The arguments in ``node`` (a YAML node), or None after reporting each problem to
        ``ck``; ``where`` is the field path (``events[2].lock_joint``)."""

    @abstractmethod
    def label(self, args: dict) -> str:
        """A short label: ``lock r_shoulder_z at 0°``."""

    @abstractmethod
    def apply(self, args: dict, subject: Subject) -> None:
        """Make the change to a running NICO."""

    def about(self, args: dict) -> str | None:
        """What the event is about (a joint), for pairing it with the event it undoes."""
        return None


def number_label(v: float) -> str:
    """``0``, ``0.5``, ``-15``: a number as short as it can be written."""
    return f"{float(v):g}"
