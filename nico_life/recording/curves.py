"""A memory's time series in a recording: every metric (the probe's curves, each reach's error,
the maps' sizes, the robot's clock) as scalars on the ``step`` timeline, and every scenario
event as a log line at its step (a mark on the timeline)."""

from __future__ import annotations

from collections import defaultdict

import numpy as np

from nico_life.recording import entities as E
from nico_life.recording.sdk import rerun

__all__ = ["AS_POINTS", "describe_event", "log_event", "log_metrics", "series_style"]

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


def log_metrics(rec, rows: list[tuple[int, str, float]]) -> int:
    """(step, name, value) rows on the ``step`` timeline, a column per name, each step's values
    of a name one row (a step's reaches: one value each); returns how many values."""
    rr = rerun()
    by_name: dict[str, dict[int, list[float]]] = defaultdict(lambda: defaultdict(list))
    for step, name, value in rows:
        by_name[name][step].append(value)
    for name, steps in by_name.items():
        lengths = [len(v) for v in steps.values()]
        rec.log(E.metric(name), series_style(name, max(lengths)), static=True)
        flat = np.fromiter((x for v in steps.values() for x in v), np.float64, sum(lengths))
        rec.send_columns(E.metric(name), indexes=[rr.TimeColumn(E.STEP, sequence=list(steps))],
                         columns=rr.Scalars.columns(scalars=flat).partition(lengths))
    return len(rows)


def describe_event(kind: str, args: dict) -> str:
    return f"{kind}(" + ", ".join(f"{k}={v}" for k, v in sorted(args.items())) + ")"


def log_event(rec, step: int, kind: str, args: dict) -> None:
    """One scenario event at its step."""
    rr = rerun()
    rec.set_time(E.STEP, sequence=step)
    rec.log(E.EVENTS, rr.TextLog(f"step {step}: {describe_event(kind, args)}", level="INFO"))
