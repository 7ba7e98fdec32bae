"""PRIEST's prediction hook and the privileged PriestOracle (CrowdSurfer's expert)."""

from __future__ import annotations

import numpy as np
import pytest

from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv
from crowdnav_bench.planners.priest import PriestPlanner
from crowdnav_bench.planners.priest.oracle import PriestOracle, load_state
from crowdnav_bench.planners.priest.prediction import ConstantVelocity
from crowdnav_bench.planning import available_planners

SMALL = {"num_samples": 30, "iterations": 3}


@pytest.fixture(scope="module")
def env():
    return CrowdNavEnv(world="lobby", num_pedestrians=35)


def drive(env, planner, steps: int, seed: int) -> list[np.ndarray]:
    obs, _ = env.reset(seed=seed)
    planner.reset({"seed": seed})
    cmds = []
    for _ in range(steps):
        cmds.append(planner.act(obs))
        obs, *_ = env.step(cmds[-1])
    return cmds


def test_default_prediction_hook_reproduces_priest_bit_for_bit(env):
    """No predictor and the explicit constant-velocity predictor drive the same bits."""
    plain = drive(env, PriestPlanner(**SMALL), 25, seed=3)
    hooked = drive(env, PriestPlanner(predictor=ConstantVelocity(10), **SMALL), 25, seed=3)
    assert np.array_equal(np.array(plain), np.array(hooked))
    assert np.abs(np.array(plain)).sum() > 0  # it moved


def test_oracle_predicts_the_crowd_of_a_parked_robot(env):
    """With the robot held, the predictions are where the pedestrians then are (the scratch copy
    lacks only pymunk's contact cache: sub-millimetre drift)."""
    obs, _ = env.reset(seed=11)
    for _ in range(30):  # let the crowd get going
        env.step([0.0, 0.0])
    oracle = PriestOracle(env=env, robot_motion="parked", **SMALL)
    times = np.arange(1, 31) * env.cfg.control_period
    predicted = oracle.predictor.predict_world(times, None)  # (N, 30, 2)
    actual = []
    for _ in range(30):
        env.step([0.0, 0.0])
        actual.append(env.sim.ped_pos.copy())
    actual = np.transpose(np.array(actual), (1, 0, 2))
    moved = np.hypot(*(actual[:, -1] - actual[:, 0]).T)
    assert moved.max() > 1.0  # people walked meanwhile
    error = np.hypot(*(predicted - actual).transpose(2, 0, 1))
    assert error.max() < 5e-3


def test_scratch_copy_follows_the_simulator_under_the_same_commands(env):
    env.reset(seed=4)
    for _ in range(20):
        env.step([0.6, 0.2])
    oracle = PriestOracle(env=env, **SMALL)
    scratch = oracle.predictor.scratch
    load_state(scratch, env.sim)
    for k in range(20):
        cmd = (0.7, 0.4 * np.sin(0.3 * k))
        env.step(cmd)
        scratch.step(cmd)
    assert np.abs(scratch.ped_pos - env.sim.ped_pos).max() < 5e-3
    assert scratch.robot == env.sim.robot  # the robot is kinematic: exact


def test_oracle_plans_against_the_rollout(env):
    oracle = PriestOracle(env=env, every=3, **SMALL)
    cmds = drive(env, oracle, 7, seed=5)
    assert all(np.all(np.isfinite(c)) for c in cmds)
    assert oracle.predictor.rollouts == 3  # steps 0, 3 and 6
    keep = oracle.predictor.last["indices"]
    assert len(keep) <= oracle.predictor.max_pedestrians
    assert oracle.debug["chosen"].shape == (50, 2)


def test_oracle_needs_the_env_and_is_not_a_benchmark_planner():
    assert "priest_oracle" not in available_planners()
    oracle = PriestOracle(**SMALL)
    obs = {"goal": np.array([3.0, 0.0]), "velocity": np.zeros(2)}
    with pytest.raises(RuntimeError, match="needs the env"):
        oracle.act(obs)
