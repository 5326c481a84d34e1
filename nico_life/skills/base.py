"""The shape every skill fills in, the way dm_control's ``Task`` and ``Entity`` declare theirs.

A skill owns GWR maps and the Hebbian links between them (each link names its sensory and its
motor map), declares the fields of its experience rows, and does five things: ``collect``
(babble in the world, as the paper's curriculum does), ``practise`` (gather experience in the
lifelong loop; babbling unless the skill knows better), ``learn (train its maps and links on new rows and remember them),
``replay`` (train its maps again on remembered rows) and ``get_state``/``set_state`` (whatever
else it keeps). The agent, the curriculum, the evaluation and the store loop over skills and
never name one; a map or a link added to a skill is checkpointed, restored and counted by
``stats`` without touching them.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, replace
from typing import Callable, ClassVar

import numpy as np

from nico_life.gwr import GWR, GWRParams
from nico_life.hebbian import Association
from nico_life.neuron_models import ModelParams, NeuronModels
from nico_life.skills.tools.readouts import PaperReadout, Readout
from nico_life.skills.world import World
from nico_life.store.experience import ExperienceBuffer, ExperienceLayout, Remembered
from nico_life.streams import Streams, as_streams


__all__ = ["Collected", "Link", "MapPairSkill", "Skill", "Tick", "World"]

Tick = Callable[[int], None] | None


@dataclass(frozen=True)
class Link:
    """A Hebbian association a skill owns, and the names of the maps it joins."""

    name: str
    assoc: Association
    sensory: str
    motor: str


@dataclass(frozen=True)
class Collected:
    """What one round of babbling gave: rows in the skill's layout, and iterations cancelled
    (e.g. a hand the eye could not centre)."""

    rows: np.ndarray
    cancelled: int = 0


class Skill(ABC):
    """One sensorimotor skill.

    Subclasses set ``name`` and ``layout`` and an :class:`ExperienceBuffer` ``memory`` with that
    layout, and fill in the abstract methods.
    """

    name: ClassVar[str]
    layout: ClassVar[ExperienceLayout]
    memory: ExperienceBuffer
    # the smallest median prediction error that can be a surprise (the skill's errors' unit;
    # infinite: the skill makes no predictions to test), see skills.tools.surprise
    surprise_floor: ClassVar[float] = float("inf")

    @abstractmethod
    def maps(self) -> dict[str, GWR]:
        """The maps this skill owns, by their name in the memory."""

    @abstractmethod
    def links(self) -> tuple[Link, ...]:
        """The associations this skill owns (their maps may belong to another skill)."""

    def models(self) -> dict[str, NeuronModels]:
        """The neuron models this skill's maps carry, by their map's name (taught only when the
        readout :attr:`~nico_life.skills.tools.readouts.Readout.uses_models`)."""
        return {}

    def teach_models(self, models: NeuronModels, X: np.ndarray, Y: np.ndarray) -> None:
        """Fold samples into ``models`` when the readout reads them."""
        if self.readout.uses_models and len(X):
            models.learn(X, Y)

    def teach_links(self, assoc: Association, S: np.ndarray, M: np.ndarray) -> None:
        """Strengthen ``assoc``'s links on the pairs when the readout reads links."""
        if self.readout.reads_links and len(S):
            assoc.learn(S, M)

    @abstractmethod
    def collect(self, world: World, iterations: int, *, tick: Tick = None) -> Collected:
        """Babble ``iterations`` times in ``world``; zero iterations collect nothing."""

    def practise(self, world: World, iterations: int, *, tick: Tick = None) -> Collected:
        """Lifelong practice, ``iterations`` times: the babbling of :meth:`collect` unless a
        skill knows a better way to gather experience once it has its bootstrap."""
        return self.collect(world, iterations, tick=tick)

    @abstractmethod
    def learn(self, rows: np.ndarray, *, epochs: int | None = None) -> None:
        """Train the maps (continuing them) and the links on ``rows``, then remember them."""

    @abstractmethod
    def replay(self, rows: np.ndarray, *, epochs: int) -> None:
        """Train the maps again on remembered ``rows`` (the links keep what they learnt)."""

    @property
    def knows_nothing(self) -> bool:
        """Whether the skill's readout has nothing to answer from yet (a start from nothing
        before its maps started): no link (what the paper's and the local readouts start
        from) and no neuron model (what the maps readouts read). A readout that knows from the
        start (the URDF's) never knows nothing."""
        if self.readout.knows_from_the_start:
            return False
        return not any(link.assoc.has_links for link in self.links()) and \
            not any(m.n_models for m in self.models().values())

    def starts(self, rows: np.ndarray) -> bool:
        """Whether ``rows`` can train the skill's maps: an empty GWR map starts from two samples
        at once (a start from nothing's first single row is only remembered, for replay)."""
        return len(rows) >= 2 or all(g.n_neurons for g in self.trained_maps())

    def trained_maps(self) -> list[GWR]:
        """The maps the skill's rows train (with its readout)."""
        return list(self.maps().values())

    def prediction_errors(self, rows: np.ndarray) -> np.ndarray:
        """How wrong the skill's readout is about new ``rows`` before it learns them (NaN: no
        prediction), in the unit of :attr:`surprise_floor`: its evidence that something changed."""
        return np.full(len(rows), np.nan)

    def after_surprise(self, world: World) -> None:
        """What the skill does once its predictions failed, after its links and models from
        before were weakened (nothing, unless a skill has a prior to fall back on)."""

    def get_state(self) -> dict:
        """What the skill keeps besides its maps, links and memory (JSON-able)."""
        return {}

    def set_state(self, state: dict) -> None:
        """Take back what :meth:`get_state` gave."""

    def fields(self, rows: np.ndarray) -> dict[str, np.ndarray]:
        """``rows`` split into this skill's named fields."""
        return self.layout.split(rows)

    def remembered(self, *names: str) -> Remembered:
        """The named fields of every remembered row, in the order asked for (keyed by the
        memory's version: a readout's index over them lasts while the rows do)."""
        f = self.fields(self.memory.rows)
        return Remembered((f[n] for n in names), key=(id(self.memory), self.memory.version))

    def remembered_weighted(self, *names: str, stale: float) -> tuple[np.ndarray, ...]:
        """The named fields of every remembered row, stale ones too, and each row's weight (1;
        ``stale`` for a row from before the last turnover)."""
        rows, weights = self.memory.weighted(stale)
        f = self.fields(rows)
        return (*(f[n] for n in names), weights)

    @property
    def readout(self) -> Readout:
        """How the skill reads its maps and links out; setting one rebuilds the answers."""
        return self._readout

    @readout.setter
    def readout(self, readout: Readout) -> None:
        self._readout = readout
        self._bind(readout)

    def _bind(self, readout: Readout) -> None:
        """Build the skill's answers (its mappings) with ``readout``."""


