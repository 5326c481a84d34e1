"""The SQLite memory store: one file per agent, incremental checkpoints, exact resume, stats."""

from nico_life.store.checkpoint import CheckpointInfo
from nico_life.store.digest import digest_of
from nico_life.store.errors import CheckpointError, StoreError
from nico_life.store.experience import ExperienceBuffer, ExperienceLayout
from nico_life.store.memory import MemoryStore
from nico_life.store.schema import SCHEMA_VERSION
from nico_life.store.stats import file_breakdown, peek_step, stats

__all__ = ["CheckpointError", "CheckpointInfo", "ExperienceBuffer", "ExperienceLayout",
           "MemoryStore", "SCHEMA_VERSION", "StoreError", "digest_of", "file_breakdown", "peek_step", "stats"]
