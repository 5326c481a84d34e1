"""How well NICO's eyes place the ball (what reaches, under ``sensing: senses``), against the
simulator's truth.

Run:  python benchmarks/bench_sight.py [--poses 150] [--seed 5]

For random arm poses of each workspace whose hand the right eye can centre, the ball is seen
(after centring it with the head angles that centre it, as the agent's looks end) four ways:

- let go in free space and seen whole by two eyes (the body schema's cameras triangulate the
  two outline centres): the agent's free-space rows;
- held in the hand, two eyes (the fingers hide part of it; with and without the visible-share
  test of :data:`~nico_life.skills.tools.sight.MIN_VISIBLE`);
- put down on the table, two eyes, and one eye (its line of sight meets the plane of a resting
  ball's centre): the agent's table rows.

It prints, for each, how many poses gave a place, and the median and 90th percentile of the
distance from the truth (the ball's centre, which is the grasp point of the hand that held it).
"""

from __future__ import annotations

import argparse

import numpy as np

from nico_life.body import HEAD, RIGHT_ARM, NicoBody
from nico_life.senses import Senses
from nico_life.skills.arm import REST_POSE
from nico_life.skills.base import World
from nico_life.skills.tools.perception import Eye
from nico_life.skills.tools.sight import seen_ball_cm
from nico_life.skills.tools.workspace import TABLE_BALL_Z_CM, sample_arm_configs


def _line(what: str, errors: list[float], tried: int) -> None:
    e = np.asarray(errors)
    figures = f"median {np.median(e):.2f} cm, 90th percentile {np.percentile(e, 90):.2f} cm" \
        if len(e) else "none placed"
    print(f"  {what:44s} {len(e):4d} of {tried}: {figures}")


def _world(body: NicoBody, workspace: str) -> World:
    senses = Senses(body)
    rng = np.random.default_rng(0)
    return World(senses, Eye(senses, rng=rng), rng, workspace, sensing="senses")


def free_space(poses: int, seed: int) -> None:
    q, hands, heads = sample_arm_configs(np.random.default_rng(seed), poses, "free")
    out = {"whole": [], "held": [], "held, visible-share test": []}
    with NicoBody(seed=seed, table=False) as body:
        world = _world(body, "free")
        for qi, hand, head in zip(q, hands, heads):
            body.move_to({**dict(zip(RIGHT_ARM, qi)), **dict(zip(HEAD, head))})
            body.place_ball_in_hand()
            eyes = world.eye
            if eyes.look(eye="right") is not None and eyes.look(eye="left") is not None:
                seen = seen_ball_cm(world, eyes=2, fresh=False, whole=True)  # no share test
                if seen is not None:
                    out["held"].append(np.linalg.norm(seen - hand))
            seen = world.holding_hand_cm(eyes=2)
            if seen is not None:
                out["held, visible-share test"].append(np.linalg.norm(seen - hand))
            body.let_go_ball()
            body.move_to(REST_POSE)
            seen = seen_ball_cm(world, eyes=2, fresh=True, whole=True)
            if seen is not None:
                out["whole"].append(np.linalg.norm(seen - hand))
    print(f"free space ({poses} poses):")
    _line("let go, whole, two eyes", out["whole"], poses)
    _line("held in the hand, two eyes", out["held"], poses)
    _line("held, two eyes, half its disc in view", out["held, visible-share test"], poses)


def table(poses: int, seed: int) -> None:
    q, hands, heads = sample_arm_configs(np.random.default_rng(seed), poses, "table")
    out = {2: [], 1: []}
    with NicoBody(seed=seed, table=True) as body:
        world = _world(body, "table")
        for qi, hand, head in zip(q, hands, heads):
            rest = np.array([hand[0], hand[1], TABLE_BALL_Z_CM])  # the ball resting there
            body.place_ball(rest)
            body.move_to({**REST_POSE, **dict(zip(HEAD, head))})
            for eyes in (2, 1):
                seen = seen_ball_cm(world, eyes=eyes, fresh=True, on_table=True, whole=True)
                if seen is not None:
                    out[eyes].append(np.linalg.norm(seen - rest))
    print(f"on the table ({poses} poses):")
    _line("resting, two eyes", out[2], poses)
    _line("resting, one eye (the table's plane)", out[1], poses)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--poses", type=int, default=150)
    ap.add_argument("--seed", type=int, default=5)
    args = ap.parse_args()
    free_space(args.poses, args.seed)
    table(args.poses, args.seed)


if __name__ == "__main__":
    main()
