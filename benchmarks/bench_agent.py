"""The lifelong agent's speed: steps per second and where the time goes.

Run:  python benchmarks/bench_agent.py [--steps 100]
A real agent (small bootstrap, the typical schedule: babble 2/5/2, 5 reach attempts, replay 1,
checkpoint every 25) runs ``--steps`` steps; rendering, physics, learning (GWR and Hebbian),
readouts and checkpointing are timed by wrapping the functions that do them.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

from nico_life.agent import Agent
from nico_life.body.nico_body import NicoBody
from nico_life.gwr import GWR
from nico_life.hebbian import Association
from nico_life.scenario import parse_scenario
from nico_life.skills import readout
from nico_life.store import MemoryStore

SPENT: dict[str, float] = defaultdict(float)


def timed(owner, name: str, bucket: str) -> None:
    fn = getattr(owner, name)

    def wrapper(*args, **kw):
        t = time.perf_counter()
        try:
            return fn(*args, **kw)
        finally:
            SPENT[bucket] += time.perf_counter() - t

    setattr(owner, name, wrapper)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, default=100)
    args = ap.parse_args()
    timed(NicoBody, "render_eye", "rendering")
    timed(NicoBody, "_settle", "physics")
    for owner, name in ((GWR, "fit"), (GWR, "partial_fit"), (Association, "learn")):
        timed(owner, name, "learning")
    timed(readout.Blend, "__call__", "readout")
    timed(readout.LocalInverse, "__call__", "readout")
    timed(MemoryStore, "checkpoint", "checkpointing")
    sc = parse_scenario(f"""name: bench
seed: 2
steps: {args.steps}
checkpoint_every: 25
bootstrap: {{gaze_iterations: 300, arm_iterations: 300, eye_hand_iterations: 300, epochs: 10}}
schedule: {{babble: {{gaze: 2, arm: 5, eye_hand: 2}}, replay_epochs: 1, reach_attempts: 5}}
""")
    with tempfile.TemporaryDirectory() as d, \
            MemoryStore.create(Path(d) / "bench.db", scenario=sc.text, seed=sc.seed) as store:
        agent = Agent(sc, store)
        agent.bootstrap()
        SPENT.clear()
        per_step = []
        t0 = time.perf_counter()
        while agent.step < args.steps:
            t = time.perf_counter()
            agent.run_step()
            per_step.append(time.perf_counter() - t)
        total = time.perf_counter() - t0
        frames = agent.eye.frames
        agent.close()
    print(f"{args.steps} steps in {total:.1f} s: {args.steps / total:.2f} steps/s "
          f"(median step {1e3 * np.median(per_step):.0f} ms)")
    # nested calls (a GWR fit inside a readout refresh) do not happen: the buckets are disjoint
    other = total - sum(SPENT.values())
    for bucket in ("rendering", "physics", "learning", "readout", "checkpointing"):
        print(f"  {bucket:14s} {100 * SPENT[bucket] / total:5.1f} %  ({SPENT[bucket]:.1f} s)")
    print(f"  {'other':14s} {100 * other / total:5.1f} %  (target sampling, vision, bookkeeping)")
    print(f"  frames rendered: {frames} in all (bootstrap included)")


if __name__ == "__main__":
    main()
