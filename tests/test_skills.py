"""Each skill learns: after --quick-sized training its test error is far below an untrained model's.

The untrained model of a skill is the same skill fed only the first two babbling samples (the
smallest map a GWR can be), so it answers every query with one of two commands.
"""

import numpy as np
import pytest

from nico_life.body import NicoBody
from nico_life.evaluation import QUICK_PROTOCOL, Protocol, arm_trials, gaze_trials, reach_trials, run_repeat
from nico_life.skills.arm import REST_POSE, ArmSkill
from nico_life.skills.eye_hand import EyeHandSkill
from nico_life.skills.gaze import GazeSkill
from nico_life.skills.perception import Eye
from nico_life.skills.workspace import centring_head_angles, sample_arm_configs

ITER = QUICK_PROTOCOL.gaze_iterations
EPOCHS = QUICK_PROTOCOL.epochs
TRIALS = 60


def untrained(skill_cls, *args, rng, data, **kw):
    skill = skill_cls(*args, rng=rng, epochs=1, **kw)
    skill.learn(*[d[:2] for d in data])
    return skill


@pytest.fixture(scope="module")
def world():
    rng = np.random.default_rng(0)
    with NicoBody(seed=0) as body:
        eye = Eye(body, rng=rng)
        gaze_data = GazeSkill.collect(body, eye, rng, ITER)
        gaze = GazeSkill(rng=rng, epochs=EPOCHS)
        gaze.learn(*gaze_data)
        body.move_to(REST_POSE)
        arm = ArmSkill(rng=rng, epochs=EPOCHS)
        arm_data = arm.collect(body, rng, ITER)
        arm.learn(*arm_data)
        yield rng, body, eye, gaze, gaze_data, arm, arm_data


def test_gaze_learns(world):
    rng, body, eye, gaze, data, _, _ = world
    assert len(data[0]) > 0.9 * 6.41 * ITER  # intermediate observations along each motion
    raw = untrained(GazeSkill, rng=rng, data=data)
    trained = gaze_trials(body, eye, gaze, np.random.default_rng(1), TRIALS, lambda n: None)
    before = gaze_trials(body, eye, raw, np.random.default_rng(1), TRIALS, lambda n: None)
    assert trained["median_px"] < 0.3 * before["median_px"], (trained, before)


def test_arm_learns(world):
    rng, body, _, _, _, arm, data = world
    assert len(data[0]) == round(14910 * ITER / 1000)
    raw = untrained(ArmSkill, rng=rng, data=data)
    trained = arm_trials(body, arm, np.random.default_rng(2), TRIALS, lambda n: None)
    before = arm_trials(body, raw, np.random.default_rng(2), TRIALS, lambda n: None)
    assert trained["median_cm"] < 0.3 * before["median_cm"], (trained, before)


@pytest.mark.parametrize("method", ["paper", "local"])
def test_eye_hand_learns(world, method):
    rng, body, eye, gaze, _, arm, arm_data = world
    gaze.method = arm.method = method
    try:
        trained = EyeHandSkill(arm, rng=rng, epochs=EPOCHS, method=method)
        H, Q, A, cancelled = trained.collect(body, eye, gaze, rng, ITER, "table")
        assert len(H) + cancelled == ITER and len(H) > 0.7 * ITER
        # every kept sample has the hand centred in the eye: its head angles centre the hand, up to
        # the centring tolerance (2.25 px = 1.9 degrees) and the fingers hiding part of the ball
        ang, ok = centring_head_angles(H[:20])
        assert ok.all() and np.abs(ang - A[:20]).max() < 3.0
        trained.learn(H, Q, A)
        raw = EyeHandSkill(arm, rng=rng, epochs=1, method=method)
        raw.head.fit(A[:2])
        raw.assoc.learn(A[:2], H[:2])
        _, targets, _ = sample_arm_configs(np.random.default_rng(3), TRIALS, "table")
        after = reach_trials(body, eye, gaze, trained, targets, lambda n: None)
        before = reach_trials(body, eye, gaze, raw, targets, lambda n: None)
        assert after["median_cm"] < 0.5 * before["median_cm"], (after, before)
        assert after["success_rate"] > before["success_rate"] + 0.2
        assert after["seen_rate"] >= 0.95  # the quickly trained gaze may lose a ball now and then
    finally:
        gaze.method = arm.method = "paper"


def test_targets_are_reachable_and_centrable():
    rng = np.random.default_rng(4)
    for ws in ("table", "free"):
        q, hand, head = sample_arm_configs(rng, 50, ws)
        assert q.shape == (50, 4) and hand.shape == (50, 3)
        assert np.all(head[:, 0] >= -65) and np.all(head[:, 0] <= 65)
        assert np.all(head[:, 1] >= -45) and np.all(head[:, 1] <= 25)
    with pytest.raises(ValueError, match="workspace"):
        sample_arm_configs(rng, 5, "kitchen")


def test_runs_are_reproducible_for_a_seed():
    tiny = Protocol(30, 30, 30, 15, 2, 15, 10, 1)
    a = run_repeat(7, tiny, stage="all", method="local")
    b = run_repeat(7, tiny, stage="all", method="local")
    a.pop("seconds"), b.pop("seconds")
    assert a == b
    c = run_repeat(8, tiny, stage="arm")
    assert c["arm"] != a["arm"]
