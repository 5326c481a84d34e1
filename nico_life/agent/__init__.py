"""The lifelong agent: the loop, its reports."""

from nico_life.agent.loop import Agent, StepSummary

__all__ = ["Agent", "StepSummary"]
