"""The names a scenario or a command line may choose from; cheap to import (no simulator, no
compiler), so that validating a scenario file starts in a fraction of a second."""

from nico_life.senses import SCHEMA, SENSES, SENSINGS, SIMULATOR  # what the learner knows
from nico_life.skills.tools.readouts import READOUTS

__all__ = ["METHODS", "SCHEMA", "SENSES", "SENSINGS", "SIMULATOR", "WORKSPACES"]

# the readouts a scenario's ``method`` may name (see nico_life.skills.tools.readouts)
METHODS = tuple(READOUTS)
# where targets lie: on the table's surface, or anywhere reachable and visible
WORKSPACES = ("table", "free")
