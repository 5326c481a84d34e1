"""A running daemon streamed to Rerun (``nico-life run ... --rerun``): after every step NICO's
pose and the images its eyes last looked with, every metric and event as it is recorded, and the maps at every
checkpoint, on the ``step`` timeline, to a viewer or an ``.rrd`` file.

The poses and the metrics are held and sent as columns (one call per entity) once a second and
at every checkpoint, the images at once: streaming costs the steps a few per cent
(``benchmarks/bench_rerun.py`` measures it), and a viewer is at most a second behind."""

from __future__ import annotations

import time
from collections import defaultdict

import numpy as np

from nico_life.map_view import MapView
from nico_life.recording import entities as E
from nico_life.recording.curves import log_event, send_scalars, series_style
from nico_life.recording.layout import blueprint
from nico_life.recording.maps import HAND_SPACE, log_map, predicts_hand
from nico_life.recording.scene import EYES, BodyScene, log_eye_image
from nico_life.recording.sdk import close_stream, rerun

__all__ = ["FLUSH_S", "LiveRecording"]

FLUSH_S = 1.0  # the held poses and metrics go out at least this often (and at each checkpoint)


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
        self._styled: dict[str, int] = {}  # how many series each metric's style names
        # held until the next flush: each metric's values by step, each entity's poses
        self._scalars: dict[str, dict[int, list[float]]] = defaultdict(lambda: defaultdict(list))
        self._poses: dict[str, list] = defaultdict(list)
        self._flushed = time.monotonic()
        self._seen: dict = {}  # the image of each eye logged last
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
        else:
            self._scalars[item.name][item.step].append(float(item.value))

    def on_step(self, summary) -> None:
        """After a step: the body (its poses held for the next flush) and the image each eye
        last looked with during the step (none rendered for the recording)."""
        rec = self.rec
        rec.set_time(E.STEP, sequence=summary.step)
        if self.scene is not None:
            if self._changed:
                self.scene.log_geometry(rec)
                self._changed = False
            for path, translation, quaternion in self.scene.poses():
                self._poses[path].append((summary.step, translation, quaternion))
        for eye in EYES:
            image = self.agent.eye.last_image(eye=eye)
            if image is not None and image is not self._seen.get(eye):
                log_eye_image(rec, eye, image)
                self._seen[eye] = image
        if time.monotonic() - self._flushed >= FLUSH_S:
            self.flush()

    def flush(self) -> None:
        """Send what is held: each metric's values and each entity's poses, as columns."""
        rr, rec = self.rr, self.rec
        for name, by_step in self._scalars.items():
            most = max(map(len, by_step.values()))
            if self._styled.get(name, 0) < most:  # a step with more reaches: more series
                self._styled[name] = most
                rec.log(E.metric(name), series_style(name, most), static=True)
            send_scalars(rec, name, by_step)
        for path, rows in self._poses.items():
            steps, translations, quaternions = zip(*rows)
            rec.send_columns(path, indexes=[rr.TimeColumn(E.STEP, sequence=steps)],
                             columns=rr.Transform3D.columns(translation=np.array(translations),
                                                            quaternion=np.array(quaternions)))
        self._scalars.clear()
        self._poses.clear()
        self._flushed = time.monotonic()

    def log_maps(self, step: int) -> None:
        """The agent's maps as they are now, at ``step`` (after each checkpoint); then a flush."""
        skills = self.agent.skills
        assocs = [link.assoc for link in skills.links()]
        models = skills.models()
        self.rec.set_time(E.STEP, sequence=step)
        for name, gwr in skills.maps().items():
            view = MapView.of(name, gwr, assocs)
            log_map(self.rec, view, colour_by=self.colour_by)
            if predicts_hand(models.get(name)):
                log_map(self.rec, view, colour_by=self.colour_by,
                        hands_cm=models[name].outputs_by_neuron())
        self.flush()

    def close(self) -> None:
        self.flush()
        self._stop_listening()
        self.agent.checkpoint_listeners.remove(self.log_maps)
        close_stream(self.rec)

    def __enter__(self) -> "LiveRecording":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
