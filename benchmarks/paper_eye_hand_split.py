"""How much of the `paper` readout's eye-hand shortfall is its arm's? The same eyes, two arms.

Run:  python benchmarks/paper_eye_hand_split.py [--seeds 0 1 2 3 4] [--trials 1000]

Trains the paper's curriculum (1000 iterations a stage, 40 epochs) with the `paper` readout and
tests eye-hand reaching as ``nico-life eval`` does (held-out table targets), then tests the same
targets again with only the arm's readout switched to `local` (the eye-hand estimate still the
paper's: the head's best-matching neuron, its strongest link). Prints per arm the success within
3 cm, the median error, and the error in two: the estimate's distance from the ball and the
hand's from the estimate (medians), mean over the seeds.
"""

from __future__ import annotations

import argparse

import numpy as np


def run(seed: int, trials: int) -> dict:
    from nico_life.evaluation import reach_trials
    from nico_life.skills.curriculum import curriculum
    from nico_life.skills.nico import build_nico
    from nico_life.skills.tools.readouts import readout_named
    from nico_life.skills.tools.workspace import sample_arm_configs
    from nico_life.streams import Streams

    out = {}
    with build_nico(seed=seed, workspace="table", method="paper", epochs=40,
                    streams=Streams(seed)) as nico:
        world, skills = nico.world, nico.skills
        list(curriculum(skills, world, {"gaze": 1000, "arm": 1000, "eye_hand": 1000}))
        _, targets, _ = sample_arm_configs(np.random.default_rng([seed, 1]), trials, "table")
        out["paper arm"] = reach_trials(world, skills.reacher, targets, lambda n=1: None)
        skills.arm.readout = readout_named("local")
        out["local arm"] = reach_trials(world, skills.reacher, targets, lambda n=1: None)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    ap.add_argument("--trials", type=int, default=1000)
    a = ap.parse_args()
    runs = [run(s, a.trials) for s in a.seeds]
    print(f"{'arm readout':<11} {'success':>8} {'median':>7} {'estimate':>9} {'arm':>6}  "
          f"(cm; eye-hand estimate: paper; seeds {a.seeds})")
    for arm in ("paper arm", "local arm"):
        mean = {k: np.mean([r[arm][k] for r in runs]) for k in
                ("success_rate", "median_cm", "estimate_median_cm", "arm_median_cm")}
        print(f"{arm:<11} {100 * mean['success_rate']:>7.1f}% {mean['median_cm']:>7.2f} "
              f"{mean['estimate_median_cm']:>9.2f} {mean['arm_median_cm']:>6.2f}")
    print("the paper: 76.2 % success, median 2.44 cm")


if __name__ == "__main__":
    main()
