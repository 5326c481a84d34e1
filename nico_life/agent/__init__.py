"""The lifelong agent: the loop, its reports."""

from nico_life.agent.loop import Agent, MemoryUnwritable, StepSummary

__all__ = ["Agent", "MemoryUnwritable", "StepSummary"]
