"""Which units did the paper's GWR maps see? Its neuron counts say.

Run:  python benchmarks/paper_units.py [--seed 0]

The GWR's activity is exp(-distance): its threshold a_T means a distance, so the maps one data
set grows depend on its units. This babbles the gaze and the arm as ``nico-life eval`` does
(1000 motions each, the paper's sample counts) and trains each of the four maps with the paper's
parameters (Table I, 40 epochs) on the samples in the units nico-life uses (pixels, degrees,
centimetres) and in SI units (radians, metres; pixels have no other unit), and prints the neurons
each grows beside the paper's (section V).
"""

from __future__ import annotations

import argparse

import numpy as np

PAPER_NEURONS = {"gaze_sensory": 3306, "gaze_motor": 6000, "arm_sensory": 6000,
                 "arm_motor": 6000}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()

    from nico_life.gwr import GWR
    from nico_life.skills.curriculum import curriculum
    from nico_life.skills.nico import build_nico
    from nico_life.streams import Streams

    with build_nico(seed=a.seed, workspace="table", method="paper", epochs=40,
                    streams=Streams(a.seed)) as nico:
        skills = nico.skills
        rows = {skill.name: got.rows for skill, got in
                curriculum(skills, nico.world, {"gaze": 1000, "arm": 1000})}
        gaze, arm = skills.gaze.fields(rows["gaze"]), skills.arm.fields(rows["arm"])
        data = {  # map: (samples as nico-life has them, the same in SI units, its parameters)
            "gaze_sensory": (gaze["ball_px"], gaze["ball_px"], skills.gaze.sensory.params),
            "gaze_motor": (gaze["head_change_deg"], np.radians(gaze["head_change_deg"]),
                           skills.gaze.motor.params),
            "arm_sensory": (arm["hand_cm"], arm["hand_cm"] / 100.0, skills.arm.sensory.params),
            "arm_motor": (arm["arm_deg"], np.radians(arm["arm_deg"]), skills.arm.motor.params),
        }
        print(f"{'map':<13} {'samples':>7} {'a_T':>4} {'paper':>6} {'ours (px, deg, cm)':>19} "
              f"{'SI (px, rad, m)':>16}")
        for name, (ours, si, params) in data.items():
            counts = []
            for X in (ours, si):
                gwr = GWR(X.shape[1], params, rng=np.random.default_rng(a.seed))
                gwr.fit(X)
                counts.append(gwr.n_neurons)
            print(f"{name:<13} {len(ours):>7} {params.activity_threshold:>4} "
                  f"{PAPER_NEURONS[name]:>6} {counts[0]:>19} {counts[1]:>16}")


if __name__ == "__main__":
    main()
