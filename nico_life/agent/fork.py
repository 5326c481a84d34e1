"""Forks: a new memory whose life up to a step is another memory's, and whose future is its own.

``nico-life fork life.sqlite what-if.sqlite --step 500 --scenario lock_at_500.yaml`` copies the
snapshot of step 500 (or, without ``--step``, the last checkpoint) into ``what-if.sqlite`` and
gives it the scenario of ``lock_at_500.yaml``; ``resume what-if.sqlite`` then lives that future.
The copied past must be one the new scenario could have lived: the seed, the bootstrap, the
workspace, the experience capacity and every event before the step must agree;
the rest (steps, events from the step on, the schedule, the readout, the probe, snapshots) is the
future's to choose. A fork without a scenario keeps its parent's and, resumed to the end, ends
with the parent's digest.
"""

from __future__ import annotations

import sqlite3
from dataclasses import dataclass
from pathlib import Path

from nico_life.agent.state import stored_scenario
from nico_life.scenario import Scenario, parse_scenario
from nico_life.store import MemoryStore, StoreError
from nico_life.store.connection import connect_reader
from nico_life.store.snapshots import SnapshotFolder, copy_consistent

__all__ = ["Fork", "fork", "fork_source", "past_differences"]

def _shared(sc: Scenario) -> dict:
    """The fields a fork's scenario must share with its parent's: they made the copied past."""
    return {"seed": sc.seed, "workspace": sc.workspace, "experience_capacity": sc.experience_capacity,
            **{f"bootstrap.{name}_iterations": n for name, n in sc.bootstrap.iterations.items()},
            "bootstrap.epochs": sc.bootstrap.epochs,
            "maps.arm_motor_activity_threshold": sc.maps.arm_motor_activity_threshold}


@dataclass(frozen=True)
class Fork:
    """A fork made: its file, its parent, the step, and where the past came from."""

    path: Path
    parent: Path
    step: int
    source: Path


def past_differences(parent: Scenario, child: Scenario, step: int) -> list[str]:
    """What ``child`` says of the life before ``step`` that ``parent`` (which lived it) does not.

    Returns:
        One phrase per difference, e.g. ``"seed 6 (the parent's: 5)"``; empty when they agree.
    """
    mine, theirs = _shared(child), _shared(parent)
    out = [f"{p} {mine[p]!r} (the parent's: {theirs[p]!r})" for p in mine if mine[p] != theirs[p]]
    if _past_events(child, step) != _past_events(parent, step):
        out.append(f"events before step {step}: {_shown(_past_events(child, step))} (the "
                   f"parent's: {_shown(_past_events(parent, step))})")
    return out


def _past_events(sc: Scenario, step: int) -> list[tuple]:
    return [(e.at, e.kind, e.args) for e in sc.events if e.at < step]


def _shown(events: list[tuple]) -> str:
    return "; ".join(f"{kind} at {at}" for at, kind, _ in events) or "none"


def fork(memory, new, *, step: int | None = None, scenario_text: str | None = None,
         scenario_source: str = "<scenario>") -> Fork:
    """Make ``new``, a fork of ``memory`` at ``step`` with the scenario ``scenario_text``.

    Args:
        memory: the parent memory.
        new: the fork's file (must not exist).
        step: the snapshot's step; None: the parent's last checkpoint.
        scenario_text: the fork's scenario (already valid); None: the parent's.
        scenario_source: its file, for messages.

    Returns:
        The fork.

    Raises:
        StoreError: one line: no such snapshot, the file exists, or the scenario's past differs
            (nothing is written then).
    """
    memory, new = Path(memory), Path(new)
    if new.exists():
        raise StoreError(f"{new}: already exists; fork into a new file")
    if not new.parent.is_dir():
        raise StoreError(f"{new}: the folder {new.parent} does not exist")
    source = fork_source(Path(memory), step)
    with MemoryStore.open(source, writer=False) as st:
        parent_sc, at = stored_scenario(st), st.last_step()
    if at is None:
        raise StoreError(f"{source}: no checkpoint yet to fork from")
    child_text = parent_sc.text if scenario_text is None else scenario_text
    child = parse_scenario(child_text, source=scenario_source)
    diffs = past_differences(parent_sc, child, at)
    if diffs:
        raise StoreError(f"{scenario_source}: cannot fork {memory} at step {at}: its past differs: "
                         + "; ".join(diffs))
    if child.steps is not None and child.steps <= at:
        raise StoreError(f"{scenario_source}: its last step is {child.steps - 1}, before the fork's "
                         f"step {at}: give the fork a --scenario with more steps")
    _write(source, new, scenario_text=child_text, parent=memory, step=at)
    return Fork(new, memory, at, source)


def _write(source: Path, new: Path, *, scenario_text: str, parent: Path, step: int) -> None:
    """Copy ``source`` into ``new`` and give the copy its scenario and its parent; on failure
    nothing is left at ``new``."""
    conn = connect_reader(source)
    try:
        copy_consistent(conn, new)
    except (sqlite3.Error, OSError) as exc:
        raise StoreError(f"{new}: cannot write the fork ({exc})") from None
    finally:
        conn.close()
    out = sqlite3.connect(new, isolation_level=None)
    try:
        out.execute("BEGIN")
        out.execute("UPDATE run SET scenario = ?", (scenario_text,))
        out.executemany("INSERT OR REPLACE INTO meta VALUES (?, ?)",
                        [("fork_parent", str(parent.resolve())), ("fork_step", str(step))])
        out.execute("COMMIT")
    except sqlite3.Error as exc:
        out.close()
        new.unlink(missing_ok=True)
        raise StoreError(f"{new}: cannot write the fork ({exc})") from None
    out.close()


def fork_source(memory: Path, step: int | None) -> Path:
    """The file holding the parent's life up to ``step``: a snapshot, or the memory itself."""
    if step is None:
        return memory
    folder = SnapshotFolder(memory)
    try:
        return folder.at(step).path
    except StoreError:
        with MemoryStore.open(memory, writer=False) as st:
            last = st.last_step()
        if last == step:
            return memory
        have = ", ".join(str(s.step) for s in folder.list()) or "none"
        raise StoreError(f"{memory}: no snapshot of step {step} (snapshots: {have}; the last "
                         f"checkpoint is of step {last})") from None
