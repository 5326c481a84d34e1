"""What a run's probes say: the clean learning curve and the lifelong-learning metrics around
each scenario event.

Per event (the probes at or before its step are "before", the ones after it up to the next
event are its segment):

| field | what |
|---|---|
| ``event`` | the event with every argument, ``lock_joint(joint=r_shoulder_z, angle_deg=0.0)`` |
| ``label`` | the same, short: ``lock r_shoulder_z at 0°`` |
| ``before`` | the last probe at or before the event |
| ``after`` | the first probe after it |
| ``plateau`` | the mean of the segment's last three probes (success; median error) |
| ``recovery_steps`` | steps from the event to the first probe back at the pre-event success (for an unlock: the success before the joint's lock) (None: not within the segment); the recovery time of DARPA L2M's lifelong-learning metrics |
| ``ceiling`` | the share of probe targets the body could reach in the segment (forward kinematics) |
| ``ceiling_steps`` | steps to the first probe at >= 95 % of the ceiling (None: not reached) |
| ``plateau_vs_ceiling`` | plateau success / ceiling |
| ``backward_transfer`` | an unlock only: the plateau after it minus the probe before the joint's lock (what the full body kept, or gained, through the locked time) |
"""

from __future__ import annotations

import bisect

import numpy as np

from nico_life.agent.probe_result import PROBE_FIELDS
from nico_life.events import event_kind
from nico_life.scenario import Event

__all__ = ["CEILING_SHARE", "COSTS", "PLATEAU_PROBES", "probe_adaptation", "probe_curve",
           "stored_probe_curve"]

PLATEAU_PROBES = 3
CEILING_SHARE = 0.95  # "close to the ceiling" (issue 20: within 300 steps of a change)
COSTS = ("motions", "clock_s")  # what learning cost the robot before a probe: beside its step


def probe_curve(metrics: list[tuple[int, str, float]],
                costs: list[tuple[int, str, float]] = ()) -> list[dict]:
    """``[{step, success_rate, median_cm, ...}]`` from stored ``probe:*`` metrics, by step (None
    where a figure is undefined: the estimate's error of a probe that saw no target).

    Args:
        costs: the stored ``motions`` and ``clock_s`` metrics (and their ``bootstrap_`` ones):
            each point then has ``motions`` and ``clock_s``, what the robot had done before the
            probe (the bootstrap's at step 0; None in a memory from before they were counted).
    """
    by_step: dict[int, dict] = {}
    for step, name, value in metrics:
        if name.startswith("probe:") and name[6:] in PROBE_FIELDS:
            point = by_step.setdefault(int(step), {"step": int(step), **dict.fromkeys(PROBE_FIELDS)})
            point[name[6:]] = float(value)
    points = [by_step[s] for s in sorted(by_step)]
    if costs:
        for name in COSTS:
            _attach(points, name, costs)
    return points


def _attach(points: list[dict], name: str, costs) -> None:
    """Each point's ``name``: the total recorded after the last step before the probe's (a
    step's total is recorded at that step, its probe at the next), else the bootstrap's."""
    ran = sorted((int(s), v) for s, n, v in costs if n == name)
    steps = [s for s, _ in ran]
    boot = [v for _, n, v in costs if n == f"bootstrap_{name}"]
    for p in points:
        i = bisect.bisect_left(steps, p["step"])
        value = ran[i - 1][1] if i else (boot[-1] if boot else None)
        p[name] = None if value is None else (int(value) if name == "motions" else float(value))


def stored_probe_curve(store) -> list[dict]:
    """:func:`probe_curve` of an open memory, with the motions and the robot's clock."""
    costs = [m for name in COSTS for prefix in ("", "bootstrap_")
             for m in store.metrics(f"{prefix}{name}")]
    return probe_curve(store.metrics(prefix="probe:"), costs)


def _point(p: dict | None) -> dict | None:
    return None if p is None else {"step": p["step"], "success_rate": p["success_rate"],
                                   "median_cm": p["median_cm"]}


def _plateau(segment: list[dict]) -> dict | None:
    last = segment[-PLATEAU_PROBES:]
    if not last:
        return None
    return {"steps": [last[0]["step"], last[-1]["step"]],
            "success_rate": float(np.mean([p["success_rate"] for p in last])),
            "median_cm": float(np.mean([p["median_cm"] for p in last]))}


def _first_step(segment: list[dict], at: int, goal: float) -> int | None:
    for p in segment:
        if p["success_rate"] >= goal - 1e-9:
            return p["step"] - at
    return None


def probe_adaptation(events: list[tuple[int, str, dict]], probes: list[dict]) -> list[dict]:
    """The metrics of the module's table, one entry per event, in step order."""
    ordered = sorted(events, key=lambda e: e[0])
    out = []
    for i, (at, kind, args) in enumerate(ordered):
        nxt = ordered[i + 1][0] if i + 1 < len(ordered) else None
        before = _probe_before(probes, at)
        segment = [p for p in probes if p["step"] > at and (nxt is None or p["step"] <= nxt)]
        plateau = _plateau(segment)
        ceiling = segment[-1].get("ceiling") if segment else None
        # an unlock recovers when the full body is back at what it did before the lock
        undone = _undone_before(ordered[:i], kind, args)
        level = _probe_before(probes, undone) if undone is not None else before
        event = Event(at, kind, args)
        entry = {"event": event.describe(), "label": event.label(),
                 "step": int(at), "before": _point(before),
                 "after": _point(segment[0] if segment else None), "plateau": plateau,
                 "recovery_steps": None if level is None else
                 _first_step(segment, at, level["success_rate"]),
                 "ceiling": ceiling,
                 "ceiling_steps": None if ceiling is None else
                 _first_step(segment, at, CEILING_SHARE * ceiling),
                 "plateau_vs_ceiling": None if plateau is None or not ceiling else
                 plateau["success_rate"] / ceiling}
        if event_kind(kind).undone_kind(args):
            entry["backward_transfer"] = None if level is None or plateau is None or \
                undone is None else plateau["success_rate"] - level["success_rate"]
        out.append(entry)
    return out


def _probe_before(probes: list[dict], step: int) -> dict | None:
    """The last probe at or before ``step``."""
    return next((p for p in reversed(probes) if p["step"] <= step), None)


def _undone_before(earlier, kind: str, args: dict) -> int | None:
    """The step of the last earlier event that this one undoes (an unlock: the lock of its
    joint), or None."""
    spec = event_kind(kind)
    undone = spec.undone_kind(args)
    if undone is None:
        return None
    return next((at for at, k, a in reversed(earlier) if k == undone and
                 event_kind(k).undone_kind(a) is None and
                 event_kind(k).about(a) == spec.about(args)), None)
