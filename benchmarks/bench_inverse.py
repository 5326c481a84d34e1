"""The ``maps`` arm's inverse at the paper's size: milliseconds a target, free and with a joint held.

Run:  python benchmarks/bench_inverse.py [--targets 200] [--runs 10] [--seed 0] [--against DIR]

Teaches a ``maps`` arm the paper's 1000 babbling motions (40 epochs; 3000 motor neurons) and
prints the median over ``--runs`` passes of the time ``ArmSkill.command`` takes a target, for
``--targets`` reachable hand positions: every joint free, and the shoulder held at 0 as a locked
arm plans (two sets of descents: from the neurons near the held angle and from those whose hand
is nearest). ``--against DIR`` also times the inverse kernel of the code in DIR
(``DIR/nico_life/kernels/neuron_models.py``, e.g. an older commit's) and this one on the same
models and targets, pass by pass, and prints both medians and their ratio, and whether their
answers agree: a comparison in one process (the machines are shared and noisy).
"""

from __future__ import annotations

import argparse
import importlib.util
import time
from pathlib import Path

import numpy as np

from nico_life.body import RIGHT_ARM
from nico_life.kernels import neuron_models as kernel
from nico_life.skills.nico import build_nico
from nico_life.skills.tools.workspace import joint_bounds
from nico_life.streams import Streams


def per_target_ms(fn, targets: np.ndarray, runs: int) -> list[float]:
    """The time ``fn(targets)`` takes a target, ms, for each of ``runs`` passes."""
    fn(targets[:2])  # compiled (and the models solved) before timing
    out = []
    for _ in range(runs):
        t = time.perf_counter()
        fn(targets)
        out.append(1e3 * (time.perf_counter() - t) / len(targets))
    return out


def commands(arm):
    return lambda targets: [arm.command(t) for t in targets]


def kernel_of(tree: Path):
    """The inverse kernel module of the code in ``tree``, compiled beside this one's."""
    spec = importlib.util.spec_from_file_location(
        "other_neuron_models", tree / "nico_life" / "kernels" / "neuron_models.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def compare(arm, targets: np.ndarray, runs: int, tree: Path) -> None:
    """This kernel's inverse against ``tree``'s on the same models, interleaved pass by pass."""
    other = kernel_of(tree)
    points, coef, anchor = arm.model.table()
    outputs = arm.model.outputs_at_neurons()
    lo, hi = joint_bounds(RIGHT_ARM)
    kw = dict(fixed=np.zeros(4), free=np.ones(4), starts=4, m=arm.model.params.blend,
              iterations=12, lower=lo, upper=hi)
    fns = {name: (lambda mod: lambda t: mod.inverse(points, coef, anchor, outputs, t, **kw))(mod)
           for name, mod in (("this", kernel), ("against", other))}
    times = {name: [] for name in fns}
    for _ in range(runs):
        for name, fn in fns.items():
            times[name] += per_target_ms(fn, targets, 1)
    this, base = (float(np.median(times[n])) for n in ("this", "against"))
    agree = np.allclose(fns["this"](targets), fns["against"](targets), atol=1e-9)
    print(f"  kernel, free:    this {this:.3f} ms, {tree} {base:.3f} ms a target; ratio "
          f"{base / this:.2f}x; the same answers: {agree}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--targets", type=int, default=200)
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--against", type=Path, default=None, help="a tree whose kernel to time too")
    args = ap.parse_args()
    with build_nico(seed=args.seed, workspace="table", method="maps", epochs=40,
                    streams=Streams(args.seed), experience_capacity=0) as nico:
        arm, body = nico.skills.arm, nico.world.body
        arm.learn(arm.collect(nico.world, 1000).rows)
        lo, hi = joint_bounds(RIGHT_ARM)
        targets = []
        for q in np.random.default_rng([args.seed, 1]).uniform(lo, hi, (args.targets, 4)):
            body.move_to(dict(zip(RIGHT_ARM, q)))
            targets.append(body.hand_position_cm())
        targets = np.array(targets)
        print(f"maps arm: {arm.motor.n_neurons} motor neurons, {len(targets)} targets, "
              f"median of {args.runs} passes")
        free = np.median(per_target_ms(commands(arm), targets, args.runs))
        print(f"  command, free:   {free:.3f} ms a target")
        # the record of 24 clear moves that kept the shoulder at 0 and moved the others
        state = arm.health.get_state()
        arm.health.set_state(dict(state, angle=[0.0, *state["angle"][1:]],
                                  recent=[[0.0, 10.0 * k, 5.0 * k, -5.0 * k] for k in range(24)]))
        held = np.median(per_target_ms(commands(arm), targets, args.runs))
        print(f"  command, held:   {held:.3f} ms a target (joints kept: {sorted(arm.fixed_joints())})")
        arm.health.set_state(state)
        if args.against is not None:
            compare(arm, targets, args.runs, args.against)


if __name__ == "__main__":
    main()
