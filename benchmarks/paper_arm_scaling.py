"""Why the `paper` readout's arm misses by 2.3 times the paper's error: what its error scales with.

Run:  python benchmarks/paper_arm_scaling.py [--seeds 0 1] [--trials 1000]

The paper's arm readout snaps a target to one of 6000 sensory neurons and answers with the joint
vector of one of 6000 motor neurons, so its error is set by how densely the maps cover the arm's
joint space and workspace. This trains the gaze and the arm with the paper's protocol (1000
motions, 40 epochs) and tests the arm as ``nico-life eval`` does (held-out random configurations),
for: NICO's practical joint ranges (as ``eval``); the same ranges shrunk about their middle (a
what-if: a smaller joint space for the same 6000 neurons); and the maps' cap raised from 6000.
Each line: median, min and max error (cm) over the seeds, and the arm maps' neurons.
"""

from __future__ import annotations

import argparse
from dataclasses import replace

import numpy as np


def run(seed: int, trials: int, *, range_scale: float, cap: int) -> dict:
    import nico_life.skills.arm as arm_module
    from nico_life.body import RIGHT_ARM
    from nico_life.body.kinematics import forward_cm
    from nico_life.skills.curriculum import curriculum
    from nico_life.skills.nico import build_nico
    from nico_life.skills.tools.workspace import joint_bounds
    from nico_life.streams import Streams

    lo, hi = joint_bounds(RIGHT_ARM)
    mid, half = (lo + hi) / 2, (hi - lo) / 2 * range_scale
    scaled = (mid - half, mid + half)
    arm_module.joint_bounds = lambda group=RIGHT_ARM: scaled  # the arm babbles within these
    try:
        with build_nico(seed=seed, workspace="table", method="paper", epochs=40,
                        streams=Streams(seed)) as nico:
            world, skills = nico.world, nico.skills
            for gwr in (skills.arm.sensory, skills.arm.motor):
                gwr.params = replace(gwr.params, max_neurons=cap)
                gwr._a.par[8] = cap  # the kernels read the cap from the map's parameter array
            list(curriculum(skills, world, {"gaze": 1000, "arm": 1000}))
            rng = np.random.default_rng([seed, 1])
            poses = rng.uniform(*scaled, (trials, 4))
            targets = forward_cm(dict(zip(RIGHT_ARM, poses.T)), points=("r_grasp",))["r_grasp"]
            errors = []
            for q, p in zip(poses, targets):
                world.body.move_to(dict(zip(RIGHT_ARM, q)))
                errors.append(skills.arm.reach(world.body, p))
            return {"errors": np.array(errors), "neurons": (skills.arm.sensory.n_neurons,
                                                            skills.arm.motor.n_neurons)}
    finally:
        arm_module.joint_bounds = joint_bounds


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    ap.add_argument("--trials", type=int, default=1000)
    a = ap.parse_args()
    print(f"{'joint ranges':<22} {'cap':>6} {'median':>7} {'min':>6} {'max':>6} "
          f"{'neurons (sensory, motor)':>25}")
    for label, scale, cap in (("practical (eval's)", 1.0, 6000), ("x 0.5 about the middle", 0.5, 6000),
                              ("x 0.35 about the middle", 0.35, 6000),
                              ("practical (eval's)", 1.0, 24000)):
        runs = [run(s, a.trials, range_scale=scale, cap=cap) for s in a.seeds]
        med = np.mean([np.median(r["errors"]) for r in runs])
        lo = np.mean([r["errors"].min() for r in runs])
        hi = np.mean([r["errors"].max() for r in runs])
        neurons = tuple(int(np.mean([r["neurons"][i] for r in runs])) for i in (0, 1))
        print(f"{label:<22} {cap:>6} {med:>7.2f} {lo:>6.2f} {hi:>6.2f} {str(neurons):>25}",
              flush=True)
    print("the paper: median 1.10, min 0.50, max 25.96 cm with (6000, 6000) neurons")


if __name__ == "__main__":
    main()
