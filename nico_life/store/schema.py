"""The memory's SQLite schema as this version writes it, and the check that a file is one.

Older files are brought up to :data:`SCHEMA_VERSION` by :mod:`nico_life.store.migrations`.

Version 2: ``experience_sets.layout`` names the fields of each skill's experience rows (JSON
``[[name, width], ...]``); the agent state keeps each skill's own state under ``skills`` (schema
1 had the arm's joint health under ``health``). Version 3: the agent state is a typed record.
Version 4: ``model_sets`` and ``neuron_models`` hold the maps' neuron models
(:mod:`nico_life.neuron_models`; empty unless the readout reads them). Version 5 (this one): the
metrics are ``metric_values`` clustered by (name, step) with the names in ``metric_names`` (under
a third of the bytes of a row table with two indexes); the view ``metrics`` reads them as the
(step, name, value) rows earlier versions stored.
"""

from __future__ import annotations

import sqlite3
from pathlib import Path

from nico_life.store.errors import StoreError
from nico_life.store.snapshots import damaged

__all__ = ["SCHEMA_VERSION", "DDL", "check_memory"]

SCHEMA_VERSION = 5

DDL = """
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE run (
    id INTEGER PRIMARY KEY CHECK (id = 1),
    scenario TEXT NOT NULL, seed INTEGER NOT NULL, created TEXT NOT NULL,
    software_version TEXT NOT NULL);
CREATE TABLE maps (
    name TEXT PRIMARY KEY, dim INTEGER NOT NULL, params TEXT NOT NULL, next_id INTEGER NOT NULL);
CREATE TABLE neurons (
    map TEXT NOT NULL, id INTEGER NOT NULL, weights BLOB NOT NULL, habituation REAL NOT NULL,
    PRIMARY KEY (map, id)) WITHOUT ROWID;
CREATE TABLE edges (
    map TEXT NOT NULL, a INTEGER NOT NULL, b INTEGER NOT NULL, age INTEGER NOT NULL,
    PRIMARY KEY (map, a, b)) WITHOUT ROWID;
CREATE TABLE associations (
    name TEXT PRIMARY KEY, sensory TEXT NOT NULL, motor TEXT NOT NULL, alpha REAL NOT NULL);
CREATE TABLE links (
    association TEXT NOT NULL, s INTEGER NOT NULL, m INTEGER NOT NULL, weight REAL NOT NULL,
    PRIMARY KEY (association, s, m)) WITHOUT ROWID;
CREATE TABLE model_sets (
    map TEXT PRIMARY KEY, outputs INTEGER NOT NULL, params TEXT NOT NULL);
CREATE TABLE neuron_models (
    map TEXT NOT NULL, id INTEGER NOT NULL, stats BLOB NOT NULL,
    PRIMARY KEY (map, id)) WITHOUT ROWID;
CREATE TABLE experience_sets (
    skill TEXT PRIMARY KEY, width INTEGER NOT NULL, capacity INTEGER, seen INTEGER NOT NULL,
    layout TEXT NOT NULL);
CREATE TABLE experience (
    skill TEXT NOT NULL, slot INTEGER NOT NULL, step INTEGER NOT NULL, data BLOB NOT NULL,
    PRIMARY KEY (skill, slot)) WITHOUT ROWID;
CREATE TABLE metric_names (id INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE);
CREATE TABLE metric_values (
    name INTEGER NOT NULL, step INTEGER NOT NULL, seq INTEGER NOT NULL, value REAL NOT NULL,
    PRIMARY KEY (name, step, seq)) WITHOUT ROWID;
CREATE VIEW metrics (step, name, value) AS
    SELECT v.step, n.name, v.value FROM metric_values v JOIN metric_names n ON n.id = v.name;
CREATE TABLE events (step INTEGER NOT NULL, kind TEXT NOT NULL, args TEXT NOT NULL);
CREATE TABLE checkpoints (
    id INTEGER PRIMARY KEY, step INTEGER NOT NULL, wall_time REAL NOT NULL,
    rows_written INTEGER NOT NULL, seconds REAL NOT NULL);
CREATE INDEX checkpoints_by_step ON checkpoints (step);
CREATE TABLE agent_state (key TEXT PRIMARY KEY, value BLOB NOT NULL);
"""


def _first_finding(check) -> str:
    """SQLite's first integrity finding on one line (a finding may span several), shortened."""
    if not check:
        return "no answer"
    lines = [line.strip() for line in str(check[0]).splitlines() if line.strip()]
    text = "; ".join(line for line in lines if not line.startswith("***")) or lines[0]
    return text if len(text) <= 160 else text[:157] + "..."


def check_memory(conn: sqlite3.Connection, path: Path, *, thorough: bool = False) -> int:
    """Check that ``conn`` holds a sound nico-life memory; return its schema version.

    Raises:
        StoreError: corrupted, not a memory, or written by a newer nico-life.
    """
    try:
        check = conn.execute("PRAGMA integrity_check" if thorough else "PRAGMA quick_check").fetchone()
        if not check or check[0] != "ok":
            raise damaged(path, f"the database is corrupted ({_first_finding(check)})")
        row = conn.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone()
    except sqlite3.DatabaseError as exc:
        raise damaged(path, f"not a readable nico-life memory ({exc})") from None
    if row is None:
        raise StoreError(f"{path}: not a nico-life memory (no schema version)")
    version = int(row[0])
    if version > SCHEMA_VERSION:
        raise StoreError(f"{path}: written by a newer nico-life (schema {version}, this one reads "
                         f"up to {SCHEMA_VERSION}); upgrade nico-life to open it")
    return version
