"""nico-life: a lifelong-learning simulated NICO humanoid (GWR maps, Hebbian links, SQLite memory)."""

__version__ = "0.1.0"
