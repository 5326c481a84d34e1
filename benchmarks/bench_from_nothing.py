"""A start from nothing (issue 38): the probe against motions and the robot's clock, goals chosen
by interest beside random goals, per seed.

Run:  python benchmarks/bench_from_nothing.py [--scenario scenarios/from_nothing.yaml]
          [--seeds 7 23 29] [--goals interest random] [--steps 100] [--workers 2] [--out DIR]

Each (goals, seed) is one ``nico-life run`` of the scenario with those fields replaced, into
``DIR``; then, per run, the probe's curve (success within 3 cm and within 1 cm, against motions
and minutes of the robot's clock) and the motions and minutes to the first probe at >= 95 %
within 3 cm and >= 90 % within 1 cm; last, per goals, the median of those over the seeds.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
EXE = [sys.executable, "-m", "nico_life"]


def _scenario(text: str, *, seed: int, goals: str, steps: int) -> str:
    text = re.sub(r"(?m)^seed: .*$", f"seed: {seed}", text)
    text = re.sub(r"(?m)^steps: .*$", f"steps: {steps}", text)
    return re.sub(r"(?m)^(\s*)goals: .*$", rf"\g<1>goals: {goals}", text)


def _run(text: str, out: Path, goals: str, seed: int) -> list[dict]:
    scenario, db = out / f"{goals}_{seed}.yaml", out / f"{goals}_{seed}.db"
    scenario.write_text(text)
    db.unlink(missing_ok=True)
    subprocess.run([*EXE, "run", scenario, "--db", db, "--quiet"], check=True)
    stats = subprocess.run([*EXE, "stats", db, "--json"], check=True, capture_output=True,
                           text=True)
    return json.loads(stats.stdout)["probe"]


def _first(probes: list[dict], field: str, goal: float) -> dict | None:
    return next((p for p in probes if (p[field] or 0) >= goal - 1e-9), None)


def _cost(p: dict | None) -> str:
    return "not reached" if p is None else \
        f"{p['motions']} motions, {p['clock_s'] / 60:.1f} min (step {p['step']})"


def _plot(curves: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    colours = {"interest": "tab:green", "random": "tab:orange"}
    for (goals, seed), probes in curves.items():
        for ax, field in zip(axes, ("success_rate", "success_1cm_rate")):
            ax.plot([p["motions"] for p in probes], [100 * p[field] for p in probes],
                    color=colours.get(goals, "tab:blue"), alpha=0.7, lw=1.2,
                    label=f"{goals} goals" if seed == min(s for g, s in curves if g == goals)
                    else None)
    for ax, title in zip(axes, ("success within 3 cm", "within 1 cm")):
        ax.axvline(500, color="0.5", ls=":", lw=1)
        ax.set(title=f"from nothing: {title}", xlabel="motions (arm and head)", xlim=(0, None))
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("probe of 50 held-out targets (%)")
    axes[0].legend()
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    print(f"plot: {path}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "from_nothing.yaml"))
    ap.add_argument("--seeds", type=int, nargs="+", default=[7, 23, 29])
    ap.add_argument("--goals", nargs="+", default=["interest", "random"])
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default=None, help="where the memories go (default: a temporary one)")
    ap.add_argument("--plot", default=None, help="a PNG of the curves against motions")
    args = ap.parse_args()
    text = Path(args.scenario).read_text()
    out = Path(args.out or tempfile.mkdtemp(prefix="from_nothing_"))
    out.mkdir(parents=True, exist_ok=True)
    jobs = [(g, s) for g in args.goals for s in args.seeds]
    with ThreadPoolExecutor(args.workers) as pool:
        curves = dict(zip(jobs, pool.map(lambda j: _run(
            _scenario(text, seed=j[1], goals=j[0], steps=args.steps), out, *j), jobs)))
    print(f"{Path(args.scenario).name}, {args.steps} steps; memories in {out}")
    summary: dict[str, dict[str, list]] = {}
    for (goals, seed), probes in curves.items():
        print(f"\ngoals {goals}, seed {seed}: step, motions, clock, success (3 cm), within 1 cm")
        for p in probes:
            print(f"  {p['step']:4d} {p['motions']:6d} {p['clock_s'] / 60:6.1f} min "
                  f"{100 * p['success_rate']:6.1f} % {100 * p['success_1cm_rate']:6.1f} %")
        at95, at90 = _first(probes, "success_rate", 0.95), _first(probes, "success_1cm_rate", 0.90)
        print(f"  95 % within 3 cm: {_cost(at95)}; 90 % within 1 cm: {_cost(at90)}")
        s = summary.setdefault(goals, {"95": [], "90": [], "min95": []})
        s["95"].append(np.inf if at95 is None else at95["motions"])
        s["min95"].append(np.inf if at95 is None else at95["clock_s"] / 60)
        s["90"].append(np.inf if at90 is None else at90["motions"])
    if args.plot:
        _plot(curves, Path(args.plot))
    print("\nmedian over the seeds (inf: a seed did not get there)")
    for goals, s in summary.items():
        print(f"  {goals:9s} motions to 95 % within 3 cm {np.median(s['95']):.0f} "
              f"(per seed {s['95']}; the robot's clock {np.median(s['min95']):.1f} min), "
              f"to 90 % within 1 cm {np.median(s['90']):.0f} (per seed {s['90']})")


if __name__ == "__main__":
    main()
