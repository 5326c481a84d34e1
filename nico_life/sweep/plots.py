"""``nico-life report DIR``: a sweep's curves, each grid point's mean over seeds with its 95 %
band, the scenario's events marked; and where the runs probed, the last probe's accuracy against
the arm's motor neurons, a point per run (``maps.png``: what the maps' size buys)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from nico_life.agent.probe_report import probe_curve
from nico_life.agent.report import rolling, success_percent
from nico_life.store import MemoryStore, peek_step, stats
from nico_life.sweep.stats import t_975

__all__ = ["is_sweep", "write_sweep_plots"]


def is_sweep(path: Path) -> bool:
    return path.is_dir() and (path / "summary.json").exists()


def _curves(path: Path, window: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One run's steps, and success (%) and median error (cm) over the window before each."""
    with MemoryStore.open(path, writer=False) as st:
        rows = np.array([(s, v) for s, _, v in st.metrics("reach_error_cm")]).reshape(-1, 2)
    x, ok = rolling(rows[:, 0], rows[:, 1], success_percent, window)
    return x, ok, rolling(rows[:, 0], rows[:, 1], np.median, window)[1]


def _band(curves: np.ndarray):
    n = np.sum(~np.isnan(curves), axis=0)
    mean = np.nanmean(curves, axis=0)
    sd = np.nanstd(curves, axis=0, ddof=1) if len(curves) > 1 else np.zeros_like(mean)
    half = np.array([t_975(k - 1) if k > 1 else 0.0 for k in n]) * sd / np.sqrt(np.maximum(n, 1))
    return mean, mean - half, mean + half


def write_sweep_plots(sweep_dir, out_dir) -> list[Path]:
    """success.png and error.png of the sweep in ``sweep_dir`` (its summary.json and memories)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sweep_dir, out_dir = Path(sweep_dir), Path(out_dir)
    summary = json.loads((sweep_dir / "summary.json").read_text())
    out_dir.mkdir(parents=True, exist_ok=True)
    figs = {k: plt.subplots(figsize=(9, 4.5)) for k in ("success", "error")}
    events = []
    for p in summary["points"]:
        paths = [sweep_dir / f"{r}.sqlite" for r in p["runs"]]
        if not paths:
            continue
        steps = 1 + max(peek_step(q) or 0 for q in paths)
        runs = [_curves(q, max(5, steps // 40)) for q in paths]
        x = max((r[0] for r in runs), key=len)  # a run cut short leaves a gap, not a shift
        for k, (fig, ax) in figs.items():
            col = 1 if k == "success" else 2
            mean, lo, hi = _band(np.array([np.interp(x, r[0], r[col], right=np.nan) for r in runs]))
            lo, hi = (np.clip(lo, 0, 100), np.clip(hi, 0, 100)) if k == "success" else \
                (np.maximum(lo, 0), hi)
            line, = ax.plot(x, mean, label=f"{p['label']} ({len(paths)} seeds)")
            ax.fill_between(x, lo, hi, color=line.get_color(), alpha=0.2, lw=0)
        events = events or [(e["step"], e["event"].split("(")[0]) for e in p["events"]]
    written = []
    for k, (fig, ax) in figs.items():
        for at, kind in events:
            ax.axvline(at, color="k", ls="--", lw=0.8)
            ax.annotate(kind, (at, 1), xycoords=("data", "axes fraction"), rotation=90, va="top",
                        ha="right", fontsize=8)
        ax.set_xlabel("step")
        ax.set_ylabel("success within 3 cm (%)" if k == "success" else "median error (cm)")
        ax.set_title(f"{summary['name']}: mean over seeds, 95 % band")
        ax.legend(fontsize=8)
        fig.tight_layout()
        written.append(out_dir / f"{k}.png")
        fig.savefig(written[-1], dpi=110)
        plt.close(fig)
    maps = _accuracy_against_neurons(plt, summary, sweep_dir, out_dir / "maps.png")
    return written + ([maps] if maps else [])


MAP = "arm_motor"  # the map whose neurons carry the arm's forward models


def _final(path: Path) -> tuple[int, dict] | None:
    """A run's neurons in :data:`MAP` and its last probe (None: it has no probe)."""
    with MemoryStore.open(path, writer=False) as st:
        probes = probe_curve(st.metrics(prefix="probe:"))
    return (int(stats(path)["maps"][MAP]["neurons"]), probes[-1]) if probes else None


# the last probe's figures maps.png draws against the neurons: (field, axis label, scale)
ACCURACY = (("median_cm", "median error (cm)", 1.0),
            ("arm_cm", "arm error (cm)", 1.0),
            ("success_1cm_rate", "success within 1 cm (%)", 100.0))


def _accuracy_against_neurons(plt, summary: dict, sweep_dir: Path, out: Path) -> Path | None:
    """The last probe's median error, the arm's share of it and the success within 1 cm against
    the neurons of the arm's motor map, a marker per run and a colour per grid point; None when
    no run probed."""
    fig, axes = plt.subplots(1, len(ACCURACY), figsize=(13, 4.2))
    drawn = False
    for p in summary["points"]:
        finals = [f for f in (_final(sweep_dir / f"{r}.sqlite") for r in p["runs"]
                              if (sweep_dir / f"{r}.sqlite").exists()) if f]
        colour = None
        for ax, (field, _, scale) in zip(axes, ACCURACY):
            values = [np.nan if f[1].get(field) is None else scale * f[1][field] for f in finals]
            if finals:
                dots = ax.plot([f[0] for f in finals], values, "o", color=colour, label=p["label"])
                colour, drawn = dots[0].get_color(), True
    if not drawn:
        plt.close(fig)
        return None
    for ax, (_, label, _) in zip(axes, ACCURACY):
        ax.set_xlabel(f"neurons in {MAP}")
        ax.set_ylabel(f"last probe: {label}")
    axes[0].legend(fontsize=8)
    fig.suptitle(f"{summary['name']}: accuracy against the maps' size, a point per run")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
