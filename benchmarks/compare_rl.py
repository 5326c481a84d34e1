"""The side-by-side a robot-learning user asks for: SAC (Stable-Baselines3) on ``nico_life/Reach-v0``
against nico-life's developmental learner, on the same held-out targets, both counted in physical
moves and in commanded motions; then the same after the right shoulder locks.

Run:  pip install torch --index-url https://download.pytorch.org/whl/cpu; pip install -e '.[rl]'
      python benchmarks/compare_rl.py [--seeds 1 2 3] [--sac-moves 40000] [--out docs/]
      (side by side: one process a seed with --only and its own --out, then --merge their
      compare_rl.json files)

Both learners are scored on the probe's targets of each seed (``--targets`` of them on the table,
the lifelong probe's own: ``nico_life.agent.probe.Probe``), learning nothing while scored:
success is the grasp point within 3 cm of the ball; the error the distance at the end (nico-life:
after its one reach; SAC: when the episode ends, terminated or truncated after 50 moves). Moves are
every settled move of the arm or the head while learning (babbling, practice, gazes, reaches,
resets), never the scoring's.

- nico-life: ``scenarios/control.yaml``'s schedule from a small bootstrap (``--bootstrap``
  iterations a stage, 10 epochs), probed every ``--probe-every`` steps, the shoulder locked at
  ``--lock-step``.
- SAC: ``SAC("MlpPolicy", env)``, every hyperparameter Stable-Baselines3's default (learning
  rate 3e-4, buffer 1e6, batch 256, tau 0.005, gamma 0.99, train_freq 1, 100 random steps
  first), state observations, delta actions of at most 10 degrees a joint, scored every
  ``--eval-every`` moves; after ``--sac-moves`` the shoulder locks and it trains on for
  ``--lock-moves``.

- nico-life from nothing: ``scenarios/from_nothing.yaml``'s schedule (``bootstrap: none``, goal
  babbling by interest, ``chain-stereo``), probed every 2 steps, ``--nothing-steps`` steps (no
  lock).
- SAC with HER: ``obs="goal"`` (the grasp point and the ball as achieved and desired goals, the
  sparse reward), RL Zoo's FetchReach-v1 settings (``hyperparams/her.yml``: MultiInputPolicy,
  HerReplayBuffer with 4 sampled goals, strategy ``future``, buffer 1e6, batch 256, gamma 0.95,
  learning rate 1e-3, 1000 random steps first, entropy coefficient auto, net_arch [64, 64]; not
  its TimeFeatureWrapper and observation normalisation), ``--her-moves`` moves (no lock).

An environment step is one commanded motion of the arm (and a reset one more); nico-life's
motions are every commanded motion of the arm or the head (a babbled motion's stops are one).

It prints, per learner, the moves to 90 % success (mean and 95 % t interval over seeds) and,
after the lock, the moves back to 90 % of the locked ceiling, with every curve point, and writes
``compare_rl.png`` and ``compare_rl.json`` into ``--out``.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

try:  # torch's compiler (triton) segfaults when it loads after numba has compiled a kernel
    import torch._dynamo  # noqa: F401  (SAC's optimiser loads it)
except ImportError:  # no [rl] extra: the RL learners are not run
    pass

import nico_life  # noqa: F401  (registers the environment, pins the BLAS kernels)
from nico_life.agent import Agent
from nico_life.agent.probe import Probe
from nico_life.envs.reach import ReachEnv
from nico_life.scenario import parse_scenario
from nico_life.store import MemoryStore
from nico_life.sweep.stats import mean_ci

LOCK = ("r_shoulder_z", 0.0)
ROOT = Path(__file__).resolve().parents[1]
LEARNERS = ("nico-life", "nothing", "sac", "sac-her")  # --only's names, in the learners' order
SCENARIO = """\
name: compare-rl
seed: {seed}
steps: {steps}
checkpoint_every: 1000
workspace: table
world: paper  # local is its readout, learning from the senses (set alone), as measured
sensing: senses
method: local
bootstrap: {{gaze_iterations: {boot}, arm_iterations: {boot}, eye_hand_iterations: {boot}, epochs: 10}}
probe: {{every: {every}, targets: {targets}}}
snapshots: {{every: 0}}
events:
  - at: {lock}
    lock_joint: {{joint: {joint}, angle_deg: {angle}}}
