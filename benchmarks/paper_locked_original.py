"""Why the paper's original model, its shoulder locked at 0 degrees, reaches so few targets here.

Run:  python benchmarks/paper_locked_original.py [--seeds 0 1 2] [--trials 500]

Trains the paper's curriculum with the `paper` readout (1000 iterations a stage, 40 epochs),
locks r_shoulder_z at 0 degrees and reaches for held-out table targets as ``nico-life eval``'s
original model does, recording the shoulder angle each reach planned. The locked joint stays at 0
whatever the plan says, so a reach can only succeed when the plan wanted the shoulder near 0:
prints, by how far the planned angle is from 0, the share of reaches and their success, and the
shoulder angles the arm babbled (uniform over the practical range, -75...55 degrees).
"""

from __future__ import annotations

import argparse

import numpy as np

BINS_DEG = (0.0, 5.0, 10.0, 20.0, 40.0, 180.0)


def run(seed: int, trials: int) -> tuple[np.ndarray, np.ndarray]:
    from nico_life.evaluation import LOCK_DEG, LOCKED_JOINT
    from nico_life.skills.curriculum import curriculum
    from nico_life.skills.nico import build_nico
    from nico_life.skills.tools.trial import reach_trial
    from nico_life.skills.tools.workspace import sample_arm_configs
    from nico_life.streams import Streams

    with build_nico(seed=seed, workspace="table", method="paper", epochs=40,
                    streams=Streams(seed)) as nico:
        world, skills = nico.world, nico.skills
        list(curriculum(skills, world, {"gaze": 1000, "arm": 1000, "eye_hand": 1000}))
        _, targets, _ = sample_arm_configs(np.random.default_rng([seed, 2]), trials, "table")
        world.body.lock_joint(LOCKED_JOINT, LOCK_DEG)
        planned, success = [], []
        for p in targets:
            t = reach_trial(world, skills.reacher, p)
            if t.seen:
                planned.append(t.reach.look.command_deg[0] - LOCK_DEG)
                success.append(t.success)
    return np.abs(planned), np.array(success)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--trials", type=int, default=500)
    a = ap.parse_args()
    runs = [run(s, a.trials) for s in a.seeds]
    off = np.concatenate([r[0] for r in runs])
    ok = np.concatenate([r[1] for r in runs])
    print(f"original model, r_shoulder_z locked at 0 deg; seeds {a.seeds}, {len(off)} reaches; "
          f"success {100 * ok.mean():.1f} %")
    print(f"{'planned |r_shoulder_z|':<24} {'reaches':>8} {'success':>8}")
    for lo, hi in zip(BINS_DEG[:-1], BINS_DEG[1:]):
        sel = (off >= lo) & (off < hi)
        rate = f"{100 * ok[sel].mean():.1f} %" if sel.any() else "-"
        print(f"{f'{lo:.0f}-{hi:.0f} deg':<24} {100 * sel.mean():>7.1f}% {rate:>8}")
    print("babbled r_shoulder_z: uniform over -75...55 deg, "
          f"{100 * 10 / 130:.1f} % of it within 5 deg of 0, {100 * 20 / 130:.1f} % within 10")


if __name__ == "__main__":
    main()
