"""``nico_life/Reach-v0``: Gymnasium's checker on both observation modes, registration on import,
seeding and determinism, a scenario's lock through the environment, a vector of two."""

import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import nico_life  # noqa: F401  (registers nico_life/Reach-v0)
from conftest import TINY
from nico_life.envs.reach import STATE_FIELDS, SUCCESS_BONUS, ReachEnv


@pytest.mark.parametrize("kwargs", [dict(), dict(obs="pixels"),
                                    dict(head=True, action="absolute", render_mode="rgb_array")])
def test_gymnasium_checker_passes_without_a_warning(kwargs):
    env = gym.make("nico_life/Reach-v0", **kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # every warning the checker could raise is a failure
        check_env(env.unwrapped)
    env.close()


def test_stable_baselines3_checker_passes():
    sb3 = pytest.importorskip("stable_baselines3.common.env_checker")
    for obs in ("state", "pixels"):
        env = ReachEnv(obs=obs)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            sb3.check_env(env, warn=True)
        env.close()


@pytest.mark.parametrize("order", ["import nico_life, gymnasium", "import gymnasium, nico_life"])
def test_make_works_after_importing_nico_life_either_way(order):
    code = f"{order}; e = gymnasium.make('nico_life/Reach-v0'); print(e.spec.max_episode_steps)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "50"
    cheap = subprocess.run([sys.executable, "-c", "import sys, nico_life; print('gymnasium' in "
                            "sys.modules)"], capture_output=True, text=True)
    assert cheap.stdout.strip() == "False", "import nico_life stays cheap: no Gymnasium"


def test_a_seed_gives_the_same_episode():
    env = gym.make("nico_life/Reach-v0")
    first, _ = env.reset(seed=3)
    actions = [np.array([0.5, -0.2, 0.1, -0.8], np.float32)] * 4
    run = [env.step(a) for a in actions]
    again, _ = env.reset(seed=3)
    assert np.array_equal(first, again)
    rerun = [env.step(a) for a in actions]
    for (o1, r1, t1, _, i1), (o2, r2, t2, _, i2) in zip(run, rerun):
        assert np.array_equal(o1, o2) and r1 == r2 and t1 == t2 and i1 == i2
    other, _ = env.reset(seed=4)
    assert not np.array_equal(first, other)
    assert first.shape == (len(STATE_FIELDS),) and first.dtype == np.float32
    assert first[2] == 1.0, "the head centres the ball: seen"
    env.close()


def test_the_reward_and_the_success_at_the_hand():
    env = ReachEnv()
    env.reset(seed=0)
    home = env.body.hand_position_cm()
    _, info = env.reset(options={"target_cm": home})  # the ball where the hand already is
    assert info["distance_cm"] < 1.0
    _, reward, terminated, truncated, info = env.step(np.zeros(4, np.float32))
    assert terminated and not truncated and info["is_success"]
    assert reward == pytest.approx(SUCCESS_BONUS - info["distance_cm"])
    _, info = env.reset(seed=0)
    _, reward, terminated, _, info = env.step(np.zeros(4, np.float32))
    assert not terminated and reward == pytest.approx(-info["distance_cm"]) and reward < -3
    assert info["moves"] == 2, "the reset's move home and the step's"
    env.close()


def test_a_scenario_lock_through_the_environment_lowers_the_ceiling(tmp_path):
    sc = tmp_path / "lock.yaml"
    sc.write_text(TINY.replace("at: 8", "at: 1"))  # the shoulder locks at episode 1
    env = gym.make("nico_life/Reach-v0", scenario=sc)
    env.reset(seed=0)
    free = env.unwrapped.ceiling(100)
    assert env.unwrapped.body.locked() == {}
    env.reset()
    assert env.unwrapped.body.locked() == {"r_shoulder_z": 0.0}
    locked = env.unwrapped.ceiling(100)
    assert free >= 0.95 and locked < free - 0.1, (free, locked)
    env.step(np.array([1.0, 0, 0, 0], np.float32))  # the shoulder is commanded, and stays
    assert abs(env.unwrapped.body.angles()["r_shoulder_z"]) < 0.5
    env.reset(seed=0)  # a seed starts the scenario over: unlocked
    assert env.unwrapped.body.locked() == {}
    env.close()


def test_two_environments_step_as_a_vector():
    envs = gym.vector.SyncVectorEnv([lambda: gym.make("nico_life/Reach-v0") for _ in range(2)])
    obs, _ = envs.reset(seed=[1, 2])
    assert obs.shape == (2, len(STATE_FIELDS)) and not np.array_equal(obs[0], obs[1])
    obs, reward, term, trunc, _ = envs.step(envs.action_space.sample())
    assert obs.shape == (2, len(STATE_FIELDS)) and reward.shape == (2,)
    envs.close()


def test_the_pixels_and_the_scene():
    env = ReachEnv(obs="pixels", render_mode="rgb_array", render_size=(320, 240))
    obs, _ = env.reset(seed=1)
    assert obs["image"].shape == (60, 80, 3) and obs["image"].dtype == np.uint8
    assert obs["angles"].shape == (6,)
    frame = env.render()
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8 and frame.std() > 5
    env.close()


def test_bad_arguments_say_what_to_choose():
    with pytest.raises(ValueError, match="obs='rgb'; choose one of 'state', 'pixels'"):
        ReachEnv(obs="rgb")
    with pytest.raises(ValueError, match="workspace"):
        ReachEnv(workspace="moon")


def test_the_readme_env_lines_run():
    from conftest import ROOT

    readme = (ROOT / "docs" / "tutorials" / "gymnasium.md").read_text()
    marker = "<!-- the lines below run as tests/test_env.py::test_the_readme_env_lines_run -->"
    block = readme.split(marker, 1)[1].split("```python\n", 1)[1].split("```", 1)[0]
    scope: dict = {}
    exec(compile(block, "docs/tutorials/gymnasium.md", "exec"), scope)
    assert scope["obs"].shape == (9,) and isinstance(scope["reward"], float)
    scope["env"].close()


def test_the_goal_observation_is_a_goal_env_with_a_sparse_reward():
    from gymnasium.utils.env_checker import check_env

    from nico_life.envs.reach import ReachEnv

    env = ReachEnv(obs="goal")
    try:
        check_env(env, skip_render_check=True)
        obs, _ = env.reset(seed=3)
        assert set(obs) == {"observation", "achieved_goal", "desired_goal"}
        np.testing.assert_allclose(obs["achieved_goal"], env.body.hand_position_cm() / 100, atol=1e-6)
        np.testing.assert_allclose(obs["desired_goal"], env.body.ball_position_cm() / 100, atol=1e-6)
        _, reward, terminated, _, info = env.step(env.action_space.sample())
        assert reward == (0.0 if info["is_success"] else -1.0)
        goals = np.zeros((4, 3))
        near, far = goals + [0.02, 0, 0], goals + [0.04, 0, 0]
        assert list(env.compute_reward(near, goals, {})) == [0.0] * 4
        assert list(env.compute_reward(far, goals, {})) == [-1.0] * 4
    finally:
        env.close()
    state = ReachEnv(obs="state")
    assert not hasattr(state, "compute_reward"), "only a goal env relabels"
    state.close()
