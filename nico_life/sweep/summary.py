"""What a sweep found: per grid point, over its seeds, the final success rate and median error
(the last window, and the last probe) and each event's before / after / plateau / recovery
steps (per-step success, and on the probe with its ceiling), as means with 95 % intervals."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from nico_life.agent.probe_report import probe_adaptation, probe_curve
from nico_life.agent.report import adaptation
from nico_life.skills.tools.trial import CLOSE_CM, success_rate
from nico_life.store import MemoryStore
from nico_life.sweep.spec import Sweep, point_label
from nico_life.sweep.stats import mean_ci

__all__ = ["event_rows", "run_figures", "summarize", "summary_rows"]

RATE = (0.0, 1.0)


def run_figures(path: Path) -> dict:
    """One run's figures: its final window and its adaptation around each event."""
    with MemoryStore.open(path, writer=False) as st, st.snapshot():
        step = st.last_step() or 0
        attempts = [(s, v) for s, _, v in st.metrics("reach_error_cm")]
        events = st.events()
        probes = probe_curve(st.metrics(prefix="probe:"))
    window = min(100, max(5, step // 10))
    errors = np.array([v for s, v in attempts if s >= step - window])
    return {"step": step, "final_window": [step - window, step],
            "final_success_rate": success_rate(errors) if errors.size else None,
            "final_success_1cm_rate": success_rate(errors, within_cm=CLOSE_CM) if errors.size
            else None,
            "final_median_cm": float(np.median(errors)) if errors.size else None,
            "final_probe": probes[-1] if probes else None,
            "adaptation": adaptation(events, attempts, max(step - 1, 0)),
            "probe_adaptation": probe_adaptation(events, probes)}


def _probe_event(per: list[dict]) -> dict:
    """Means and intervals of one event's probe metrics over runs."""
    rate = lambda w: mean_ci((e[w]["success_rate"] if e[w] else None for e in per), bounds=RATE)
    out = {w: rate(w) for w in ("before", "after", "plateau")}
    for key, bounds in (("recovery_steps", None), ("ceiling", RATE), ("ceiling_steps", None),
                        ("plateau_vs_ceiling", RATE), ("backward_transfer", (-1.0, 1.0))):
        if any(key in e for e in per):
            out[key] = mean_ci((e.get(key) for e in per), bounds=bounds)
    return out


def summarize(sweep: Sweep, out_dir: Path) -> dict:
    """The summary of every grid point (runs without a memory yet are left out)."""
    points = []
    for point in sweep.points():
        runs = [r for r in sweep.runs if r.point == point and (out_dir / f"{r.run_id}.sqlite").exists()]
        figs = [run_figures(out_dir / f"{r.run_id}.sqlite") for r in runs]
        entry = {"point": dict(point), "label": point_label(point),
                 "runs": [r.run_id for r in runs], "seeds": [r.seed for r in runs],
                 "final_success_rate": mean_ci((f["final_success_rate"] for f in figs), bounds=RATE),
                 "final_success_1cm_rate": mean_ci((f.get("final_success_1cm_rate") for f in figs),
                                                   bounds=RATE),
                 "final_median_cm": mean_ci(f["final_median_cm"] for f in figs),
                 "final_probe_success_rate": mean_ci(
                     (f["final_probe"]["success_rate"] for f in figs if f["final_probe"]), bounds=RATE),
                 "final_probe_success_1cm_rate": mean_ci(
                     (f["final_probe"].get("success_1cm_rate") for f in figs if f["final_probe"]),
                     bounds=RATE),
                 "final_probe_median_cm": mean_ci(
                     f["final_probe"]["median_cm"] for f in figs if f["final_probe"]),
                 "events": []}
        for k, first in enumerate(figs[0]["adaptation"] if figs else []):
            per = [f["adaptation"][k] for f in figs if len(f["adaptation"]) > k]
            entry["events"].append({
                "event": first["event"], "label": first.get("label", first["event"]),
                "step": first["step"],
                **{w: {"success_rate": mean_ci((e[w]["success_rate"] for e in per), bounds=RATE),
                       "median_cm": mean_ci(e[w]["median_cm"] for e in per)}
                   for w in ("before", "after", "plateau")},
                "recovery_steps": mean_ci(e["recovery_steps"] for e in per),
                "probe": _probe_event([f["probe_adaptation"][k] for f in figs
                                       if len(f["probe_adaptation"]) > k])})
        points.append(entry)
    return {"name": sweep.name, "sweep": sweep.source, "seeds": list(sweep.seeds),
            "grid": sweep.grid, "points": points}


def _fmt(stat: dict, scale: float = 1.0, unit: str = "") -> str:
    if stat["mean"] is None:
        return "-"
    text = f"{scale * stat['mean']:.1f}{unit}"
    if stat["ci95"] is not None:
        lo, hi = stat["ci95"]
        text += f" [{scale * lo:.1f}, {scale * hi:.1f}]"
    return text


def summary_rows(summary: dict) -> tuple[list[str], list[list[str]]]:
    """The printed table: a header and one row per grid point (the events' columns when every
    point has the same events; :func:`event_rows` has them all)."""
    lists = {tuple(e["event"] for e in p["events"]) for p in summary["points"]}
    events = list(lists.pop()) if len(lists) == 1 else []
    head = ["grid point", "seeds", "final success % [95 % CI]", "within 1 cm %",
            "final median cm", "last probe %", "within 1 cm %", "last probe median cm"]
    for e in events:
        head += [f"{e}: before / after / plateau %", "recovery steps",
                 "probe: before / after / plateau %", "probe plateau / ceiling %"]
    rows = []
    means = lambda e: " / ".join(_fmt(e[w], 100).split(" [")[0] for w in ("before", "after", "plateau"))
    for p in summary["points"]:
        close = lambda key: _fmt(p.get(key) or {"mean": None}, 100).split(" [")[0]
        row = [p["label"], str(len(p["seeds"])), _fmt(p["final_success_rate"], 100),
               close("final_success_1cm_rate"), _fmt(p["final_median_cm"]),
               _fmt(p["final_probe_success_rate"], 100), close("final_probe_success_1cm_rate"),
               _fmt(p["final_probe_median_cm"])]
        for e in p["events"] if events else ():
            row += [means({w: e[w]["success_rate"] for w in ("before", "after", "plateau")}),
                    _fmt(e["recovery_steps"]), means(e["probe"]),
                    _fmt(e["probe"].get("plateau_vs_ceiling", {"mean": None}), 100)]
        rows.append(row)
    return head, rows


def event_rows(summary: dict) -> tuple[list[str], list[list[str]]]:
    """The adaptation table: one row per grid point and event, on the probe: the ceiling, the
    probe before, just after and at the plateau, the steps to 95 % of the ceiling, the plateau
    over the ceiling and, for a repair, the backward transfer (the plateau after it minus the
    probe before what it repairs, points); means over seeds."""
    head = ["grid point", "event", "step", "ceiling %", "before %", "just after %", "plateau %",
            "steps to 95 % of ceiling", "plateau / ceiling %", "backward transfer (points)"]
    rows = []
    mean = lambda stat, scale=100.0: "-" if stat is None or stat["mean"] is None else \
        f"{scale * stat['mean']:.1f}"
    for p in summary["points"]:
        for e in p["events"]:
            probe = e["probe"]
            rows.append([p["label"], e.get("label", e["event"]), str(e["step"]),
                         mean(probe.get("ceiling")),
                         mean(probe["before"]), mean(probe["after"]), mean(probe["plateau"]),
                         mean(probe.get("ceiling_steps"), 1.0), mean(probe.get("plateau_vs_ceiling")),
                         mean(probe.get("backward_transfer"))])
    return head, rows
