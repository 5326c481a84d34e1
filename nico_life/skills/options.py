"""The names a scenario or a command line may choose from; cheap to import (no simulator, no
compiler), so that validating a scenario file starts in a fraction of a second."""

__all__ = ["METHODS", "WORKSPACES", "interpolates"]

# readouts: ``paper`` (the paper's: best-matching sensory neuron, strongest link), ``local``
# (interpolating; see nico_life.skills.readout) and ``stereo`` (local, and the eye-hand skill
# adds the disparity between the two eyes: see nico_life.skills.stereo)
METHODS = ("paper", "local", "stereo")
# where targets lie: on the table's surface, or anywhere reachable and visible
WORKSPACES = ("table", "free")


def interpolates(method: str) -> bool:
    """Whether ``method`` reads the maps out by local interpolation (``local`` and ``stereo``)."""
    return method in ("local", "stereo")
