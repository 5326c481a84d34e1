"""Sensorimotor experience of one skill: rows of named fields, bounded by reservoir sampling.

A row's fields are declared once, by an :class:`ExperienceLayout`, and read by name::

    layout = ExperienceLayout(hand_cm=3, arm_deg=4)
    rows = layout.join(hand_cm=H, arm_deg=Q)      # (N, 7)
    layout.split(rows)["arm_deg"]                 # (N, 4), a view

Without a capacity every sample is kept. With one, the buffer keeps a uniform random sample of
everything it was offered (Vitter's algorithm R), so a lifelong run's memory stays bounded while
old and new experience stay represented in proportion. With ``supersede=(field, radius)`` a new
row instead takes the slot of the remembered row nearest it in that field when one lies within
the radius: a newer look at the same place replaces the older one (where the world is the same
there, as what the eye sees of a place on the table), so the memory follows what the agent
learns to measure better instead of averaging it with what it measured worse.

After a change of the body or the world (a skill's surprise, :mod:`~nico_life.skills.tools.surprise`)
:meth:`ExperienceBuffer.turn_over` makes every row remembered so far stale: new rows take the
stale rows' slots first, and once the new rows number :data:`TRUSTED_MIN_ROWS` (or a quarter of
the memory, if less) :attr:`ExperienceBuffer.rows` holds the new rows only, so that the readouts
fit the body that is, not the one that was. Once no stale row is left the reservoir goes on over
what came after the change.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ExperienceBuffer", "ExperienceChanges", "ExperienceLayout", "Remembered",
           "TRUSTED_MIN_ROWS", "TRUSTED_MIN_SHARE"]

TRUSTED_MIN_ROWS = 2000  # new rows a turned-over memory needs before it fits them alone ...
TRUSTED_MIN_SHARE = 0.25  # ... or this share of the memory, if fewer


class ExperienceLayout:
    """The named fields of an experience row, in order, each with its width.

    Args:
        **widths: field name -> number of values, in row order (e.g. ``hand_cm=3, arm_deg=4``).
    """

    def __init__(self, **widths: int):
        if not widths:
            raise ValueError("ExperienceLayout needs at least one field, e.g. values=3")
        for name, w in widths.items():
            if isinstance(w, bool) or not isinstance(w, int) or w < 1:
                raise ValueError(f"ExperienceLayout.{name}: width must be a positive integer, got {w!r}")
        self.fields: tuple[tuple[str, int], ...] = tuple(widths.items())
        self.width = sum(widths.values())
        starts = np.cumsum([0] + list(widths.values()))
        self._slices = {n: slice(int(a), int(b)) for n, a, b in zip(widths, starts[:-1], starts[1:])}

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self._slices)

    def slice_of(self, name: str) -> slice:
        """The columns of field ``name`` in a row."""
        return self._slices[name]

    def split(self, rows) -> dict[str, np.ndarray]:
        """{field name: (N, width) view} of ``rows`` (N, :attr:`width`)."""
        rows = np.asarray(rows, np.float64).reshape(-1, self.width)
        return {n: rows[:, s] for n, s in self._slices.items()}

    def join(self, **parts) -> np.ndarray:
        """Rows from every field, given by name: ``join(hand_cm=H, arm_deg=Q)``."""
        if set(parts) != set(self._slices):
            raise ValueError(f"ExperienceLayout.join: expected the fields {', '.join(self.names)}; "
                             f"got {', '.join(parts) or 'none'}")
        cols = [np.asarray(parts[n], np.float64).reshape(-1, w) for n, w in self.fields]
        if len({len(c) for c in cols}) > 1:
            raise ValueError("ExperienceLayout.join: every field needs the same number of rows; got "
                             + ", ".join(f"{n} {len(c)}" for (n, _), c in zip(self.fields, cols)))
        return np.hstack(cols)

    def empty(self) -> np.ndarray:
        return np.zeros((0, self.width))

    def to_json(self) -> list[list]:
        return [[n, w] for n, w in self.fields]

    @classmethod
    def from_json(cls, fields) -> "ExperienceLayout":
        return cls(**{str(n): int(w) for n, w in fields})

    def __eq__(self, other) -> bool:
        return isinstance(other, ExperienceLayout) and self.fields == other.fields

    def __hash__(self) -> int:
        return hash(self.fields)

    def __repr__(self) -> str:
        return "ExperienceLayout(" + ", ".join(f"{n}={w}" for n, w in self.fields) + ")"


class Remembered(tuple):
    """Fields of a memory's rows (a tuple of arrays, unpacked as one), and ``key``: while the key
    is the same, so are the rows (what an index over them may rely on)."""

    def __new__(cls, fields, *, key):
        self = super().__new__(cls, fields)
        self.key = key
        return self


@dataclass(frozen=True)
class ExperienceChanges:
    """Slots written since the last drain, with their current rows and the step they came at."""

    slots: np.ndarray
    rows: np.ndarray
    steps: np.ndarray


class ExperienceBuffer:
    """Rows laid out by ``layout``.

    Args:
        layout: the row's named fields.
        capacity: the most rows kept (None: unbounded; 0: none, for a readout that answers from
            its maps alone).
        rng: decides which old row a new one replaces once full, and what :meth:`sample` draws.
        supersede: (field name, radius in that field's units): a new row replaces the nearest
            remembered row within the radius, if any (None: never).
    """

    def __init__(self, layout: ExperienceLayout, *, capacity: int | None = None,
                 rng: np.random.Generator, supersede: tuple[str, float] | None = None):
        if not isinstance(layout, ExperienceLayout):
            raise ValueError("ExperienceBuffer.layout must be an ExperienceLayout, e.g. "
                             "ExperienceLayout(hand_cm=3, arm_deg=4)")
        if capacity is not None and capacity < 0:
            raise ValueError(f"ExperienceBuffer.capacity must be >= 0 or None, got {capacity}")
        if supersede is not None and (supersede[0] not in layout.names or not supersede[1] > 0):
            raise ValueError(f"ExperienceBuffer.supersede must be (a field of {layout}, a positive "
                             f"radius), got {supersede!r}")
        self.layout = layout
        self.supersede = supersede
        self.width = layout.width
        self.capacity = capacity
        self.rng = rng
        self._rows = np.zeros((0, self.width))
        self._steps = np.zeros(0, np.int64)
        self._n = 0
        self.seen = 0
        self.step = 0  # stamped on rows added without an explicit step
        self._dirty: dict[int, None] = {}
        self._view: np.ndarray | None = None  # the rows a turned-over memory offers
        self.version = 0  # changes whenever :attr:`rows` may have (an index over them is stale)
        self._trust(None)  # sets trusted_from: a turnover's step, rows stamped before are stale

    def __len__(self) -> int:
        return self._n

    @property
    def rows(self) -> np.ndarray:
        """The remembered rows the readouts fit: all of them, or after a turnover the new ones
        once there are enough (see the module)."""
        if self.trusted_from is None:
            return self._rows[: self._n]
        if self._view is None:
            fresh = ~self._stale_mask()
            enough = fresh.sum() >= min(TRUSTED_MIN_ROWS, np.ceil(TRUSTED_MIN_SHARE * self._n))
            self._view = self._rows[: self._n][fresh] if enough else self._rows[: self._n]
        return self._view

    def _stale_mask(self) -> np.ndarray:
        """Which remembered rows are stale: stamped before the turnover (the rows added since
        are stamped at or after it), so the steps the store keeps are all a resume needs."""
        return self._steps[: self._n] < self.trusted_from

    @property
    def stale(self) -> int:
        """Rows from before the last turnover still held (0: none, or no turnover)."""
        return 0 if self.trusted_from is None else self._stale

    def _trust(self, step: int | None) -> None:
        """Rows stamped before ``step`` are stale from now on (None: every row is trusted).
        Their count and the first slot that may hold one are kept up to date by :meth:`add`, so
        that a turnover's new rows find the stale slots without a pass over every row."""
        self.trusted_from, self._view = (None if step is None else int(step)), None
        self.version += 1
        self._stale = 0 if step is None else int(self._stale_mask().sum())
        self._stale_cursor = 0  # no stale slot below it

    def turn_over(self, step: int) -> None:
        """Make every row stamped before ``step`` stale (the body or the world changed then)."""
        self._trust(step)
        self.seen = self._n - self.stale  # the reservoir restarts after the change
        if not self.stale:
            self._trust(None)

    def weighted(self, stale: float) -> tuple[np.ndarray, np.ndarray]:
        """Every remembered row and its weight: 1, or ``stale`` for a row from before the last
        turnover (a fit that keeps the body that was as a prior where new rows are few)."""
        rows, w = self._rows[: self._n], np.ones(self._n)
        if self.trusted_from is not None:
            w[self._stale_mask()] = stale
        return rows, w

    def field(self, name: str) -> np.ndarray:
        """One field of every remembered row, (N, width), by name."""
        return self.layout.split(self.rows)[name]

    def sample(self, k: int) -> np.ndarray:
        """``k`` distinct rows of :attr:`rows` (at most all of them), drawn uniformly."""
        rows = self.rows
        return rows[self.rng.choice(len(rows), min(k, len(rows)), replace=False)]

    def add(self, rows, *, step: int | None = None) -> None:
        step = self.step if step is None else step
        rows = np.asarray(rows, np.float64).reshape(-1, self.width)
        for row in rows:
            slot = self._superseded(row)
            if slot is None:
                slot = self._stale_slot() if self.trusted_from is not None else None
            held = self._n  # slots below it hold a row; _free_slot may add one
            if slot is None:
                slot = self._free_slot()
            self.seen += 1
            if slot is None:  # the reservoir keeps what it has
                continue
            if self.trusted_from is not None:
                was = slot < held and self._steps[slot] < self.trusted_from
                now = step < self.trusted_from
                self._stale += int(now) - int(was)
                if now:
                    self._stale_cursor = min(self._stale_cursor, slot)
            self._rows[slot] = row
            self._steps[slot] = step
            self._dirty[slot] = None
            self._view = None
            self.version += 1
        if self.trusted_from is not None and not self.stale:
            self._trust(None)  # every stale row replaced: the reservoir goes on

    def _stale_slot(self) -> int | None:
        """The first stale slot (a turned-over memory's new rows replace those first)."""
        if not self._stale:
            return None
        steps, slot = self._steps, self._stale_cursor
        while slot < self._n and steps[slot] >= self.trusted_from:
            slot += 1
        self._stale_cursor = slot
        return slot if slot < self._n else None

    def _free_slot(self) -> int | None:
        """A new slot while there is room; once full, algorithm R's pick (None: not kept)."""
        if self.capacity is None or self._n < self.capacity:
            self._grow(self._n + 1)
            self._n += 1
            return self._n - 1
        if self.capacity == 0:  # nothing is kept (and nothing drawn)
            return None
        slot = int(self.rng.integers(0, self.seen + 1))
        return slot if slot < self.capacity else None

    def _superseded(self, row: np.ndarray) -> int | None:
        """The slot a new row supersedes, or None."""
        if self.supersede is None or not self._n:
            return None
        name, radius = self.supersede
        cols = self.layout.slice_of(name)
        d2 = ((self._rows[: self._n, cols] - row[cols]) ** 2).sum(1)
        slot = int(np.argmin(d2))
        return slot if d2[slot] <= radius * radius else None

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

    def requeue(self, changes: ExperienceChanges) -> None:
        """Mark drained slots unwritten again (their write failed): the next drain has them."""
        for slot in changes.slots.tolist():
            self._dirty[slot] = None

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
        self._trust(None)

    def restore_turnover(self, step: int | None) -> None:
        """After :meth:`restore`: the turnover of ``step`` (None: none) in force again; the rows
        stamped before it that are still held are the stale ones, as they were."""
        self._trust(step)
