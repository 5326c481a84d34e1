"""The memory store's SQLite schema (one file per agent, WAL mode)."""

from __future__ import annotations

SCHEMA_VERSION = 1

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
CREATE TABLE experience_sets (
    skill TEXT PRIMARY KEY, width INTEGER NOT NULL, capacity INTEGER, seen INTEGER NOT NULL);
CREATE TABLE experience (
    skill TEXT NOT NULL, slot INTEGER NOT NULL, step INTEGER NOT NULL, data BLOB NOT NULL,
    PRIMARY KEY (skill, slot)) WITHOUT ROWID;
CREATE TABLE metrics (step INTEGER NOT NULL, name TEXT NOT NULL, value REAL NOT NULL);
CREATE INDEX metrics_by_name ON metrics (name, step);
CREATE INDEX metrics_by_step ON metrics (step);
CREATE TABLE events (step INTEGER NOT NULL, kind TEXT NOT NULL, args TEXT NOT NULL);
CREATE TABLE checkpoints (
    id INTEGER PRIMARY KEY, step INTEGER NOT NULL, wall_time REAL NOT NULL,
    rows_written INTEGER NOT NULL, seconds REAL NOT NULL);
CREATE INDEX checkpoints_by_step ON checkpoints (step);
CREATE TABLE agent_state (key TEXT PRIMARY KEY, value BLOB NOT NULL);
"""
