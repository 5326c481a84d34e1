"""How much can the choice of goals gain a start from nothing? Goals drawn where the probe's
targets lie, beside goals by interest and random goals (issue 38).

Run:  python benchmarks/diagnose_goals.py [--seeds 7 23 29] [--steps 30]
          [--modes interest random reachable] [--workers 2] [--out DIR]

``reachable`` is a diagnostic, not a mode of the product: the hand's goals are drawn from the
reachable, visible hand positions of the URDF's kinematics (the distribution the probe's held-out
targets come from, another draw of it), everything else as under ``random`` (the gaze's goals,
the exploratory noise). It knows what no interest model can learn sooner than it learns to reach:
where the targets will be and which corners of the goal box no hand reaches. So its motions to
the probe's 95 % bound what any choice of hand goals can gain over random goals on this body and
readout. Each (mode, seed) is one run of the scenario in its own process (``nico_life.run``);
then per mode the motions to the first probe >= 95 % within 3 cm and >= 90 % within 1 cm, per
seed, their median and mean (inf: not within the steps).
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from functools import lru_cache
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
from bench_from_nothing import _first, _scenario  # this folder: one scenario rewrite, one count

ROOT = Path(__file__).resolve().parents[1]
MODES = ("interest", "random", "reachable")
POOL_SEED, POOL_SIZE = 5, 4000  # the reachable goals' own draw (not the probe's targets)


@lru_cache(maxsize=None)
def _reachable_goals(workspace: str) -> np.ndarray:
    from nico_life.skills.tools.workspace import TABLE_BALL_Z_CM, sample_arm_configs

    _, hands, _ = sample_arm_configs(np.random.default_rng(POOL_SEED), POOL_SIZE, workspace)
    hands = np.array(hands, np.float64)
    if workspace == "table":
        hands[:, 2] = TABLE_BALL_Z_CM  # the resting ball's height, as the goal box's
    return hands


def _draw_reachable(workspace: str) -> None:
    """Hand goals (the only Interest with three axes) from the reachable pool, in this process."""
    from nico_life.skills.tools import interest

    uniform = interest.Interest.choose

    def choose(self, rng):
        if len(self.cells) != 3:
            return uniform(self, rng)
        pool = _reachable_goals(workspace)
        return pool[rng.integers(len(pool))]

    interest.Interest.choose = choose


def _one(job: tuple[str, int, int, str, str]) -> list[dict]:
    mode, seed, steps, text, out = job
    import nico_life

    text = _scenario(text, seed=seed, goals="random" if mode == "reachable" else mode,
                     steps=steps)
    if mode == "reachable":
        workspace = re.search(r"(?m)^workspace: (\w+)", text)
        _draw_reachable(workspace.group(1) if workspace else "table")  # the scenario's default
    scenario, db = Path(out) / f"{mode}_{seed}.yaml", Path(out) / f"{mode}_{seed}.db"
    scenario.write_text(text)
    db.unlink(missing_ok=True)
    nico_life.run(scenario, db)
    return nico_life.open(db).probe().to_dict("records")


def _motions_to(probes: list[dict], field: str, goal: float) -> float:
    p = _first(probes, field, goal)
    return np.inf if p is None else float(p["motions"])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "from_nothing.yaml"))
    ap.add_argument("--seeds", type=int, nargs="+", default=[7, 23, 29])
    ap.add_argument("--modes", nargs="+", choices=MODES, default=list(MODES))
    ap.add_argument("--steps", type=int, default=30)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default=None, help="where the memories go (default: a temporary one)")
    args = ap.parse_args()
    text = Path(args.scenario).read_text()
    out = Path(args.out or tempfile.mkdtemp(prefix="diagnose_goals_"))
    out.mkdir(parents=True, exist_ok=True)
    jobs = [(m, s, args.steps, text, str(out)) for m in args.modes for s in args.seeds]
    # a process each: the reachable goals patch the process they run in
    with ProcessPoolExecutor(args.workers, max_tasks_per_child=1) as pool:
        curves = dict(zip([(m, s) for m, s, *_ in jobs], pool.map(_one, jobs)))
    print(f"{Path(args.scenario).name}, {args.steps} steps, seeds {args.seeds}; memories in {out}")
    print("motions to the first probe >= 95 % within 3 cm | >= 90 % within 1 cm (inf: not reached)")
    at95 = {}
    for mode in args.modes:
        at95[mode] = a = np.array([_motions_to(curves[mode, s], "success_rate", 0.95)
                                   for s in args.seeds])
        at90 = np.array([_motions_to(curves[mode, s], "success_1cm_rate", 0.90)
                         for s in args.seeds])
        print(f"  {mode:9s} 95 %: median {np.median(a):.0f}, mean {np.mean(a):.0f} "
              f"(per seed {a.astype(int) if np.isfinite(a).all() else a.tolist()}) | "
              f"1 cm: median {np.median(at90):.0f}, mean {np.mean(at90):.0f}")
    if {"random", "reachable"} <= at95.keys():
        best, random = at95["reachable"], at95["random"]
        if not np.isfinite(random).all():
            print("random goals did not reach 95 % for every seed: give more --steps")
        else:
            print(f"reachable goals against random: {np.median(best) / np.median(random):.2f} of "
                  f"the median, {np.mean(best) / np.mean(random):.2f} of the mean, fewer motions "
                  f"for {int((best < random).sum())} of {len(args.seeds)} seeds")


if __name__ == "__main__":
    sys.exit(main())
