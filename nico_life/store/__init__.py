"""The SQLite memory store: schema, incremental checkpoints, exact resume, stats."""

from nico_life.store.experience import ExperienceBuffer
from nico_life.store.memory import CheckpointInfo, MemoryStore, StoreError, digest_of, stats
from nico_life.store.schema import SCHEMA_VERSION

__all__ = ["CheckpointInfo", "ExperienceBuffer", "MemoryStore", "SCHEMA_VERSION", "StoreError",
           "digest_of", "stats"]
