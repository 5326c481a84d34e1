"""``nico-life rerun MEMORY``: a recording of a memory. Its metrics and events on the ``step``
timeline; its maps at every snapshot's step and at its last checkpoint (so they grow along the
timeline); and fresh reaches by its replica, frame by frame, at the last step."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from nico_life.agent.replica import replica
from nico_life.recording import entities as E
from nico_life.recording.curves import log_event, log_metrics
from nico_life.recording.layout import blueprint
from nico_life.recording.maps import HAND_SPACE, log_map, predicts_hand
from nico_life.recording.reaches import log_reaches
from nico_life.recording.scene import BodyScene
from nico_life.recording.sdk import close_stream, open_stream
from nico_life.store import MemoryStore, StoreError
from nico_life.store.snapshots import SnapshotFolder

__all__ = ["RecordingResult", "log_maps_of", "record"]


@dataclass(frozen=True)
class RecordingResult:
    """What :func:`record` wrote.

    Args:
        out: the ``.rrd`` file (None: streamed to a viewer).
        map_steps: the steps at which the maps were logged (snapshots, then the last checkpoint).
        metric_rows: metric values logged.
        events: scenario events logged.
        reach_errors_cm: the replayed reaches' errors.
        frames: frames of the reaches.
        seconds: wall time.
        bytes: the file's size (0 when streamed).
    """

    out: Path | None
    map_steps: tuple[int, ...]
    metric_rows: int
    events: int
    reach_errors_cm: tuple[float, ...]
    frames: int
    seconds: float
    bytes: int


def log_maps_of(rec, store: MemoryStore, step: int, *, colour_by: str) -> dict[str, int]:
    """Every map of ``store`` (one checkpoint of it) at ``step``; returns those drawn in their
    own space, with their dimensions."""
    rec.set_time(E.STEP, sequence=step)
    own = {}
    for name in store.map_names():
        view = store.map_view(name)
        log_map(rec, view, colour_by=colour_by)
        if name not in HAND_SPACE:
            own[name] = view.dim
        hands = _model_hands(store, name) if len(view.ids) else None
        if hands is not None:
            log_map(rec, view, colour_by=colour_by, hands_cm=hands)
    return own


def _model_hands(store: MemoryStore, name: str) -> tuple[np.ndarray, np.ndarray] | None:
    """(neuron ids, the hand each one's model predicts, cm) of map ``name``; None without models
    of the hand."""
    if store.model_outputs(name) != 3:  # no models, or not of the hand: no map built
        return None
    store.restore_map(name, rng=np.random.default_rng(0))  # the map the models sit on
    models = store.restore_models(name)
    return models.outputs_by_neuron() if predicts_hand(models) else None


def record(memory, out=None, *, reaches: int = 5, seed: int = 0, workspace: str | None = None,
           colour_by: str = "habituation", to: str | None = None, spawn: bool = False,
           tick: Callable[[str], None] | None = None) -> RecordingResult:
    """A recording of the memory at ``memory`` into ``out`` (an ``.rrd``), or to a viewer.

    Args:
        memory: the memory file (read only; a running daemon goes on).
        out: the ``.rrd`` file to write.
        reaches: fresh reaches the replica makes (0: none).
        seed: seeds their targets.
        workspace: where their targets lie (default: the memory's scenario's).
        colour_by: the neurons' colours: ``habituation`` or ``links``.
        to: a viewer's address to stream to instead of ``out``.
        spawn: start a viewer and stream to it instead.
        tick: called with what is being logged (a progress line).

    Returns:
        What was written.

    Raises:
        StoreError: no such memory, not one, or no checkpoint yet (one line each).
        RerunMissing: rerun-sdk is not installed.
    """
    memory = Path(memory)
    t0 = time.perf_counter()
    tick = tick or (lambda _: None)
    with MemoryStore.open(memory, writer=False) as store:  # the file's errors before the stream
        if store.last_step() is None:
            raise StoreError(f"{memory}: no checkpoint yet; wait for the run's first checkpoint "
                             "and try again")
    streamed = to is not None or spawn
    rec = open_stream(name=memory.name, to=to if streamed else out, spawn=spawn)
    try:
        tick("metrics and events")
        n_rows, events, last = _log_history(rec, memory)
        steps, own = _log_snapshot_maps(rec, memory, last, colour_by=colour_by, tick=tick)
        rec.send_blueprint(blueprint(own))
        logged = None
        with replica(memory) as agent:
            _log_body_from_the_start(rec, agent)
            if reaches:
                tick(f"{reaches} reaches of the replica at step {last}")
                logged = log_reaches(rec, agent, reaches=reaches, step=last, seed=seed,
                                     workspace=workspace)
    finally:
        close_stream(rec)
    out = None if streamed else Path(out)
    return RecordingResult(out, steps, n_rows, events, logged.errors_cm if logged else (),
                           logged.frames if logged else 0, time.perf_counter() - t0,
                           0 if out is None else out.stat().st_size)


def _log_body_from_the_start(rec, agent) -> None:
    """NICO's body and eyes at the timeline's first step, as the memory's last checkpoint left
    them: the body is in view wherever the timeline is scrubbed (the memory keeps no poses)."""
    scene = BodyScene(agent.body)
    rec.set_time(E.STEP, sequence=0)
    rec.set_time(E.REACH_S, duration=0.0)
    scene.log_geometry(rec)
    scene.log_pose(rec)
    scene.log_eyes(rec)


def _log_history(rec, memory: Path) -> tuple[int, int, int]:
    """The memory's metrics and events (one checkpoint of them): (values, events, its step)."""
    with MemoryStore.open(memory, writer=False) as store, store.snapshot():
        n_rows = log_metrics(rec, store.metrics())
        events = store.events()
        for step, kind, args in events:
            log_event(rec, step, kind, args)
        return n_rows, len(events), store.last_step()


def _log_snapshot_maps(rec, memory: Path, last: int, *, colour_by: str,
                       tick: Callable[[str], None]) -> tuple[tuple[int, ...], dict[str, int]]:
    """The maps of every sound snapshot, then of the memory's last checkpoint."""
    sources = [(s.step, s.path) for s in SnapshotFolder(memory).list() if s.step < last]
    sources.append((last, memory))
    own: dict[str, int] = {}
    for step, path in sources:
        tick(f"the maps at step {step}")
        with MemoryStore.open(path, writer=False) as store, store.snapshot():
            own = log_maps_of(rec, store, step, colour_by=colour_by)
    return tuple(step for step, _ in sources), own
