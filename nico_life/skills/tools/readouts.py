"""Readouts: how a skill turns what it senses into what it does, from its maps and links.

A readout is an object a skill is given, chosen once from the scenario's ``method`` by
:func:`readout_named`; no skill tests a readout's name. Each readout builds the two kinds of
answer the skills need:

- :meth:`Readout.mapping`, a one-to-one mapping (gaze: ball pixels -> head change; eye-hand:
  head angles -> hand position): ``f(X (N, d)) -> (N, m)``;
- :meth:`Readout.inverse`, the redundant arm (hand position -> 4 joints):
  ``f(targets (N, 3), *, fixed={joint index: angle}) -> (N, 4)``.

| readout | answer | eyes |
|---|---|---|
| ``paper`` | the paper's: the sensory BMU's most strongly linked motor neuron | one |
| ``local`` | interpolated: a blend of the nearest samples; the arm's, a local forward model around the paper's answer (:mod:`~nico_life.skills.tools.local_fits`) | one |
| ``stereo`` | ``local``, and the eye-hand skill adds the disparity between the two eyes (:mod:`~nico_life.skills.stereo`) | two |
| ``maps`` | from the maps alone: the blended models of the neurons nearest the query (:mod:`~nico_life.neuron_models`; a data-poor neuron pools its neighbours' statistics); the arm's, Gauss-Newton on its motor neurons' quadratic forward models (3000 neurons), keeping the joints its recent moves kept still; the eye sights a ball by its outline | one |
| ``maps-stereo`` | ``maps``, with the two eyes of ``stereo`` | two |
| ``chain`` | ``local``, but the arm's: a forward model over every remembered row in the basis of a chain of revolute joints, exact from about 100 rows (:mod:`~nico_life.skills.tools.chain_fits`), inverted by Gauss-Newton; the gaze's, a cubic in the ball's offset over every remembered look (:mod:`~nico_life.skills.tools.gaze_fits`); for a start from nothing | one |
| ``chain-stereo`` | ``chain``, with the two eyes of ``stereo``, whose estimate is a fit over every remembered row in the head's chain basis times (1, 1 / disparity) | two |
| ``urdf`` | no learning: the URDF and its cameras' pinhole model (:mod:`~nico_life.skills.tools.urdf_fits`): the gaze turns by the pinhole's angles, two eyes triangulate, the arm inverts the URDF's kinematics; the baseline beside every learner | two |

A readout that ``uses_models`` has every skill teach its maps' neuron models from each sample
(the others leave them empty, so their memories and figures are what they were). A readout that
does not ``reads_links`` answers from those models alone, so the skills grow neither the Hebbian
links nor the map only the links join (the gaze's head-change map, the arm's hand map): a
``maps`` memory holds one map a skill, each neuron with its model.

Adding a readout is one class here and one line in :data:`READOUTS`. This module is cheap to
import (no compiler): the fits are imported when a skill first asks for one.
"""

from __future__ import annotations

from typing import Callable, ClassVar

import numpy as np

__all__ = ["ChainReadout", "ChainStereoReadout", "LocalReadout", "MapsReadout", "MapsStereoReadout", "PaperReadout", "READOUTS", "Readout",
           "StereoReadout", "UrdfReadout", "readout_named", "refusal_in_world"]

Mapping = Callable[[np.ndarray], np.ndarray]
Samples = Callable[[], tuple[np.ndarray, np.ndarray]] | None


