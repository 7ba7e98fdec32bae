"""One observation space for every world, so that a policy moves between worlds."""

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest

import crowdnav_bench
from crowdnav_bench.envs.crowd_nav_env import OBS_DISTANCE_BOUND, CrowdNavEnv
from crowdnav_bench.world.errors import MAX_EXTENT_SIDE

PEDSIM = ["worlds/pedsim/social_contexts.xml", "worlds/pedsim/airport_activities.xml"]


def test_every_world_has_the_same_spaces():
    envs = [gym.make(i, num_pedestrians=0) for i in sorted(crowdnav_bench.ALL_ENV_IDS)]
    envs += [CrowdNavEnv(path, num_pedestrians=0) for path in PEDSIM]
    first = envs[0]
    for env in envs[1:]:
        assert env.observation_space == first.observation_space, env.unwrapped.world.name
        assert env.action_space == first.action_space
    goal = first.observation_space["goal"]
    assert (goal.low == -OBS_DISTANCE_BOUND).all() and (goal.high == OBS_DISTANCE_BOUND).all()
    for env in envs:
        env.close()


def test_the_bound_holds_every_loadable_world():
    # A world file is at most MAX_EXTENT_SIDE a side; the values are clipped to its diagonal
    # + 1 m, so they never leave the space.
    assert math.hypot(MAX_EXTENT_SIDE, MAX_EXTENT_SIDE) + 1.0 <= OBS_DISTANCE_BOUND


def test_a_goal_outside_the_world_is_clipped_to_its_diagonal_and_stays_in_the_space():
    env = CrowdNavEnv("lobby", num_pedestrians=0, global_plan=False)
    e = env.world.extent
    span = math.hypot(e.width, e.height) + 1.0
    start = env.world.robot_start
    far = (e.xmax + 400.0, e.ymax + 400.0)
    obs, _ = env.reset(seed=0, options={"start": (start.x, start.y, 0.0), "goal": far})
    for _ in range(3):
        assert env.observation_space.contains(obs)
        assert np.abs(obs["goal"]).max() == np.float32(span)  # the clip of the world, as before
        assert np.abs(obs["path"]).max() <= np.float32(span)
        obs, *_ = env.step((0.5, 0.1))
    env.close()


def test_gymnasium_check_env_finds_every_observation_inside_the_space():
    from gymnasium.utils.env_checker import check_env

    env = gym.make("CrowdNav-Freiburg-v0")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    about_obs = [str(w.message) for w in caught if "observation" in str(w.message).lower()]
    assert about_obs == []
    env.close()


def test_a_policy_saved_in_lobby_loads_with_a_freiburg_env(tmp_path):
    pytest.importorskip("torch")
    sb3 = pytest.importorskip("stable_baselines3")

    lobby = gym.make("CrowdNav-Lobby-v0", num_pedestrians=3)
    model = sb3.PPO("MultiInputPolicy", lobby, n_steps=16, batch_size=16, n_epochs=1, seed=0,
                    policy_kwargs={"net_arch": [16]}, device="cpu")  # fmt: skip
    model.learn(total_timesteps=16)
    model.save(tmp_path / "lobby_policy")
    lobby.close()

    freiburg = gym.make("CrowdNav-Freiburg-v0", num_pedestrians=3)
    loaded = sb3.PPO.load(tmp_path / "lobby_policy", env=freiburg, device="cpu")
    assert loaded.observation_space == freiburg.observation_space
    obs, _ = freiburg.reset(seed=1)
    action, _ = loaded.predict(obs, deterministic=True)
    assert freiburg.action_space.contains(action)
    np.testing.assert_array_equal(action, model.predict(obs, deterministic=True)[0])
    loaded.learn(total_timesteps=16)  # and trains on in the new world
    freiburg.close()


def test_drl_vo_network_input_is_the_same_in_every_world():
    # DRL-VO's policy sees its preprocessed input (image and sub-goal in [-1, 1]), never the
    # env's goal and path boxes; its shipped weights hold that space.
    from crowdnav_bench.baselines.drl_vo.preprocess import DrlVoObservation

    spaces = [
        DrlVoObservation(gym.make(i, num_pedestrians=0)).observation_space
        for i in ("CrowdNav-Lobby-v0", "CrowdNav-Freiburg-v0", "CrowdNav-Hospital-v1")
    ]
    assert spaces[0] == spaces[1] == spaces[2]
