"""The shape every skill fills in, the way dm_control's ``Task`` and ``Entity`` declare theirs.

A skill owns GWR maps and the Hebbian links between them (each link names its sensory and its
motor map), declares the fields of its experience rows, and does four things: ``collect``
(babble in the world), ``learn`` (train its maps and links on new rows and remember them),
``replay`` (train its maps again on remembered rows) and ``get_state``/``set_state`` (whatever
else it keeps). The agent, the curriculum, the evaluation and the store loop over skills and
never name one; a map or a link added to a skill is checkpointed, restored and counted by
``stats`` without touching them.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable, ClassVar

import numpy as np

from nico_life.gwr import GWR
from nico_life.hebbian import Association
from nico_life.store.experience import ExperienceBuffer, ExperienceLayout

if TYPE_CHECKING:  # the simulator is imported by whoever builds a world, not by this module
    from nico_life.body.nico_body import NicoBody
    from nico_life.skills.perception import Eye

__all__ = ["Collected", "Link", "Skill", "Tick", "World"]

Tick = Callable[[int], None] | None


@dataclass(frozen=True)
class World:
    """What skills act in and sense with.

    Attributes:
        body: the simulated NICO.
        eye: its right eye.
        rng: the generator every random choice of babbling draws from.
        workspace: where eye-hand babbling puts the hand (``table`` or ``free``).
    """

    body: "NicoBody"
    eye: "Eye"
    rng: np.random.Generator
    workspace: str = "table"


@dataclass(frozen=True)
class Link:
    """A Hebbian association a skill owns, and the names of the maps it joins."""

    name: str
    assoc: Association
    sensory: str
    motor: str


@dataclass(frozen=True)
class Collected:
    """What one round of babbling gave: rows in the skill's layout, and iterations cancelled
    (e.g. a hand the eye could not centre)."""

    rows: np.ndarray
    cancelled: int = 0


class Skill(ABC):
    """One sensorimotor skill.

    Subclasses set ``name`` and ``layout`` and an :class:`ExperienceBuffer` ``memory`` with that
    layout, and fill in the abstract methods.
    """

    name: ClassVar[str]
    layout: ClassVar[ExperienceLayout]
    memory: ExperienceBuffer

    @abstractmethod
    def maps(self) -> dict[str, GWR]:
        """The maps this skill owns, by their name in the memory."""

    @abstractmethod
    def links(self) -> tuple[Link, ...]:
        """The associations this skill owns (their maps may belong to another skill)."""

    @abstractmethod
    def collect(self, world: World, iterations: int, *, tick: Tick = None) -> Collected:
        """Babble ``iterations`` times in ``world``; zero iterations collect nothing."""

    @abstractmethod
    def learn(self, rows: np.ndarray, *, epochs: int | None = None) -> None:
        """Train the maps (continuing them) and the links on ``rows``, then remember them."""

    @abstractmethod
    def replay(self, rows: np.ndarray, *, epochs: int) -> None:
        """Train the maps again on remembered ``rows`` (the links keep what they learnt)."""

    def get_state(self) -> dict:
        """What the skill keeps besides its maps, links and memory (JSON-able)."""
        return {}

    def set_state(self, state: dict) -> None:
        """Take back what :meth:`get_state` gave."""

    def fields(self, rows: np.ndarray) -> dict[str, np.ndarray]:
        """``rows`` split into this skill's named fields."""
        return self.layout.split(rows)
