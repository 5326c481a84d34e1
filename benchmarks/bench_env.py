"""``nico_life/Reach-v0``'s speed: environment steps per second of random-action episodes, with
state and with pixel observations, on one core.

Run:  python benchmarks/bench_env.py [--steps 2000] [--runs 5]

Each run makes a fresh environment (``gymnasium.make``, so with the 50-move time limit), resets it
with the run's seed and steps random actions (the action space's own sampler, seeded), resetting
when an episode ends; resets count as steps too. Pinned to one core (``os.sched_setaffinity``),
one rendering thread (``LP_NUM_THREADS=0``, nico-life's default). Medians of ``--runs``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import nico_life  # noqa: F401  (first: registers the environment)
import gymnasium as gym


def steps_per_second(obs: str, steps: int, seed: int) -> float:
    env = gym.make("nico_life/Reach-v0", obs=obs)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    t = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    rate = steps / (time.perf_counter() - t)
    env.close()
    return rate


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--runs", type=int, default=5)
    args = ap.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    rates = {obs: [] for obs in ("state", "pixels")}
    for run in range(args.runs):
        for obs in rates:  # alternately: a noisy machine slows both alike
            rates[obs].append(steps_per_second(obs, args.steps, seed=run))
    state, pixels = (statistics.median(rates[o]) for o in ("state", "pixels"))
    print(f"Reach-v0, random actions, one core, median of {args.runs} runs of {args.steps} steps:")
    print(f"  obs=state   {state:7.0f} steps/s")
    print(f"  obs=pixels  {pixels:7.0f} steps/s  (state / pixels: {state / pixels:.2f}x)")


if __name__ == "__main__":
    main()
