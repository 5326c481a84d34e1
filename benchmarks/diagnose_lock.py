"""Why a locked arm's reaches slip: the arm's inverse on postures the locked arm takes, against
the URDF's hand (exact in the ideal simulator).

    python benchmarks/diagnose_lock.py MEMORY.db [SNAPSHOT.sqlite ...] [--targets 150]

For each memory (a run's, or its snapshots under ``MEMORY.db.snapshots/``) it draws targets from
its remembered rows whose stuck joint sits at its stuck angle, takes the URDF's hand of each as a
target, and prints, in cm, the median and 90th percentile of:

- the forward models' error at those rows' postures (what the arm learnt where it has been);
- the inverse's true miss: the URDF's hand of the joints it answers, against the target;
- the models' error at those answers (a miss the models do not see: they say it lands).

Measured on ``scenarios/shoulder_lock.yaml`` (the lock at step 500; seed 7). Before the arm kept
the schema as its prior under a lock, the inverse missed by 0.21 cm at step 1000 and by 0.41 cm
(1.22 at the 90th percentile) at step 1500, while the models at the rows stayed at 0.20. With the
prior: 0.20 cm (0.25) at step 1500.
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402

from nico_life.agent.replica import replica  # noqa: E402
from nico_life.body import schema  # noqa: E402

STUCK_AT_DEG = 0.5  # a row within this of the stuck angle is a locked posture


def figures(path, targets: int) -> str:
    """The module's three figures for one memory, as a line."""
    with replica(path) as agent:
        arm = agent.skills.arm
        stuck = arm.health.stuck()
        if not stuck or not arm.readout.uses_models:
            return f"{path}: no stuck joint, or a readout without motor models: nothing to test"
        hands, joints = arm.remembered("hand_cm", "arm_deg")
        locked = np.ones(len(joints), bool)
        for j, angle in stuck.items():
            locked &= np.abs(joints[:, j] - angle) < STUCK_AT_DEG
        postures = joints[locked]
        if not len(postures):
            return f"{path}: no remembered row at the stuck angle yet"
        q = postures[np.random.default_rng(0).choice(len(postures), targets)]
        wanted = schema.hand_cm(q)
        models = arm.model.predict
        answers = np.array([arm.command(t) for t in wanted])
        at_rows = np.linalg.norm(models(q) - wanted, axis=1)
        miss = np.linalg.norm(schema.hand_cm(answers) - wanted, axis=1)
        unseen = np.linalg.norm(models(answers) - schema.hand_cm(answers), axis=1)
        cell = lambda e: f"{np.median(e):.2f} (p90 {np.percentile(e, 90):.2f})"
        return (f"{path} (step {agent.step}, {len(postures)} locked rows): the models at the rows "
                f"{cell(at_rows)} cm; the inverse misses by {cell(miss)} cm; the models at its "
                f"answers {cell(unseen)} cm")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("memories", nargs="+")
    ap.add_argument("--targets", type=int, default=150)
    args = ap.parse_args()
    for path in args.memories:
        print(figures(path, args.targets), flush=True)


if __name__ == "__main__":
    main()
