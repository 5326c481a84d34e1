"""The paper's open choices, and the readings of them that ``nico-life eval --reading`` runs.

The paper (Rahrakhshan et al., "Learning to Autonomously Reach Objects with NICO and
Grow-When-Required Networks") leaves parts of its protocol open.
Each faithful reading of such a choice is an option here, with the words it rests on; a
:class:`Reading` fixes every choice. ``best`` is the reading best supported by the text (the
protocol ``nico-life eval`` runs by default); each other reading changes one choice, so that
its effect is measured alone (the README's "Reproducing the paper" has the figures).

The options of each choice, with the paper's words, are :data:`CHOICES`
(``nico-life eval --readings`` prints them, and the readings).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

__all__ = ["Reading", "READINGS", "CHOICES", "DEFAULT_READING", "reading_named", "describe_readings"]

# each choice's options, the first the best supported, with the paper's words each rests on
CHOICES: dict[str, dict[str, str]] = {
    "arm_targets": {
        "configurations": "IV-C2 'random motor babbling is performed on the joints'; V-B 'tested "
                          "for 1000 iterations': held-out random joint configurations",
        "babbling": "IV-C2 'We record the dataset for 1000 iterations, while also interpolating "
                    "the data': the poses of a held-out babbling run",
        "training": "V-B names no held-out set: the arm's own training samples",
    },
    "arm_samples": {
        "recorded": "IV-C2 'We record the dataset for 1000 iterations, while also interpolating "
                    "the data, yielding 14910 samples': each motion's poses on the way, settled "
                    "and recorded",
        "interpolated": "the same words: the 1000 recorded poses, and between each two of them "
                        "points interpolated linearly (hand and joints alike) up to 14910",
    },
    "eye_hand_targets": {
        "workspace": "IV-C3 'randomly moving the arm within the reachable workspace': held-out "
                     "random poses in the workspace",
        "training": "V-C names no held-out set: where the eye-hand training triplets held the ball",
    },
    "env_change_targets": {
        "all": "V-D 'the locked shoulder joint ... makes it impossible to reach certain poses': "
               "the free arm's targets, some out of reach",
        "reachable": "IV-C4 'conducted in the same manner as in the eye-hand coordination "
                     "experiment': targets the locked arm can reach",
    },
}


@dataclass(frozen=True)
class Reading:
    """One reading of every open choice (the options in :data:`CHOICES`)."""

    name: str
    summary: str
    # each choice's first option, the best supported
    arm_targets: str = next(iter(CHOICES["arm_targets"]))
    arm_samples: str = next(iter(CHOICES["arm_samples"]))
    eye_hand_targets: str = next(iter(CHOICES["eye_hand_targets"]))
    env_change_targets: str = next(iter(CHOICES["env_change_targets"]))

    def __post_init__(self):
        for f in fields(self):
            if f.name in CHOICES and getattr(self, f.name) not in CHOICES[f.name]:
                raise ValueError(f"Reading {self.name!r}: {f.name} must be one of "
                                 f"{', '.join(CHOICES[f.name])}; got {getattr(self, f.name)!r}")

    def choices(self) -> dict[str, str]:
        """{choice: option} of this reading."""
        return {c: getattr(self, c) for c in CHOICES}


DEFAULT_READING = Reading("best", "the best-supported reading (the default)")
READINGS: dict[str, Reading] = {r.name: r for r in (
    DEFAULT_READING,
    Reading("arm-babbling", "the arm tested on a held-out babbling run's poses",
            arm_targets="babbling"),
    Reading("arm-training", "the arm tested on its own training samples", arm_targets="training"),
    Reading("arm-interpolated", "the arm's samples interpolated between its recorded poses",
            arm_samples="interpolated"),
    Reading("eye-hand-training", "eye-hand tested where its training triplets held the ball",
            eye_hand_targets="training"),
    Reading("locked-reachable", "the locked shoulder tested on targets the locked arm can reach",
            env_change_targets="reachable"),
)}


def reading_named(name: str) -> Reading:
    """The reading called ``name``.

    Raises:
        ValueError: no reading has that name (the message lists them).
    """
    try:
        return READINGS[name]
    except KeyError:
        raise ValueError(f"unknown reading {name!r}; choose one of {', '.join(READINGS)}") from None


def describe_readings() -> str:
    """The readings, what each changes, and every choice's options with the paper's words."""
    lines = [f"readings ({DEFAULT_READING.name}: the default; each other changes one choice):"]
    width = max(len(n) for n in READINGS)
    for r in READINGS.values():
        changed = ", ".join(f"{c}={o}" for c, o in r.choices().items()
                            if o != DEFAULT_READING.choices()[c])
        lines.append(f"  {r.name.ljust(width)}  {r.summary}" + (f" ({changed})" if changed else ""))
    lines.append(f"choices (the first option is {DEFAULT_READING.name}'s reading):")
    for choice, options in CHOICES.items():
        lines.append(f"  {choice}")
        lines += [f"    {o}: {words}" for o, words in options.items()]
    return "\n".join(lines)
