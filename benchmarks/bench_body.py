"""Simulated NICO speed: a settled arm move, render + find_ball, the direct 80 x 60 render.

Run:  python benchmarks/bench_body.py [--runs 200]
Figures are medians over ``--runs`` repetitions.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from nico_life.body import NicoBody
from nico_life.vision import find_ball


def timed(fn, runs: int) -> np.ndarray:
    out = []
    for _ in range(runs):
        t = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t)
    return np.array(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=int, default=200)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    with NicoBody(seed=0, table=False) as body:  # the table would hide the hand in this pose
        steps = []

        def move():
            body.move_to(body.random_angles(NicoBody.RIGHT_ARM, rng=rng))
            steps.append(body.last_move_steps)

        t = timed(move, args.runs)
        print(f"settled arm move (random pose to random pose): median {1e3 * np.median(t):.2f} ms, "
              f"90th pct {1e3 * np.percentile(t, 90):.2f} ms, median {int(np.median(steps))} physics "
              f"steps (target <= 5 ms)")
        body.move_to({"r_shoulder_z": 0, "r_shoulder_y": 60, "r_arm_x": 0, "r_elbow_y": -40,
                      "head_y": 20, "head_z": -20})
        body.place_ball_in_hand()
        body.render_eye()
        body.render_eye(width=80, height=60)
        image = body.render_eye()
        assert find_ball(image) is not None
        full = timed(lambda: find_ball(body.render_eye()), args.runs)
        render = timed(body.render_eye, args.runs)
        vision = timed(lambda: find_ball(image), args.runs)
        small = timed(lambda: body.render_eye(width=80, height=60), args.runs)
        print(f"render 640x480 + find_ball: median {1e3 * np.median(full):.2f} ms (target <= 30 ms) "
              f"[render {1e3 * np.median(render):.2f} ms, find_ball {1e3 * np.median(vision):.2f} ms]")
        print(f"direct 80x60 render: median {1e3 * np.median(small):.2f} ms")


if __name__ == "__main__":
    main()
