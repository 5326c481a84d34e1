"""Where to try next: goals chosen by the learning progress of regions of a sensed space.

Intrinsically motivated goal exploration (Baranes & Oudeyer's SAGG-RIAC; the ``explauto``
library's discretised interest model) splits the space of outcomes into regions and keeps, per
region, the errors of its latest attempts (how far the outcome fell from the goal). A region's
interest is its learning progress: how much the mean of its latest :data:`WINDOW` errors fell
below the mean of the :data:`WINDOW` before them. Only a fall counts (SAGG-RIAC's absolute change
made a region whose attempts swing between a miss and a failure, an unreachable corner of the
box, look like progress: from nothing, random goals then needed fewer motions than interest).
Goals are drawn from a region chosen with
probability proportional to its interest, uniformly inside it; a share of goals
(:data:`RANDOM_SHARE`) is uniform over the whole space, and a region with fewer than two
attempts counts as the most interesting one (it has never been measured). ``random`` goals, the
baseline, are uniform over the whole space.

What the choice can gain is bounded by measurement (``benchmarks/diagnose_goals.py``): on a table
with the chain readout from nothing, hand goals drawn where the probe's targets lie reach its 95 %
in 0.95 of random goals' motions at the median and 1.00 in the mean (14 seeds), less than the
seeds scatter them; every outcome teaches the arm's one model everywhere.

| state field | what |
|---|---|
| ``errors`` | per region (row-major over the grid), its latest ``2 x window`` errors, oldest first |
"""

from __future__ import annotations

import numpy as np

__all__ = ["GOALS", "Interest", "RANDOM_SHARE", "WINDOW"]

GOALS = ("none", "random", "interest")  # a scenario's schedule.goals
WINDOW = 4  # attempts per half of a region's progress window
RANDOM_SHARE = 0.2  # goals drawn uniformly however interesting the regions are
FLOOR = 1e-3  # the least interest a measured region keeps (no region is never chosen)


class Interest:
    """Goals in a box of a sensed space, by the learning progress of its regions.

    Args:
        low, high: the box's corners (the goal space's units: cm, pixels).
        cells: regions along each axis (1: the axis is not split).
        mode: ``interest`` (by learning progress) or ``random`` (uniform goals).
        window: attempts per half of a region's progress window.
        random_share: the share of uniform goals under ``interest``.
    """

    def __init__(self, low, high, cells, *, mode: str = "interest", window: int = WINDOW,
                 random_share: float = RANDOM_SHARE):
        self.low, self.high = np.asarray(low, np.float64), np.asarray(high, np.float64)
        self.cells = tuple(int(c) for c in cells)
        if not (self.low.shape == self.high.shape == (len(self.cells),)):
            raise ValueError("Interest: low, high and cells need one entry per axis of the space")
        if mode not in GOALS[1:]:
            raise ValueError(f"Interest: mode {mode!r}; choose random or interest")
        self.mode, self.window, self.random_share = mode, int(window), float(random_share)
        self.errors: list[list[float]] = [[] for _ in range(int(np.prod(self.cells)))]

    # ---------------------------------------------------------------------------- regions
    def region_of(self, goal: np.ndarray) -> int:
        """The region (row-major index) a point lies in (points outside: the nearest one)."""
        span = self.high - self.low
        t = (np.asarray(goal, np.float64) - self.low) / np.where(span > 0, span, 1.0)
        idx = np.clip((t * self.cells).astype(int), 0, np.array(self.cells) - 1)
        return int(np.ravel_multi_index(tuple(idx), self.cells))

    def progress(self) -> np.ndarray:
        """Each region's learning progress: how much the mean of its newer window of errors
        fell below the mean of the older one, 0 if it did not (a region with one window or
        less: over what it has; NaN: under two attempts)."""
        out = np.full(len(self.errors), np.nan)
        for i, e in enumerate(self.errors):
            if len(e) < 2:
                continue
            half = min(self.window, len(e) // 2)
            out[i] = max(0.0, np.mean(e[-2 * half:-half]) - np.mean(e[-half:]))
        return out

    def probabilities(self) -> np.ndarray:
        """The chance each region gives the next goal (``interest`` mode; the uniform share
        spread by the regions' volume, all equal)."""
        n = len(self.errors)
        p = self.progress()
        top = np.nanmax(p) if np.isfinite(p).any() else 1.0
        p = np.where(np.isnan(p), max(top, FLOOR), np.maximum(p, FLOOR))
        return self.random_share / n + (1.0 - self.random_share) * p / p.sum()

    # ------------------------------------------------------------------------------ goals
    def choose(self, rng: np.random.Generator) -> np.ndarray:
        """The next goal (drawn from ``rng``)."""
        if self.mode == "random":
            return rng.uniform(self.low, self.high)
        region = int(rng.choice(len(self.errors), p=self.probabilities()))
        idx = np.array(np.unravel_index(region, self.cells))
        size = (self.high - self.low) / self.cells
        return self.low + (idx + rng.uniform(size=len(self.cells))) * size

    def update(self, goal: np.ndarray, error: float) -> None:
        """Record an attempt at ``goal`` that missed it by ``error``."""
        e = self.errors[self.region_of(goal)]
        e.append(float(error))
        del e[:-2 * self.window]

    # ------------------------------------------------------------------------------ state
    def get_state(self) -> dict:
        return {"errors": [list(e) for e in self.errors]}

    def set_state(self, state: dict) -> None:
        errors = state.get("errors")
        if errors is not None:
            if len(errors) != len(self.errors):
                raise ValueError(f"Interest.set_state: {len(errors)} regions saved, this space has "
                                 f"{len(self.errors)}; was it saved with another grid?")
            self.errors = [[float(v) for v in e] for e in errors]
