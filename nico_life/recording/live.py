"""A running daemon streamed to Rerun (``nico-life run ... --rerun``): after every step NICO's
pose and what its eyes see, every metric and event as it is recorded, and the maps at every
checkpoint, on the ``step`` timeline, to a viewer or an ``.rrd`` file.

What it logs per step is a handful of transforms and two 80 x 60 images: a small share of a
step (``benchmarks/bench_rerun.py`` measures it)."""

from __future__ import annotations

from nico_life.map_view import MapView
from nico_life.recording import entities as E
from nico_life.recording.curves import log_event, series_style
from nico_life.recording.layout import blueprint
from nico_life.recording.maps import HAND_SPACE, log_map
from nico_life.recording.scene import BodyScene
from nico_life.recording.sdk import close_stream, rerun

__all__ = ["LiveRecording"]


class LiveRecording:
    """Streams an agent while it lives; use as a context manager around its run.

    Args:
        agent: the agent (:class:`nico_life.agent.Agent`) about to run.
        stream: an open stream (:func:`~nico_life.recording.sdk.open_stream`); the recording
            closes it.
        colour_by: the neurons' colours: ``habituation`` or ``links``.

    Raises:
        RerunMissing: rerun-sdk is not installed.
    """

    def __init__(self, agent, stream, *, colour_by: str = "habituation"):
        self.agent, self.colour_by = agent, colour_by
        self.rr = rerun()
        self.rec = stream
        self.scene = BodyScene(agent.body) if agent.body is not None else None  # a robot: none
        self._styled: dict[str, int] = {}  # the series each metric's style names
        self._pending: dict[str, tuple[int, list[float]]] = {}  # a step's values, by metric
        self._changed = True  # the body's geometry to log (at the start, after an event)
        self._stop_listening = agent.store.listen(self._recorded)
        agent.checkpoint_listeners.append(self.log_maps)
        if agent.bootstrapped:  # a resumed run: its maps as they are
            self.log_maps(agent.step)
        self.rec.send_blueprint(blueprint({name: gwr.dim for name, gwr in agent.maps().items()
                                           if name not in HAND_SPACE}))

    def _recorded(self, item) -> None:
        if item.what == "event":
            log_event(self.rec, item.step, item.name, item.value)
            self._changed = True
            return
        pending = self._pending.get(item.name)
        if pending is not None and pending[0] != item.step:
            self._flush(item.name)
        self._pending.setdefault(item.name, (item.step, []))[1].append(float(item.value))

    def _flush(self, name: str | None = None) -> None:
        """The values of each metric (or of ``name``) held for their step: one row a step."""
        rr, rec = self.rr, self.rec
        for key in [name] if name is not None else list(self._pending):
            step, values = self._pending.pop(key)
            path = E.metric(key)
            if self._styled.get(key, 0) < len(values):
                self._styled[key] = len(values)
                rec.log(path, series_style(key, len(values)), static=True)
            rec.set_time(E.STEP, sequence=step)
            rec.log(path, rr.Scalars(values))

    def on_step(self, summary) -> None:
        """After a step: the body and the eyes."""
        rec = self.rec
        self._flush()
        rec.set_time(E.STEP, sequence=summary.step)
        if self.scene is not None:
            if self._changed:
                self.scene.log_geometry(rec)
                self._changed = False
            self.scene.log_pose(rec)
            self.scene.log_eyes(rec)

    def log_maps(self, step: int) -> None:
        """The agent's maps as they are now, at ``step`` (after each checkpoint)."""
        skills = self.agent.skills
        assocs = [link.assoc for link in skills.links()]
        models = skills.models()
        self.rec.set_time(E.STEP, sequence=step)
        for name, gwr in skills.maps().items():
            view = MapView.of(name, gwr, assocs)
            log_map(self.rec, view, colour_by=self.colour_by)
            m = models.get(name)
            if m is not None and m.outputs == 3 and m.n_models:
                log_map(self.rec, view, colour_by=self.colour_by, hands_cm=m.outputs_by_neuron())

    def close(self) -> None:
        self._flush()
        self._stop_listening()
        self.agent.checkpoint_listeners.remove(self.log_maps)
        close_stream(self.rec)

    def __enter__(self) -> "LiveRecording":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
