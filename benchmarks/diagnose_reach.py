"""Where a memory's reach error comes from: the eye-hand estimate, the arm, or vision.

    python benchmarks/diagnose_reach.py MEMORY.db [--targets 300] [--seed 123]

Reads the memory (a running daemon's too), rebuilds its agent at the last checkpoint and prints:

- the probe over fresh targets of the memory's workspace: success within 3 cm, median error, the
  median eye-hand estimate error (estimate -> ball) and arm error (hand -> estimate), and of the
  misses how many are estimate errors above 3 cm;
- the estimate's bias: its error along the line of sight (eye -> ball) and across it;
- the eye-hand experience's bias: each remembered sample's head angles minus the angles that put
  its grasp point on the eye's axis (forward kinematics), median and 90th percentile of |.|;
- the occluded ball: the ball held in the open hand, the head aimed at its centre, how far the
  detected centroid is from the image centre (pixels at 80 x 60), against the same ball alone.
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np

from nico_life.agent.probe import Probe
from nico_life.agent.replica import replica
from nico_life.body import HEAD, RIGHT_ARM
from nico_life.body.kinematics import forward_cm
from nico_life.skills.tools.perception import CENTRE_PX
from nico_life.skills.tools.workspace import centring_head_angles, sample_arm_configs


def estimate_bias(agent, targets: np.ndarray) -> dict:
    """Median error of the eye-hand estimate along and across the line of sight."""
    reacher, body, world = agent.skills.reacher, agent.body, agent.world
    state = body.get_state()
    along, across, total = [], [], []
    for t in targets:
        body.place_ball(t)
        r = reacher.reach(world, truth=body)  # the agent's own reach: its estimate as it makes it
        if r.look is None:
            continue
        eye = body.camera_pose()[0]  # the head stays where it centred the ball
        sight = (t - eye) / np.linalg.norm(t - eye)
        e = r.look.estimate_cm - t
        along.append(e @ sight)
        across.append(np.linalg.norm(e - (e @ sight) * sight))
        total.append(np.linalg.norm(e))
    body.set_state(state)
    return {"along_median_cm": float(np.median(along)),
            "along_abs_median_cm": float(np.median(np.abs(along))),
            "across_median_cm": float(np.median(across)), "total_median_cm": float(np.median(total))}


def experience_bias(agent) -> dict:
    """Remembered eye-hand samples: head angles minus the angles centring their grasp point."""
    mem = agent.skills.eye_hand.memory
    if not len(mem):
        return {}
    hand, head = mem.field("hand_cm"), mem.field("head_deg")
    ideal, ok = centring_head_angles(hand)
    d = (head - ideal)[ok]
    return {"samples": int(ok.sum()), "median_deg": np.median(d, axis=0).round(3).tolist(),
            "p90_abs_deg": np.percentile(np.abs(d), 90, axis=0).round(3).tolist()}


def occlusion(agent, rng: np.random.Generator, n: int) -> dict:
    """Centroid offset (px) of the held ball with the head aimed at its centre, and alone."""
    body, eye = agent.body, agent.eye
    state = body.get_state()
    q, hand, head = sample_arm_configs(rng, n, agent.scenario.workspace, locked=body.locked())
    held, alone = [], []
    for qi, hi, ai in zip(q, hand, head):
        body.move_to({**dict(zip(RIGHT_ARM, qi)), **dict(zip(HEAD, ai))})
        body.place_ball_in_hand()
        s = eye.look()
        if s is not None:
            held.append(np.linalg.norm(s - CENTRE_PX))
        body.place_ball(forward_cm(dict(zip(RIGHT_ARM, qi)), points=("r_grasp",))["r_grasp"][0])
        body.move_to(dict.fromkeys(RIGHT_ARM, 0.0))
        s = eye.look()
        if s is not None:
            alone.append(np.linalg.norm(s - CENTRE_PX))
    body.set_state(state)
    q = lambda v, p: float(np.percentile(v, p)) if v else float("nan")
    return {"held_median_px": q(held, 50), "held_p90_px": q(held, 90),
            "alone_median_px": q(alone, 50), "alone_p90_px": q(alone, 90)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("memory")
    ap.add_argument("--targets", type=int, default=300)
    ap.add_argument("--seed", type=int, default=123, help="seeds the fresh targets")
    args = ap.parse_args()
    with replica(args.memory) as agent:
        probe = Probe(seed=args.seed, workspace=agent.scenario.workspace, targets=args.targets)
        per = probe.reaches(agent.skills, agent.body, step=agent.step, noise_px=agent.eye.noise_px)
        r = probe.summary(per, step=agent.step, locked=agent.body.locked())
        miss = per["error_cm"] > 3.0
        print(f"{args.memory}: step {agent.step}, locks {agent.body.locked() or 'none'}")
        print(f"probe ({args.targets} targets): success {100 * r.success_rate:.1f} %, median "
              f"{r.median_cm:.2f} cm, estimate {r.estimate_cm:.2f} cm, arm {r.arm_cm:.2f} cm, "
              f"seen {100 * r.seen_rate:.1f} %, ceiling {100 * r.ceiling:.1f} %")
        print(f"misses: {int(miss.sum())}, of which estimate errors above 3 cm: "
              f"{int((miss & (per['estimate_cm'] > 3.0)).sum())}, arm errors above 3 cm: "
              f"{int((miss & (per['arm_cm'] > 3.0)).sum())}, not centred: "
              f"{int((miss & np.isnan(per['estimate_cm'])).sum())}")
        print("estimate bias:", estimate_bias(agent, probe.targets_cm))
        print("eye-hand experience bias:", experience_bias(agent))
        print("occluded ball:", occlusion(agent, np.random.default_rng(args.seed), 100))


if __name__ == "__main__":
    main()
