"""What a run's memory says about it: store stats, adaptation around each event, PNG plots."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from nico_life.agent.probe_report import probe_adaptation, stored_probe_curve
from nico_life.agent.state import stored_scenario
from nico_life.body import RIGHT_ARM
from nico_life.scenario import Event
from nico_life.skills.catalog import ARM
from nico_life.skills.tools.health import JointHealth
from nico_life.skills.tools.trial import CLOSE_CM, succeeded, success_rate
from nico_life.store import MemoryStore, StoreError, stats

__all__ = ["adaptation", "joint_health", "memory_report", "rolling", "success_percent", "write_plots",
           "write_report"]

RECOVERY_MARGIN = 0.05  # "within 5 points of the plateau"


def _window_stats(steps: np.ndarray, errors: np.ndarray, lo: int, hi: int) -> dict:
    sel = (steps >= lo) & (steps < hi)
    if not sel.any():
        return {"success_rate": None, "success_1cm_rate": None, "median_cm": None, "attempts": 0,
                "steps": [int(lo), int(hi)]}
    e = errors[sel]
    return {"success_rate": success_rate(e),
            "success_1cm_rate": success_rate(e, within_cm=CLOSE_CM),
            "median_cm": float(np.median(e)), "attempts": int(sel.sum()), "steps": [int(lo), int(hi)]}


def adaptation(events: list[tuple[int, str, dict]], attempts: list[tuple[int, float]],
               last_step: int, *, window: int | None = None) -> list[dict]:
    """Success rate and median error before, just after and long after each event.

    Args:
        events: (step, kind, args) as stored.
        attempts: (step, error cm) of every reach attempt.
        last_step: the last step run.
        window: steps per window (default: a quarter of the span to the next event, 5 to 100).

    Returns:
        One entry per event: {"event", "step", "before", "after", "plateau", "recovery_steps"}.
    """
    if not attempts:
        steps, errors = np.zeros(0, np.int64), np.zeros(0)
    else:
        steps, errors = (np.array(v) for v in zip(*attempts))
    per_step_success = {}
    for s, e in zip(steps.tolist(), errors.tolist()):
        ok, n = per_step_success.get(s, (0, 0))
        per_step_success[s] = (ok + bool(succeeded(e)), n + 1)
    out = []
    ordered = sorted(events, key=lambda e: e[0])
    for i, (at, kind, args) in enumerate(ordered):
        prev = ordered[i - 1][0] if i else 0
        nxt = ordered[i + 1][0] if i + 1 < len(ordered) else last_step + 1
        w = window or int(np.clip((nxt - at) // 4, 5, 100))
        before = _window_stats(steps, errors, max(prev, at - w), at)
        after = _window_stats(steps, errors, at, min(nxt, at + w))
        plateau = _window_stats(steps, errors, max(at, nxt - w), nxt)
        recovery = None
        if plateau["success_rate"] is not None:
            goal = plateau["success_rate"] - RECOVERY_MARGIN
            ok = np.array([per_step_success.get(s, (0, 0)) for s in range(at, nxt)]).reshape(-1, 2)
            csum = np.vstack([[0, 0], np.cumsum(ok, axis=0)])
            for s in range(0, max(1, nxt - at - w + 1)):
                hits, n = csum[min(s + w, len(ok))] - csum[s]
                if n and hits / n >= goal:
                    recovery = s
                    break
        event = Event(at, kind, args)
        out.append({"event": event.describe(), "label": event.label(), "step": int(at),
                    "before": before, "after": after, "plateau": plateau,
                    "recovery_steps": recovery, "window_steps": w})
    return out


def memory_report(path) -> dict:
    """:func:`nico_life.store.stats` plus ``adaptation`` (the per-step success around each
    scenario event), ``probe`` (the probe curve), ``probe_adaptation`` (the lifelong-learning
    metrics of :mod:`~nico_life.agent.probe_report`), ``learner`` (the run's ``world``, ``method`` and
    ``sensing``: what its learner knew of its hand), ``turnovers`` (each surprise that turned
    a skill's memory over: its step, the skill and the rows it made stale) and ``joints`` (what
    the arm's proprioception says at the last checkpoint: :func:`joint_health`), ``schema_fit``
    (the arm's body schema as last refitted to what the eyes saw after a surprise: each joint's
    zero, the reaching point in the palm, the median miss, its step and whether it was used;
    None before any), ``seen_fit`` (where that refit missed and the arm's readout fits every
    row: the eyes' frame refitted instead, its left-one-out miss and whether it was used),
    ``body``
    (what the run last learnt on: ``simulated``, ``virtual bus`` or ``physical``), ``reality``
    (the in-process body's: ``ideal``, ``nico`` or a file's path; None over a bus) and
    ``touch_rate`` (where there was no truth: the share of reaches the hand felt touch)."""
    report = stats(path)
    with MemoryStore.open(path, writer=False) as st:
        with st.snapshot():
            state = st.state() if st.last_step() is not None else {}
            report["joints"] = joint_health(state)
            arm = _arm_state(state)
            report["schema_fit"], seen = arm.get("schema_fit"), arm.get("seen_fit")
            report["seen_fit"] = None if seen is None else \
                {k: seen[k] for k in ("residual_cm", "used")}
            report["body"] = state.get("body") or "simulated"
            # the reality the body lived in: its record, else ideal (a memory from before
            # realities, or an ideal body's); a physical NICO is its own, and a virtual bus
            # keeps its own behind the wire (`nico-life virtual-bus --reality`)
            lived = state.get("reality") or {"name": "ideal"}
            report["reality"] = lived["name"] if report["body"] == "simulated" else None
            touches = [v for _, _, v in st.metrics("reach_touched")]
            report["touch_rate"] = sum(touches) / len(touches) if touches else None
            try:
                run = stored_scenario(st)
                report["learner"] = {"world": run.world, "method": run.method,
                                     "sensing": run.sensing}
            except StoreError:  # its scenario no longer parses: the rest of the report stands
                report["learner"] = None
            events = st.events()
            attempts = [(s, v) for s, _, v in st.metrics("reach_error_cm")]
            probes = stored_probe_curve(st)
            turnovers = [{"step": int(s), "skill": n.split(":", 1)[1], "stale_rows": int(v)}
                         for s, n, v in st.metrics(prefix="turnover:")]
    last = report["step"] if report["step"] is not None else 0
    report["adaptation"] = adaptation(events, attempts, max(last - 1, 0))
    report["probe"] = probes
    report["probe_adaptation"] = probe_adaptation(events, probes)
    report["turnovers"] = sorted(turnovers, key=lambda t: (t["step"], t["skill"]))
    return report


def _arm_state(state: dict) -> dict:
    """The arm skill's own record in an agent state ({} when it has none)."""
    return (state.get("skills") or {}).get(ARM.name) or {}


def joint_health(state: dict) -> dict | None:
    """The arm's joints its proprioception takes to be stuck (not following their commands) and
    held (kept still by its recent moves, stuck ones among them), from an agent state:
    {"stuck": {joint: degrees}, "held": {joint: degrees}}; None when the state has no record."""
    record = _arm_state(state).get("health")
    if not record:
        return None
    health = JointHealth(RIGHT_ARM)
    health.set_state(record)
    return {kind: {RIGHT_ARM[j]: round(deg, 3) for j, deg in found.items()}
            for kind, found in (("stuck", health.stuck()), ("held", health.held()))}


def success_percent(errors_cm: np.ndarray) -> float:
    """The share of successful reaches (:func:`~nico_life.skills.tools.trial.succeeded`), %."""
    return 100 * success_rate(errors_cm)


def rolling(steps: np.ndarray, values: np.ndarray, fn, w: int):
    """``fn`` of the values of the ``w`` steps up to each step (at most ~400 steps, evenly).

    Returns:
        (steps, fn values) as arrays.
    """
    order = np.argsort(steps, kind="stable")
    steps, values = steps[order], values[order]
    uniq = np.unique(steps)
    xs, ys = [], []
    for s in uniq[:: max(1, len(uniq) // 400)]:
        sel = (steps > s - w) & (steps <= s)
        xs.append(s)
        ys.append(fn(values[sel]))
    return np.array(xs), np.array(ys)


PROBE_AXES = {"step": ("step", 1.0, "step"), "motions": ("motions", 1.0, "motions (arm and head)"),
              "clock": ("clock_s", 1 / 60, "the robot's clock (minutes of NICO's motion)")}


def write_report(path, out_dir, *, x: str = "step") -> list[Path]:
    """``scene.png`` (NICO at the table, the first frame of ``nico-life video``) when the memory
    has a checkpoint, then the plots of :func:`write_plots` (the probe's against ``x``: one of
    :data:`PROBE_AXES`)."""
    from nico_life.agent.film import scene_still

    out_dir = Path(out_dir)
    plots = write_plots(path, out_dir, x=x)  # checks the file, makes the folder
    with MemoryStore.open(path, writer=False) as st:
        has_checkpoint = st.last_step() is not None
    return ([scene_still(path, out_dir / "scene.png")] if has_checkpoint else []) + plots


def write_plots(path, out_dir, *, x: str = "step") -> list[Path]:
    """PNG plots of a run: the probe curve (when it has probes), success and error over steps with
    events, neurons per map, and the
    paper's Figure 3 view (the arm's hand-position map over its sensorimotor samples)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    with MemoryStore.open(path, writer=False) as st:
        events = st.events()
        attempts = np.array([(s, v) for s, _, v in st.metrics("reach_error_cm")]).reshape(-1, 2)
        neurons = {}
        for s, name, v in st.metrics(prefix="neurons:"):
            neurons.setdefault(name.split(":", 1)[1], []).append((s, v))
        probes = stored_probe_curve(st)
        rng = np.random.default_rng(0)  # only to construct the maps; nothing is drawn
        hand_map = f"{ARM.name}_sensory"  # the paper's Figure 3: the arm's hand positions
        arm_map = st.restore_map(hand_map, rng=rng) if hand_map in st.map_names() else None
        arm_hands = st.restore_experience(ARM.name, rng=rng).field("hand_cm") \
            if arm_map is not None else None
    figures = [("reaching.png", _reaching(plt, attempts, events)),
               ("neurons.png", _neurons(plt, neurons))]
    field = PROBE_AXES[x][0]
    if any(p.get(field) is None for p in probes):
        raise StoreError(f"{path}: its probes have no {field} (the memory was begun before they "
                         "were counted); plot against steps: --x step")
    if probes:
        figures.insert(0, ("probe.png", _probe(plt, probes, events, x=x)))
    if arm_map is not None:
        figures.append(("figure3_arm_map.png", _arm_map(plt, arm_map.weights, arm_hands)))
    written = []
    for name, fig in figures:
        fig.tight_layout()
        written.append(out_dir / name)
        fig.savefig(written[-1], dpi=110)
        plt.close(fig)
    return written


def _reaching(plt, attempts: np.ndarray, events: list):
    """Success and median error over steps (rolling windows), the events marked."""
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    if len(attempts):
        steps, errs = attempts[:, 0], attempts[:, 1]
        w = max(5, int((steps.max() - steps.min() + 1) // 40))
        x, y = rolling(steps, errs, success_percent, w)
        a1.plot(x, y, color="tab:green")
        x, y = rolling(steps, errs, np.median, w)
        a2.plot(x, y, color="tab:red")
        a1.set_title(f"reaching: rolling window of {w} steps")
    _mark_events(a1, a2, events)
    a1.set_ylabel("success within 3 cm (%)")
    a2.set_ylabel("median error (cm)")
    a2.set_xlabel("step")
    return fig


def _probe(plt, probes: list[dict], events: list, *, x: str = "step"):
    """The probe's success and median error against ``x`` (:data:`PROBE_AXES`: steps, motions
    or the robot's clock), each segment's ceiling dashed."""
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    field, scale, label = PROBE_AXES[x]
    steps = np.array([p["step"] for p in probes])
    along = np.array([scale * p[field] for p in probes], np.float64)
    # events and segment bounds, from steps to the axis (the probes' own steps to it)
    to_axis = lambda at: float(np.interp(at, steps, along))
    a1.plot(along, [100 * p["success_rate"] for p in probes], "o-", color="tab:green", ms=3,
            label="probe success")
    bounds = [steps.min()] + sorted(at for at, _, _ in events if steps.min() < at < steps.max()) \
        + [steps.max()]
    for k, (lo, hi) in enumerate(zip(bounds[:-1], bounds[1:])):
        inside = [p for p in probes if lo < p["step"] <= hi or (k == 0 and p["step"] == lo)]
        if inside and inside[-1]["ceiling"] is not None:
            a1.hlines(100 * inside[-1]["ceiling"], to_axis(lo), to_axis(hi), colors="0.4",
                      linestyles="--",
                      label="ceiling (forward kinematics)" if k == 0 else None)
    a2.plot(along, [p["median_cm"] for p in probes], "o-", color="tab:red", ms=3, label="median")
    nan = lambda v: np.nan if v is None else v
    a2.plot(along, [nan(p["estimate_cm"]) for p in probes], ".:", color="tab:purple",
            label="eye-hand estimate")
    a2.plot(along, [nan(p["arm_cm"]) for p in probes], ".:", color="tab:blue",
            label="arm (hand to estimate)")
    _mark_events(a1, a2, [(to_axis(at), kind, args) for at, kind, args in events])
    a1.set_title(f"probe: {len(probes)} probes of the same held-out targets, no learning")
    a1.set_ylabel("success within 3 cm (%)")
    a2.set_ylabel("error (cm), median")
    a2.set_xlabel(label)
    a1.legend(fontsize=8, loc="lower right")
    a2.legend(fontsize=8)
    return fig


def _mark_events(a1, a2, events: list) -> None:
    for at, kind, args in events:
        for ax in (a1, a2):
            ax.axvline(at, color="k", ls="--", lw=0.8)
        a1.annotate(Event(at, kind, args).label(), (at, 1), xycoords=("data", "axes fraction"),
                    rotation=90, va="top", ha="right", fontsize=8)


def _neurons(plt, neurons: dict):
    fig, ax = plt.subplots(figsize=(9, 4))
    for name, rows in sorted(neurons.items()):
        s, v = np.array(rows).T
        ax.plot(s, v, marker=".", label=name)
    ax.set_xlabel("step")
    ax.set_ylabel("neurons")
    ax.legend(fontsize=8)
    return fig


def _arm_map(plt, W: np.ndarray, hands: np.ndarray | None):
    """The paper's Figure 3: the hand-position map's neurons over the remembered hand positions."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.5))
    for ax, (i, j, xl, yl) in zip(axes, ((0, 1, "x (cm)", "y (cm)"), (0, 2, "x (cm)", "z (cm)"))):
        if hands is not None and len(hands):
            ax.scatter(hands[:, i], hands[:, j], s=1, c="0.7", label="samples")
        ax.scatter(W[:, i], W[:, j], s=2, c="tab:blue", label="neurons")
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.set_aspect("equal", adjustable="datalim")
    axes[0].legend(fontsize=8, markerscale=4)
    fig.suptitle(f"arm: hand-position map ({len(W)} neurons) over its sensorimotor samples")
    return fig
