"""What the learner may know of a NICO: its senses and its acts, never the simulator's truth.

A physical NICO has its encoders (which may read off), its two cameras (which may turn in their
mounts), touch, and its URDF. :class:`Senses` is a body as the learner meets it under
``sensing: senses`` (and ``schema``): it commands joints, reads the encoders, renders the eyes'
images and feels touch, and it can act on the world (put the ball in the open hand, let it go,
hold it up before the eyes) without being told where anything is. It has no method that returns
the hand's, the ball's or a camera's true position: a skill handed one cannot read the truth,
and a skill that tries fails at once.

The truth stays with the world's own acts (placing a ball, applying an event: the
:class:`~nico_life.body.nico_body.NicoBody` itself) and with the scorer
(:mod:`nico_life.skills.tools.trial`, the probe, the ceilings).

The sensings (``sensing:`` in a scenario, ``nico-life eval --sensing``):

| sensing | where the hand is, to the learner | success, to the learner |
|---|---|---|
| ``senses`` | seen: the eyes triangulate the ball it holds or has put down (the body schema's cameras, :mod:`nico_life.body.schema`); unseen, no row | touch |
| ``schema`` | the URDF's forward kinematics of the encoder readings, never looked at (the baseline the eyes are measured against) | touch |
| ``simulator`` | the physics' exact grasp point (the paper's simulator reported it to the model) | the true distance |
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Mapping, Protocol

import numpy as np

if TYPE_CHECKING:
    from nico_life.body.nico_body import NicoBody

__all__ = ["ROBOT_MEMBERS", "Robot", "SCHEMA", "SENSES", "SENSINGS", "SIMULATOR", "Senses",
           "check_sensing"]

# what the learner knows of where its hand is (the module's table)
SENSES, SCHEMA, SIMULATOR = "senses", "schema", "simulator"
SENSINGS = (SENSES, SCHEMA, SIMULATOR)


class Robot(Protocol):
    """What a learner may do with a NICO and read of it: the one interface both bodies have,
    the simulated NICO's :class:`Senses` and the physical NICO's
    :class:`~nico_life.physical.body.PhysicalNico` (over its Dynamixel bus, or a virtual bus's).
    Nothing in it says where the hand, the ball or a camera truly is."""

    HEAD: tuple[str, ...]
    RIGHT_ARM: tuple[str, ...]
    JOINTS: tuple[str, ...]
    last_move_settled: bool
    moves: int  # settled (or given-up) moves
    motions: int  # commanded motions among them
    clock_us: int  # the robot's clock: what the moves took, microseconds

    def limits(self) -> dict[str, tuple[float, float]]: ...

    def angles(self) -> dict[str, float]: ...

    def angles_of(self, joints: tuple[str, ...]) -> np.ndarray: ...

    def move_to(self, targets: Mapping[str, float], *, along: bool = False) -> dict[str, float]:
        ...

    def change_angles(self, deltas: Mapping[str, float]) -> dict[str, float]: ...

    def random_angles(self, group=None, *, rng=None) -> dict[str, float]: ...

    def render_eye(self, *, width: int, height: int, eye: str = "right") -> np.ndarray: ...

    def touching_ball(self) -> bool: ...

    def ball_on_table(self) -> bool: ...

    @property
    def ball_in_hand(self) -> bool: ...

    def place_ball_in_hand(self) -> None: ...

    def grasp_ball(self) -> bool: ...

    def release_ball(self) -> None: ...

    def show_ball(self, depth_cm: float) -> None: ...


# the interface's members, by name (a test holds both bodies to them)
ROBOT_MEMBERS = tuple(sorted(
    {n for n in vars(Robot) if not n.startswith("_")} | set(Robot.__annotations__)))


class Senses:
    """A NICO as its learner may know it (see the module's docstring): the simulated NICO's
    :class:`Robot`.

    Args:
        body: the simulated NICO behind it (kept private: nothing here hands its truth out).
    """

    def __init__(self, body: "NicoBody"):
        self.__body = body
        self.HEAD, self.RIGHT_ARM, self.JOINTS = body.HEAD, body.RIGHT_ARM, body.JOINTS

    # ----------------------------------------------------------------- proprioception, commands
    def limits(self) -> dict[str, tuple[float, float]]:
        """Every joint's practical range, degrees (the URDF's)."""
        return self.__body.limits()

    def angles(self) -> dict[str, float]:
        """The encoders' readings, degrees."""
        return self.__body.angles()

    def angles_of(self, joints: tuple[str, ...]) -> np.ndarray:
        """The readings of ``joints``, degrees, in that order."""
        return self.__body.angles_of(joints)

    def move_to(self, targets: Mapping[str, float], *, along: bool = False) -> dict[str, float]:
        """Command joints (degrees, the encoders' frame) and wait until they settle; returns the
        readings (see :meth:`NicoBody.move_to <nico_life.body.nico_body.NicoBody.move_to>`)."""
        return self.__body.move_to(targets, along=along)

    def change_angles(self, deltas: Mapping[str, float]) -> dict[str, float]:
        """Move joints by ``deltas`` degrees from their readings (NICO's changeAngle)."""
        return self.__body.change_angles(deltas)

    def random_angles(self, group=None, *, rng: np.random.Generator | None = None) -> dict[str, float]:
        """Uniform random angles within the limits of ``group`` (default: the right arm)."""
        return self.__body.random_angles(self.RIGHT_ARM if group is None else group, rng=rng)

    @property
    def last_move_settled(self) -> bool:
        """Whether the last move came to rest (the servos report it)."""
        return self.__body.last_move_settled

    # what learning has cost: the moves, the commanded motions, the robot's clock (microseconds)
    @property
    def moves(self) -> int:
        return self.__body.moves

    @property
    def motions(self) -> int:
        return self.__body.motions

    @property
    def clock_us(self) -> int:
        return self.__body.clock_us

    # ------------------------------------------------------------------------------ the eyes
    def render_eye(self, *, width: int, height: int, eye: str = "right") -> np.ndarray:
        """One eye's image, uint8 RGB (height, width, 3)."""
        return self.__body.render_eye(width=width, height=height, eye=eye)

    # --------------------------------------------------------------------------------- touch
    def touching_ball(self) -> bool:
        """The hand (or a held tool) feels the ball."""
        return self.__body.touches("hand-ball")

    def ball_on_table(self) -> bool:
        """The ball the hand holds presses on the table (the hand feels it stop)."""
        return self.__body.touches("ball-table")

    @property
    def ball_in_hand(self) -> bool:
        """The hand holds the ball (it feels it)."""
        return self.__body.ball_in_hand

    # ------------------------------------------------------------------ acts on the world
    def place_ball_in_hand(self) -> None:
        """The experimenter puts the ball in the open hand (the paper's eye-hand babbling)."""
        self.__body.place_ball_in_hand()

    def grasp_ball(self) -> bool:
        """Close the hand on the ball it touches: the ball comes to the grasp point. Returns
        whether there was a ball to grasp (touch)."""
        if not self.touching_ball():
            return False
        self.__body.place_ball_in_hand()
        return True

    def release_ball(self) -> None:
        """Open the hand: on the table the ball rests where the hand set it down; elsewhere it
        stays where the hand held it (see :meth:`NicoBody.let_go_ball
        <nico_life.body.nico_body.NicoBody.let_go_ball>`)."""
        self.__body.let_go_ball()

    def show_ball(self, depth_cm: float) -> None:
        """The experimenter holds the ball ``depth_cm`` in front of the right eye, on its line
        of sight (gaze babbling starts with the ball at the image's centre)."""
        if not (math.isfinite(depth_cm) and depth_cm > 0):
            raise ValueError(f"show_ball: depth_cm must be positive, got {depth_cm!r}")
        self.__body.place_ball(self.__body.before_eye_cm(depth_cm))


def check_sensing(sensing: str) -> str:
    """``sensing`` if it is one of :data:`SENSINGS`; a ValueError that lists them otherwise."""
    if sensing not in SENSINGS:
        raise ValueError(f"unknown sensing {sensing!r}; choose one of {', '.join(SENSINGS)}")
    return sensing
