"""Rerun recordings of a life (the ``[rerun]`` extra): ``nico-life rerun MEMORY`` and
``nico-life run ... --rerun``. What goes where: :mod:`nico_life.recording.entities`."""

from nico_life.recording.sdk import INSTALL, RerunMissing

__all__ = ["INSTALL", "LiveRecording", "RecordingResult", "RerunMissing", "record"]


def __getattr__(name: str):
    # the loggers import rerun (and MuJoCo) only when a recording is made
    if name in ("record", "RecordingResult"):
        from nico_life.recording import offline
        return getattr(offline, name)
    if name == "LiveRecording":
        from nico_life.recording.live import LiveRecording
        return LiveRecording
    raise AttributeError(f"module 'nico_life.recording' has no attribute {name!r}")
