"""The names a scenario or a command line may choose from; cheap to import (no simulator, no
compiler), so that validating a scenario file starts in a fraction of a second."""

__all__ = ["METHODS", "WORKSPACES"]

# readouts: ``paper`` (the paper's: best-matching sensory neuron, strongest link) and ``local``
# (interpolating; see nico_life.skills.readout)
METHODS = ("paper", "local")
# where targets lie: on the table's surface, or anywhere reachable and visible
WORKSPACES = ("table", "free")
