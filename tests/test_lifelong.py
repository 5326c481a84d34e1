"""A learner that keeps getting better, and the metrics that show it: the probe (held-out
targets, reached without learning) and the ceiling of what the body can reach at all."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from conftest import cli, stats_json
from nico_life.agent.probe_report import probe_adaptation, probe_curve
from nico_life.body.kinematics import RIGHT_ARM, forward_cm
from nico_life.skills.tools.reachability import ceiling, nearest_reach_cm
from nico_life.skills.tools.workspace import joint_bounds, sample_arm_configs

# a small bootstrap, then practice: the eye-hand skill puts the ball down on the table and looks
LEARNS = """\
name: learns
seed: 3
steps: 60
checkpoint_every: 20
workspace: table
world: paper  # local is its readout
sensing: senses
method: local
bootstrap: {gaze_iterations: 300, arm_iterations: 300, eye_hand_iterations: 150, epochs: 10}
schedule:
  babble: {gaze: 1, arm: 2, eye_hand: 3}
  replay_epochs: 1
  reach_attempts: 4
probe: {every: 30, targets: 50}
"""


def brute_force_cm(targets, locked, rng, *, poses=2_000_000):
    """The nearest hand position over many random poses with the locks applied."""
    lo, hi = joint_bounds(RIGHT_ARM)
    best = np.full(len(targets), np.inf)
    for _ in range(poses // 250_000):
        q = rng.uniform(lo, hi, (250_000, 4))
        for name, deg in locked.items():
            q[:, RIGHT_ARM.index(name)] = deg
        hand = forward_cm(dict(zip(RIGHT_ARM, q.T)), points=("r_grasp",))["r_grasp"]
        best = np.minimum(best, cKDTree(hand).query(targets)[0])
    return best


def test_the_ceiling_matches_brute_force():
    rng = np.random.default_rng(3)
    _, targets, _ = sample_arm_configs(rng, 60, "table")
    locked = {"r_shoulder_z": 0.0}
    fast = nearest_reach_cm(targets, locked=locked)
    brute = brute_force_cm(targets, locked, rng)
    assert np.all(fast <= brute + 0.01), "never further than brute force finds"
    assert np.all(fast >= brute - 0.5), "brute force's random poses lie ~0.3 cm apart at worst"
    clear = np.abs(brute - 3.0) > 0.5
    assert np.array_equal((fast <= 3.0)[clear], (brute <= 3.0)[clear])
    share = ceiling(targets, locked=locked)
    assert share == np.mean(fast <= 3.0) and 0.75 < share < 0.97, "the locked arm misses a few"
    assert nearest_reach_cm(targets).max() < 0.1, "the whole arm reaches every table target"
    far = np.array([[100.0, -20.0, 80.0]])
    assert nearest_reach_cm(far)[0] == pytest.approx(brute_force_cm(far, {}, rng)[0], abs=0.3)


@pytest.mark.slow
def test_practice_makes_a_later_probe_beat_the_first(tmp_path):
    (tmp_path / "learns.yaml").write_text(LEARNS)
    run = cli("run", tmp_path / "learns.yaml", "--db", tmp_path / "l.db", "--quiet")
    assert run.returncode == 0, run.stderr
    s = stats_json(tmp_path / "l.db")
    first, *_, last = s["probe"]
    assert [p["step"] for p in s["probe"]] == [0, 30, 60]
    assert first["ceiling"] == last["ceiling"] == 1.0
    # measured: 86 % -> 96 % within 3 cm, median 1.42 -> 0.89 cm (a ratio of 0.63)
    assert last["median_cm"] <= 0.8 * first["median_cm"], s["probe"]
    assert last["success_rate"] >= first["success_rate"], s["probe"]
    assert last["estimate_cm"] < first["estimate_cm"], "the eye-hand estimate is what improves"


def test_the_probe_metrics_of_each_event():
    lock = (300, "lock_joint", {"joint": "r_shoulder_z", "angle_deg": 0.0})
    unlock = (600, "unlock_joint", {"joint": "r_shoulder_z"})
    rates = {0: 0.80, 100: 0.90, 200: 0.94, 300: 0.96, 400: 0.70, 500: 0.80, 600: 0.82,
             700: 0.93, 800: 0.97, 900: 0.98}
    probes = [{"step": s, "success_rate": r, "median_cm": 2 - r, "ceiling": 0.85 if 300 < s <= 600
               else 1.0} for s, r in rates.items()]
    first, second = probe_adaptation([unlock, lock], probes)  # any order: sorted by step
    assert first["event"] == "lock_joint(joint=r_shoulder_z, angle_deg=0.0)"
    assert first["before"]["step"] == 300 and first["after"]["step"] == 400
    assert first["plateau"]["success_rate"] == pytest.approx((0.70 + 0.80 + 0.82) / 3)
    assert first["recovery_steps"] is None, "never back at 96 % while locked"
    assert first["ceiling"] == 0.85 and first["ceiling_steps"] == 300, "0.82 >= 0.95 * 0.85"
    assert first["plateau_vs_ceiling"] == pytest.approx(first["plateau"]["success_rate"] / 0.85)
    assert "backward_transfer" not in first
    assert second["before"]["step"] == 600
    assert second["recovery_steps"] == 200, "back at the 96 % from before the lock at step 800"
    assert second["ceiling"] == 1.0
    assert second["backward_transfer"] == pytest.approx((0.93 + 0.97 + 0.98) / 3 - 0.96)
    assert probe_adaptation([lock], []) == [{**probe_adaptation([lock], [])[0]}]
    assert probe_adaptation([lock], [])[0]["before"] is None


def test_a_probe_that_saw_nothing_has_no_estimate_error():
    (point,) = probe_curve([(0, "probe:success_rate", 0.0), (0, "probe:median_cm", 12.5),
                            (0, "probe:seen_rate", 0.0), (0, "probe:ceiling", 1.0),
                            (0, "reach_error_cm", 3.0)])
    assert point == {"step": 0, "success_rate": 0.0, "success_1cm_rate": None, "median_cm": 12.5,
                     "estimate_cm": None, "arm_cm": None, "seen_rate": 0.0, "ceiling": 1.0}