class Readout:
    """The paper's readout; subclasses override what they answer differently.

    Attributes:
        name: what a scenario's ``method`` calls it.
        refines_look: the eye-hand skill corrects the head angles of a look by the gaze's change
            for what is left of the ball's offset from the image centre (an interpolating gaze
            can say it; the paper's snaps to a neuron).
        eyes: how many eyes the eye-hand skill looks with.
        uses_models: the skills teach their maps' neuron models (:mod:`nico_life.neuron_models`).
        sights_outline: one eye sights the ball by its outline's centre, not its centroid (the
            fingers hide part of a ball in the hand and pull the centroid off its centre; a look
            at a whole ball agrees either way).
        keeps_held_joints: the arm plans with the joints its recent moves kept still where they
            are (:meth:`~nico_life.skills.tools.health.JointHealth.held`), as with stuck ones: a
            descent over the whole map otherwise wanders to postures the body no longer takes.
        reads_links: the answers read the Hebbian links (the paper's, and the interpolating
            readouts' starting points); when false the skills learn no links, and a map that
            only links read (:attr:`~nico_life.skills.base.MapPairSkill.unmodelled`) is not
            grown: nothing would read either (half the memory of a ``maps`` run, and its time).
        fits_all_rows: the arm's answers are one fit over every remembered row, weighted (after
            a surprise under a sensing, the arm adds its refitted schema's rows to them).
        unfit_for_nico: why NICO's world does not offer it (measured under the senses), or ""
            where it does: it adapts to the benchmark of changes there.
        starts_from_nothing: it reaches from ``bootstrap: none`` under the senses (NICO's world
            refuses a start from nothing to the others).
        unfit_after_curriculum: why NICO's world runs it from nothing only (measured after the
            curriculum), or "".
        knows_from_the_start: it answers before any experience (the URDF's answers): no skill
            of it ever :attr:`~nico_life.skills.base.Skill.knows_nothing`.
    """

    name: ClassVar[str] = "paper"
    refines_look: ClassVar[bool] = False
    eyes: ClassVar[int] = 1
    uses_models: ClassVar[bool] = False
    sights_outline: ClassVar[bool] = False
    keeps_held_joints: ClassVar[bool] = False
    reads_links: ClassVar[bool] = True
    fits_all_rows: ClassVar[bool] = False
    unfit_for_nico: ClassVar[str] = ("the paper's own readout, kept to reproduce it: a neuron's "
                                      "answer, 3.05 cm at the median with the simulator's hand")
    starts_from_nothing: ClassVar[bool] = False
    unfit_after_curriculum: ClassVar[str] = ""
    knows_from_the_start: ClassVar[bool] = False

    def mapping(self, assoc, *, samples: Samples = None, k: int | None = None,
                models=None) -> Mapping:
        """A one-to-one mapping read from ``assoc`` (sensory -> motor).

        Args:
            assoc: the association (its sensory map takes the input).
            samples: the remembered (input, output) rows an interpolating readout may fit.
            k: how many neighbours an interpolating readout blends.
            models: the sensory map's neuron models (input -> output), for a readout that uses them.
        """
        return lambda X: assoc.predict(np.atleast_2d(np.asarray(X, np.float64)))

    def gaze_mapping(self, assoc, *, samples: Samples = None, models=None) -> Mapping:
        """The gaze's mapping (ball pixels -> head change): a :meth:`mapping` unless a readout
        fits the remembered looks (``samples``) as a whole."""
        return self.mapping(assoc, models=models)

    def stereo_mapping(self, assoc, *, samples: Samples = None, k: int | None = None,
                       models=None, weighted: Samples = None,
                       disparity_weight: float = 1.0) -> Mapping:
        """The two-eyed estimate (head angles and ``disparity_weight`` x disparity -> hand): a
        :meth:`mapping` unless a readout knows the inputs' geometry (``weighted``: every
        remembered row and its weight, for a fit over all of them)."""
        return self.mapping(assoc, samples=samples, k=k, models=models)

    def inverse(self, assoc, lower, upper, *, samples: Samples = None, neighbours: int = 16,
                iterations: int = 3, models=None, weighted: Samples = None
                ) -> Callable[..., np.ndarray]:
        """The arm's inverse read from ``assoc`` (hand -> joints).

        Args:
            lower, upper: joint limits, degrees.
            samples: remembered (hand, joints) rows a local fit may use.
            weighted: every remembered (hand, joints) row and its weight, for a fit over all.
            neighbours, iterations: the local fit's size and Gauss-Newton steps.
            models: the motor map's neuron models (joints -> hand), for a readout that uses them.
        """
        return lambda targets, *, fixed=None: assoc.predict(np.atleast_2d(targets))

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


