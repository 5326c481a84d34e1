"""The memory's time series: metrics (step, name, value: ``metric_values`` clustered by name and
step, the names in ``metric_names``), ``events`` (what a scenario did, when), ``checkpoints``
(one row a checkpoint) and ``agent_state`` (the state of the last one); old metrics and checkpoint
rows are thinned so that a lifelong run's file stays bounded."""

from __future__ import annotations

import json
import time
from typing import Any

from nico_life.store.codec import decode, encode
from nico_life.store.rows import Rows

__all__ = ["History", "KEEP_STEPS", "OLD_FACTOR"]

# metrics older than KEEP_STEPS keep one step in 10, older than OLD_FACTOR * KEEP_STEPS one in
# 100: a lifelong run's history grows by a hundredth of its full rate (the probes are all kept).
# Before schema 5 full rate was ~0.75 MB per 1000 steps (ten per-reach rows a step), one in 10
# ~0.13 MB, one in 100 ~0.03 (benchmarks/bench_history.py); at 2000 the history stayed near 2 MB
# from step 4000 on. Schema 5's rows, clustered by name, take under a third: at 2000 it stays
# near 0.7 MB (0.64 at step 5000, 0.74 at 20,000)
KEEP_STEPS = 2000
OLD_FACTOR = 2


class History(Rows):
    """Reads and writes the time series of one connection."""

    table, key = "metrics", "name"

    # -------------------------------------------------------------------------------- writing
    def write(self, metrics: list, events: list, state: dict[str, Any], step: int) -> int:
        c = self.conn
        c.executemany("INSERT INTO metric_values VALUES (?, ?, ?, ?)", self._numbered(metrics))
        c.executemany("INSERT INTO events VALUES (?, ?, ?)", events)
        c.executemany("INSERT OR REPLACE INTO agent_state VALUES (?, ?)",
                      [(k, encode(v)) for k, v in state.items()])
        c.execute("INSERT OR REPLACE INTO agent_state VALUES ('step', ?)", (encode(int(step)),))
        return len(metrics) + len(events) + len(state) + 1

    def _numbered(self, metrics: list) -> list[tuple[int, int, int, float]]:
        """(name id, step, seq, value) rows: a new name gets an id, and each value is numbered
        after those its name already has at that step (a probe may follow a checkpoint)."""
        c, ids, seq = self.conn, {}, {}
        for name in dict.fromkeys(n for _, n, _ in metrics):
            c.execute("INSERT OR IGNORE INTO metric_names (name) VALUES (?)", (name,))
            ids[name] = c.execute("SELECT id FROM metric_names WHERE name = ?", (name,)).fetchone()[0]
        out = []
        for step, name, value in metrics:
            key = (ids[name], step)
            if key not in seq:
                seq[key] = c.execute("SELECT COALESCE(MAX(seq) + 1, 0) FROM metric_values "
                                     "WHERE name = ? AND step = ?", key).fetchone()[0]
            out.append((*key, seq[key], value))
            seq[key] += 1
        return out

    def log_checkpoint(self, step: int, rows: int, seconds: float) -> None:
        self.conn.execute("INSERT INTO checkpoints (step, wall_time, rows_written, seconds) "
                          "VALUES (?, ?, ?, ?)", (int(step), time.time(), rows, seconds))

    def thin(self, step: int) -> int:
        """Thin old metrics and checkpoint rows (in batches); return the rows deleted."""
        c, keep_steps = self.conn, KEEP_STEPS
        done = 0
        for level, (age, stride) in enumerate(((keep_steps, 10), (OLD_FACTOR * keep_steps, 100))):
            key = f"thinned_{level}"
            row = c.execute("SELECT value FROM meta WHERE key = ?", (key,)).fetchone()
            lo, hi = int(row[0]) if row else 0, step - age
            if hi - lo < keep_steps // 5:  # thin in batches, not at every checkpoint
                continue
            # the probes are the run's clean curve, a handful of rows per hundred steps: kept
            for table, keep in (("metric_values", " AND name NOT IN (SELECT id FROM metric_names "
                                                  "WHERE name LIKE 'probe:%')"), ("checkpoints", "")):
                done += c.execute(f"DELETE FROM {table} WHERE step >= ? AND step < ? AND step % ? != 0"
                                  + keep, (lo, hi, stride)).rowcount
            c.execute("INSERT OR REPLACE INTO meta VALUES (?, ?)", (key, str(hi)))
        return done

    # -------------------------------------------------------------------------------- reading
    def last_step(self) -> int | None:
        row = self.conn.execute("SELECT value FROM agent_state WHERE key = 'step'").fetchone()
        return None if row is None else int(decode(row[0]))

    def state(self) -> dict[str, Any]:
        return {k: decode(v) for k, v in self.conn.execute("SELECT key, value FROM agent_state")}

    def metrics(self, name: str | None = None, *,
                prefix: str | None = None) -> list[tuple[int, str, float]]:
        """(step, name, value) rows by step, then name (in the order names were first written),
        a step's values of one name in the order written: all, one ``name``, or the names
        starting with ``prefix``."""
        q, args = ("SELECT v.step, n.name, v.value FROM metric_values v JOIN metric_names n "
                   "ON n.id = v.name"), ()
        if name is not None:
            q, args = q + " WHERE n.name = ?", (name,)
        elif prefix is not None:  # every name that starts with prefix sorts below prefix + U+FFFF
            q, args = q + " WHERE n.name >= ? AND n.name < ?", (prefix, prefix + "\uffff")
        return list(self.conn.execute(q + " ORDER BY v.step, v.name, v.seq", args))

    def events(self) -> list[tuple[int, str, dict]]:
        return [(s, k, json.loads(a)) for s, k, a in
                self.conn.execute("SELECT step, kind, args FROM events ORDER BY rowid")]

    def checkpoints(self) -> tuple[int, dict | None]:
        """(how many, the last one as {"step", "rows_written", "seconds"} or None)."""
        count = self.conn.execute("SELECT COUNT(*) FROM checkpoints").fetchone()[0]
        last = self.conn.execute("SELECT step, rows_written, seconds FROM checkpoints "
                                 "ORDER BY id DESC LIMIT 1").fetchone()
        return count, None if last is None else dict(zip(("step", "rows_written", "seconds"), last))
