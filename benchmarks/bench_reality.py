"""What a real NICO's imperfections cost the agent: steps per second under ``reality: nico``
against ``reality: ideal``, timed in one run.

Run:  python benchmarks/bench_reality.py [--runs 3] [--steps 60] [--method maps-stereo]

Runs ``benchmarks/bench_agent.py`` (a small bootstrap, then the typical schedule) under each
reality alternately, ``--runs`` times each, every run a fresh process; prints each run's
steps/s, both medians and their ratio, and where each spent its time (the last run's buckets).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import numpy as np

AGENT = Path(__file__).with_name("bench_agent.py")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--steps", type=int, default=60)
    ap.add_argument("--method", default="maps-stereo")
    args = ap.parse_args()
    rates: dict[str, list[float]] = {"ideal": [], "nico": []}
    last: dict[str, str] = {}
    for r in range(args.runs):
        for reality in rates:
            out = subprocess.run([sys.executable, str(AGENT), "--steps", str(args.steps),
                                  "--method", args.method, "--sensing", "senses", "--reality",
                                  reality, "--probe-every", "0"],
                                 capture_output=True, text=True, check=True).stdout
            line = next(l for l in out.splitlines() if "steps/s" in l)
            rates[reality].append(float(line.split(" steps/s")[0].rsplit(" ", 1)[1]))
            last[reality] = out
            print(f"run {r + 1}, reality {reality}: {line}", flush=True)
    ideal, nico = (float(np.median(v)) for v in rates.values())
    print(f"median steps/s: ideal {ideal:.2f}, nico {nico:.2f}; ratio {nico / ideal:.2f}x "
          f"(per run: {', '.join(f'{n / i:.2f}' for i, n in zip(*rates.values()))})")
    for reality, out in last.items():
        print(f"where reality {reality}'s last run spent its time:")
        print("\n".join(l for l in out.splitlines() if l.startswith("  ")))


if __name__ == "__main__":
    main()