PaperReadout = Readout


class LocalReadout(Readout):
    """Interpolating readouts (see :mod:`nico_life.skills.tools.local_fits`)."""

    name = "local"
    refines_look = True
    unfit_for_nico = ("under the senses it does not adapt (a turned eye left it at 52 % and a "
                      "held tool at 30 % of a 96 % ceiling, 300 steps after the change)")

    def mapping(self, assoc, *, samples: Samples = None, k: int | None = None,
                models=None) -> Mapping:
        from nico_life.skills.tools.local_fits import Blend

        return Blend(assoc, k=k, samples=samples)

    def inverse(self, assoc, lower, upper, *, samples: Samples = None, neighbours: int = 16,
                iterations: int = 3, models=None, weighted: Samples = None
                ) -> Callable[..., np.ndarray]:
        from nico_life.skills.tools.local_fits import LocalInverse

        return LocalInverse(assoc, lower, upper, neighbours=neighbours, iterations=iterations,
                            samples=samples)


class StereoReadout(LocalReadout):
    """``local``, with two eyes."""

    name = "stereo"
    eyes = 2
    unfit_for_nico = "its arm is local's, which does not adapt under the senses"


class MapsReadout(Readout):
    """From the maps alone (see :mod:`nico_life.skills.tools.model_fits`): no remembered rows."""

    name = "maps"
    refines_look = True
    uses_models = True
    sights_outline = True
    keeps_held_joints = True
    reads_links = False
    unfit_for_nico = ("one eye, never measured against the benchmark of changes under the "
                      "senses; two eyes see what it sees, and depth")

    def mapping(self, assoc, *, samples: Samples = None, k: int | None = None,
                models=None) -> Mapping:
        from nico_life.skills.tools.model_fits import ModelMapping

        return ModelMapping(assoc, models)

    def inverse(self, assoc, lower, upper, *, samples: Samples = None, neighbours: int = 16,
                iterations: int = 3, models=None, weighted: Samples = None
                ) -> Callable[..., np.ndarray]:
        from nico_life.skills.tools.model_fits import ModelInverse

        return ModelInverse(assoc, models, lower, upper)


class MapsStereoReadout(MapsReadout):
    """``maps``, with two eyes."""

    name = "maps-stereo"
    eyes = 2
    unfit_for_nico = ""


class ChainReadout(LocalReadout):
    """``local``, with the arm's forward model in a revolute chain's basis over every remembered
    row (see :mod:`nico_life.skills.tools.chain_fits`)."""

    name = "chain"
    keeps_held_joints = True
    fits_all_rows = True
    unfit_for_nico = ("one eye, which cannot place the ball a hand still holds: it cannot start "
                      "from nothing, the one thing it is for")

    def inverse(self, assoc, lower, upper, *, samples: Samples = None, neighbours: int = 16,
                iterations: int = 3, models=None, weighted: Samples = None
                ) -> Callable[..., np.ndarray]:
        from nico_life.skills.tools.chain_fits import ChainInverse

        return ChainInverse(lower, upper, samples=weighted or samples)

    def stereo_mapping(self, assoc, *, samples: Samples = None, k: int | None = None,
                       models=None, weighted: Samples = None,
                       disparity_weight: float = 1.0) -> Mapping:
        from nico_life.skills.tools.chain_fits import ChainSight

        return ChainSight(samples=weighted or samples, disparity_weight=disparity_weight,
                          fallback=self.mapping(assoc, samples=samples, k=k, models=models))

    def gaze_mapping(self, assoc, *, samples: Samples = None, models=None) -> Mapping:
        from nico_life.skills.tools.gaze_fits import GazeFit

        return GazeFit(samples=samples, fallback=self.mapping(assoc, models=models))


