"""One NICO, built in one place: the body, its eye, the world its skills act in, the pose pools
and the skills, from a scenario or from the evaluation's sizes.

The lifelong agent, the evaluation's repeats, the probe (a world of its own around the agent's
body) and the read-only replica all build theirs here; so will the Gymnasium environment. Each
component draws from its own random stream (:mod:`nico_life.streams`).
"""

from __future__ import annotations

from dataclasses import dataclass

from nico_life.body import NicoBody
from nico_life.senses import SIMULATOR
from nico_life.skills.base import World
from nico_life.skills.repertoire import Repertoire
from nico_life.skills.tools.perception import Eye
from nico_life.skills.tools.readouts import readout_named
from nico_life.skills.tools.workspace import PosePool
from nico_life.streams import Streams

__all__ = ["Nico", "build_nico"]


@dataclass
class Nico:
    """A NICO and its skills.

    Attributes:
        body: the simulated robot: the world's acts and the scorer read its truth (a virtual
            bus's simulated body over its side channel; None on a physical NICO).
        eye: its eyes as the skills use them (the noise draws from the ``eye`` stream).
        world: what the skills act in (babbling draws from the ``babbling`` stream).
        skills: the repertoire (gaze, arm, eye-hand) with the scenario's readout.
        target_poses: where reach targets come from (the whole arm's reach).
        streams: every random stream of this NICO.
    """

    body: NicoBody
    eye: Eye
    world: World
    skills: Repertoire
    target_poses: PosePool
    streams: Streams

    @property
    def robot(self):
        """The body the skills move and sense with (:attr:`world`'s)."""
        return self.world.body

    def close(self) -> None:
        if self.body is not None:
            self.body.close()
        if self.robot is not self.body and hasattr(self.robot, "close"):
            self.robot.close()

    def __enter__(self) -> "Nico":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def build_nico(*, seed: int, workspace: str, method: str, epochs: int,
               experience_capacity: int = 50_000, streams: Streams | None = None,
               arm_motor_activity: float | None = None, sensing: str = SIMULATOR,
               robot=None, truth=None, reality=None) -> Nico:
    """A fresh NICO.

    Args:
        seed: seeds the streams (unless given) and the body.
        workspace: ``table`` (the table stands in front of NICO) or ``free``.
        method: the readout every skill is given (:func:`~nico_life.skills.tools.readouts.
            readout_named`).
        epochs: GWR epochs per learning call.
        experience_capacity: samples each skill remembers.
        streams: the random streams (default: ``Streams(seed)``).
        arm_motor_activity: the arm's motor map's activity threshold (None: the paper's).
        sensing: what the skills know of where the hand is (:data:`~nico_life.senses.SENSINGS`):
            other than ``simulator``, the world hands them the body's senses, no truth.
        robot: a physical NICO (:class:`~nico_life.physical.PhysicalNico`) for the skills to
            move and sense with, instead of a simulated one (``sensing`` then not ``simulator``).
        truth: with ``robot``, what scores it: a virtual bus's simulated body, or None.
        reality: how the simulated body differs from its URDF
            (:class:`~nico_life.body.reality.Reality`; None: ideal).

    Raises:
        ValueError: ``method`` names no readout, or ``sensing`` no sensing.
    """
    readout = readout_named(method)
    streams = Streams(seed) if streams is None else streams
    skills = Repertoire(rng=streams, epochs=epochs, readout=readout,
                        experience_capacity=experience_capacity,
                        arm_motor_activity=arm_motor_activity)
    body = NicoBody(seed=seed, table=workspace == "table", reality=reality) if robot is None \
        else truth
    world = World.build(body, Eye(body if robot is None else robot, rng=streams("eye")), streams,
                        workspace, sensing=sensing, robot=robot)
    skills.arm.learn_in(senses_only=not world.reports_hand)
    return Nico(body, world.eye, world, skills, PosePool(streams("poses:targets"), workspace),
                streams)