class MapPairSkill(Skill):
    """A skill of one sensory map, one motor map and the link between them (the paper's gaze and
    arm skills): maps ``<name>_sensory`` and ``<name>_motor``, association ``<name>``.

    Subclasses set ``sensory_field`` and ``motor_field`` (the layout's fields each map learns)
    and ``sensory_params`` and ``motor_params`` (their GWR parameters), and ``modelled``: which
    map's neurons model the other side (``sensory``: sensory -> motor, a one-to-one mapping;
    ``motor``: motor -> sensory, a forward model of a redundant skill) and ``model_params``
    (how those models learn and answer).

    Args:
        rng: the random streams (:class:`~nico_life.streams.Streams`; each map and the memory
            draw from their own), or one generator they all share.
        epochs: GWR epochs per :meth:`learn`.
        readout: how the links are read out (see :mod:`nico_life.skills.tools.readouts`).
        experience_capacity: samples remembered (reservoir sampling).
        motor_activity: the motor map's activity threshold (None: ``motor_params``').
    """

    sensory_field: ClassVar[str]
    motor_field: ClassVar[str]
    sensory_params: ClassVar[GWRParams]
    motor_params: ClassVar[GWRParams]
    modelled: ClassVar[str] = "sensory"
    model_params: ClassVar[ModelParams] = ModelParams()
    modelled_max_neurons: ClassVar[int | None] = None  # the modelled map's cap when models are read

    def __init__(self, *, rng: "Streams | np.random.Generator", epochs: int = 40,
                 readout: Readout = PaperReadout(), experience_capacity: int | None = 50_000,
                 motor_activity: float | None = None):
        streams = as_streams(rng)
        width = dict(self.layout.fields)
        motor_params = self.motor_params if motor_activity is None else \
            replace(self.motor_params, activity_threshold=motor_activity)
        params = {"sensory": replace(self.sensory_params, epochs=epochs),
                  "motor": replace(motor_params, epochs=epochs)}
        if readout.uses_models and self.modelled_max_neurons is not None:
            params[self.modelled] = replace(params[self.modelled],
                                            max_neurons=self.modelled_max_neurons)
        self.sensory = GWR(width[self.sensory_field], params["sensory"],
                           rng=streams(f"map:{self.name}_sensory"))
        self.motor = GWR(width[self.motor_field], params["motor"],
                         rng=streams(f"map:{self.name}_motor"))
        self.assoc = Association(self.sensory, self.motor)
        modelled, other = (self.sensory, self.motor_field) if self.modelled == "sensory" else \
            (self.motor, self.sensory_field)
        self.model = NeuronModels(modelled, width[other], self.model_params)
        self.memory = ExperienceBuffer(self.layout, capacity=experience_capacity,
                                       rng=streams(f"experience:{self.name}"))
        self.readout = readout

    def maps(self) -> dict[str, GWR]:
        return {f"{self.name}_sensory": self.sensory, f"{self.name}_motor": self.motor}

    def links(self) -> tuple[Link, ...]:
        return (Link(self.name, self.assoc, f"{self.name}_sensory", f"{self.name}_motor"),)

    def models(self) -> dict[str, NeuronModels]:
        return {f"{self.name}_{self.modelled}": self.model}

    def trained_maps(self) -> list[GWR]:
        """Both maps; not the unmodelled one when the readout reads no links."""
        return [g for g in (self.sensory, self.motor)
                if self.readout.reads_links or g is not self.unmodelled]

    @property
    def unmodelled(self) -> GWR:
        """The map whose neurons carry no model: only the links read it."""
        return self.motor if self.modelled == "sensory" else self.sensory

    def learn(self, rows: np.ndarray, *, epochs: int | None = None) -> None:
        """Train both maps on the rows (continuing them), link the pairs, remember the rows
        (a readout that reads no links leaves the links and the unmodelled map alone; an empty
        map's first single row is only remembered: :meth:`starts`)."""
        if len(rows) and not self.starts(rows):
            self.memory.add(rows)
        elif len(rows):
            S, M = self._pair(rows)
            self._fit_maps(S, M, epochs)
            self.teach_links(self.assoc, S, M)
            self.teach_models(self.model, *((S, M) if self.modelled == "sensory" else (M, S)))
            self.memory.add(rows)

    def replay(self, rows: np.ndarray, *, epochs: int) -> None:
        if self.starts(rows):
            self._fit_maps(*self._pair(rows), epochs)

    def _fit_maps(self, S: np.ndarray, M: np.ndarray, epochs: int | None) -> None:
        trained = self.trained_maps()
        for gwr, X in ((self.sensory, S), (self.motor, M)):
            if any(gwr is t for t in trained):
                gwr.fit(X, epochs)

    def _pair(self, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        f = self.fields(rows)
        return f[self.sensory_field], f[self.motor_field]
