"""The agent's skills together, in the order the curriculum teaches them: gaze, arm, eye-hand."""

from __future__ import annotations

from contextlib import contextmanager
from typing import Iterator

import numpy as np

from nico_life.gwr import GWR
from nico_life.hebbian import Association
from nico_life.neuron_models import NeuronModels
from nico_life.skills.arm import ArmSkill
from nico_life.skills.base import Collected, Link, Skill
from nico_life.skills.eye_hand import EyeHandSkill
from nico_life.skills.goal_babbling import GoalBabbling
from nico_life.skills.gaze import GazeSkill
from nico_life.skills.practice import TablePractice
from nico_life.skills.reaching import ReachController
from nico_life.skills.tools.readouts import PaperReadout, Readout
from nico_life.skills.stereo import StereoEyeHandSkill
from nico_life.streams import Streams

__all__ = ["Repertoire"]


class Repertoire:
    """Every skill of one NICO.

    Args:
        rng: the random streams every map and memory draws from (each its own), or one
            generator they all share.
        epochs: GWR epochs per learning call of the curriculum.
        readout: how every skill reads its links out (with two eyes, the eye-hand skill is
            :class:`~nico_life.skills.stereo.StereoEyeHandSkill`).
        experience_capacity: samples each skill remembers.
        arm_motor_activity: the arm's motor map's activity threshold (None: the paper's).
    """

    def __init__(self, *, rng: "Streams | np.random.Generator", epochs: int = 40,
                 readout: Readout = PaperReadout(), experience_capacity: int = 50_000,
                 arm_motor_activity: float | None = None):
        kw = dict(rng=rng, epochs=epochs, readout=readout, experience_capacity=experience_capacity)
        self.gaze = GazeSkill(**kw)
        self.arm = ArmSkill(**kw, motor_activity=arm_motor_activity)
        eye_hand = StereoEyeHandSkill if readout.eyes == 2 else EyeHandSkill
        self.eye_hand = eye_hand(self.arm, self.gaze, **kw)
        self._skills: tuple[Skill, ...] = (self.gaze, self.arm, self.eye_hand)
        # what the skills do together: reach, and the eye-hand skill's lifelong practice
        self.reacher = ReachController(self.eye_hand)
        self.practice = TablePractice(self.eye_hand)
        self._practise = {self.eye_hand.name: self.practice.practise,
                          self.arm.name: self.practice.arm_practise}
        self._collect = {self.eye_hand.name: self.practice.collect}
        self.goals: GoalBabbling | None = None  # goal babbling, once :meth:`explore` sets it

    def explore(self, mode: str, *, workspace: str) -> None:
        """How the gaze and eye-hand skills practise: ``none`` (the paper's babbling and the
        table practice), or goal babbling with ``random`` or ``interest`` goals
        (:mod:`~nico_life.skills.goal_babbling`)."""
        if mode == "none":
            return
        self.goals = goals = GoalBabbling(self.gaze, self.eye_hand, workspace=workspace, mode=mode)
        self._practise[self.gaze.name] = goals.gaze
        self._practise[self.eye_hand.name] = lambda world, n, tick=None: goals.hand(
            world, n, aim=self.practice.goal_aim(world), look=self.practice.goal_look(world),
            tick=tick)

    def __iter__(self) -> Iterator[Skill]:
        return iter(self._skills)

    def __getitem__(self, name: str) -> Skill:
        for skill in self._skills:
            if skill.name == name:
                return skill
        raise KeyError(f"no skill named {name!r}; skills: {', '.join(self.names)}")

    def collect(self, skill: Skill, world, iterations: int, *, tick=None) -> Collected:
        """The curriculum's babbling of ``skill``: its own, but for the eye-hand skill's on a
        table under a sensing (:meth:`~nico_life.skills.practice.TablePractice.collect`)."""
        return self._collect.get(skill.name, skill.collect)(world, iterations, tick=tick)

    def practise(self, skill: Skill, world, iterations: int) -> Collected:
        """Lifelong practice of ``skill``: its own policy where it has one (the eye-hand
        skill's :class:`~nico_life.skills.practice.TablePractice`; goal babbling after
        :meth:`explore`), else its babbling."""
        return self._practise.get(skill.name, skill.practise)(world, iterations)

    @contextmanager
    def learning_along(self) -> Iterator[dict[str, list[np.ndarray]]]:
        """While open, the rows the skills' own control gives along the way, by skill name
        (goal babbling: each centring's looks, the gaze's exact samples); nothing otherwise (the
        paper's curriculum learns from its babbling only)."""
        if self.goals is None:
            yield {}
            return
        with self.gaze.learning_from_saccades() as looks:
            yield {self.gaze.name: looks}

    def get_state(self) -> dict:
        """What the repertoire keeps besides its skills' own: the goals' interest."""
        return {} if self.goals is None else {"goals": self.goals.get_state()}

    def set_state(self, state: dict) -> None:
        if self.goals is not None and "goals" in state:
            self.goals.set_state(state["goals"])

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(s.name for s in self._skills)

    def maps(self) -> dict[str, GWR]:
        """Every map of every skill, by its name in the memory."""
        return {name: gwr for s in self._skills for name, gwr in s.maps().items()}

    def links(self) -> list[Link]:
        return [link for s in self._skills for link in s.links()]

    def associations(self) -> dict[str, Association]:
        return {link.name: link.assoc for link in self.links()}

    def models(self) -> dict[str, NeuronModels]:
        """Every map's neuron models, by the map's name."""
        return {name: m for s in self._skills for name, m in s.models().items()}

    def describe(self) -> str:
        """``gaze_sensory 812, gaze_motor 640, ...``: neurons per map."""
        return ", ".join(f"{n} {g.n_neurons}" for n, g in self.maps().items())
