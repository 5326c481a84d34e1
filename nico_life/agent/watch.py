"""What ``nico-life watch`` shows of a memory: read in one snapshot with a few cheap queries (no
integrity check, no digest: a daemon writing the file must not feel it), the writer found
without touching its lock."""

from __future__ import annotations

import json
import sqlite3
import time
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from nico_life.scenario import Event, ScenarioError, parse_scenario
from nico_life.skills.tools.trial import success_rate
from nico_life.store.history import History
from nico_life.store.connection import check_file, connect_reader, writer_pid
from nico_life.store.snapshots import damaged

__all__ = ["Glance", "glance", "sparkline"]

_BARS = "▁▂▃▄▅▆▇█"


@dataclass
class Glance:
    """One look at a memory.

    Attributes:
        step: the step of the last checkpoint (None before the first).
        steps: the scenario's last step (None: unbounded).
        writer: the pid of the process writing it, or None.
        steps_per_s: over the last checkpoints (None with fewer than two).
        checkpoint_age_s: seconds since the last checkpoint.
        windows: (first step, success rate, median cm) of each window of reach attempts, oldest
            first.
        neurons / links: per map / association.
        events: (step, description) of the events so far; ``next_event`` the next one due.
    """

    step: int | None
    steps: int | None
    writer: int | None
    steps_per_s: float | None = None
    checkpoint_age_s: float | None = None
    windows: list[tuple[int, float, float]] = field(default_factory=list)
    neurons: dict[str, int] = field(default_factory=dict)
    links: dict[str, int] = field(default_factory=dict)
    events: list[tuple[int, str]] = field(default_factory=list)
    next_event: tuple[int, str] | None = None


def glance(path, *, window: int = 25, windows: int = 30) -> Glance:
    """Read what the watch view shows.

    Args:
        window: steps per window of reach attempts.
        windows: how many windows, the latest.

    Raises:
        StoreError: not a readable memory (one line).
    """
    path = Path(path)
    check_file(path)
    conn = connect_reader(path)
    try:
        conn.execute("BEGIN")
        g = _read(conn, path, window, windows)
        conn.execute("COMMIT")
    except sqlite3.DatabaseError as exc:
        raise damaged(path, f"not a readable nico-life memory ({exc})") from None
    finally:
        conn.close()
    return g


def _read(conn, path: Path, window: int, windows: int) -> Glance:
    step = History(conn).last_step()
    sc = _scenario(conn.execute("SELECT scenario FROM run").fetchone()[0])
    g = Glance(step, sc.steps if sc else None, writer_pid(path))
    recent = conn.execute("SELECT step, wall_time FROM checkpoints ORDER BY id DESC LIMIT 6").fetchall()
    if recent:
        g.checkpoint_age_s = max(0.0, time.time() - recent[0][1])
    if len(recent) >= 2 and recent[0][1] > recent[-1][1]:
        g.steps_per_s = (recent[0][0] - recent[-1][0]) / (recent[0][1] - recent[-1][1])
    g.windows = _windows(conn, step or 0, window, windows)
    g.neurons = dict(conn.execute("SELECT m.name, COUNT(n.id) FROM maps m LEFT JOIN neurons n "
                                  "ON n.map = m.name GROUP BY m.name ORDER BY m.name"))
    g.links = dict(conn.execute("SELECT a.name, COUNT(l.s) FROM associations a LEFT JOIN links l "
                                "ON l.association = a.name GROUP BY a.name ORDER BY a.name"))
    g.events = [(s, Event(s, k, json.loads(a)).label()) for s, k, a in
                conn.execute("SELECT step, kind, args FROM events ORDER BY rowid")]
    if sc is not None:
        due = [e for e in sc.events if step is None or e.at >= step]
        g.next_event = (due[0].at, due[0].label()) if due else None
    return g


@lru_cache(maxsize=4)
def _scenario(text: str):
    """The run's scenario (parsed once: a run's scenario never changes), or None."""
    try:
        return parse_scenario(text)
    except ScenarioError:
        return None


def _windows(conn, step: int, window: int, count: int) -> list[tuple[int, float, float]]:
    first = max(0, (step // window - count) * window)
    rows = np.array(conn.execute("SELECT step, value FROM metrics WHERE name = 'reach_error_cm' "
                                 "AND step >= ? ORDER BY step", (first,)).fetchall()).reshape(-1, 2)
    out = []
    for lo in range(first, step, window):
        e = rows[(rows[:, 0] >= lo) & (rows[:, 0] < lo + window), 1]
        if len(e):
            out.append((lo, success_rate(e), float(np.median(e))))
    return out


def sparkline(values, *, lo: float | None = None, hi: float | None = None) -> str:
    """``values`` as a line of block characters (``lo`` .. ``hi``: lowest to highest bar)."""
    v = np.asarray(values, np.float64)
    if not v.size:
        return ""
    lo = float(v.min()) if lo is None else lo
    hi = float(v.max()) if hi is None else hi
    k = np.clip((v - lo) / max(hi - lo, 1e-12) * (len(_BARS) - 1), 0, len(_BARS) - 1)
    return "".join(_BARS[int(round(x))] for x in k)
