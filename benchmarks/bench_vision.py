"""What the eye measures, against where the ball is: the figures behind the stereo readout.

Run:  python benchmarks/bench_vision.py [--views 60] [--held 80]

1. ``--views`` balls on the table, the head a few degrees off the pose that centres each: the
   centroid's and the outline centre's error against the pinhole projection of the ball's centre
   (median, 90th percentile, max, px of the 80 x 60 image), and the render time.
2. ``--held`` babbling poses in free space, the ball in the open hand (the arm hides part of it),
   then the same ball alone at the same place: how far each measure lies from the projected
   centre, and how much the held ball's disparity differs from the lone ball's (what a depth
   estimate learnt from babbling carries into reaches at whole balls).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from nico_life.body import HEAD, RIGHT_ARM, NicoBody
from nico_life.body.entity import EYE_FOVY_DEG
from nico_life.skills.arm import REST_POSE
from nico_life.skills.tools.workspace import sample_arm_configs
from nico_life.vision import ball_outline_centre, find_ball, pinhole_project


def projected(body: NicoBody, eye: str) -> np.ndarray:
    pos, R = body.camera_pose(eye=eye)
    return pinhole_project(R.T @ (body.ball_position_cm() - pos), width=80, height=60,
                           fovy_deg=EYE_FOVY_DEG)


def measures(body: NicoBody, eye: str) -> tuple[np.ndarray, np.ndarray] | None:
    """(centroid, outline centre) in ``eye``'s 80 x 60 view, or None when either fails."""
    image = body.render_eye(width=80, height=60, eye=eye)
    obs, outline = find_ball(image), ball_outline_centre(image)
    return None if obs is None or outline is None else (obs.xy, outline)


def spread(values) -> str:
    v = np.abs(np.asarray(values))
    return f"median {np.median(v):.3f}, p90 {np.percentile(v, 90):.3f}, max {v.max():.3f}"


def table_views(n: int) -> None:
    rng = np.random.default_rng(0)
    _, hands, heads = sample_arm_configs(rng, n, "table")
    errors = {"centroid": [], "outline": []}
    times = []
    with NicoBody(seed=0) as body:
        for hand, head in zip(hands, heads):
            body.move_to(dict(zip(HEAD, head + rng.uniform(-5, 5, 2))))
            body.place_ball(hand)
            t = time.perf_counter()
            body.render_eye(width=80, height=60)
            times.append(time.perf_counter() - t)
            got = measures(body, "right")
            if got is not None:
                for name, xy in zip(errors, got):
                    errors[name].append(np.linalg.norm(xy - projected(body, "right")))
    print(f"{n} table views, against the pinhole projection (px):")
    for name, e in errors.items():
        print(f"  {name:8s} {spread(e)}")
    print(f"  80x60 render: median {1e3 * np.median(times):.2f} ms")


def held_balls(n: int) -> None:
    q, _, heads = sample_arm_configs(np.random.default_rng(3), n, "free")
    off = {"centroid": [], "outline": []}
    disparity = {"centroid": [], "outline": []}
    with NicoBody(seed=0, table=False) as body:
        for arm, head in zip(q, heads):
            body.place_ball_in_hand()
            body.move_to({**dict(zip(RIGHT_ARM, arm)), **dict(zip(HEAD, head))})
            held = [measures(body, eye) for eye in ("right", "left")]
            truth = projected(body, "right")
            body.place_ball(body.hand_position_cm())
            body.move_to(REST_POSE)  # the arm out of view, the head where it was
            alone = [measures(body, eye) for eye in ("right", "left")]
            if any(m is None for m in held + alone):
                continue
            for k, name in enumerate(off):
                off[name].append(np.linalg.norm(held[0][k] - truth))
                disparity[name].append((held[1][k][0] - held[0][k][0])
                                       - (alone[1][k][0] - alone[0][k][0]))
    print(f"{len(off['centroid'])} balls held in the hand (free space; of {n} poses):")
    for name in off:
        d = np.asarray(disparity[name])
        print(f"  {name:8s} off the projected centre: {spread(off[name])} px; disparity held - "
              f"alone: median {np.median(d):+.3f} px, |.| {spread(d)}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--views", type=int, default=60)
    ap.add_argument("--held", type=int, default=80)
    args = ap.parse_args()
    table_views(args.views)
    held_balls(args.held)


if __name__ == "__main__":
    main()
