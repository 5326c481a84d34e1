"""Rerun recordings of a life (the ``[rerun]`` extra): ``nico-life rerun MEMORY`` and
``nico-life run ... --rerun``. What goes where: :mod:`nico_life.recording.entities`."""

from nico_life.recording.sdk import INSTALL, RerunMissing

__all__ = ["INSTALL", "LiveRecording", "RecordingResult", "RerunMissing", "live_recording",
           "record"]


def live_recording(agent, stream):
    """The live recording of ``agent`` into the open ``stream`` (a context manager around its
    run), or a context that does nothing when ``stream`` is None."""
    from contextlib import nullcontext

    if stream is None:
        return nullcontext()
    from nico_life.recording.live import LiveRecording

    return LiveRecording(agent, stream)


def __getattr__(name: str):
    # the loggers import rerun (and MuJoCo) only when a recording is made
    if name in ("record", "RecordingResult"):
        from nico_life.recording import offline
        return getattr(offline, name)
    if name == "LiveRecording":
        from nico_life.recording.live import LiveRecording
        return LiveRecording
    raise AttributeError(f"module 'nico_life.recording' has no attribute {name!r}")
