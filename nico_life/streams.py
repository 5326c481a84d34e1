"""Random streams: one named, seeded generator per component of a run.

Every random choice of a run flows from its seed, but not through one generator: the eye's noise,
babbling, the reach targets, each map and each experience buffer draw from a child of the seed's
:class:`numpy.random.SeedSequence` of their own, keyed by the component's name. One more draw in
one component (one more babbling move, a new event, a new practice) leaves every other stream as
it was, as dm_control passes a ``random_state`` into each call and Gymnasium keeps an
``np_random`` per environment. A checkpoint keeps each stream's state.

| stream | who draws from it |
|---|---|
| ``eye`` | the eye's centroid noise |
| ``babbling`` | the skills' babbling (head and arm commands, ball depths) |
| ``poses:babble``, ``poses:targets`` | the pose pools of babbling and of reach targets |
| ``map:<name>`` | each GWR map (its first neurons, the order of each epoch) |
| ``experience:<skill>`` | each skill's experience buffer (reservoir sampling, replay) |

:class:`SingleStream` is the old way, kept for comparison: every name returns the same generator.
"""

from __future__ import annotations

import zlib

import numpy as np

__all__ = ["SingleStream", "Streams", "as_streams"]


class Streams:
    """One generator per name, each a child of ``seed``'s seed sequence (made on first use).

    Args:
        seed: the run's seed.
    """

    def __init__(self, seed: int):
        self.seed = int(seed)
        self._generators: dict[str, np.random.Generator] = {}

    def __call__(self, name: str) -> np.random.Generator:
        """The generator of the component ``name``; the same object every call."""
        gen = self._generators.get(name)
        if gen is None:
            key = zlib.crc32(name.encode())  # stable across runs and Python versions
            gen = np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(key,)))
            self._generators[name] = gen
        return gen

    def get_state(self) -> dict[str, dict]:
        """Each stream's bit generator state, by name (JSON-able)."""
        return {name: g.bit_generator.state for name, g in sorted(self._generators.items())}

    def set_state(self, state: dict[str, dict]) -> None:
        """Take back what :meth:`get_state` gave."""
        for name, s in state.items():
            self(name).bit_generator.state = s


class SingleStream(Streams):
    """Every component draws from one generator (how runs drew before the streams).

    Args:
        rng: the generator every name returns.
    """

    def __init__(self, rng: np.random.Generator):
        self.rng = rng

    def __call__(self, name: str) -> np.random.Generator:
        return self.rng

    def get_state(self) -> dict[str, dict]:
        return {"": self.rng.bit_generator.state}

    def set_state(self, state: dict[str, dict]) -> None:
        self.rng.bit_generator.state = state[""]


def as_streams(rng: "Streams | np.random.Generator") -> Streams:
    """``rng`` as streams: streams as they are; a single generator shared by every name."""
    if isinstance(rng, Streams):
        return rng
    if isinstance(rng, np.random.Generator):
        return SingleStream(rng)
    raise TypeError(f"expected Streams or a numpy Generator (np.random.default_rng(seed)), got "
                    f"{type(rng).__name__}")
