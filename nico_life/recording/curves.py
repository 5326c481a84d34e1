"""A memory's time series in a recording: every metric (the probe's curves, each reach's error,
the maps' sizes, the robot's clock) as scalars on the ``step`` timeline, and every scenario
event as a log line at its step (a mark on the timeline)."""

from __future__ import annotations

from collections import defaultdict

import numpy as np

from nico_life.recording import entities as E
from nico_life.scenario import Event
from nico_life.recording.sdk import rerun

__all__ = ["AS_POINTS", "log_event", "log_metrics", "send_scalars", "series_style"]

# metrics drawn as points (many values a step, no line through them); the rest as lines
AS_POINTS = ("reach_error_cm", "gaze_error_px", "reach_touched")


def series_style(name: str, values: int = 1):
    """How the metric ``name`` is drawn: a named line, or points for per-reach values (one
    series per reach of a step: ``values`` of them)."""
    rr = rerun()
    if name in AS_POINTS:
        names = [name] if values == 1 else [f"{name} (reach {i + 1})" for i in range(values)]
        return rr.SeriesPoints(names=names, marker_sizes=[1.5] * len(names))
    return rr.SeriesLines(names=name)


def send_scalars(rec, name: str, by_step: dict[int, list[float]]) -> None:
    """One metric's values as a column on the ``step`` timeline, each step's values one row (a
    step's reaches: one value each)."""
    rr = rerun()
    lengths = [len(v) for v in by_step.values()]
    flat = np.fromiter((x for v in by_step.values() for x in v), np.float64, sum(lengths))
    rec.send_columns(E.metric(name), indexes=[rr.TimeColumn(E.STEP, sequence=list(by_step))],
                     columns=rr.Scalars.columns(scalars=flat).partition(lengths))


def log_metrics(rec, rows: list[tuple[int, str, float]]) -> int:
    """(step, name, value) rows, each name drawn as :func:`series_style` says and sent as
    :func:`send_scalars`; returns how many values."""
    by_name: dict[str, dict[int, list[float]]] = defaultdict(lambda: defaultdict(list))
    for step, name, value in rows:
        by_name[name][step].append(value)
    for name, by_step in by_name.items():
        rec.log(E.metric(name), series_style(name, max(map(len, by_step.values()))), static=True)
        send_scalars(rec, name, by_step)
    return len(rows)


def log_event(rec, step: int, kind: str, args: dict) -> None:
    """One scenario event at its step, as the logs and ``stats --json`` describe it."""
    rr = rerun()
    rec.set_time(E.STEP, sequence=step)
    rec.log(E.EVENTS, rr.TextLog(f"step {step}: {Event(step, kind, args).describe()}",
                                 level="INFO"))
