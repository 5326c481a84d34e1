"""nico-life: a lifelong-learning simulated NICO humanoid (GWR maps, Hebbian links, SQLite memory)."""

import os

# Headless rendering by default: MuJoCo (and dm_control) read MUJOCO_GL when first imported.
os.environ.setdefault("MUJOCO_GL", "egl")

__version__ = "0.1.0"
