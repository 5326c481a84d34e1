"""What a checkpoint keeps of an agent besides its maps, links and experience: a typed record.

One row of the memory's ``agent_state`` table per field (the store writes ``step`` beside them).
Upgrades of older memories' rows live in :mod:`nico_life.store.migrations`, so this record reads
every memory the same way.

| field | what |
|---|---|
| ``next_step`` | the next step to run |
| ``streams`` | each random stream's state (:mod:`nico_life.streams`); a single ``""`` entry: the run draws from one generator (memories from before the streams resume as they ran) |
| ``physics`` | the simulator's integration state (None on a physical NICO) |
| ``locks`` | {joint: angle in degrees} of the locked joints |
| ``ball_in_hand`` | whether the ball follows the hand |
| ``noise_px`` | the eye's centroid noise |
| ``target_region`` | ``{center_cm, radius_cm}`` reach targets are drawn from, or None |
| ``poses`` | the pose pools' states (``babble``, ``targets``); None: as the seed makes them (memories from before the pools) |
| ``skills`` | each skill's own state (:meth:`~nico_life.skills.base.Skill.get_state`), by name |
| ``repertoire`` | what the skills keep together: the goals' interest (:mod:`~nico_life.skills.goal_babbling`) of a run with ``schedule.goals``; None otherwise |
| ``body_changes`` | what the scenario's events changed in the body and the world besides locks (:class:`~nico_life.body.changes.BodyChanges`); memories from before them have none |
| ``moves`` | the physical moves the agent has made (babbling, practice, reaches; not the probe's); memories from before the count have none |
| ``motions`` | the commanded motions among them (a babbled motion, whose stops on the way record its samples, is one); memories from before the count have none |
| ``clock_s`` | the robot's clock: the seconds those moves take NICO at the speed its own software commands (:data:`~nico_life.body.mechanics.ROBOT_SPEED_DEG_S`); memories from before the clock have none |
| ``world``, ``sensing``, ``method`` | the world it lived in (:mod:`nico_life.worlds`), what the learner knew of its hand and the readout it answered with, as the run resolved them (memories from before them: ``paper``, ``simulator`` and, unless their scenario names one, ``local``) |
| ``body`` | what the run last learnt on: ``simulated``, ``virtual bus`` (its simulated body the scorer; ``virtual bus, no truth``) or ``physical`` (no truth: ``physics`` is None); memories from before it: simulated |
| ``reality``, ``reality_live`` | the reality the body lived in (:meth:`~nico_life.body.reality.Reality.to_json`: its name and numbers, so a resumed run builds the same robot whatever its file says now), and its eyes' live state (noise stream, drift, a frame's age); absent for an ideal body and memories from before realities |
| ``adaptation`` | by skill: ``trusted_from`` (the step of its memory's last turnover still in force, or None) and ``surprise`` (its recent prediction errors); memories from before them have none |
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from typing import Any

import numpy as np

from nico_life.body.reality import REALITIES
from nico_life.scenario import LEGACY_DEFAULTS, Scenario, ScenarioError, parse_scenario
from nico_life.store import MemoryStore, StoreError

__all__ = ["AgentState", "stored_scenario"]


@dataclass
class AgentState:
    """An agent's state at a checkpoint (fields in the module's table)."""

    next_step: int
    streams: dict[str, dict]
    physics: np.ndarray
    locks: dict[str, float]
    ball_in_hand: bool
    noise_px: float
    target_region: dict | None
    poses: dict[str, dict] | None
    skills: dict[str, dict]
    body_changes: dict | None = None
    repertoire: dict | None = None
    adaptation: dict | None = None
    moves: int | None = None
    motions: int | None = None
    clock_s: float | None = None
    sensing: str | None = None
    method: str | None = None
    body: str | None = None
    world: str | None = None
    reality: dict | None = None
    reality_live: dict | None = None

    def to_rows(self) -> dict[str, Any]:
        """{row key: value} as the store writes them (an ideal body's none of the reality's:
        its memory is what it was before realities)."""
        rows = asdict(self)
        if self.reality is None or self.reality.get("name") == "ideal":
            rows.pop("reality")
        if self.reality_live is None:
            rows.pop("reality_live")
        return rows

    @classmethod
    def from_rows(cls, rows: dict[str, Any]) -> "AgentState":
        """The record of a memory's rows (upgraded to this schema).

        Raises:
            KeyError: a row is missing (the memory was not written by an agent).
        """
        # rows a memory from before them lacks
        optional = {"body_changes", "adaptation", "moves", "motions", "clock_s", "sensing",
                    "method", "repertoire", "body", "world", "reality", "reality_live"}
        return cls(**{f.name: rows[f.name] for f in fields(cls)
                      if f.name in rows or f.name not in optional})

    @property
    def single_stream(self) -> bool:
        """Whether the run draws every random choice from one generator."""
        return set(self.streams) == {""}


def _recorded(state: dict, field: str):
    """What the run's record says of a scenario field: the reality by its name when it is a
    built-in one (a reality file's numbers are in the record itself; the body is built from
    them, wherever the file is now)."""
    value = state.get(field)
    if field == "reality" and isinstance(value, dict):
        return value.get("name") if value.get("name") in REALITIES else None
    return value


def stored_scenario(store: MemoryStore) -> Scenario:
    """The scenario the memory's run was started with.

    Raises:
        StoreError: it no longer parses (its first problem, naming the file).
    """
    state = store.state() if store.last_step() is not None else None
    # the fields its text leaves out mean what they meant to the run: the run's own record, or
    # (a memory from before the record) what they meant then
    defaults = None if state is None else \
        {k: _recorded(state, k) or v for k, v in LEGACY_DEFAULTS.items()}
    try:
        return parse_scenario(store.run_info()["scenario"], source=f"{store.path} (its scenario)",
                              defaults=defaults)
    except ScenarioError as exc:
        raise StoreError(exc.problems[0]) from None
