"""The interaction suite's gym ids: registered on import, conformant, and deterministic.

The six worlds' ids are checked one test per id (tests/envs/test_env.py); a suite env is small
and quick (a check and a 200-step rollout take well under a second), so every suite id gets
the same checks here without slowing the suite down.
"""

import gymnasium as gym
import numpy as np
import pytest
from helpers import check_env_both, rollout_digest

import crowdnav_bench
from crowdnav_bench.envs.registration import SUITE_IDS, gym_id
from crowdnav_bench.world.loader import SUITE_SCENARIOS, load_world

IDS = crowdnav_bench.SUITE_ENV_IDS


def test_suite_ids_are_registered_beside_the_six_worlds():
    assert IDS == tuple(f"CrowdNav-Suite-{title}-v0" for title in SUITE_IDS)
    assert len(IDS) == len(SUITE_SCENARIOS) == 8
    assert not set(IDS) & set(crowdnav_bench.ALL_ENV_IDS)
    for env_id in IDS:
        assert env_id in gym.registry
    assert gym_id("doorway", 0) == "CrowdNav-Suite-Doorway-v0"
    assert gym_id("doorway", 1) is None  # the suite exists at the standard env only
    assert gym_id("lobby", 1) == "CrowdNav-Lobby-v1"


@pytest.mark.parametrize("env_id", IDS)
def test_checkers_and_same_seed_rollout(env_id):
    check_env_both(env_id)
    assert rollout_digest(env_id) == rollout_digest(env_id)


@pytest.mark.parametrize("title", ["Doorway", "StandingGroup"])
def test_reset_begins_the_scenarios_trial_with_a_fresh_crowd(title):
    env = gym.make(f"CrowdNav-Suite-{title}-v0").unwrapped
    world = load_world(SUITE_IDS[title][0])
    _, info = env.reset(seed=3)
    start = world.robot_start
    assert info["pose"].tolist() == [start.x, start.y, start.yaw]
    assert info["goal_world"].tolist() == list(world.route[0])
    assert info["time_limit"] == world.interaction.time_limit
    assert len(env.sim.ped_pos) == SUITE_IDS[title][1]
    first = env.sim.ped_pos.copy()
    for _ in range(5):
        env.step((0.5, 0.0))
    env.reset(seed=3)  # the same trial again: same crowd, robot back at the start
    assert np.array_equal(env.sim.ped_pos, first)
    env.reset(seed=4)
    assert not np.array_equal(env.sim.ped_pos, first)
    # explicit start/goal and keep_crowd still work as in every world
    _, info = env.reset(options={"goal": (5.0, 2.0), "keep_crowd": True})
    assert info["goal_world"].tolist() == [5.0, 2.0]
