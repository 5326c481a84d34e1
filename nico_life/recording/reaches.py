"""Reaches a memory's replica makes at fresh targets (as ``nico-life video`` films them), in a
recording: NICO's body and eyes every frame on the ``reach_s`` timeline, and where each reach
landed against its ball."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nico_life.recording import entities as E
from nico_life.recording.scene import BodyScene
from nico_life.recording.sdk import rerun
from nico_life.skills.tools.trial import reach_trial, succeeded
from nico_life.skills.tools.workspace import sample_arm_configs

__all__ = ["ReachLog", "log_reaches"]

FRAMES_PER_S = 15.0  # frames per simulated second of a reach
HIT, MISS, TARGET = (60, 200, 60), (230, 40, 40), (255, 255, 255)


@dataclass(frozen=True)
class ReachLog:
    """What :func:`log_reaches` logged: each reach's error, and the frames."""

    errors_cm: tuple[float, ...]
    frames: int


class _Frames:
    """Logs a frame of the body and the eyes every ``1 / FRAMES_PER_S`` simulated seconds of the
    reaches (called at each physics step of a move), at ``step`` and along ``reach_s``."""

    def __init__(self, rec, body, step: int):
        self.rec, self.body, self.step = rec, body, step
        self.scene = BodyScene(body)
        self.every = max(1, round(1.0 / FRAMES_PER_S / body.observe_interval_s))
        self.seconds, self.calls, self.frames = 0.0, 0, 0

    def at_now(self) -> None:
        self.rec.set_time(E.STEP, sequence=self.step)
        self.rec.set_time(E.REACH_S, duration=self.seconds)

    def frame(self) -> None:
        self.at_now()
        self.scene.log_pose(self.rec)
        self.scene.log_eyes(self.rec)
        self.frames += 1

    def tick(self) -> None:
        self.calls += 1
        self.seconds += self.body.observe_interval_s
        if self.calls % self.every == 0:
            self.frame()


def _log_landings(rec, targets_cm: np.ndarray, hands_cm: list, errors_cm: list) -> None:
    """The reaches so far: their balls, where the hand landed, a line from one to the other."""
    rr = rerun()
    done, landed = np.asarray(targets_cm) / 100.0, np.asarray(hands_cm) / 100.0
    colours = [HIT if ok else MISS for ok in succeeded(errors_cm)]
    rec.log(E.REACH_TARGETS, rr.Points3D(done, radii=0.006, colors=[TARGET]))
    rec.log(E.REACH_HANDS, rr.Points3D(landed, radii=0.006, colors=colours,
                                       labels=[f"{e:.1f} cm" for e in errors_cm]))
    rec.log(E.REACH_MISSES, rr.LineStrips3D(np.stack([done, landed], axis=1), radii=0.0015,
                                            colors=colours))


def log_reaches(rec, agent, *, reaches: int, step: int, seed: int = 0,
                workspace: str | None = None) -> ReachLog:
    """``reaches`` reaches of ``agent`` (a replica: it learns nothing) at targets seeded by ``seed``,
    logged at ``step`` on the ``step`` timeline and along ``reach_s``.

    Args:
        rec: the recording stream.
        agent: the memory's replica (:func:`nico_life.agent.replica.replica`).
        reaches: how many.
        step: the memory's step (where the reaches sit on the ``step`` timeline).
        seed: seeds the targets.
        workspace: where the targets lie (default: the memory's scenario's).

    Returns:
        The errors and the frame count.
    """
    body = agent.body
    targets = sample_arm_configs(np.random.default_rng(seed), reaches,
                                 workspace or agent.scenario.workspace)[1]
    frames = _Frames(rec, body, step)
    frames.at_now()
    frames.scene.log_geometry(rec)
    errors, hands = [], []
    for target in targets:
        body.place_ball(target)
        frames.frame()
        with body.observed(frames.tick):
            reach = reach_trial(agent.world, agent.skills.reacher, target, truth=body).reach
        frames.frame()
        errors.append(reach.error_cm)
        hands.append(body.hand_position_cm() if reach.hand_cm is None else reach.hand_cm)
        _log_landings(rec, targets[:len(hands)], hands, errors)
        frames.seconds += 0.5  # a pause between reaches on the timeline
    return ReachLog(tuple(float(e) for e in errors), frames.frames)
