"""PRIEST's prediction hook and the privileged PriestOracle (CrowdSurfer's expert)."""

from __future__ import annotations

import numpy as np
import pytest

from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv
from crowdnav_bench.planners.priest import PriestPlanner
from crowdnav_bench.planners.priest.oracle import PriestOracle, gap_ahead, load_state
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


# Lobby's west wall has its inner face at x = 0.1 from y = -0.1 to 24.1; facing it from x = 2
# the robot's disc (0.2 m) has 1.7 m to go.
FACING_THE_WALL = {"start": (2.0, 10.0, np.pi), "goal": (20.0, 10.0)}


def test_wall_gap_is_how_far_the_robot_drives_straight_before_touching_a_wall():
    env = CrowdNavEnv(world="lobby", num_pedestrians=0)
    env.reset(seed=0, options=FACING_THE_WALL)
    oracle = PriestOracle(env=env, wall_brake=True, **SMALL)
    gap = oracle.wall_gap()
    assert gap == pytest.approx(1.7, abs=1e-3)
    for _ in range(100):
        *_, info = env.step([0.5, 0.0])
        if info["static_collision"]:
            break
    travelled = 2.0 - float(info["pose"][0])
    assert info["static_collision"] and travelled == pytest.approx(gap, abs=0.06)


def test_wall_brake_caps_the_speed_near_a_wall_and_only_there():
    env = CrowdNavEnv(world="lobby", num_pedestrians=0)
    obs, _ = env.reset(seed=0, options=FACING_THE_WALL)
    free = PriestOracle(env=env, **SMALL)
    braked = PriestOracle(env=env, wall_brake=True, **SMALL)
    fast = {"velocity": np.array([0.9, 0.0], np.float32)}
    for planner in (free, braked):
        planner.reset({"seed": 0})
    # 1.7 m from the wall the cap (sqrt(2 x 1.6) m/s) is above full speed: nothing changes.
    assert np.array_equal(free.act(obs | fast), braked.act(obs | fast))
    while braked.wall_gap() > 0.25:  # creep up to the wall
        obs, *_ = env.step([0.3, 0.0])
    for planner in (free, braked):
        planner.reset({"seed": 0})
    # The goal is behind: PRIEST alone keeps going; the governor brakes as hard as it may.
    assert free.act(obs | fast)[0] > 0.85
    assert braked.act(obs | fast)[0] == pytest.approx(0.9 - 0.1)  # dv_max x control period


def test_gap_ahead_is_where_the_disc_meets_a_point_of_its_corridor():
    def one(x: float, y: float) -> float:
        return gap_ahead(np.array([x]), np.array([y]), 0.5)

    assert one(2.0, 0.0) == pytest.approx(1.5)
    assert one(2.0, 0.3) == pytest.approx(2.0 - 0.4)  # sqrt(0.5^2 - 0.3^2)
    assert one(2.0, -0.55) == pytest.approx(2.0)  # in the slack beside the swept path
    assert one(2.0, 0.7) == np.inf and one(-1.0, 0.0) == np.inf
    assert gap_ahead(np.array([3.0, 2.0]), np.array([0.0, 0.0]), 0.5) == pytest.approx(1.5)


def test_pedestrian_gap_measures_to_the_person_ahead():
    env = CrowdNavEnv(world="lobby", num_pedestrians=35)
    env.reset(seed=0, options=FACING_THE_WALL)
    oracle = PriestOracle(env=env, pedestrian_brake=True, **SMALL)
    robot = env.sim.robot
    env.sim.ped_pos[:] = [robot.x + 5.0, robot.y]  # everyone behind (the robot faces -x) ...
    env.sim.ped_pos[0] = [robot.x - 1.2, robot.y]  # ... but one, 1.2 m ahead
    assert oracle.pedestrian_gap() == pytest.approx(1.2 - 0.5, abs=1e-9)  # 0.2 + 0.3 m discs
