"""How much the readouts need: the arm's reach and two eyes' estimate from few rows (a start
from nothing has a few hundred motions' worth).

Run:  python benchmarks/bench_small_data.py [--methods chain-stereo stereo maps-stereo]
          [--rows 25 50 100 200 400 800] [--targets 200]

- The arm: rows (hand, joints) of the table workspace's postures, the hand the URDF's forward
  kinematics (the truth: what the readout can do, not what the eyes see), learnt as the lifelong
  loop does (five a step, each step replaying 64 remembered rows); then the median distance from
  ``--targets`` fresh table targets at which the commanded joints put the hand, and the share
  within 3 cm.
- Two eyes' estimate: looks at balls on the table (the head centring each, the two eyes'
  disparity, as the stereo skill's views), the readout's estimate fitted on the first N rows,
  the median miss over 60 held-out looks: the chain basis and the local blend over the same rows.
"""

from __future__ import annotations

import argparse

import numpy as np

from nico_life.body import HEAD, NicoBody
from nico_life.body.kinematics import RIGHT_ARM, forward_cm
from nico_life.skills.nico import build_nico
from nico_life.skills.stereo import DISPARITY_WEIGHT_DEG, StereoEyeHandSkill
from nico_life.skills.tools.chain_fits import ChainSight
from nico_life.skills.tools.local_fits import blend
from nico_life.skills.tools.perception import Eye
from nico_life.skills.tools.workspace import sample_arm_configs


def _hand(Q) -> np.ndarray:
    return forward_cm(dict(zip(RIGHT_ARM, np.asarray(Q).T)), points=("r_grasp",))["r_grasp"]


def arm_curve(method: str, sizes: list[int], targets: int) -> None:
    q, h, _ = sample_arm_configs(np.random.default_rng(1), max(sizes), "table")
    _, goals, _ = sample_arm_configs(np.random.default_rng(2), targets, "table")
    line = []
    for n in sizes:
        with build_nico(seed=3, workspace="table", method=method, epochs=1,
                        experience_capacity=20_000) as nico:
            arm = nico.skills.arm
            rows = arm.layout.join(hand_cm=h[:n], arm_deg=q[:n])
            for i in range(0, n, 5):
                arm.learn(rows[i:i + 5], epochs=1)
                arm.replay(arm.memory.sample(min(len(arm.memory), 64)), epochs=1)
            err = np.linalg.norm(_hand([arm.command(t) for t in goals]) - goals, axis=1)
        line.append(f"{n}: {np.median(err):.2f} cm ({100 * np.mean(err <= 3.0):.0f} %)")
    print(f"  {method:13s} " + ", ".join(line), flush=True)


def sight_curve(sizes: list[int]) -> None:
    held_out = 60
    _, points, heads = sample_arm_configs(np.random.default_rng(3), max(sizes) + held_out, "table")
    inputs = []
    with NicoBody(seed=0) as body:
        eye = Eye(body, rng=np.random.default_rng(0))
        for p, head in zip(points, heads):
            body.place_ball(p)
            body.move_to(dict(zip(HEAD, head)))
            right, left = eye.look(eye="right"), eye.look(eye="left")
            d = np.nan if right is None or left is None else left[0] - right[0]
            inputs.append(StereoEyeHandSkill.stereo_input(head[None], np.array([[d]]))[0])
    inputs = np.array(inputs)
    seen = np.isfinite(inputs).all(1)
    inputs, points = inputs[seen], points[seen]
    test = slice(len(inputs) - held_out, None)
    chain, local = [], []
    for n in sizes:
        train = slice(0, n)
        fit = ChainSight(samples=lambda: (inputs[train], points[train]),
                         disparity_weight=DISPARITY_WEIGHT_DEG, fallback=None)
        chain.append(np.median(np.linalg.norm(fit(inputs[test]) - points[test], axis=1)))
        local.append(np.median(np.linalg.norm(
            blend(inputs[train], points[train], inputs[test], min(12, n)) - points[test], axis=1)))
    print("  rows:       " + ", ".join(f"{n:5d}" for n in sizes))
    print("  chain basis " + ", ".join(f"{v:5.2f}" for v in chain) + " cm")
    print("  local blend " + ", ".join(f"{v:5.2f}" for v in local) + " cm")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--methods", nargs="+", default=["chain-stereo", "stereo", "maps-stereo"])
    ap.add_argument("--rows", type=int, nargs="+", default=[25, 50, 100, 200, 400, 800])
    ap.add_argument("--targets", type=int, default=200)
    args = ap.parse_args()
    print(f"the arm: median miss (share within 3 cm) over {args.targets} table targets, by rows")
    for method in args.methods:
        arm_curve(method, args.rows, args.targets)
    print("two eyes' estimate: median miss over 60 held-out looks, by rows")
    sight_curve([n for n in (5, 10, 20, 40, 80) if n <= max(args.rows)])


if __name__ == "__main__":
    main()
