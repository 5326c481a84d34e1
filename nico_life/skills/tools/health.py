"""Which joints obey: proprioceptive evidence from the arm's own moves.

After each move the arm compares how far each joint went with how far it was commanded to go. A
joint that, over its last few clearly commanded moves, barely moved is taken to be stuck (a
locked or damaged servo) at the angle it keeps; the local readout then plans with the others. As
soon as a stuck joint follows a command again (babbling keeps commanding every joint), it is
trusted again.

A joint the arm's recent moves kept still (neither moved by a command nor moving against one)
is *held* (:meth:`JointHealth.held`): babbling that draws poses a locked arm can take never
commands the locked joint, so it never shows as stuck, yet the body has been working without it.
A readout that plans in the posture it has been using (``maps``) keeps held joints where they are.
"""

from __future__ import annotations

from collections import deque

import numpy as np

__all__ = ["JointHealth"]

MIN_COMMANDED_DEG = 3.0  # smaller commanded changes say little about a joint
STUCK_RATIO = 0.1  # moved less than a tenth of what was commanded
EVIDENCE = 4  # consecutive clear moves before a joint counts as stuck
HELD_MOVES = 24  # clear moves over which a held joint stayed ...
HELD_SPREAD_DEG = 0.5  # ... within this range of angles


class JointHealth:
    def __init__(self, joints: tuple[str, ...]):
        self.joints = joints
        self._ratios = [deque(maxlen=EVIDENCE) for _ in joints]
        self._angle = np.zeros(len(joints))
        self._recent = deque(maxlen=HELD_MOVES)  # the angles after each of the last clear moves

    def observe(self, before, command, after) -> None:
        before, command, after = (np.asarray(v, np.float64) for v in (before, command, after))
        asked = command - before
        for j, d in enumerate(asked):
            if abs(d) >= MIN_COMMANDED_DEG:
                self._ratios[j].append(abs(after[j] - before[j]) / abs(d))
        if np.abs(asked).max() >= MIN_COMMANDED_DEG:
            self._recent.append(after.tolist())
        self._angle = after

    def stuck(self) -> dict[int, float]:
        """{joint index: the angle it is stuck at} for the joints that do not follow commands."""
        return {j: float(self._angle[j]) for j, r in enumerate(self._ratios)
                if len(r) == EVIDENCE and max(r) < STUCK_RATIO}

    def held(self) -> dict[int, float]:
        """{joint index: its angle} for the joints that stayed within :data:`HELD_SPREAD_DEG`
        over the last :data:`HELD_MOVES` clear moves (stuck ones among them)."""
        if len(self._recent) < HELD_MOVES:
            return {}
        recent = np.asarray(self._recent)
        spread = recent.max(axis=0) - recent.min(axis=0)
        return {int(j): float(self._angle[j]) for j in np.flatnonzero(spread < HELD_SPREAD_DEG)}

    def get_state(self) -> dict:
        return {"ratios": [list(r) for r in self._ratios], "angle": self._angle.tolist(),
                "recent": list(self._recent)}

    def set_state(self, state: dict) -> None:
        for d, values in zip(self._ratios, state["ratios"]):
            d.clear()
            d.extend(values)
        self._angle = np.asarray(state["angle"], np.float64)
        self._recent.clear()
        self._recent.extend(state.get("recent", ()))  # memories from before held none
