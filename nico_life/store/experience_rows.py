"""Experience buffers as rows: ``experience_sets`` (layout, capacity, how many were offered) and
``experience`` (one row a slot, the sample as float64 bytes, the step it came at)."""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from nico_life.store.codec import f8, f8_rows
from nico_life.store.experience import ExperienceBuffer, ExperienceChanges, ExperienceLayout
from nico_life.store.rows import Rows

__all__ = ["ExperienceRows", "StoredExperience"]


@dataclass(frozen=True)
class StoredExperience:
    """One skill's experience as the file holds it."""

    layout: ExperienceLayout
    capacity: int | None
    seen: int
    slots: np.ndarray
    steps: np.ndarray
    rows: np.ndarray

    def into(self, buf: ExperienceBuffer) -> None:
        if len(self.slots):
            buf.restore(self.slots, self.rows, self.steps, seen=self.seen)
        else:
            buf.seen = self.seen


class ExperienceRows(Rows):
    """Reads and writes the experience of one connection."""

    table, key = "experience_sets", "skill"

    def counts(self) -> dict[str, int]:
        """{skill: rows remembered}."""
        return dict(self.conn.execute(
            "SELECT s.skill, COUNT(e.slot) FROM experience_sets s LEFT JOIN experience e "
            "ON e.skill = s.skill GROUP BY s.skill ORDER BY s.skill").fetchall())

    def register(self, skill: str, buf: ExperienceBuffer) -> None:
        self.conn.execute("INSERT OR IGNORE INTO experience_sets VALUES (?, ?, ?, ?, ?)",
                          (skill, buf.width, buf.capacity, buf.seen,
                           json.dumps(buf.layout.to_json())))

    def write(self, skill: str, ch: ExperienceChanges, *, seen: int) -> int:
        """Write the slots that changed and the count offered; return the rows written."""
        self.conn.executemany("INSERT OR REPLACE INTO experience VALUES (?, ?, ?, ?)",
                              [(skill, int(s), int(st), f8(r))
                               for s, st, r in zip(ch.slots, ch.steps, ch.rows)])
        self.conn.execute("UPDATE experience_sets SET seen = ? WHERE skill = ?", (seen, skill))
        return len(ch.slots) + 1

    def read(self, skill: str) -> StoredExperience | None:
        row = self.conn.execute("SELECT width, capacity, seen, layout FROM experience_sets "
                                "WHERE skill = ?", (skill,)).fetchone()
        if row is None:
            return None
        width, capacity, seen, layout = row
        data = self.conn.execute("SELECT slot, step, data FROM experience WHERE skill = ? "
                                 "ORDER BY slot", (skill,)).fetchall()
        slots, steps, blobs = zip(*data) if data else ((), (), ())
        return StoredExperience(ExperienceLayout.from_json(json.loads(layout)), capacity, seen,
                                np.array(slots, np.int64), np.array(steps, np.int64),
                                f8_rows(blobs, width))
