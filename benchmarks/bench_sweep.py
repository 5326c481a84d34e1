"""Sweeps and evaluations on several cores: the same work with --jobs 1 and --jobs 2.

Run:  python benchmarks/bench_sweep.py [--seeds 4] [--steps 30]
Prints the wall time of a sweep of ``--seeds`` seeds of a short scenario with --jobs 1 and with
--jobs 2, their ratio (target <= 0.6 on 2 cores), and the same for ``nico-life eval --quick``
with as many repeats; then checks that both sweeps gave the same memories.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SCENARIO = """\
name: bench-sweep
seed: 1
steps: {steps}
checkpoint_every: 10
bootstrap: {{gaze_iterations: 100, arm_iterations: 100, eye_hand_iterations: 100, epochs: 5}}
schedule: {{babble: {{gaze: 2, arm: 5, eye_hand: 2}}, replay_epochs: 1, reach_attempts: 5}}
events:
  - at: {lock}
    lock_joint: {{joint: r_shoulder_z, angle_deg: 0}}
"""


def nico(*args) -> float:
    t = time.perf_counter()
    subprocess.run([sys.executable, "-m", "nico_life", *map(str, args)], check=True,
                   stdout=subprocess.DEVNULL)
    return time.perf_counter() - t


def digests(folder: Path) -> dict:
    out = {}
    for db in sorted(folder.glob("*.sqlite")):
        stats = subprocess.run([sys.executable, "-m", "nico_life", "stats", str(db), "--json"],
                               check=True, capture_output=True, text=True).stdout
        out[db.name] = json.loads(stats)["digest"]
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--steps", type=int, default=30)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        (d / "s.yaml").write_text(SCENARIO.format(steps=args.steps, lock=args.steps // 2))
        (d / "sweep.yaml").write_text(f"name: bench\nscenario: s.yaml\n"
                                      f"seeds: {{first: 1, count: {args.seeds}}}\n")
        nico("scenario", "validate", d / "s.yaml")  # warm caches (imports, the GWR kernel)
        times = {j: nico("sweep", d / "sweep.yaml", "--out", d / f"j{j}", "--jobs", j, "--quiet")
                 for j in (1, 2)}
        print(f"sweep of {args.seeds} seeds x {args.steps} steps: --jobs 1 {times[1]:.1f} s, "
              f"--jobs 2 {times[2]:.1f} s, ratio {times[2] / times[1]:.2f} (target <= 0.6)")
        same = digests(d / "j1") == digests(d / "j2")
        print(f"  the same memories with 1 and 2 jobs: {same}")
        ev = {j: nico("eval", "--quick", "--quiet", "--repeats", args.seeds, "--jobs", j)
              for j in (1, 2)}
        print(f"eval --quick, {args.seeds} repeats: --jobs 1 {ev[1]:.1f} s, --jobs 2 {ev[2]:.1f} s, "
              f"ratio {ev[2] / ev[1]:.2f} (target <= 0.6)")


if __name__ == "__main__":
    main()
