"""Where a learner's miss comes from under a reality: how well the body's eyes and arm repeat
themselves, and, for a memory, how the miss splits between the estimate and the arm.

Run:  python benchmarks/diagnose_reality.py [--reality nico] [--memory M.db] [--reaches 40]

First the floor of the body (no learning): one resting ball sighted again and again from other
head poses (the head aimed by the pinhole's angles, the two eyes triangulated by the URDF's
cameras), and one arm command reached again and again from other poses: the median distance
from the mean sighting and hand. Then, with ``--memory``, reaches of the memory's agent at fresh
targets (the body restored afterwards): the true miss; the agent's estimate against where its
own eyes triangulate the ball; and, as the eyes see it, the hand (put on the table's plane)
against the estimate.
"""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path

import numpy as np

from nico_life.body import HEAD, NicoBody, schema
from nico_life.body.reality import reality_named
from nico_life.skills.tools.perception import CENTRE_PX, Eye


def _sight(body: NicoBody, eye: Eye) -> np.ndarray | None:
    """The ball triangulated by the URDF's cameras, the head first aimed at it."""
    for _ in range(4):
        s = eye.look()
        if s is None:
            return None
        off = (s - CENTRE_PX) / schema.FOCAL_PX
        body.change_angles({"head_z": -np.degrees(np.arctan(off[0])),
                            "head_y": np.degrees(np.arctan(off[1]))})
    if eye.look() is None or eye.look(eye="left") is None:
        return None
    right, left = eye.outline(eye="right"), eye.outline(eye="left")
    if right is None or left is None:
        return None
    return schema.triangulate_cm(body.angles_of(HEAD), right, left)


def floor(reality: str, *, seed: int = 3, places: int = 8, repeats: int = 10) -> None:
    rng = np.random.default_rng(1)
    real = reality_named(reality)
    with NicoBody(seed=seed, reality=None if real.ideal else real) as body:
        eye = Eye(body, rng=np.random.default_rng(0))
        spread = []
        for _ in range(places):
            body.place_ball([rng.uniform(25, 40), rng.uniform(-25, 0), 78.5])
            seen = []
            for _ in range(repeats):
                body.move_to({"head_z": rng.uniform(-40, 20), "head_y": rng.uniform(0, 25)})
                p = _sight(body, eye)
                if p is not None:
                    seen.append(p)
            seen = np.array(seen)
            spread.append(np.median(np.linalg.norm(seen - seen.mean(0), axis=1)))
        print(f"reality {reality}: one ball sighted again, median distance from the mean sighting "
              f"{np.median(spread):.2f} cm ({places} places, {repeats} looks each)")
        spread = []
        for _ in range(places):
            q = body.random_angles(rng=rng)
            hands = []
            for _ in range(repeats):
                body.move_to(body.random_angles(rng=rng))
                body.move_to(q)
                hands.append(body.hand_position_cm())
            hands = np.array(hands)
            spread.append(np.median(np.linalg.norm(hands - hands.mean(0), axis=1)))
        print(f"reality {reality}: one arm command reached again, median distance from the mean "
              f"hand {np.median(spread):.2f} cm")


def split(memory: Path, reaches: int) -> None:
    from nico_life.agent.loop import Agent
    from nico_life.agent.state import stored_scenario
    from nico_life.skills.arm import REST_POSE
    from nico_life.skills.tools.sight import seen_ball_cm
    from nico_life.skills.tools.trial import reach_trial
    from nico_life.store import MemoryStore

    with MemoryStore.open(memory, writer=True) as store:
        agent = Agent(stored_scenario(store), store)
        world, body, eh = agent.world, agent.body, agent.skills.eye_hand

        def placed(p):
            body.place_ball(p)
            world.body.move_to(REST_POSE)
            if eh.gaze.centre(world) is None:
                return None
            return seen_ball_cm(world, eyes=2, fresh=True, on_table=True, whole=True)

        rows = []
        with body.kept():
            for target in agent._targets(reaches):
                r = reach_trial(world, agent.skills.reacher, target, truth=body).reach
                if r.look is None:
                    continue
                hand = body.hand_position_cm().copy()
                at_target = placed(target)
                at_hand = placed(np.array([hand[0], hand[1], target[2]]))
                if at_target is None or at_hand is None:
                    continue
                rows.append((r.error_cm, np.linalg.norm(r.look.estimate_cm - at_target),
                             np.linalg.norm(at_hand - r.look.estimate_cm)))
        agent.close()
    R = np.array(rows)
    print(f"{memory}: {len(R)} reaches")
    for i, what in enumerate(("the true miss", "the estimate against the eyes' own triangulation "
                              "of the ball", "the hand against the estimate, as the eyes see it")):
        print(f"  {what}: median {np.median(R[:, i]):.2f} cm, 90th percentile "
              f"{np.percentile(R[:, i], 90):.2f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reality", default="nico")
    ap.add_argument("--memory", type=Path, default=None)
    ap.add_argument("--reaches", type=int, default=40)
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    floor("ideal")
    floor(args.reality)
    if args.memory is not None:
        split(args.memory, args.reaches)


if __name__ == "__main__":
    main()
