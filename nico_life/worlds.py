"""The two worlds a NICO lives in: the paper's and NICO's.

A world is a coherent set of settings, not a flag a setting: one name in a scenario (``world:``)
or on the command line (``nico-life eval --world``) sets them all, and each can still be set
alone for an experiment that varies one of them.

| world | sensing | reality | readouts offered | for |
|---|---|---|---|---|
| ``paper`` | ``simulator``: the physics reports the hand, as the paper's simulator did | ``ideal``: the body is its URDF | every one | reproducing the paper bit for bit (``eval``'s default) |
| ``nico`` | ``senses``: the eyes, the encoders and touch, never the truth | :data:`NICO_WORLD_REALITY` | those fit for the senses (:attr:`~nico_life.skills.tools.readouts.Readout.unfit_for_nico`) | every other figure (the scenarios' default) |

The experimenter joins this table when its issue adds it. This module
is cheap to import: validating a scenario reads it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from nico_life.body.reality import IDEAL
from nico_life.senses import SENSES, SIMULATOR

__all__ = ["NICO", "NICO_FROM_NOTHING", "NICO_WORLD_REALITY", "PAPER", "WORLDS", "WorldSettings", "check_world", "world_settings"]

PAPER, NICO = "paper", "nico"


@dataclass(frozen=True)
class WorldSettings:
    """What a world sets.

    Attributes:
        name: ``paper`` or ``nico``.
        title: how messages name it.
        sensing: what the learner knows of where its hand is (:data:`~nico_life.senses.SENSINGS`).
        reality: how the simulated body differs from its URDF (:mod:`nico_life.body.reality`).
        offers_every_readout: every readout may run here (the paper's world); in NICO's world a
            readout must be fit for the senses, and start from nothing to run ``bootstrap: none``.
        from_nothing: {scenario field path: value} a start from nothing (``bootstrap: none``)
            takes where the file does not set them: the agent measured to reach from nothing.
    """

    name: str
    title: str
    sensing: str
    offers_every_readout: bool
    from_nothing: dict = field(default_factory=dict)
    reality: str = IDEAL

    def fields(self, *, from_nothing: bool = False) -> dict:
        """{scenario field path: value} of what this world sets (``from_nothing``: for a start
        from nothing)."""
        return {"sensing": self.sensing, "reality": self.reality,
                **(self.from_nothing if from_nothing else {})}


# NICO's world's agent from nothing: the readout that learns from a few hundred rows, and a step
# of one gaze goal, four hand goals (random: interest is no better, measured) and one reach; 95 %
# within 3 cm after 241 motions at the median of 7 held-out seeds (docs/concepts/worlds.md)
NICO_FROM_NOTHING = {"method": "chain-stereo", "schedule.babble.gaze": 1,
                     "schedule.babble.arm": 0, "schedule.babble.eye_hand": 4,
                     "schedule.goals": "random", "schedule.reach_attempts": 1}


# NICO's world's reality: ``ideal`` until the learners meet the goals of the reality profile
# under ``nico`` (docs/concepts/reality.md); a scenario sets ``reality: nico`` to live there now
NICO_WORLD_REALITY = IDEAL

WORLDS: dict[str, WorldSettings] = {
    NICO: WorldSettings(NICO, "NICO's world", SENSES, offers_every_readout=False,
                        from_nothing=NICO_FROM_NOTHING, reality=NICO_WORLD_REALITY),
    PAPER: WorldSettings(PAPER, "the paper's world", SIMULATOR, offers_every_readout=True),
}


def check_world(name: str) -> str:
    """``name`` if it names a world; a ValueError that lists them otherwise."""
    if name not in WORLDS:
        raise ValueError(f"unknown world {name!r}; choose one of {', '.join(WORLDS)}")
    return name


def world_settings(name: str) -> WorldSettings:
    """The settings of the world ``name`` (:func:`check_world`)."""
    return WORLDS[check_world(name)]
