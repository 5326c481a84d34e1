"""The physical backend over the virtual bus against the in-process NICO (issue 39): the same
lifelong run (``scenarios/virtual_bus.yaml``) learnt both ways, its probe side by side (scored by
the simulator behind the bus), and the steps per second of each, the two kinds of run alternating.

Run:  python benchmarks/bench_virtual_bus.py [--seeds 1 2 3] [--steps 500] [--camera-size 80x60]
                                            [--reality ideal|nico|FILE]

Prints, per seed, each probe's success (in-process, over the bus, the difference in points), the
mean absolute difference, and each run's steps per second (lifelong steps only: the bootstrap's
and the start's time left out) with their ratio; then the medians over the seeds.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from nico_life.agent import Agent  # noqa: E402
from nico_life.agent.report import memory_report  # noqa: E402
from nico_life.scenario import load_scenario  # noqa: E402
from nico_life.store import MemoryStore  # noqa: E402


def learn(sc, db: Path) -> tuple[float, dict[int, float]]:
    """Run ``sc`` into ``db``: (lifelong steps per second, {probe step: success rate})."""
    seconds = []
    with MemoryStore.create(db, scenario=sc.text, seed=sc.seed) as store:
        agent = Agent(sc, store)
        try:
            agent.live(sc.steps, on_step=lambda s: seconds.append(s.seconds))
        finally:
            agent.close()
    probes = {p["step"]: p["success_rate"] for p in memory_report(db)["probe"]}
    return len(seconds) / sum(seconds), probes


def over_bus(sc, db: Path, camera_size: str, reality: str) -> tuple[float, dict[int, float]]:
    bus = subprocess.Popen([sys.executable, "-m", "nico_life", "virtual-bus", "--seed",
                            str(sc.seed), "--workspace", sc.workspace, "--camera-size",
                            camera_size, "--reality", reality], stdout=subprocess.PIPE, text=True)
    try:
        port = bus.stdout.readline().split()[1]
        return learn(replace(sc, body=replace(sc.body, kind="physical", port=port)), db)
    finally:
        bus.terminate()
        bus.wait()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--steps", type=int, default=500)
    ap.add_argument("--camera-size", default="80x60")
    ap.add_argument("--scenario", type=Path, default=ROOT / "scenarios" / "virtual_bus.yaml")
    ap.add_argument("--reality", default="ideal",
                    help="the simulated NICO's, in-process and behind the bus alike")
    args = ap.parse_args()
    base = load_scenario(args.scenario)
    diffs, ratios = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for i, seed in enumerate(args.seeds):
            sc = replace(base, seed=seed, steps=args.steps, reality=args.reality)
            runs = {}
            # alternate which goes first: the machine's load drifts
            order = ("in-process", "bus") if i % 2 == 0 else ("bus", "in-process")
            for kind in order:
                db = Path(tmp) / f"{kind}-{seed}.db"
                runs[kind] = learn(sc, db) if kind == "in-process" else \
                    over_bus(replace(sc, reality="ideal"), db, args.camera_size, args.reality)
            (rate_in, probe_in), (rate_bus, probe_bus) = runs["in-process"], runs["bus"]
            print(f"seed {seed}: probe success, in-process / over the bus (points apart)")
            seed_diffs = []
            for step in sorted(probe_in):
                a, b = 100 * probe_in[step], 100 * probe_bus.get(step, float("nan"))
                seed_diffs.append(abs(a - b))
                print(f"  step {step:4d}: {a:5.1f} % / {b:5.1f} % ({b - a:+.1f})")
            mean = statistics.fmean(seed_diffs)
            diffs.append(mean)
            ratios.append(rate_bus / rate_in)
            print(f"  mean |difference| {mean:.1f} points; steps/s {rate_in:.2f} in-process, "
                  f"{rate_bus:.2f} over the bus: {rate_bus / rate_in:.2f}x")
    print(f"median over seeds {args.seeds}: |probe difference| {statistics.median(diffs):.1f} "
          f"points (means {', '.join(f'{d:.1f}' for d in diffs)}); bus/in-process steps/s "
          f"{statistics.median(ratios):.2f}x ({', '.join(f'{r:.2f}' for r in ratios)}); cameras "
          f"{args.camera_size}; reality {args.reality}")


if __name__ == "__main__":
    main()
