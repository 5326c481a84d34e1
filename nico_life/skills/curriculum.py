"""The paper's curriculum: each skill in turn babbles, then learns from what it babbled (gaze,
then arm, then eye-hand, which builds on both). The lifelong agent's bootstrap and the
evaluation's repeats both run it; the evaluation tests each stage as it is learnt."""

from __future__ import annotations

from typing import Callable, Iterator, Mapping

from nico_life.skills.base import Collected, Skill, World
from nico_life.skills.repertoire import Repertoire

__all__ = ["curriculum"]

Progress = Callable[[str, int], Callable[[int], None]]


Collect = Callable[[World, int, Callable[[int], None] | None], Collected]


def curriculum(skills: Repertoire, world: World, iterations: Mapping[str, int], *,
               progress: Progress | None = None,
               collect: Mapping[str, Collect] | None = None) -> Iterator[tuple[Skill, Collected]]:
    """Teach the skills in order; yield each skill and what it collected once it has learnt.

    Args:
        skills: the skills to teach.
        world: where they babble.
        iterations: babbling iterations per skill name; a skill given none is skipped.
        progress: ``progress(skill name, iterations)`` returns a tick for a progress bar.
        collect: by skill name, ``collect(world, iterations, tick)`` gathering that skill's
            rows instead of its own babbling (an evaluation's reading of the paper).
    """
    for skill in skills:
        n = iterations.get(skill.name, 0)
        if n <= 0:
            continue
        tick = progress(skill.name, n) if progress else None
        own = (collect or {}).get(skill.name)
        got = own(world, n, tick) if own else skills.collect(skill, world, n, tick=tick)
        skill.learn(got.rows)
        if skill is skills.eye_hand:  # the first hands the eyes saw: is the body its URDF?
            f = skill.fields(got.rows)
            skills.arm.doubt_schema(world, f["arm_deg"], f["hand_cm"])
        yield skill, got
