"""Sensorimotor experience of one skill: fixed-width rows, bounded by reservoir sampling.

Without a capacity every sample is kept. With one, the buffer keeps a uniform random sample of
everything it was offered (Vitter's algorithm R), so a lifelong run's memory stays bounded while
old and new experience stay represented in proportion.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ExperienceBuffer", "ExperienceChanges"]


@dataclass(frozen=True)
class ExperienceChanges:
    """Slots written since the last drain, with their current rows and the step they came at."""

    slots: np.ndarray
    rows: np.ndarray
    steps: np.ndarray


class ExperienceBuffer:
    """Rows of ``width`` numbers.

    Args:
        width: numbers per sample (e.g. 3 hand + 4 joint values).
        capacity: the most rows kept (None: unbounded).
        rng: decides which old row a new one replaces once full.
    """

    def __init__(self, width: int, *, capacity: int | None = None, rng: np.random.Generator):
        if capacity is not None and capacity < 1:
            raise ValueError(f"ExperienceBuffer.capacity must be positive or None, got {capacity}")
        self.width = int(width)
        self.capacity = capacity
        self.rng = rng
        self._rows = np.zeros((0, self.width))
        self._steps = np.zeros(0, np.int64)
        self._n = 0
        self.seen = 0
        self.step = 0  # stamped on rows added without an explicit step
        self._dirty: dict[int, None] = {}

    def __len__(self) -> int:
        return self._n

    @property
    def rows(self) -> np.ndarray:
        return self._rows[: self._n]

    def add(self, rows, *, step: int | None = None) -> None:
        step = self.step if step is None else step
        rows = np.asarray(rows, np.float64).reshape(-1, self.width)
        for row in rows:
            if self.capacity is None or self._n < self.capacity:
                slot = self._n
                self._grow(slot + 1)
                self._n += 1
            else:
                slot = int(self.rng.integers(0, self.seen + 1))
                if slot >= self.capacity:
                    self.seen += 1
                    continue
            self._rows[slot] = row
            self._steps[slot] = step
            self._dirty[slot] = None
            self.seen += 1

    def _grow(self, n: int) -> None:
        if n > len(self._rows):
            size = max(n, 2 * len(self._rows), 64)
            if self.capacity is not None:
                size = min(size, self.capacity)
            rows = np.zeros((size, self.width))
            rows[: self._n] = self._rows[: self._n]
            steps = np.zeros(size, np.int64)
            steps[: self._n] = self._steps[: self._n]
            self._rows, self._steps = rows, steps

    def drain_changes(self) -> ExperienceChanges:
        slots = np.fromiter(self._dirty, np.int64, len(self._dirty))
        self._dirty.clear()
        return ExperienceChanges(slots, self._rows[slots].copy(), self._steps[slots].copy())

    def restore(self, slots, rows, steps, *, seen: int) -> None:
        """Rebuild from stored rows (slot numbers as written)."""
        slots = np.asarray(slots, np.int64)
        n = int(slots.max()) + 1 if slots.size else 0
        self._grow(n)
        self._rows[slots] = np.asarray(rows, np.float64).reshape(-1, self.width)
        self._steps[slots] = steps
        self._n = n
        self.seen = int(seen)
        self._dirty.clear()
