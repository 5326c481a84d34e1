"""The skills, in the order the curriculum teaches them, and what a scenario sets for each.

Cheap to import (scenario validation reads it; the skills themselves pull in the simulator and
the compiler). A skill's class takes its name from here, so a skill is named in this one place;
adding a skill is its file, its line here and its line in the repertoire.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["ARM", "EYE_HAND", "GAZE", "SKILLS", "SkillEntry"]


@dataclass(frozen=True)
class SkillEntry:
    """One skill as a scenario sees it.

    Attributes:
        name: the skill's name (its maps, links and experience in a memory are named after it).
        babble: the default babbling iterations per lifelong step (``schedule.babble.<name>``).
        bootstrap: the default babbling iterations of the bootstrap curriculum
            (``bootstrap.<name>_iterations``; the paper's 1000).
        builds_on: the skills it needs trained first (the evaluation's stage of this skill
            trains them too).
    """

    name: str
    babble: int
    bootstrap: int = 1000
    builds_on: tuple[str, ...] = ()

    @property
    def stage(self) -> str:
        """The evaluation's name for this skill's stage (``eye-hand``)."""
        return self.name.replace("_", "-")


GAZE = SkillEntry("gaze", babble=2)
ARM = SkillEntry("arm", babble=5)
EYE_HAND = SkillEntry("eye_hand", babble=2, builds_on=(GAZE.name, ARM.name))
SKILLS: tuple[SkillEntry, ...] = (GAZE, ARM, EYE_HAND)
