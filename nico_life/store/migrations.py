"""Schema upgrades: one registered step per version, all steps of an upgrade in one transaction.

A writer opening an older memory upgrades the file itself (it holds the lock); a reader gets an
upgraded copy in memory and leaves the file as it is. A step describes the data of its own
version and never imports the code of today: old files stay readable however the code moves on.
"""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path
from typing import Callable

from nico_life.store.codec import decode, encode
from nico_life.store.errors import StoreError
from nico_life.store.schema import SCHEMA_VERSION

__all__ = ["MIGRATIONS", "migration", "upgrade", "upgraded_copy"]

Step = Callable[[sqlite3.Connection], None]
MIGRATIONS: dict[int, Step] = {}  # from-version -> the step that makes it from-version + 1


def migration(from_version: int) -> Callable[[Step], Step]:
    """Register ``fn`` as the upgrade from ``from_version`` to the next version."""
    def register(fn: Step) -> Step:
        if from_version in MIGRATIONS:
            raise ValueError(f"two migrations from schema {from_version}")
        MIGRATIONS[from_version] = fn
        return fn
    return register


# the experience rows schema 1 wrote, by skill (schema 1 stored only their widths)
_SCHEMA_1_LAYOUTS = {
    "gaze": [["ball_px", 2], ["head_change_deg", 2]],
    "arm": [["hand_cm", 3], ["arm_deg", 4]],
    "eye_hand": [["hand_cm", 3], ["arm_deg", 4], ["head_deg", 2]],
}


@migration(1)
def _name_experience_fields_and_skill_state(conn: sqlite3.Connection) -> None:
    conn.execute("ALTER TABLE experience_sets ADD COLUMN layout TEXT NOT NULL DEFAULT ''")
    for skill, width in conn.execute("SELECT skill, width FROM experience_sets").fetchall():
        layout = _SCHEMA_1_LAYOUTS.get(skill)
        if layout is None or sum(w for _, w in layout) != width:
            layout = [["values", width]]  # not an agent's skill: one unnamed field
        conn.execute("UPDATE experience_sets SET layout = ? WHERE skill = ?",
                     (json.dumps(layout), skill))
    row = conn.execute("SELECT value FROM agent_state WHERE key = 'health'").fetchone()
    if row is not None:
        conn.execute("DELETE FROM agent_state WHERE key = 'health'")
        conn.execute("INSERT INTO agent_state VALUES ('skills', ?)",
                     (encode({"arm": {"health": decode(row[0])}}),))


@migration(2)
def _typed_agent_state(conn: sqlite3.Connection) -> None:
    """Schema 2's agent state rows as the typed record of schema 3 reads them: the one generator
    every component drew from is the run's single stream (it resumes as it ran), ``body`` is the
    physics, ``body_meta`` the locks and the ball, ``frames`` (never read) goes, and a memory from
    before the pose pools says so with null poses."""
    rows = {k: decode(v) for k, v in conn.execute("SELECT key, value FROM agent_state")}
    if not rows:
        return  # no checkpoint yet
    meta = rows.pop("body_meta")
    new = {"streams": {"": rows.pop("rng")}, "physics": rows.pop("body"),
           "locks": meta["locks"], "ball_in_hand": meta["ball_in_hand"],
           "poses": rows.pop("poses", None), "skills": rows.pop("skills", {})}
    rows.pop("frames", None)
    conn.execute("DELETE FROM agent_state")
    conn.executemany("INSERT INTO agent_state VALUES (?, ?)",
                     [(k, encode(v)) for k, v in {**rows, **new}.items()])


@migration(3)
def _neuron_models(conn: sqlite3.Connection) -> None:
    """Schema 4 keeps the maps' neuron models; a memory from before has none (its readout did
    not read them), so the tables start empty."""
    conn.execute("CREATE TABLE model_sets (map TEXT PRIMARY KEY, outputs INTEGER NOT NULL, "
                 "params TEXT NOT NULL)")
    conn.execute("CREATE TABLE neuron_models (map TEXT NOT NULL, id INTEGER NOT NULL, "
                 "stats BLOB NOT NULL, PRIMARY KEY (map, id)) WITHOUT ROWID")


@migration(4)
def _clustered_metrics(conn: sqlite3.Connection) -> None:
    """Schema 5 clusters the metrics by (name, step), the names apart; ``seq`` keeps the order
    a step's values of one name were written in, and the view ``metrics`` reads them as before."""
    conn.execute("CREATE TABLE metric_names (id INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE)")
    conn.execute("CREATE TABLE metric_values (name INTEGER NOT NULL, step INTEGER NOT NULL, "
                 "seq INTEGER NOT NULL, value REAL NOT NULL, PRIMARY KEY (name, step, seq)) "
                 "WITHOUT ROWID")
    conn.execute("INSERT INTO metric_names (name) SELECT name FROM metrics GROUP BY name "
                 "ORDER BY MIN(rowid)")
    conn.execute("INSERT INTO metric_values SELECT n.id, m.step, ROW_NUMBER() OVER (PARTITION BY "
                 "m.name, m.step ORDER BY m.rowid) - 1, m.value FROM metrics m JOIN metric_names n "
                 "ON n.name = m.name")
    conn.execute("DROP TABLE metrics")  # its indexes go with it
    conn.execute("CREATE VIEW metrics (step, name, value) AS SELECT v.step, n.name, v.value "
                 "FROM metric_values v JOIN metric_names n ON n.id = v.name")


def upgrade(conn: sqlite3.Connection, path: Path, version: int) -> int:
    """Bring ``conn`` from schema ``version`` to :data:`SCHEMA_VERSION` in one transaction.

    Returns:
        The version it started from.
    """
    if version == SCHEMA_VERSION:
        return version
    missing = [v for v in range(version, SCHEMA_VERSION) if v not in MIGRATIONS]
    if missing:
        raise StoreError(f"{path}: no upgrade from schema {missing[0]}; open it with the "
                         "nico-life that wrote it")
    try:
        conn.execute("BEGIN IMMEDIATE")
        for v in range(version, SCHEMA_VERSION):
            MIGRATIONS[v](conn)
        conn.execute("UPDATE meta SET value = ? WHERE key = 'schema_version'", (str(SCHEMA_VERSION),))
        conn.execute("COMMIT")
    except sqlite3.Error as exc:
        if conn.in_transaction:
            conn.execute("ROLLBACK")
        raise StoreError(f"{path}: upgrading from schema {version} failed ({exc}); the file is "
                         "unchanged") from None
    return version


def upgraded_copy(conn: sqlite3.Connection, path: Path, version: int) -> sqlite3.Connection:
    """An in-memory copy of ``conn``'s database, upgraded; the file is not touched."""
    copy = sqlite3.connect(":memory:", isolation_level=None)
    conn.backup(copy)
    conn.close()
    upgrade(copy, path, version)
    return copy
