"""nico-life: a lifelong-learning simulated NICO humanoid (GWR maps, Hebbian links, SQLite memory)."""

import os

from nico_life.numerics import pin_blas

# One BLAS kernel family on every x86-64 CPU that runs it, so that a seed gives the same memory on
# every machine (nico_life/numerics.py says why); it must come before numpy loads.
pin_blas()

# Headless rendering by default: MuJoCo (and dm_control) read MUJOCO_GL when first imported.
os.environ.setdefault("MUJOCO_GL", "egl")

# Mesa's software rasteriser (llvmpipe) draws on the calling thread by default: an eye's 80 x 60
# image is too small to share out, and handing each one to worker threads cost a third of a look
# (0.93 -> 0.60 ms a render, median). Large frames (videos) gain from the threads:
# :func:`render_threads_per_core` asks for them. A user's own LP_NUM_THREADS stands.
_USER_RENDER_THREADS = "LP_NUM_THREADS" in os.environ
os.environ.setdefault("LP_NUM_THREADS", "0")


def render_threads_per_core() -> None:
    """Let the software rasteriser split each image over every core (a 640 x 480 scene frame:
    24 -> 15 ms on 2 cores). Mesa reads this when the process's first renderer is made: call it
    before that."""
    if not _USER_RENDER_THREADS:
        os.environ["LP_NUM_THREADS"] = str(os.cpu_count() or 1)


__version__ = "0.1.0"


def _register_envs_with_gymnasium() -> None:
    """``gymnasium.make("nico_life/Reach-v0")`` after ``import nico_life``, whichever came first,
    without importing Gymnasium (a fifth of a second) into every ``nico-life`` command: at once if
    Gymnasium is loaded, else as soon as it is."""
    import sys

    if "gymnasium" in sys.modules:
        from nico_life.envs import register_envs

        register_envs()
        return
    import importlib.abc
    import importlib.util

    class _AfterGymnasium(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            if name != "gymnasium":
                return None
            sys.meta_path.remove(self)
            spec = importlib.util.find_spec(name)
            if spec is not None and spec.loader is not None:
                run = spec.loader.exec_module

                def exec_then_register(module):
                    run(module)
                    from nico_life.envs import register_envs

                    register_envs()
                spec.loader.exec_module = exec_then_register
            return spec

    sys.meta_path.insert(0, _AfterGymnasium())


_register_envs_with_gymnasium()

# the Python API (nico_life.api), imported when first used: `import nico_life` stays cheap
_API = ("run", "resume", "fork", "open", "open_sweep", "Memory", "Sweep")
__all__ = [*_API, "ScenarioError", "StoreError", "render_threads_per_core", "__version__"]


def __getattr__(name: str):
    if name in _API:
        from nico_life import api

        return getattr(api, name)
    if name == "StoreError":
        from nico_life.store.errors import StoreError

        return StoreError
    if name == "ScenarioError":
        from nico_life.scenario import ScenarioError

        return ScenarioError
    raise AttributeError(f"module 'nico_life' has no attribute {name!r}")
