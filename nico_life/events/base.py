"""The shape every kind of scenario event fills in.

An event kind is the YAML key of a scenario's event (``lock_joint: {joint: ..., angle_deg: ...}``)
and what it says about itself: how its arguments are read and checked (every problem as
``file:line: field: message``), a short label for tables and plots, what it does to a running
NICO, which earlier event it repairs, and (for the README's table) its arguments, what it does and
what it does to the reachability ceiling. What an event changes lives in the body or the world,
whose state every checkpoint keeps; a kind keeps none of its own. Adding a kind is one file in
this package and one line in :data:`nico_life.events.EVENT_KINDS`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING, Any, ClassVar, Protocol

import yaml

from nico_life.yaml_checks import Checker

if TYPE_CHECKING:  # the simulator is imported by whoever applies an event, not by this module
    from nico_life.body.nico_body import NicoBody
    from nico_life.skills.tools.perception import Eye

__all__ = ["EventKind", "RepairedByZero", "Subject", "event_fields", "number_label", "ranged"]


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
            lock of its joint), so that the probe can measure what the body kept through it;
            a kind whose zero value repairs (``degrees: 0``) says so in :meth:`undone_kind`.
        arguments: its YAML arguments, for the README's table.
        does: what it does, for the README's table.
        on_ceiling: what it does to the reachability ceiling (what the body can reach at all).
    """

    kind: ClassVar[str]
    undoes: ClassVar[str | None] = None
    arguments: ClassVar[str] = ""
    does: ClassVar[str] = ""
    on_ceiling: ClassVar[str] = "none"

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

    def undone_kind(self, args: dict) -> str | None:
        """The kind of the earlier event (about the same thing) this one repairs, or None."""
        return self.undoes


class RepairedByZero(EventKind):
    """A kind whose zero (or neutral) value repairs what an earlier one of it did."""

    def repairs(self, args: dict) -> bool:
        """Whether these arguments put the body back as it was built."""
        return False

    def undone_kind(self, args: dict) -> str | None:
        return self.kind if self.repairs(args) else None


def event_fields(ck: Checker, node, where: str, required: tuple[str, ...],
                 optional: tuple[str, ...] = ()) -> dict:
    """{key: value node} of an event's mapping; unknown keys and each missing required one
    reported."""
    found = ck.mapping(node, where, required + optional)
    for key in required:
        if key not in found and isinstance(node, yaml.MappingNode):
            ck.error(node, f"{where}.{key}", "required")
    return {k: v for k, (_, v) in found.items()}


def ranged(ck: Checker, fields: dict, key: str, where: str, lo: float, hi: float, *,
           above_lo: bool = False, unit: str = "") -> float | None:
    """The number ``fields[key]`` within [lo, hi] ((lo, hi] with ``above_lo``), or None after
    reporting it (a missing key was reported already)."""
    if key not in fields:
        return None
    v = ck.number(fields[key], f"{where}.{key}")
    if v is None:
        return None
    if v > hi or v < lo or (above_lo and v == lo):
        ck.error(fields[key], f"{where}.{key}", f"{number_label(v)}{unit} is outside "
                 f"{'(' if above_lo else '['}{number_label(lo)}, {number_label(hi)}]{unit}")
        return None
    return float(v)


def number_label(v: float) -> str:
    """``0``, ``0.5``, ``-15``: a number as short as it can be written."""
    return f"{float(v):g}"