"""


def nico_life_curve(seed: int, a) -> list[dict]:
    """The probe after every ``a.probe_every`` steps: [{moves, success, median_cm, locked}]."""
    text = SCENARIO.format(seed=seed, steps=a.steps, boot=a.bootstrap, every=a.probe_every,
                           targets=a.targets, lock=a.lock_step, joint=LOCK[0], angle=LOCK[1])
    sc = parse_scenario(text)
    curve, scoring = [], [0, 0]
    with tempfile.TemporaryDirectory() as d, \
            MemoryStore.create(Path(d) / "m.sqlite", scenario=text, seed=seed) as store:
        agent = Agent(sc, store)
        probe, apply_event = agent.run_probe, agent.apply_event
        scoring[1] = agent.body.motions  # the body's first move: no motion of learning
        lock_moves = [None]

        def applied(event):  # the moves (less the scoring's) when the shoulder locks
            lock_moves[0] = agent.body.moves - scoring[0]
            apply_event(event)

        def scored():
            before = agent.body.moves, agent.body.motions
            result = probe()
            scoring[0] += agent.body.moves - before[0]
            scoring[1] += agent.body.motions - before[1]
            if result is not None:
                moves = agent.body.moves - scoring[0]
                locked = bool(agent.body.locked())
                curve.append({"moves": moves, "motions": agent.body.motions - scoring[1],
                              "step": agent.step, "success": result.success_rate,
                              "median_cm": result.median_cm, "ceiling": result.ceiling,
                              "locked": locked,
                              "since_lock": moves - lock_moves[0] if locked else None})
            return result
        agent.run_probe, agent.apply_event = scored, applied
        agent.live(sc.steps)
        agent.close()
    return curve


def nothing_curve(seed: int, a) -> list[dict]:
    """nico-life from nothing (``scenarios/from_nothing.yaml``'s schedule): the probe after every
    second step, [{moves, motions, success, median_cm, locked}]."""
    import re

    text = (ROOT / "scenarios" / "from_nothing.yaml").read_text()
    for field, value in (("seed", seed), ("steps", a.nothing_steps), ("checkpoint_every", 1000)):
        text = re.sub(rf"(?m)^{field}: .*$", f"{field}: {value}", text)
    text = re.sub(r"(?m)^probe: .*$", f"probe: {{every: 2, targets: {a.targets}}}", text)
    sc = parse_scenario(text)
    curve, scoring = [], [0, 0]
    with tempfile.TemporaryDirectory() as d, \
            MemoryStore.create(Path(d) / "m.sqlite", scenario=text, seed=seed) as store:
        agent = Agent(sc, store)
        probe = agent.run_probe
        scoring[0], scoring[1] = agent.body.moves, agent.body.motions  # the body's first move

        def scored():
            before = agent.body.moves, agent.body.motions
            result = probe()
            scoring[0] += agent.body.moves - before[0]
            scoring[1] += agent.body.motions - before[1]
            if result is not None:
                curve.append({"moves": agent.body.moves - scoring[0],
                              "motions": agent.body.motions - scoring[1], "step": agent.step,
                              "success": result.success_rate, "median_cm": result.median_cm,
                              "ceiling": result.ceiling, "locked": False, "since_lock": None})
            return result
        agent.run_probe = scored
        agent.live(sc.steps)
        agent.close()
    return curve


def sac_curve(seed: int, a, *, her: bool = False) -> list[dict]:
    """SAC's score every ``a.eval_every`` moves, before and after the lock; with ``her``, SAC
    with hindsight experience replay on the goal-conditioned observation, no lock."""
    from stable_baselines3 import SAC, HerReplayBuffer
    from stable_baselines3.common.callbacks import BaseCallback
    from gymnasium.wrappers import TimeLimit

    obs = "goal" if her else "state"
    probe = Probe(seed=seed, workspace="table", targets=a.targets)
    env = TimeLimit(ReachEnv(workspace="table", obs=obs), 50)
    scorer = ReachEnv(workspace="table", obs=obs)
    curve: list[dict] = []
    model = SAC("MultiInputPolicy", env, seed=seed, verbose=0, device="cpu",
                replay_buffer_class=HerReplayBuffer,
                replay_buffer_kwargs=dict(n_sampled_goal=4, goal_selection_strategy="future"),
                buffer_size=1_000_000, batch_size=256, gamma=0.95, learning_rate=1e-3,
                learning_starts=1000, ent_coef="auto", policy_kwargs=dict(net_arch=[64, 64])) \
        if her else SAC("MlpPolicy", env, seed=seed, verbose=0, device="cpu")
    lock_moves = [None]

    def score(locked: bool) -> None:
        errors = []
        scorer.reset(seed=seed)
        if locked:
            scorer.body.lock_joint(*LOCK)
        for target in probe.targets_cm:
            obs, info = scorer.reset(options={"target_cm": target})
            for _ in range(50):
                action, _ = model.predict(obs, deterministic=True)
                obs, _, terminated, _, info = scorer.step(action)
                if terminated:
                    break
            errors.append(info["distance_cm"])
        errors = np.array(errors)
        moves = env.unwrapped.moves
        curve.append({"moves": moves, "motions": moves, "success": float(np.mean(errors <= 3.0)),
                      "median_cm": float(np.median(errors)), "locked": locked,
                      "ceiling": probe.ceiling(dict([LOCK]) if locked else {}),
                      "since_lock": moves - lock_moves[0] if locked else None})

    class Score(BaseCallback):
        def __init__(self, locked: bool):
            super().__init__()
            self.locked, self.next = locked, env.unwrapped.moves + a.eval_every

        def _on_step(self) -> bool:
            if env.unwrapped.moves >= self.next:
                score(self.locked)
                self.next += a.eval_every
            return True

    score(False)
    model.learn(a.her_moves if her else a.sac_moves, callback=Score(False))
    if her:
        env.close()
        scorer.close()
        return curve
    env.unwrapped.body.lock_joint(*LOCK)  # the same lock, and SAC trains on
    lock_moves[0] = env.unwrapped.moves
    score(True)
    model.learn(a.lock_moves, callback=Score(True), reset_num_timesteps=False)
    env.close()
    scorer.close()
    return curve


def _her(seed: int, a) -> list[dict]:
    every, a.eval_every = a.eval_every, a.her_eval_every
    try:
        return sac_curve(seed, a, her=True)
    finally:
        a.eval_every = every


def moves_to(curve: list[dict], *, share: float, locked: bool,
             unit: str = "motions") -> float | None:
    """Motions (or moves; since the lock, for ``locked``) to the first score >= ``share`` of the
    ceiling (of 1 before the lock); None when never within the budget."""
    for p in (p for p in curve if p["locked"] == locked):
        if p["success"] >= share * (p["ceiling"] if locked else 1.0):
            return p["since_lock"] if locked else p[unit]
    return None


def _summary(name: str, curves: list[list[dict]]) -> dict:
    free = [moves_to(c, share=0.9, locked=False) for c in curves]
    moves = [moves_to(c, share=0.9, locked=False, unit="moves") for c in curves]
    lock = [moves_to(c, share=0.9, locked=True) for c in curves]
    return {"learner": name, "to_90": free, "to_90_ci": mean_ci(free),
            "to_90_moves": moves, "to_90_moves_ci": mean_ci(moves),
            "after_lock_to_90_of_ceiling": lock, "after_lock_ci": mean_ci(lock),
            "best": [max(p["success"] for p in c if not p["locked"]) for c in curves],
            "budget": [max(p["motions"] for p in c) for c in curves]}


def _shown(ci: dict, values: list) -> str:
    """``mean [95 % interval] (each seed's)``; moves cannot be negative: the interval is cut
    at 0. A seed that never got there within the budget shows as ``-``."""
    each = ", ".join("-" if v is None else f"{v:.0f}" for v in values)
    if any(v is None for v in values):
        return f"not all within the budget ({each})"
    if ci["ci95"] is None:
        return f"{ci['mean']:.0f}"
    return f"{ci['mean']:.0f} [{max(ci['ci95'][0], 0):.0f}, {ci['ci95'][1]:.0f}] ({each})"


def _plot(curves: dict[str, list[list[dict]]], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    colours = ("tab:red", "tab:blue", "tab:green", "tab:purple")
    for (name, runs), colour in zip(curves.items(), colours):
        for i, c in enumerate(runs):
            for ax, locked in zip(axes, (False, True)):
                pts = [p for p in c if p["locked"] == locked]
                if not pts:
                    continue
                x = [p["since_lock"] if locked else p["motions"] for p in pts]
                ax.plot(x, [100 * p["success"] for p in pts],
                        color=colour, alpha=0.8, label=name if i == 0 else None)
    axes[0].set(title="from scratch", xlabel="motions (an environment step is one)",
                ylabel="success within 3 cm (%)", xscale="symlog", xlim=(0, None))
    axes[1].set(title="after the shoulder locks (r_shoulder_z at 0°)",
                xlabel="physical moves since the lock", xlim=(0, None))
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(out / "compare_rl.png", dpi=110)


def report(curves: dict[str, list], seconds: dict[str, float], seeds: list, targets: int,
           out: Path) -> None:
    """The table (printed), compare_rl.json and compare_rl.png in ``out``."""
    summaries = [_summary(n, c) for n, c in curves.items()]
    print(f"seeds {seeds}, {targets} held-out table targets each; motions and moves while "
          "learning (an environment step is one of each)")
    print("| learner | motions to 90 % success | moves to 90 % | best success | moves after the "
          "lock to 90 % of its ceiling | budget (motions) | wall time |")
    print("|---|---|---|---|---|---|---|")
    for s in summaries:
        print(f"| {s['learner']} | {_shown(s['to_90_ci'], s['to_90'])} | "
              f"{_shown(s['to_90_moves_ci'], s['to_90_moves'])} | "
              f"{100 * np.mean(s['best']):.0f} % | "
              f"{_shown(s['after_lock_ci'], s['after_lock_to_90_of_ceiling'])} | "
              f"{max(s['budget'])} | {seconds[s['learner']]:.0f} s |")
    (out / "compare_rl.json").write_text(json.dumps({"seeds": seeds, "targets": targets,
                                                     "summaries": summaries, "curves": curves,
                                                     "seconds": seconds}, indent=1))
    _plot(curves, out)
    print(f"curves: {out / 'compare_rl.json'}, plot: {out / 'compare_rl.png'}")


def merged(files: list[Path]) -> tuple[dict, dict, list, int]:
    """The curves of several runs of this script (e.g. one a seed, run side by side), as one."""
    curves: dict[str, list] = {}
    seconds: dict[str, float] = {}
    seeds, targets = [], None
    for f in files:
        got = json.loads(f.read_text())
        for name, runs in got["curves"].items():  # an environment step is one motion: an RL
            for p in (p for c in runs for p in c):  # learner's file from before motions counted
                if name.startswith("SAC"):
                    p.setdefault("motions", p["moves"])
        for name, runs in got["curves"].items():
            curves.setdefault(name, []).extend(runs)
            seconds[name] = seconds.get(name, 0.0) + got["seconds"][name]
        seeds += [s for s in got["seeds"] if s not in seeds]
        targets = got["targets"]
    return curves, seconds, seeds, targets


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--targets", type=int, default=50)
    ap.add_argument("--bootstrap", type=int, default=200, help="nico-life: iterations a stage")
    ap.add_argument("--steps", type=int, default=140, help="nico-life: lifelong steps")
    ap.add_argument("--probe-every", type=int, default=5)
    ap.add_argument("--lock-step", type=int, default=70)
    ap.add_argument("--sac-moves", type=int, default=40_000)
    ap.add_argument("--lock-moves", type=int, default=10_000)
    ap.add_argument("--eval-every", type=int, default=2_500)
    ap.add_argument("--nothing-steps", type=int, default=40, help="nico-life from nothing: steps")
    ap.add_argument("--her-moves", type=int, default=20_000, help="SAC+HER: RL Zoo's budget")
    ap.add_argument("--her-eval-every", type=int, default=1_000)
    ap.add_argument("--only", choices=LEARNERS, nargs="+", default=None)
    ap.add_argument("--quick", action="store_true",
                    help="a smoke test: one seed, tiny budgets (what the test suite runs)")
    ap.add_argument("--merge", type=Path, nargs="+", default=None,
                    help="compare_rl.json files of earlier runs (e.g. a seed each): one table")
    ap.add_argument("--out", type=Path, default=Path("docs"))
    a = ap.parse_args()
    if a.quick:
        a.seeds, a.targets, a.bootstrap, a.steps, a.probe_every, a.lock_step = [1], 4, 20, 4, 2, 2
        a.sac_moves, a.lock_moves, a.eval_every, a.nothing_steps = 300, 100, 150, 4
        a.her_moves, a.her_eval_every = 1_100, 550
    a.out.mkdir(parents=True, exist_ok=True)
    if a.merge:
        report(*merged(a.merge), a.out)
        return
    curves, seconds = {}, {}
    learners = {"nico-life": nico_life_curve, "nico-life from nothing": nothing_curve,
                "SAC": sac_curve, "SAC+HER": lambda seed, a: _her(seed, a)}
    for name, fn in learners.items():
        if a.only and LEARNERS[list(learners).index(name)] not in a.only:
            continue
        t = time.perf_counter()
        curves[name] = []
        for seed in a.seeds:
            curves[name].append(fn(seed, a))
            last = curves[name][-1][-1]
            print(f"{name} seed {seed}: {last['moves']} moves, last score "
                  f"{100 * last['success']:.0f} % ({time.perf_counter() - t:.0f} s so far)",
                  file=sys.stderr, flush=True)
        seconds[name] = time.perf_counter() - t
    report(curves, seconds, a.seeds, a.targets, a.out)


if __name__ == "__main__":
    main()
