"""GWR speed and memory: training rate at 6000 neurons, batch BMU, memory, the paper-sized job.

Run:  python benchmarks/bench_gwr.py [--runs 5]
Every rate is the median of several runs; the JIT compile time is measured in a fresh process with
an empty numba cache, and the cached start-up in a second fresh process.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

STARTUP = (
    "import time; t = time.perf_counter(); import numpy as np; from nico_life.gwr import GWR, GWRParams; "
    "m = GWR(3, GWRParams(0.5, 0.7), rng=np.random.default_rng(0)); "
    "m.fit(np.random.default_rng(1).uniform(0, 9, (300, 3)), epochs=1); m.bmu(np.zeros((2, 3))); "
    "m.drain_changes(); m.apply_changes(m.snapshot()); print(time.perf_counter() - t)"
)


def startup_seconds(cache_dir: str | None) -> float:
    env = dict(os.environ)
    if cache_dir:
        env["NUMBA_CACHE_DIR"] = cache_dir
    out = subprocess.run([sys.executable, "-c", STARTUP], env=env, capture_output=True, text=True,
                         check=True)
    return float(out.stdout.strip().splitlines()[-1])


def arm_babbling(rng: np.random.Generator, iterations: int = 1000, samples: int = 14910):
    """Random arm poses in the practical ranges, interpolated along each motion (as in the paper)."""
    from nico_life.body.kinematics import JOINTS, RIGHT_ARM, forward_cm

    lo = np.array([JOINTS[j].lower_deg for j in RIGHT_ARM])
    hi = np.array([JOINTS[j].upper_deg for j in RIGHT_ARM])
    poses = rng.uniform(lo, hi, (iterations, 4))
    per = np.full(iterations - 1, samples // (iterations - 1))
    per[: samples - per.sum()] += 1
    q = np.concatenate([a + np.linspace(0, 1, k, endpoint=False)[:, None] * (b - a)
                        for a, b, k in zip(poses[:-1], poses[1:], per)])
    hand = forward_cm(dict(zip(RIGHT_ARM, q.T)), points=("r_grasp",))["r_grasp"]
    return hand, q


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=int, default=5)
    args = ap.parse_args()

    with tempfile.TemporaryDirectory() as cold:
        compile_s = startup_seconds(cold)
    startup_seconds(None)  # make sure the default cache is filled
    cached_s = np.median([startup_seconds(None) for _ in range(3)])
    print(f"jit compile (empty cache, fresh process): {compile_s:.2f} s")
    print(f"start-up with the on-disk cache:          {cached_s:.2f} s (median of 3)")
    rng = np.random.default_rng(0)
    m = training_rate(rng, args.runs)
    batch_bmu(m, rng, args.runs)
    map_memory(rng)
    paper_arm_job()


def full_map(dim: int, params, rng, seed: int):
    from nico_life.gwr import GWR

    m = GWR(dim, params, rng=np.random.default_rng(seed))
    while m.n_neurons < 6000:
        m.fit(rng.uniform(0, 60, (100_000, dim)), epochs=1)
    return m


def training_rate(rng, runs: int):
    """Training a 3-D map that already holds 6000 neurons; returns the map."""
    from nico_life.gwr import GWRParams

    m = full_map(3, GWRParams(0.5, 0.7), rng, 1)
    rates = []
    for _ in range(runs):
        X = rng.uniform(0, 60, (200_000, 3))
        t = time.perf_counter()
        m.fit(X, epochs=1)
        rates.append(len(X) / (time.perf_counter() - t))
    print(f"train 3-D map at {m.n_neurons} neurons:       {np.median(rates):,.0f} samples/s "
          f"(median of {runs}; target >= 150,000)")
    return m


def batch_bmu(m, rng, runs: int) -> None:
    import numba

    Q = rng.uniform(0, 60, (10_000, 3))
    m.bmu(Q)
    for threads in sorted({1, numba.config.NUMBA_NUM_THREADS}):
        numba.set_num_threads(threads)
        times = []
        for _ in range(max(7, runs)):
            t = time.perf_counter()
            m.bmu(Q)
            times.append(time.perf_counter() - t)
        print(f"bmu of 10,000 queries vs {m.n_neurons} neurons, {threads} thread(s): "
              f"{1e3 * np.median(times):.2f} ms (median; target <= 5 ms)")
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)


def map_memory(rng) -> None:
    """Memory of a 6000-neuron 4-D map with its edges."""
    from nico_life.gwr import GWRParams

    m4 = full_map(4, GWRParams(0.1, 0.5), rng, 2)
    m4.drain_changes()  # as after a checkpoint: the journal holds nothing
    print(f"memory of a {m4.n_neurons}-neuron 4-D map with {len(m4.edges)} edges: "
          f"{m4.nbytes() / 1e6:.2f} MB (target <= 4 MB)")


def paper_arm_job() -> None:
    """The paper-sized job: the arm stage's two maps and their links."""
    from nico_life.gwr import GWR, GWRParams
    from nico_life.hebbian import Association

    hand, joints = arm_babbling(np.random.default_rng(3))
    t0 = time.perf_counter()
    sensory = GWR(3, GWRParams(0.5, 0.7), rng=np.random.default_rng(4)).fit(hand)
    t1 = time.perf_counter()
    motor = GWR(4, GWRParams(0.1, 0.5), rng=np.random.default_rng(5)).fit(joints)
    t2 = time.perf_counter()
    assoc = Association(sensory, motor)
    assoc.learn(hand, joints)
    t3 = time.perf_counter()
    print(f"paper-sized arm job ({len(hand)} samples x 40 epochs): total {t3 - t0:.2f} s "
          f"[sensory 3-D {t1 - t0:.2f} s -> {sensory.n_neurons} neurons, "
          f"motor 4-D {t2 - t1:.2f} s -> {motor.n_neurons} neurons, Hebbian {t3 - t2:.2f} s; "
          f"connected {assoc.connected('sensory')}/{assoc.connected('motor')}]")


if __name__ == "__main__":
    main()
