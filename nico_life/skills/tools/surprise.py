"""Surprise: when a skill's predictions suddenly fail, its body or its world has changed.

Each skill measures how wrong it was about its new rows before it learns them
(:meth:`~nico_life.skills.base.Skill.prediction_errors`; the arm: how far from each new hand the
remembered rows put it for the same joints; the eye-hand skill: how far its estimate of a view is
from where the ball lay). A :class:`Surprise` keeps those errors and says when the recent ones
jumped: the median of the last :data:`WINDOW` is more than :data:`FACTOR` times the median of the
(at least :data:`BASELINE`) ones before them, and beyond the skill's own noise floor. A change that
only narrows what the body can reach (a locked joint) leaves the remembered rows true and is no
surprise: the arm's joint health handles it.
Then the history starts over, so one change is noticed once, and the errors the skill makes
while it relearns are the baseline the next change is measured against.

A skill's answer to a surprise is to trust only what it experiences from then on
(:meth:`~nico_life.store.experience.ExperienceBuffer.turn_over`): the rows from before the change
describe a body that is gone, and a uniform reservoir would let them outvote the new ones for
thousands of steps.
"""

from __future__ import annotations

from collections import deque

import numpy as np

__all__ = ["BASELINE", "FACTOR", "HISTORY", "Surprise", "WINDOW"]

WINDOW = 20  # recent errors compared ...
HISTORY = 200  # ... with up to this many before them
BASELINE = 100  # (at least this many: the baseline)
FACTOR = 3.0


class Surprise:
    """The prediction errors of one skill and the test for a jump in them.

    Args:
        floor: the smallest recent median that counts as a surprise, in the errors' unit (a
            skill's errors can triple within its noise: a jump must also be this large).
    """

    def __init__(self, *, floor: float):
        self.floor = float(floor)
        self._errors: deque[float] = deque(maxlen=HISTORY + WINDOW)

    def observe(self, errors) -> None:
        """Add errors (finite ones; NaN, a prediction not made, is left out)."""
        e = np.asarray(errors, np.float64).ravel()
        self._errors.extend(e[np.isfinite(e)].tolist())

    def surprised(self) -> bool:
        """Whether the recent errors jumped (see the module); True starts the history over."""
        if len(self._errors) < WINDOW + BASELINE:
            return False
        errors = np.fromiter(self._errors, np.float64, len(self._errors))
        recent, before = np.median(errors[-WINDOW:]), np.median(errors[:-WINDOW])
        if recent > self.floor and recent > FACTOR * before:
            self._errors.clear()
            return True
        return False

    def get_state(self) -> list[float]:
        return list(self._errors)

    def set_state(self, errors) -> None:
        self._errors.clear()
        self._errors.extend(float(e) for e in errors)
