"""One reach trial: place the ball, look, reach, score. The lifelong loop, the probe, the
evaluation and the film each run this one, and success is decided here alone.

A trial's record (:class:`Trial`):

| field | unit | what |
|---|---|---|
| ``target_cm`` | cm, torso frame | where the ball was put |
| ``reach`` | | the :class:`~nico_life.skills.reaching.Reach` |
| ``error_cm`` | cm | the hand's distance from the ball after the reach |
| ``success`` | | the hand within :data:`SUCCESS_CM` of the ball |
| ``estimate_error_cm`` | cm | the eye-hand estimate's distance from the ball (NaN: not seen) |
| ``arm_error_cm`` | cm | the hand's distance from the estimate (NaN: not seen) |
| ``depth_error_cm`` | cm | the estimate beyond (+) or short of (-) the ball along the right eye's line of sight (NaN: not seen) |
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from nico_life.skills.base import World
    from nico_life.skills.reaching import Reach, ReachController

__all__ = ["SUCCESS_CM", "CLOSE_CM", "Trial", "reach_trial", "succeeded", "success_rate"]

SUCCESS_CM = 3.0  # graspable: the hand within 3 cm of the ball (the paper's criterion)
CLOSE_CM = 1.0  # reported beside it (``success_1cm_rate``): 3 cm is loose for a 5 cm ball


def succeeded(error_cm, *, within_cm: float = SUCCESS_CM):
    """Whether a reach that ended ``error_cm`` from the ball succeeded (a bool, or an array of
    them for an array of errors): within ``within_cm`` (default the paper's 3 cm)."""
    return np.asarray(error_cm) <= within_cm


def success_rate(errors_cm, *, within_cm: float = SUCCESS_CM) -> float:
    """The share of successful reaches among ``errors_cm`` (NaN for none), within ``within_cm``
    (default the paper's 3 cm; :data:`CLOSE_CM` for the strict rate)."""
    errors = np.asarray(errors_cm, np.float64)
    return float(np.mean(succeeded(errors, within_cm=within_cm))) if errors.size else float("nan")


@dataclass(frozen=True)
class Trial:
    """One reach trial's record (fields in the module's table)."""

    target_cm: np.ndarray
    reach: "Reach"
    depth_error_cm: float

    @property
    def error_cm(self) -> float:
        return self.reach.error_cm

    @property
    def seen(self) -> bool:
        return self.reach.seen

    @property
    def success(self) -> bool:
        return bool(succeeded(self.reach.error_cm))

    @property
    def estimate_error_cm(self) -> float:
        look = self.reach.look
        return float("nan") if look is None else float(np.linalg.norm(look.estimate_cm -
                                                                       self.target_cm))

    @property
    def arm_error_cm(self) -> float:
        look = self.reach.look
        return float("nan") if look is None else float(np.linalg.norm(look.hand_cm -
                                                                       look.estimate_cm))


def reach_trial(world: "World", reacher: "ReachController", target_cm) -> Trial:
    """Put the ball at ``target_cm``, let ``reacher`` look and reach, and score it.

    Args:
        world: the body and eye the skills act in.
        reacher: the reach controller (a repertoire's ``reacher``).
        target_cm: the ball's centre, torso frame.
    """
    body = world.body
    target = np.asarray(target_cm, np.float64)
    body.place_ball(target)
    r = reacher.reach(world)
    depth = float("nan")
    if r.look is not None:
        sight = target - body.point_cm("right_eye")
        depth = float((r.look.estimate_cm - target) @ sight / np.linalg.norm(sight))
    return Trial(target, r, depth)