class ChainStereoReadout(ChainReadout):
    """``chain``, with two eyes."""

    name = "chain-stereo"
    eyes = 2
    unfit_for_nico = ""
    starts_from_nothing = True
    unfit_after_curriculum = ("a turned eye held it at 89.7 % of its ceiling 400 steps on (seed 3 "
                              "of the benchmark of changes)")


class UrdfReadout(Readout):
    """The URDF's own answers, no learning (see :mod:`nico_life.skills.tools.urdf_fits`)."""

    name = "urdf"
    eyes = 2
    refines_look = True
    sights_outline = True
    reads_links = False
    unfit_for_nico = ""
    starts_from_nothing = True
    knows_from_the_start = True

    def mapping(self, assoc, *, samples: Samples = None, k: int | None = None,
                models=None) -> Mapping:
        from nico_life.skills.tools.urdf_fits import UrdfMonoSight

        return UrdfMonoSight()

    def gaze_mapping(self, assoc, *, samples: Samples = None, models=None) -> Mapping:
        from nico_life.skills.tools.urdf_fits import UrdfGaze

        return UrdfGaze()

    def stereo_mapping(self, assoc, *, samples: Samples = None, k: int | None = None,
                       models=None, weighted: Samples = None,
                       disparity_weight: float = 1.0) -> Mapping:
        from nico_life.skills.tools.urdf_fits import UrdfSight

        return UrdfSight(disparity_weight=disparity_weight)

    def inverse(self, assoc, lower, upper, *, samples: Samples = None, neighbours: int = 16,
                iterations: int = 3, models=None, weighted: Samples = None
                ) -> Callable[..., np.ndarray]:
        from nico_life.skills.tools.urdf_fits import UrdfInverse

        return UrdfInverse(lower, upper)


READOUTS: dict[str, type[Readout]] = {r.name: r for r in (PaperReadout, LocalReadout, StereoReadout,
                                                          MapsReadout, MapsStereoReadout,
                                                          ChainReadout, ChainStereoReadout,
                                                          UrdfReadout)}


def refusal_in_world(method: str, *, world, from_nothing: bool,
                     paper: str = "world: paper") -> str | None:
    """Why ``world`` (a :class:`~nico_life.worlds.WorldSettings`) does not run the readout
    ``method`` (from nothing: with ``bootstrap: none``), naming what to use (``paper``: how the
    message names the paper's world); None where it does.

    Raises:
        ValueError: no such readout.
    """
    readout = readout_named(method)
    if world.offers_every_readout:
        return None
    # the learners offered (the URDF's answer is a baseline, not a learner to suggest)
    offered = [r for r in READOUTS.values() if not r.unfit_for_nico and not r.knows_from_the_start]
    fit = " or ".join(r.name for r in offered if not r.unfit_after_curriculum)
    can = " or ".join(r.name for r in offered if r.starts_from_nothing)
    if readout.unfit_for_nico:
        return (f"{method} is not offered in {world.title}: {readout.unfit_for_nico}; use {fit} "
                f"(from nothing: {can}), or {paper}")
    if from_nothing and not readout.starts_from_nothing:
        return (f"{method} does not reach from nothing under the senses; with bootstrap: none use "
                f"{can}, or {paper}")
    if not from_nothing and readout.unfit_after_curriculum:
        return (f"{method} runs in {world.title} from nothing only (bootstrap: none): after the "
                f"curriculum {readout.unfit_after_curriculum}; use {fit}, or {paper}")
    return None


def readout_named(name: str) -> Readout:
    """The readout a scenario's ``method`` names.

    Raises:
        ValueError: no such readout (the message lists them).
    """
    try:
        return READOUTS[name]()
    except KeyError:
        raise ValueError(f"unknown method {name!r}; choose one of {', '.join(READOUTS)}") from None
