"""Env versions: what each id fixes, and how run specs record them."""

import warnings

import gymnasium as gym
import pytest

import crowdnav_bench  # noqa: F401 - registers the ids
from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv
from crowdnav_bench.envs.registration import register_envs
from crowdnav_bench.envs.versions import ENV_VERSIONS, STANDARD_VERSION
from crowdnav_bench.eval.spec import RunSpec
from crowdnav_bench.sim.config import CrowdConfig


def test_the_standard_crowd_is_pedsims_and_v0_is_the_standard_env():
    assert CrowdConfig().robot_reaction == "pedsim"
    assert STANDARD_VERSION == 0 and RunSpec("blind", "lobby", 5, 0).env_version == 0
    with warnings.catch_warnings(record=True) as caught:
        register_envs()  # pytest puts its filters first in every test; ours go back in front
        env = gym.make("CrowdNav-Lobby-v0", num_pedestrians=3)
    assert not [w for w in caught if "out of date" in str(w.message)]  # v1 is no upgrade
    base = env.unwrapped
    assert base.cfg.crowd.robot_reaction == "pedsim" and base.planner.search == "astar"
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    assert env.step(env.action_space.sample())[0]["scan"].shape == (1080,)
    env.close()


def test_v1_is_the_env_of_the_earlier_results_and_overrides_still_apply():
    base = gym.make("CrowdNav-Lobby-v1", num_pedestrians=3).unwrapped
    assert base.cfg.crowd.robot_reaction == "attentive" and base.planner.search == "dijkstra"
    mixed = CrowdNavEnv(
        num_pedestrians=3, version=1, sim_config={"crowd": {"radius": 0.25}}, global_search="astar"
    )
    assert mixed.cfg.crowd.robot_reaction == "attentive" and mixed.cfg.crowd.radius == 0.25
    assert mixed.planner.search == "astar"
    assert CrowdNavEnv(num_pedestrians=3).cfg.crowd.robot_reaction == "pedsim"


def test_an_unknown_version_is_refused_by_name():
    with pytest.raises(ValueError, match=r"unknown env version 7; known: 0 \(.*\), 1 \("):
        CrowdNavEnv(num_pedestrians=3, version=7)
    with pytest.raises(ValueError, match="unknown env version 3"):
        RunSpec.from_dict({"planner": "blind", "world": "lobby", "peds": 5, "seed": 0,
                           "env_version": 3})  # fmt: skip


def test_specs_stored_without_a_version_read_as_v1_and_round_trip():
    old = {"planner": "blind", "world": "lobby", "peds": 5, "seed": 0}
    assert RunSpec.from_dict(old).env_version == 1 == max(ENV_VERSIONS)
    new = RunSpec("blind", "lobby", 5, 0)
    assert RunSpec.from_dict(new.to_dict()) == new and new.to_dict()["env_version"] == 0
