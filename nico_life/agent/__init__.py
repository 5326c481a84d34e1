"""The lifelong agent: the loop, its reports."""

__all__ = ["Agent", "MemoryUnwritable", "StepSummary"]


def __getattr__(name):
    # the loop pulls in the skills, MuJoCo and the compiled kernels; a report of a memory
    # (``nico-life stats``) reads the store alone, so import the loop only when asked for
    if name in __all__:
        from nico_life.agent import loop

        return getattr(loop, name)
    raise AttributeError(f"module 'nico_life.agent' has no attribute {name!r}")
