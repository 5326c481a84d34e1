"""How fast the Python API reads: Memory.probe() of a long memory, open_sweep(dir).probe() of a
20-run sweep.

Run:  python benchmarks/bench_api.py [--memory DB] [--sweep DIR] [--runs 7]

Without ``--memory`` it runs ``scenarios/lock_unlock.yaml`` (1500 steps, a probe every 100: a few
minutes) into a temporary file; without ``--sweep`` it runs a 20-run sweep (10 seeds x 2
readouts of a 40-step scenario, probed every 4 steps). The times are medians of ``--runs`` reads,
pandas imported beforehand (its import, about 0.2 s, is a notebook's first cell).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas  # noqa: F401  (imported before timing, as in a notebook)

import nico_life

ROOT = Path(__file__).resolve().parents[1]
SWEEP = """\
name: api-bench
scenario: small.yaml
seeds: {first: 1, count: 10}
grid:
  world: [paper]
  method: [paper, local]
"""
SMALL = """\
name: small
seed: 1
steps: 40
checkpoint_every: 10
workspace: table
world: paper  # local is its readout, learning from the senses (set alone)
sensing: senses
method: local
bootstrap: {gaze_iterations: 40, arm_iterations: 40, eye_hand_iterations: 40, epochs: 3}
schedule:
  babble: {gaze: 1, arm: 2, eye_hand: 1}
  reach_attempts: 3
experience_capacity: 2000
probe: {every: 4, targets: 12}
"""


def nico_life_cli(*args) -> None:
    subprocess.run([sys.executable, "-m", "nico_life", *map(str, args)], check=True, cwd=ROOT,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def median_ms(fn, runs: int) -> float:
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return 1e3 * statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--memory", type=Path)
    parser.add_argument("--sweep", type=Path)
    parser.add_argument("--runs", type=int, default=7)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        db = args.memory
        if db is None:
            db = tmp / "life.db"
            nico_life_cli("run", ROOT / "scenarios" / "lock_unlock.yaml", "--db", db, "--quiet")
        sweep = args.sweep
        if sweep is None:
            (tmp / "small.yaml").write_text(SMALL)
            (tmp / "sweep.yaml").write_text(SWEEP)
            sweep = tmp / "sweep"
            nico_life_cli("sweep", tmp / "sweep.yaml", "--out", sweep)
        mem = nico_life.open(db)
        probes = mem.probe()
        ms = median_ms(mem.probe, args.runs)
        print(f"Memory.probe() of {db.name} (step {mem.stats()['step']}, {len(probes)} probes, "
              f"{db.stat().st_size / 1e6:.1f} MB): {ms:.1f} ms (median of {args.runs}; target "
              "< 50 ms)")
        sw = nico_life.open_sweep(sweep)
        rows = sw.probe()
        ms = median_ms(sw.probe, args.runs)
        print(f"open_sweep().probe() of {len(sw.runs)} runs ({len(rows)} rows): {ms:.0f} ms "
              f"(median of {args.runs}; target < 1000 ms)")


if __name__ == "__main__":
    main()
