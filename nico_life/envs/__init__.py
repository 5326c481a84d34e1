"""Gymnasium environments of NICO: ``gymnasium.make("nico_life/Reach-v0")`` once ``nico_life`` is
imported (Gymnasium 1.0 removed plugin entry points: the package registers its environments when
it is imported, before or after Gymnasium)."""

from __future__ import annotations

__all__ = ["ENV_IDS", "register_envs"]

# id -> (entry point, max_episode_steps)
ENV_IDS = {"nico_life/Reach-v0": ("nico_life.envs.reach:ReachEnv", 50)}


def register_envs() -> None:
    """Register every environment of :data:`ENV_IDS` with Gymnasium (again: a no-op)."""
    import gymnasium

    for env_id, (entry_point, steps) in ENV_IDS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=entry_point, max_episode_steps=steps)
